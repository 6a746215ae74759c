"""Test-suite wide settings: a headless matplotlib backend for tests and doctests."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
