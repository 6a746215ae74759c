"""Locus exercises answered exactly as their texts say, judged by the spec's own comparator.

The open loop of each exercise comes from the lesson's own locked cells, executed here; the
answer is encoded and decoded as the grader's kernel payload is, so what is judged is what the
grader would see. An answer that follows the text to the letter must earn full marks, and what
the texts say of sparser or cluttered answers must be what the judge does with them.
"""

from __future__ import annotations

import gc
from pathlib import Path

import matplotlib
import nbformat
import numpy as np
import pytest

from rootlocus_grader.codec import decode
from rootlocus_grader.kernel.encode import encode
from rootlocus_grader.author.spec import load_spec
from rootlocus import OpenLoop, evans_rules

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

LESSONS = Path(__file__).resolve().parents[2] / "lessons"


def _lesson(prefix: str) -> tuple[Path, nbformat.NotebookNode]:
    (path,) = LESSONS.glob(f"{prefix}_*.ipynb")
    return path, nbformat.read(path, as_version=4)


def _run_cells(nb: nbformat.NotebookNode, cell_ids: list[str]) -> dict:
    """Execute the named (given, locked) cells of a lesson in order; return their namespace."""
    namespace: dict = {"display": lambda *args, **kwargs: None}
    sources = {cell.get("id"): cell.source for cell in nb.cells}
    frozen = gc.get_freeze_count()
    with np.printoptions(), matplotlib.rc_context():      # the cells' settings stay in them
        for cell_id in cell_ids:
            source = "\n".join(line for line in sources[cell_id].splitlines() if not line.startswith("%"))
            exec(compile(source, f"<{cell_id}>", "exec"), namespace)  # noqa: S102 - the kit's own lesson
    if not frozen:      # the setup cell freezes its kernel's heap; this process is the test run's
        gc.unfreeze()
    namespace.pop("display")
    return namespace


def _judge(prefix: str, question_id: str, answer, num, den, sign: int):
    path, _ = _lesson(prefix)
    question = load_spec(path.with_name(path.stem + ".checks.toml")).question(question_id)
    reference = {"num": list(map(float, num)), "den": list(map(float, den)), "sign": sign}
    return question.check(decode(encode(answer)), reference)


def _roots(num, den, gains, *, order: bool) -> np.ndarray:
    rows = [np.roots(np.polyadd(den, k * np.asarray(num, dtype=float))) for k in gains]
    return np.array([np.sort_complex(r) if order else r for r in rows])


def _figure(roots: np.ndarray, *, style: str, extra=None):
    fig, ax = plt.subplots()
    if style in ("branches", "branch markers"):
        for branch in roots.T:
            ax.plot(branch.real, branch.imag, "-" if style == "branches" else ".")
    else:
        ax.plot(roots.real.ravel(), roots.imag.ravel(), ".", ms=2)
    if extra is not None:
        extra(ax)
    return fig


@pytest.fixture(scope="module")
def lesson4_system():
    _, nb = _lesson("04")
    ns = _run_cells(nb, ["l04-02", "flight-condition", "l04-04", "l04-31", "l04-36", "l04-44"])
    loop = ns["rl"].OpenLoop.from_coeffs(num=ns["num_mq"], den=ns["den_mq"])
    meeting = [abs(float(p.gain)) for p in ns["rl"].evans_rules(loop).breakaway_points
               if float(p.gain) < 0]
    assert len(meeting) == 1
    return ns["num_mq"], ns["den_mq"], meeting[0]


@pytest.mark.parametrize("style", ["branches", "branch markers", "scatter"])
@pytest.mark.parametrize("order", [True, False], ids=["sorted", "numpy-order"])
def test_lesson4_q7_done_as_the_text_says_earns_full_marks(lesson4_system, style, order):
    num, den, meeting = lesson4_system
    # "M_q = 0, at least 1000 values with |M_q| logarithmically spaced from 1e-3 to 1e4, and the
    # gain at which the two roots meet"
    gains = -np.concatenate([[0.0], np.logspace(-3, 4, 1000), [meeting]])
    fig = _figure(_roots(num, den, gains, order=order), style=style)
    result = _judge("04", "q7", fig, num, den, -1)
    plt.close(fig)
    assert result.fraction == 1.0, result.message


def test_lesson4_q7_without_the_meeting_gain_jumps_across_it_as_the_tip_says(lesson4_system):
    """A log grid alone has no root near the meeting point and still earns full marks; with the
    meeting gain, a root lies on it."""
    num, den, meeting = lesson4_system
    loop = OpenLoop.from_coeffs(num=list(num), den=list(den))
    (point,) = [p for p in evans_rules(loop).breakaway_points if float(p.gain) < 0]
    where = complex(point.s)
    for extra, full in (([], False), ([meeting], True)):
        gains = -np.concatenate([[0.0], np.logspace(-3, 4, 400), extra])
        roots = _roots(num, den, gains, order=True)
        nearest = np.min(np.abs(roots - where)) / abs(where)
        assert (nearest < 1e-6) if full else (nearest > 0.02)
        fig = _figure(roots, style="branches")
        result = _judge("04", "q7", fig, num, den, -1)
        plt.close(fig)
        assert result.fraction == 1.0, result.message


@pytest.fixture(scope="module")
def lesson2_system():
    _, nb = _lesson("02")
    ns = _run_cells(nb, ["41b396f8", "dcdaa6a9", "e6ba6be9", "584a7614"])
    return ns["num_a1"], ns["den_a1"]


@pytest.mark.parametrize("lowest", [-5, -4, -3, -2])
def test_lesson2_q11_with_150_gains_per_decade_earns_full_marks(lesson2_system, lowest):
    num, den = lesson2_system
    gains = np.concatenate([[0.0], np.logspace(lowest, 4, 150 * (4 - lowest) + 1)])
    answer = {"gains": gains, "roots": _roots(num, den, gains, order=False)}
    result = _judge("02", "q11", answer, num, den, +1)
    assert result.fraction == 1.0, result.message


@pytest.mark.parametrize("per_decade", [5, 20])
def test_lesson2_q11_a_log_sweep_of_five_or_more_per_decade_is_joined_everywhere(lesson2_system,
                                                                                 per_decade):
    num, den = lesson2_system
    gains = np.concatenate([[0.0], np.logspace(-4, 4, per_decade * 8 + 1)])
    answer = {"gains": gains, "roots": _roots(num, den, gains, order=False)}
    result = _judge("02", "q11", answer, num, den, +1)
    assert result.fraction == 1.0, result.message


@pytest.mark.parametrize("gains", [np.concatenate([[0.0], np.logspace(-4, 4, 3 * 8 + 1)]),
                                   np.linspace(0.0, 1e4, 1201)], ids=["3 per decade", "linear"])
def test_lesson2_q11_three_per_decade_or_an_even_sweep_draws_two_of_four_branches(lesson2_system,
                                                                                   gains):
    num, den = lesson2_system
    answer = {"gains": gains, "roots": _roots(num, den, gains, order=False)}
    result = _judge("02", "q11", answer, num, den, +1)
    assert result.fraction == 0.5 and "2 of its 4 branches" in result.message, result.message
