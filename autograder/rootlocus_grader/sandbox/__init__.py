"""Where a submission runs: the sandbox plan, bubblewrap and fork-server kernels, jails, limits and work directories."""
