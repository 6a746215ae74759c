"""Locus exercises answered exactly as their texts say, judged by the spec's own comparator.

The open loop of each exercise comes from the lesson's own locked cells, executed here; the
answer is encoded and decoded as the grader's kernel payload is, so what is judged is what the
grader would see. An answer that follows the text to the letter must earn full marks; the
sparser or cluttered answers the texts warn against must not.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import nbformat
import numpy as np
import pytest

from rootlocus_grader.codec import decode
from rootlocus_grader.kernel.encode import encode
from rootlocus_grader.author.spec import load_spec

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
    with np.printoptions(), matplotlib.rc_context():      # the cells' settings stay in them
        for cell_id in cell_ids:
            source = "\n".join(line for line in sources[cell_id].splitlines() if not line.startswith("%"))
            exec(compile(source, f"<{cell_id}>", "exec"), namespace)  # noqa: S102 - the kit's own lesson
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
    ns = _run_cells(nb, ["l04-02", "flight-condition", "l04-04", "l04-44"])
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


def test_lesson4_q7_without_the_meeting_gain_falls_short_as_the_tip_warns(lesson4_system):
    num, den, _ = lesson4_system
    gains = -np.concatenate([[0.0], np.logspace(-3, 4, 400)])
    fig = _figure(_roots(num, den, gains, order=True), style="branches")
    result = _judge("04", "q7", fig, num, den, -1)
    plt.close(fig)
    assert result.fraction < 1.0 and "missing or too sparsely sampled" in result.message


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


def test_lesson2_q11_a_sweep_several_times_sparser_leaves_gaps(lesson2_system):
    num, den = lesson2_system
    gains = np.concatenate([[0.0], np.logspace(-4, 4, 20 * 8 + 1)])
    answer = {"gains": gains, "roots": _roots(num, den, gains, order=False)}
    result = _judge("02", "q11", answer, num, den, +1)
    assert result.fraction < 1.0 and "missing or too sparsely sampled" in result.message


def _circle(ax):
    theta = np.linspace(0.0, 2 * np.pi, 400)
    ax.plot(3 * np.cos(theta), 3 * np.sin(theta), color="0.7")


def _axis_lines(ax):
    ax.axhline(0.0, color="0.7")
    ax.axvline(0.0, color="0.7")


@pytest.mark.parametrize(("extra", "full"), [(None, True), (_axis_lines, True), (_circle, False)],
                         ids=["locus only", "with two-point axis lines", "with a dense circle"])
def test_lesson2_q12_every_plotted_point_counts_as_the_text_says(lesson2_system, extra, full):
    num, den = lesson2_system
    gains = -np.concatenate([[0.0], np.logspace(-4, 4, 1201)])
    fig = _figure(_roots(num, den, gains, order=False), style="scatter", extra=extra)
    result = _judge("02", "q12", fig, num, den, -1)
    plt.close(fig)
    assert (result.fraction == 1.0) is full, result.message
