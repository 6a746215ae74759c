"""The lessons that fly the student's own airplane: one given cell defines it, and any airplane works.

A lesson whose answers depend on the airplane has exactly one locked given cell with the grade_id
``flight-condition``, right after the setup cell, defining ``condition``; the grader replaces its
source by the student's variant. The kernel tests do that here for three students (drawn with
``variant_for`` from fixed ids and a test secret), execute each solution notebook once per
variant in one module-scoped fixture, and check that every cell runs (so every assert of the
given cells holds for those airplanes), that the answers differ from airplane to airplane where
the airplane matters, and that numbers the text refers to ("printed above") are the library's
for that airplane. The static tests check the cell layout, the specs' ``[variants]`` tables and
that no decimal number typed in the markdown can belong to one airplane.
"""

from __future__ import annotations

import json
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

import rootlocus as rl
from rootlocus.aircraft import D_V, L_alpha, M_alpha, M_q, V_N
from rootlocus.feedback import pitch_rate_loop
from rootlocus.variants import default_family, variant_for
from rootlocus_grader.author.spec import load_spec
from rootlocus_grader.author.variants import load_variants, variant_source

LESSONS = Path(__file__).resolve().parents[2] / "lessons"
NOTEBOOKS = sorted(LESSONS.glob("[0-9][0-9]_*.ipynb"))
VARIANT_LESSONS = ("01", "03", "04", "05", "06")
"""Lessons whose answers depend on the airplane. Lesson 2 works on the lecture's quartic itself."""
CELL_ID = "flight-condition"
SECRET = "the lessons' test secret, not a course's"
STUDENTS = ("lesson-test-1", "lesson-test-2", "lesson-test-3")

AIRPLANE_INDEPENDENT = {
    # answers that are the same for every airplane (symbolic, or about data the exercise gives)
    "01": set(),
    "03": {"a2_lon", "a2_misprint", "n_Malpha", "n_Mq", "centroid_Malpha", "centroid_Mq",
           "asym_Malpha_neg", "asym_Mq_neg"},
    "04": {"omega_ph_a", "zeta_ph_a", "period_ph_a", "omega_250", "period_250", "zeta_250",
           "V_for_60s"},
    "05": {"cl_num", "cl_den", "asym_pos", "asym_neg", "Mq_eff", "const_extra"},
    "06": {"Malpha_for_zeta", "asym_lag"},
}

DECIMAL = re.compile(r"(?<![\w.\\])\d+\.\d+")
ALLOWED_DECIMALS = {
    # the lecture's example quartic, its printed factors, their exact values and product
    "2.57", "9.68", "0.202", "0.145", "0.0678", "0.124", "0.411", "3.1",
    "0.0692", "0.1228", "0.4115", "3.1019", "0.148",
    # g of this course and standard gravity
    "9.81", "9.80665",
    # the Level 1 short-period band (categories A and C) and the design target inside it
    "0.35", "1.30", "0.7", "0.5",
    # initial conditions and what-ifs the exercises give (the same for every airplane)
    "0.05", "2.9", "2.5", "4.0", "0.3",
    # lesson 4: the faster transport of q1, the airspeed estimates' constants, the fighter tables
    "0.0850", "0.0052", "0.1", "13.87", "0.45", "2.3", "3.25", "0.44",
    # gains the texts choose and search brackets they give (they hold for every airplane of the family)
    "0.8", "0.2",
}


def _lesson(number: str) -> Path:
    (path,) = LESSONS.glob(f"{number}_*.ipynb")
    return path


def _read(number: str) -> nbformat.NotebookNode:
    return nbformat.read(_lesson(number), as_version=4)


def _grade_id(cell) -> str | None:
    return cell.metadata.get("nbgrader", {}).get("grade_id")


def _assigns_condition(source: str) -> bool:
    return re.search(r"^\s*condition\s*(?::[^=]*)?=(?!=)", source, re.M) is not None


@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_one_locked_flight_condition_cell_right_after_setup_and_nothing_reassigns_it(number):
    nb = _read(number)
    cells = [i for i, cell in enumerate(nb.cells) if _grade_id(cell) == CELL_ID]
    assert len(cells) == 1, f"lesson {number} has {len(cells)} cells {CELL_ID!r}"
    (index,) = cells
    cell = nb.cells[index]
    meta = cell.metadata["nbgrader"]
    assert cell.cell_type == "code" and meta["locked"] is True and meta["solution"] is False
    assert _grade_id(nb.cells[index - 1]) == "setup"
    assert _assigns_condition(cell.source) and "rl.example_flight_condition()" in cell.source
    later = [c.source[:60] for c in nb.cells[index + 1:]
             if c.cell_type == "code" and _assigns_condition(c.source)]
    assert later == [], f"lesson {number} reassigns condition after the given cell"


def test_lesson_2_is_the_lectures_quartic_and_says_so():
    nb = _read("02")
    assert not any(_grade_id(cell) == CELL_ID for cell in nb.cells)
    assert not any(cell.cell_type == "code" and _assigns_condition(cell.source) for cell in nb.cells)
    text = " ".join(" ".join(c.source.split()) for c in nb.cells if c.cell_type == "markdown")
    assert "The lecture's quartic, not your airplane." in text
    assert load_variants(_lesson("02").with_name(_lesson("02").stem + ".checks.toml")) is None


@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_spec_declares_the_family_of_the_library(number):
    family = load_variants(_lesson(number).with_name(_lesson(number).stem + ".checks.toml"))
    assert family is not None, f"lesson {number}'s spec has no [variants] table"
    course = {grid.symbol.name: grid for grid in default_family().ranges}
    for grid in family.ranges:
        assert course[grid.symbol.name].low <= grid.low and grid.high <= course[grid.symbol.name].high
    others = [load_variants(_lesson(n).with_name(_lesson(n).stem + ".checks.toml")) for n in VARIANT_LESSONS]
    assert all(other == family for other in others), "the lessons draw the same airplane for a student"


@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_no_decimal_number_in_the_text_belongs_to_one_airplane(number):
    nb = _read(number)
    found = {m.group(0) for cell in nb.cells if cell.cell_type == "markdown"
             for m in DECIMAL.finditer(cell.source)}
    assert found - ALLOWED_DECIMALS == set(), (
        f"lesson {number} types numbers that may be one airplane's: print them from a given cell")


@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_exercises_speak_of_the_students_airplane(number):
    text = " ".join(" ".join(c.source.split()) for c in _read(number).cells if c.cell_type == "markdown")
    for phrase in ("example flight condition", "example airplane", "at this flight condition",
                   "the nominal airplane is"):
        assert phrase not in text, f"lesson {number} still says {phrase!r}"


# ------------------------------------------------------------------ executed per variant

_FINGERPRINT = r'''
import json as _json
import numpy as _np
def _fingerprint(value):
    import matplotlib.figure
    if isinstance(value, matplotlib.figure.Figure):
        value = [line.get_xydata() for ax in value.axes for line in ax.lines]
        value = _np.concatenate([_np.asarray(v, dtype=float).ravel() for v in value])
    try:
        array = _np.asarray(value, dtype=complex).ravel()
        return [f"{z.real:.6g}" if z.imag == 0 else f"{z.real:.6g}{z.imag:+.6g}j" for z in array]
    except (TypeError, ValueError):
        return str(value)
print("ANSWERS" + _json.dumps({name: _fingerprint(globals()[name]) for name in %r}))
'''


def _execute(number: str, student: str) -> dict:
    path = _lesson(number)
    nb = nbformat.read(path, as_version=4)
    variant = variant_for(student, SECRET)
    (cell,) = [c for c in nb.cells if _grade_id(c) == CELL_ID]
    cell.source = variant_source(variant)
    names = [name for q in load_spec(path.with_name(path.stem + ".checks.toml")).questions
             for name in q.answers]
    nb.cells.append(nbformat.v4.new_code_cell(_FINGERPRINT % (names,)))
    NotebookClient(nb, timeout=300, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(LESSONS)}}).execute()
    errors = [(c.source[:80], o.get("ename"), o.get("evalue")) for c in nb.cells if c.cell_type == "code"
              for o in c.get("outputs", []) if o.output_type == "error"]
    text = {c.get("id"): "".join(o.get("text", "") for o in c.get("outputs", []) if o.output_type == "stream")
            for c in nb.cells if c.cell_type == "code"}
    last = text[nb.cells[-1].get("id")]
    answers = json.loads(last.split("ANSWERS", 1)[1]) if "ANSWERS" in last else {}
    return {"variant": variant, "errors": errors, "text": text, "answers": answers}


@pytest.fixture(scope="module")
def executed():
    """Each variant lesson's solution, executed for each of three students' airplanes."""
    jobs = [(number, student) for number in VARIANT_LESSONS for student in STUDENTS]
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda job: _execute(*job), jobs))
    return {job: run for job, run in zip(jobs, runs)}


def test_the_three_students_fly_different_airplanes():
    variants = [variant_for(student, SECRET).values for student in STUDENTS]
    assert len(set(variants)) == 3


@pytest.mark.kernel
@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_solution_runs_clean_for_every_airplane(executed, number):
    for student in STUDENTS:
        run = executed[number, student]
        assert run["errors"] == [], f"lesson {number}, {run['variant']}: {run['errors']}"
        assert run["answers"], f"lesson {number}: the answers were not read"


@pytest.mark.kernel
@pytest.mark.parametrize("number", VARIANT_LESSONS)
def test_answers_differ_between_airplanes_where_the_airplane_matters(executed, number):
    runs = [executed[number, student]["answers"] for student in STUDENTS]
    for name in runs[0]:
        values = [json.dumps(run[name]) for run in runs]
        if name in AIRPLANE_INDEPENDENT[number]:
            assert len(set(values)) == 1, f"lesson {number}: {name} changes with the airplane"
        else:
            assert len(set(values)) == 3, f"lesson {number}: {name} is the same for two airplanes"


def _numbers(text: str, label: str) -> list[float]:
    """The numbers on the printed line that starts with ``label``."""
    (line,) = [line for line in text.splitlines() if line.strip().startswith(label)]
    return [float(x) for x in re.findall(r"[-+]?\d+\.\d*(?:e[-+]?\d+)?", line[len(label):])]


def _numeric_loop(poly, k, condition) -> rl.OpenLoop:
    d, n = rl.split(poly, k)
    others = {x: v for x, v in condition.items() if x != k}
    exact = rl.OpenLoop(num=n, den=d).subs(others)
    return rl.OpenLoop.from_coeffs(num=exact.num_array, den=exact.den_array)


def _modes(condition):
    return rl.longitudinal_modes(rl.characteristic_polynomial(rl.longitudinal_matrix().subs(condition)))


@pytest.mark.kernel
@pytest.mark.parametrize("student", STUDENTS)
def test_printed_numbers_the_texts_refer_to_are_the_airplanes(executed, student):
    condition = variant_for(student, SECRET).condition()
    modes = _modes(condition)
    nominal = _modes(rl.example_flight_condition())

    # lesson 1: the separation of the modes, for the airplane and the nominal one
    text = executed["01", student]["text"]["l01-34"]
    ratio, nominal_ratio = _numbers(text, "short period / phugoid natural frequency:")
    assert ratio == pytest.approx(modes.short_period.natural_frequency / modes.phugoid.natural_frequency, abs=0.05)
    assert nominal_ratio == pytest.approx(
        nominal.short_period.natural_frequency / nominal.phugoid.natural_frequency, abs=0.05)

    # lesson 3: the poles of the M_alpha locus, the centroid, the approximation's boundary
    text = executed["03", student]["text"]["11ae5eaf-poles"]
    delta = rl.characteristic_polynomial(rl.longitudinal_matrix())
    loop = _numeric_loop(delta, M_alpha, condition)
    assert _numbers(text, "centroid (M_q - L_alpha/V_N)/2 =")[0] == pytest.approx(
        float(rl.evans_rules(loop).centroid), abs=1e-4)
    printed_poles = sorted(_numbers(text, "poles of the M_alpha locus (M_alpha = 0):"))
    assert printed_poles == pytest.approx(sorted(np.roots(loop.den_array).real), abs=1e-4)
    boundary = _numbers(text, "short-period approximation's static-stability boundary -M_q L_alpha/V_N =")[0]
    assert boundary == pytest.approx(float((-M_q * L_alpha / V_N).subs(condition)), abs=1e-3)
    text = executed["03", student]["text"]["9bd5b96e-numbers"]
    breaks = [p for p in rl.evans_rules(_numeric_loop(delta, M_q, condition)).breakaway_points
              if float(p.gain) < 0 and float(p.s) < -1.0]
    assert _numbers(text, "break-in left of -L_alpha/V_N: s =")[-1] == pytest.approx(float(breaks[0].gain), abs=0.01)

    # lesson 4: the phugoid model's errors, -D_V/2, the short-period breakaway gains
    text = executed["04", student]["text"]["l04-08"]
    omega_2x2 = float(rl.second_order_parameters(rl.phugoid_polynomial())[0].subs(condition))
    frequency_error = _numbers(text, "2x2 model too high by")[0]
    assert frequency_error == pytest.approx(100 * (omega_2x2 / modes.phugoid.natural_frequency - 1), abs=0.05)
    assert _numbers(executed["04", student]["text"]["l04-26"], "-D_V/2 =")[0] == pytest.approx(
        float(-condition[D_V] / 2), abs=1e-5)
    text = executed["04", student]["text"]["l04-37"]
    short = _numeric_loop(rl.short_period_polynomial(), M_alpha, condition)
    (leave,) = [float(p.gain) for p in rl.evans_rules(short).breakaway_points if float(p.gain) < 0]
    assert _numbers(text, "k = M_alpha: leaves the real axis at M_alpha =")[0] == pytest.approx(leave, abs=1e-5)

    # lesson 5: the zero of the pitch-rate loop next to -L_alpha/V_N
    text = executed["05", student]["text"]["c40cd255"]
    zero, minus_la = _numbers(text, "zero of q/dE:")
    loop_q = pitch_rate_loop().subs(condition)
    assert zero == pytest.approx(float(np.roots(loop_q.num_array)[0].real), abs=0.0051)
    assert minus_la == pytest.approx(float(-condition[L_alpha] / condition[V_N]), abs=0.0051) and zero > minus_la


@pytest.mark.kernel
def test_lesson_5_design_gains_differ_by_well_under_a_percent_for_every_airplane(executed):
    for student in STUDENTS:
        answers = executed["05", student]["answers"]
        k_full, k_design = (float(answers[name][0]) for name in ("K_full", "K_design"))
        assert abs(k_full / k_design - 1) < 0.005


@pytest.mark.kernel
def test_lesson_3_pitch_damping_boundaries_agree_to_a_fraction_of_a_percent_for_every_airplane(executed):
    # "the full model agrees to a fraction of a percent" (after q7), checked on the solution's answers
    for student in STUDENTS:
        answers = executed["03", student]["answers"]
        full, approximate = (float(answers[name][0]) for name in ("Mq_cross_full", "Mq_cross_sp"))
        assert abs(full / approximate - 1) < 0.01
