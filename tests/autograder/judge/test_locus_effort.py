"""Locus credit is monotone in honest effort, and full at the effort each exercise text asks for.

For every locus question of every lesson, the open loop is read from the lesson's solution
notebook, executed through the grader's own path (``run_solution``). Honest answers are that
locus sampled at 10 to 320 gains per decade, on logarithmic and linear gain grids, with and
without the event gains the course library finds (breakaway and crossing gains), given as the
question's gains and roots and drawn as figures (one line per branch, or all roots as one
scatter). A denser sampling never earns less; the sampling the text asks for earns full marks.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rootlocus_grader.author.spec import load_spec
from rootlocus_grader.codec import AxesData, FigureData, LineData
from rootlocus_grader.run.pipeline import GradeOptions, load_lesson, run_solution, spec_path_of

LESSONS = Path(__file__).resolve().parents[3] / "lessons"
LOCUS_QUESTIONS = [(path.name, question.id)
                   for path in sorted(LESSONS.glob("[0-9][0-9]_*.ipynb"))
                   for question in load_spec(spec_path_of(path)).questions
                   if question.kind == "locus"]

TEXT_ASKS = {
    # lesson, question: (lowest |k|, highest |k|, gains per decade, event gains asked for)
    ("02_evans_rules.ipynb", "q11"): (1e-4, 1e4, 150, False),    # "150 gains per decade,
    ("02_evans_rules.ipynb", "q12"): (1e-4, 1e4, 150, False),    #  starting at 1e-4, to 1e4"
    ("04_phugoid_short_period.ipynb", "q7"): (1e-3, 1e4, 1000 / 7, True),  # ">= 1000 values,
    #   1e-3 to 1e4, and the gain at which the two roots meet"
    ("06_designing_to_requirements.ipynb", "q5"): (1e-4, 1e3, 300, False),  # "to about -1e3,
    #   a few hundred values per decade"
}
"""What each locus exercise's text asks a student to sample (read from the texts)."""

DENSITIES = (10, 20, 40, 80, 160, 320)
"""Gains per decade tried, in order of effort: each grid refines the one before it (it holds
all of its gains and one more between each two), as a student who samples more does. Between
grids that do not refine each other (30 and 40 per decade) the gains fall at other places
relative to a break-in point, where the roots move fastest, and a branch covered by one
sampling may be missed by the other."""


@pytest.fixture(scope="module")
def solutions():
    """Lesson file name -> its references, from executing its solution notebook."""
    cache: dict[str, dict] = {}

    def references(name: str) -> dict:
        if name not in cache:
            lesson = load_lesson(LESSONS / name)
            cache[name] = run_solution(lesson, GradeOptions(sandbox="none"))[0].values
        return cache[name]

    return references


def _system(solutions, name: str, question_id: str):
    question = load_spec(spec_path_of(LESSONS / name)).question(question_id)
    values = solutions(name)[question_id]
    num_name, den_name = question.system
    num = np.asarray(values[num_name], dtype=float)
    den = np.asarray(values[den_name], dtype=float)
    return question, num, den


def _event_gains(num, den, sign) -> np.ndarray:
    from rootlocus import OpenLoop, root_locus_map

    data = root_locus_map(OpenLoop.from_coeffs(num=list(num), den=list(den)), sign=sign)
    return np.abs(np.asarray(data.event_gains, dtype=float))


def _gains(grid: str, low: float, high: float, density: float, events: np.ndarray) -> np.ndarray:
    decades = round(float(np.log10(high / low)))
    count = int(round(density * decades)) + 1
    if grid == "log":
        magnitudes = np.logspace(np.log10(low), np.log10(low) + decades, count)
    else:
        magnitudes = np.linspace(0.0, high, count)
    return np.unique(np.concatenate([[0.0], magnitudes, events]))


def _roots(num, den, gains) -> np.ndarray:
    """The roots of d + k n at every gain, each row sorted (as ``numpy.sort_complex`` does)."""
    from rootlocus.geometry import closed_loop_roots

    padded = np.concatenate([np.zeros(len(den) - len(num)), num])
    return np.sort(closed_loop_roots(padded, den, gains), axis=1)


def _figure(lines) -> FigureData:
    return FigureData(axes=(AxesData(lines=tuple(LineData(x=np.real(line), y=np.imag(line),
                                                          label="") for line in lines),
                                     xlabel="Re", ylabel="Im"),))


def _answers(question, gains, roots):
    """The honest forms of one sampling: gains and roots (where the question asks for them),
    one line per branch, and one scatter of every root."""
    forms = {"branch lines": _figure(list(roots.T)), "scatter": _figure([roots.ravel()])}
    if len(question.answers) == 2:
        forms["gains and roots"] = {"gains": gains, "roots": roots}
    return forms


def _credit(question, num, den, answer) -> float:
    reference = {"num": list(num), "den": list(den), "sign": question.sign}
    return question.check(answer, reference).fraction


@pytest.mark.kernel
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("name, question_id", LOCUS_QUESTIONS)
def test_locus_credit_never_falls_with_denser_honest_sampling(solutions, name, question_id):
    question, num, den = _system(solutions, name, question_id)
    low, high, _, _ = TEXT_ASKS[(name, question_id)]
    sign = question.sign
    events = _event_gains(num, den, sign)
    curves: dict[tuple[str, bool, str], list[float]] = {}
    for grid in ("log", "linear"):
        for with_events in (False, True):
            for density in DENSITIES:
                gains = sign * _gains(grid, low, high, density,
                                      events if with_events else np.array([]))
                roots = _roots(num, den, gains)
                for form, answer in _answers(question, gains, roots).items():
                    curves.setdefault((grid, with_events, form), []).append(
                        _credit(question, num, den, answer))
    falls = {key: credits for key, credits in curves.items()
             if any(b < a for a, b in zip(credits, credits[1:]))}
    assert falls == {}, f"credit by density {DENSITIES}: {falls}"
    log_full = [credits[-1] for (grid, _, _), credits in curves.items() if grid == "log"]
    assert log_full == [1.0] * len(log_full), curves


@pytest.mark.kernel
@pytest.mark.parametrize("name, question_id", LOCUS_QUESTIONS)
def test_the_sampling_the_text_asks_for_earns_full_marks(solutions, name, question_id):
    question, num, den = _system(solutions, name, question_id)
    low, high, density, events_asked = TEXT_ASKS[(name, question_id)]
    events = _event_gains(num, den, question.sign)
    for with_events in ((True,) if events_asked else (False, True)):
        gains = question.sign * _gains("log", low, high, density,
                                       events if with_events else np.array([]))
        roots = _roots(num, den, gains)
        for form, answer in _answers(question, gains, roots).items():
            assert _credit(question, num, den, answer) == 1.0, (form, with_events)


@pytest.mark.kernel
@pytest.mark.parametrize("name, question_id", LOCUS_QUESTIONS)
def test_a_few_points_earn_nothing_half_the_branches_half_and_all_of_them_full(
        solutions, name, question_id):
    """Every point drawn lies on the locus in all three. Half the branches: each root below
    the real axis replaced by its conjugate (on the locus too, which is symmetric), so the
    branches that leave their poles upwards are drawn and their mirror images are not.
    (Which half of a break-in continues which branch is the library tracker's choice, so
    branches are left out here by half-plane, not by the order of a student's columns.)"""
    question, num, den = _system(solutions, name, question_id)
    low, high, density, _ = TEXT_ASKS[(name, question_id)]
    events = _event_gains(num, den, question.sign)
    gains = question.sign * _gains("log", low, high, 2 * density, events)
    roots = _roots(num, den, gains)
    few = roots[:: max(len(roots) // 5, 1)][:5]
    assert _credit(question, num, den, _figure([few.ravel()])) == 0.0
    upper = np.where(roots.imag < 0, roots.conj(), roots)
    assert _credit(question, num, den, _figure([upper.ravel()])) == 0.5
    assert _credit(question, num, den, _figure([roots.ravel()])) == 1.0


@pytest.mark.kernel
@pytest.mark.parametrize("densities", [(30, 40), (20, 30, 40, 50)])
def test_lesson2_q11_sparse_sweeps_earn_no_less_when_denser(solutions, densities):
    """The case once reported: 30 gains per decade passed and 40 failed."""
    name, question_id = "02_evans_rules.ipynb", "q11"
    question, num, den = _system(solutions, name, question_id)
    credits = []
    for density in densities:
        gains = _gains("log", 1e-4, 1e4, density, np.array([]))
        credits.append(_credit(question, num, den, {"gains": gains,
                                                     "roots": _roots(num, den, gains)}))
    assert credits == sorted(credits) and credits[-1] < 1.0, credits
