"""The instructor side of a lesson: check specs, validation, releases of student notebooks, the
student workspace, the Gradescope bundle, sample classes."""
