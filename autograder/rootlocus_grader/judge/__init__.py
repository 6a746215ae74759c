"""Grader-side judging of decoded answers against references: the comparators and the limited check server."""
