"""A feedback page, opened in a real headless chromium, shows its text and its locus plot."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from rootlocus_grader.report.figures import REFERENCE_COLOUR, STUDENT_COLOUR
from rootlocus_grader.report.outputs import write_submission_reports
from rootlocus_grader.report.records import Curve, LocusPicture, QuestionResult, SubmissionResult
from tests.support import CHROMIUM, require

pytestmark = pytest.mark.browser


def _chromium() -> str:
    require(os.path.exists(CHROMIUM), f"Debian's chromium ({CHROMIUM}) is not installed here")
    return CHROMIUM


def _branches(num, den, gains) -> tuple[Curve, ...]:
    roots = np.array([np.sort_complex(np.roots(np.polyadd(den, k * np.asarray(num))))
                      for k in gains])
    return tuple(Curve(tuple(roots[:, j].real), tuple(roots[:, j].imag))
                 for j in range(roots.shape[1]))


def _rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])


def _chromium_args(profile: Path) -> list[str]:
    return [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", f"--user-data-dir={profile}"]


def test_feedback_page_renders_text_and_plot(tmp_path):
    num, den = [1.0, 2.0], [1.0, 5.0, 8.0, 6.0]
    gains = np.concatenate([[0.0], np.logspace(-3, 3, 300)])
    picture = LocusPicture(reference=_branches(num, den, gains),
                           student=_branches(num, den, gains[::15]))
    questions = (
        QuestionResult("q1", 2.0, 2.0, "passed", "omega_n: correct; zeta: correct", "h1"),
        QuestionResult("q4", 1.5, 3.0, "partial", "your points lie on the locus but cover 40 %",
                       "Use logarithmically spaced gains.", picture=picture),
    )
    result = SubmissionResult("alice", "alice.ipynb", "graded", "", questions, (), 2.0, 5.0)
    write_submission_reports(tmp_path / "out", result, title="A small root-locus exercise")
    page = tmp_path / "out" / "feedback" / "alice.html"
    shot = tmp_path / "shot.png"
    subprocess.run([*_chromium_args(tmp_path / "profile"), f"--screenshot={shot}",
                    "--window-size=1000,1400", page.as_uri()],
                   check=True, capture_output=True, timeout=120)
    dom = subprocess.run([*_chromium_args(tmp_path / "profile2"), "--dump-dom", page.as_uri()],
                         check=True, capture_output=True, text=True, timeout=120).stdout
    assert "A small root-locus exercise" in dom and "Score:" in dom
    assert "Use logarithmically spaced gains." in dom and "partly right" in dom

    pixels = matplotlib.image.imread(str(shot))[..., :3]
    assert pixels.shape[:2] == (1400, 1000)
    assert pixels.std() > 0.05                          # not a blank page
    dark_text = (pixels.max(axis=2) < 0.35).sum()
    assert dark_text > 2_000                            # the page's text is drawn
    for colour, least in ((REFERENCE_COLOUR, 300), (STUDENT_COLOUR, 100)):
        close = np.abs(pixels - _rgb(colour)).max(axis=2) < 0.12
        rows = np.nonzero(close.any(axis=1))[0]
        assert close.sum() > least, colour
        assert rows.min() > 150                         # in the plot, below the page header
