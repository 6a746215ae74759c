"""Names shared by every stage of the grader, the student-kernel side included (stdlib only).

They mark what the grader owns in a notebook (its metadata key, the ids of its probe cells),
the one mime type answers leave the kernel in, and the kernelspec graded notebooks are pinned to.
Keeping them here, apart from the stages that use them, keeps those stages free of import cycles.
"""

from __future__ import annotations

GRADER_KEY = "rootlocus_grader"
"""The key of the grader's own entries in notebook and cell metadata."""

PROBE_PREFIX = "rlg-probe-"
"""The id prefix of the snapshot cells the grader appends after each answer cell."""

KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
"""The kernelspec every graded notebook is pinned to."""

ANSWERS_MIME = "application/x-rootlocus-answers+json"
"""The mime type of the one display_data message a snapshot cell publishes."""

FIGURES_DRAWN = "figures_drawn"
"""Key under the executed notebook's ``metadata["rootlocus_grader"]`` (set by the grader after
the run) saying whether the kernel drew its figures as images."""

LESSON_KEY = "rootlocus_lesson"
"""The key of a released notebook's metadata naming its lesson: ``{"name": ..., "title": ...}``.
It stays in the notebook the student saves, so a notebook of another lesson is recognised."""
