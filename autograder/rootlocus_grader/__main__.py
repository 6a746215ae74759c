"""``python -m rootlocus_grader``: the same as the ``rootlocus-grader`` command."""

from __future__ import annotations

import sys

from rootlocus_grader.cli import main

if __name__ == "__main__":
    sys.exit(main())
