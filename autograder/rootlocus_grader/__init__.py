"""rootlocus_grader: release, execute and grade the rootlocus-kit lesson notebooks."""
