"""The instructor side of a lesson: check specs, releases of student notebooks, sample classes."""
