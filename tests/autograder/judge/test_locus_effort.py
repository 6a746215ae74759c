"""Locus credit is monotone in honest effort, and full at the effort each exercise text asks for.

For every locus question of every lesson, the open loop is read from the lesson's solution
notebook, executed through the grader's own path (``run_solution``). Honest answers are that
locus sampled at 10 to 320 gains per decade on grids that do not refine each other (10, 15,
20, 30, 40, 60, 80, 120, 160, 240 and 320 per decade), logarithmic and linear, aligned on
round gains, shifted by a random offset, and with every gain jittered; with and without the
event gains the course library finds (breakaway and crossing gains); given as the question's
gains and roots and drawn as figures (one line per branch, or all roots as one scatter). A
denser sampling never earns less; the sampling the text asks for earns full marks.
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

DENSITIES = (10, 15, 20, 30, 40, 60, 80, 120, 160, 240, 320)
"""Gains per decade tried, in order of effort. Most of these grids do not refine each other
(30 and 40 per decade share only the round gains), so the gains fall at other places relative
to a break-in point, where the roots move fastest."""

PLACEMENTS = {
    # name: (offset of the grid, in steps; jitter of each gain, in steps), drawn per name
    "aligned": (False, 0.0),
    "offset": (True, 0.0),
    "jittered": (True, 0.3),
}
"""Where the gains of a logarithmic grid fall: on round gains, shifted by one random offset
(the same for every density of a curve), or shifted and each gain moved at random by up to 0.3
of a step in log |k|. Linear grids are tried aligned (0, then steps of k_max / count): shifted,
a linear grid's first gain after 0 falls anywhere in its first step, so a sparser grid can
start nearer the open-loop poles than a denser one and draw more of the branches leaving
them, a difference in what is drawn rather than in where the judge looks."""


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


def _gains(grid: str, low: float, high: float, density: float, events: np.ndarray,
           offset: float = 0.0, jitter: float = 0.0,
           rng: np.random.Generator | None = None) -> np.ndarray:
    decades = round(float(np.log10(high / low)))
    count = int(round(density * decades)) + 1
    steps = np.arange(count) + offset
    if jitter:
        steps = steps + (rng or np.random.default_rng(0)).uniform(-jitter, jitter, count)
    if grid == "log":
        magnitudes = 10.0 ** (np.log10(low) + steps / density)
    else:
        magnitudes = np.clip(steps, 0.0, None) * high / (count - 1)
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
    rng = np.random.default_rng(sum(map(ord, name + question_id)))
    curves: dict[tuple[str, str, bool, str], list[float]] = {}
    for grid in ("log", "linear"):
        for placement, (shifted, jitter) in PLACEMENTS.items():
            if grid == "linear" and placement != "aligned":
                continue                # see PLACEMENTS: a shifted linear grid moves its start
            offset = float(rng.uniform(0.0, 1.0)) if shifted else 0.0
            for with_events in (False, True):
                for density in DENSITIES:
                    gains = sign * _gains(grid, low, high, density,
                                          events if with_events else np.array([]),
                                          offset, jitter, rng)
                    roots = _roots(num, den, gains)
                    for form, answer in _answers(question, gains, roots).items():
                        curves.setdefault((grid, placement, with_events, form), []).append(
                            _credit(question, num, den, answer))
    falls = {key: credits for key, credits in curves.items()
             if any(b < a for a, b in zip(credits, credits[1:]))}
    assert falls == {}, f"credit by density {DENSITIES}: {falls}"
    log_full = [credits[-1] for (grid, *_), credits in curves.items() if grid == "log"]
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
@pytest.mark.parametrize("name, question_id, densities", [
    ("02_evans_rules.ipynb", "q11", (20, 30, 40, 50)),
    ("06_designing_to_requirements.ipynb", "q5", (30, 40)),
])
def test_the_sparse_log_sweeps_once_reported_earn_full_marks(solutions, name, question_id,
                                                             densities):
    """The cases once reported: lesson 2's q11 passed at 30 gains per decade and failed at 40,
    lesson 6's q5 drew 3 of its 4 branches at 30 and 2 at 40. Ten or more logarithmically
    spaced gains per decade draw every branch of these loci."""
    question, num, den = _system(solutions, name, question_id)
    low, high, _, _ = TEXT_ASKS[(name, question_id)]
    credits = []
    for density in densities:
        gains = question.sign * _gains("log", low, high, density, np.array([]))
        credits.append(_credit(question, num, den, {"gains": gains,
                                                     "roots": _roots(num, den, gains)}))
    assert credits == [1.0] * len(densities), credits
