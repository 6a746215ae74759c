"""Benchmark: grading a class with ``rootlocus-grader`` against nbgrader and the plain-nbclient floor.

Run with ``python bench/grading.py`` (or ``python3 kit.py bench bench/grading.py``). The same N
submissions of one lesson (built from its student release: correct, partly wrong and blank
answers, in the ratio 2 : 1 : 1) are graded or run, side by side in one run, four ways:

- ``rootlocus-grader grade --jobs 2`` with the sandbox on, with the fork server (the default
  backend) drawing no figures and drawing them (``--figures``), and with fresh kernels
  (``--backend fresh``); the lesson's references are computed once beforehand and copied into each
  output directory, so only the submissions are timed. At most 2 of its kernels run cells at a
  time, as the floor runs 2 notebooks at a time; a third is started (and the last one torn
  down) while they do;
- ``nbgrader autograde`` (serial by design) on the same lesson authored for nbgrader: the
  lesson's answer cells are nbgrader solution cells already, and one hidden-test cell per
  question compares the answers with the reference values. nbgrader lives in the benchmark's
  own environment ``bench/.venv-nbgrader``, created on first use (it is not a dependency of
  the kit);
- the floor: plain nbclient executing the same notebooks in fresh kernels, 2 at a time, with
  no grading, no sandbox and nbclient's default graceful shutdown.

Every command is timed from the outside, whole (start-up of the command included), and the
result is the wall-clock time divided by N. The grader in both of its modes (fork server,
figures off and ``--figures``) and the floor run ``--rounds`` times (default 3), one after the
other in turn, so that a slow stretch of the machine hits all three; their medians are
compared, and the ratio of each round is printed too. Every kernel runs with one BLAS thread
and matplotlib's inline backend, as the grader's kernels do. nbgrader's and the floor's kernels
draw every figure as a PNG, as any Jupyter kernel does; the grader's kernels draw none by
default (nothing is graded from a picture), and with ``--figures`` they draw them exactly as
the peers' kernels do (IPython's default display: every figure rasterised to PNG, cropped to
its tight bounding box), which is the like-for-like comparison. For each mode it prints
seconds per notebook and the ratios the grader is held to: nbgrader's seconds over the
grader's (throughput, target >= 8) and the grader's seconds over the floor's (target <= 0.4).
It also counts the PNG images in every notebook executed by ``--figures`` and by the floor in
the first round, which must agree notebook by notebook for the comparison to be like for like.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import nbformat
import numpy as np
from nbclient import NotebookClient
from nbformat import NotebookNode

from rootlocus_grader import codec
from rootlocus_grader.run.pipeline import CACHE_DIR, load_lesson
from rootlocus_grader.author.samples import build_samples
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

ROOT = Path(__file__).resolve().parents[1]
LESSON = ROOT / "lessons" / "01_modes_of_motion.ipynb"
"""The lesson the benchmark grades (the first real lesson that scores full marks)."""

NBGRADER_VENV = ROOT / "bench" / ".venv-nbgrader"
NBGRADER_VERSION = "0.9.6"
GRADER = Path(sys.executable).with_name("rootlocus-grader")
MIX = ("correct", "correct", "partly_wrong", "blank")
JOBS = 2
CELL_TIMEOUT = 120
THREADS_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

TEST_CELL = '''# hidden test of question {qid}
### BEGIN HIDDEN TESTS
import numpy as _np
import sympy as _sp


def _numbers(value, roots):
    if hasattr(value, "all_coeffs"):
        value = value.all_coeffs()
    elif isinstance(value, _sp.Expr):
        free = sorted(value.free_symbols, key=str)
        value = _sp.Poly(value, *free).all_coeffs() if free else complex(value)
    flat = _np.ravel(_np.asarray(value, dtype=complex))
    if roots:
        flat = _np.sort_complex(flat)
    return flat / (flat[0] if {scaled} and flat[0] != 0 else 1)


for _name, _reference in {references!r}.items():
    _want = _np.array([complex(*pair) for pair in _reference])
    _got = _numbers(globals()[_name], {roots})
    assert _got.shape == _want.shape and _np.allclose(_got, _want, rtol={rtol}, atol=1e-12), _name
### END HIDDEN TESTS
'''


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env.update(THREADS_ENV)
    env.update(extra)
    return env


def _run(argv: Sequence[str], *, cwd: Path | None = None,
         env: Mapping[str, str] | None = None) -> float:
    began = time.perf_counter()
    done = subprocess.run(list(argv), cwd=cwd, env=dict(env or _env()), capture_output=True,
                          text=True)
    seconds = time.perf_counter() - began
    if done.returncode != 0:
        raise SystemExit(f"bench: {' '.join(map(str, argv))} failed ({done.returncode}):\n"
                         f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    return seconds


def submissions(lesson_path: Path, references_dir: Path, out: Path, n: int) -> list[Path]:
    """Release the lesson (computing its references into ``references_dir``) and write ``n``
    submissions built from the student release."""
    _run([str(GRADER), "release", str(lesson_path), "--out", str(out / "release")])
    lesson = load_lesson(lesson_path)
    released = nbformat.read(str(out / "release" / lesson_path.name), as_version=4)
    samples = build_samples(lesson.notebook, released, lesson.answers, lesson_path=lesson.path,
                            spec_path=lesson.spec_path)
    subs = out / "submissions"
    subs.mkdir()
    paths = []
    for i in range(n):
        path = subs / f"student{i:03d}.ipynb"
        nbformat.write(samples[MIX[i % len(MIX)]], str(path))
        paths.append(path)
    one = out / "references-run"
    _run([str(GRADER), "grade", str(lesson_path), str(paths[0]), "--out", str(one)])
    shutil.copytree(one / CACHE_DIR, references_dir)
    return paths


def images(nb: NotebookNode) -> int:
    """How many PNG images the outputs of an executed notebook hold."""
    return sum("image/png" in out.get("data", {}) for cell in nb.cells
               for out in cell.get("outputs", []))


def time_grader(lesson_path: Path, subs: Path, references: Path, out: Path, backend: str,
                extra: Sequence[str] = (), drawn: list[int] | None = None) -> float:
    """Seconds for ``rootlocus-grader grade --jobs 2`` (and ``extra`` options) over the whole
    directory; the PNG images of each executed notebook are appended to ``drawn``."""
    shutil.copytree(references, out / CACHE_DIR)
    seconds = _run([str(GRADER), "grade", str(lesson_path), str(subs), "--out", str(out),
                    "--jobs", str(JOBS), "--backend", backend,
                    "--cell-timeout", str(CELL_TIMEOUT), *extra])
    results = list((out / "results").glob("*.json"))
    if len(results) != len(list(subs.glob("*.ipynb"))):
        raise SystemExit(f"bench: the {backend} run wrote {len(results)} results")
    if drawn is not None:
        drawn.extend(images(nbformat.read(str(path), as_version=4))
                     for path in sorted((out / "executed").glob("*.ipynb")))
    return seconds


def time_floor(paths: Sequence[Path], work: Path, drawn: list[int] | None = None) -> float:
    """Seconds for plain nbclient to run every notebook in a fresh kernel, 2 at a time; the
    PNG images of each executed notebook are appended to ``drawn``."""
    env = _env()

    def run(path: Path) -> int:
        nb = nbformat.read(str(path), as_version=4)
        cwd = work / path.stem
        cwd.mkdir()
        NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", allow_errors=True,
                       resources={"metadata": {"path": str(cwd)}}).execute(env=env)
        return images(nb)

    began = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=JOBS) as pool:
        counted = list(pool.map(run, paths))
    seconds = time.perf_counter() - began
    if drawn is not None:
        drawn.extend(counted)
    return seconds


# ----------------------------------------------------------------------------- nbgrader

def nbgrader_python() -> Path:
    """The Python of the benchmark's own environment with nbgrader and the kit (made once)."""
    python = NBGRADER_VENV / "bin" / "python"
    stamp = NBGRADER_VENV / ".bench-installed"
    if python.exists() and stamp.exists() and stamp.read_text().strip() == NBGRADER_VERSION:
        return python
    print(f"bench: creating {NBGRADER_VENV.relative_to(ROOT)} with nbgrader {NBGRADER_VERSION} "
          "...", flush=True)
    if not python.exists():
        subprocess.run([sys.executable, "-m", "venv", str(NBGRADER_VENV)], check=True)
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                    f"nbgrader=={NBGRADER_VERSION}", "--editable", str(ROOT)], check=True)
    stamp.write_text(NBGRADER_VERSION + "\n")
    return python


def _reference_numbers(encoded: Mapping[str, object], roots: bool,
                       scaled: bool) -> list[list[float]]:
    value = codec.decode(encoded)
    if hasattr(value, "all_coeffs"):
        value = value.all_coeffs()
    flat = np.ravel(np.asarray(value, dtype=complex))
    if roots:
        flat = np.sort_complex(flat)
    if scaled and flat.size and flat[0] != 0:
        flat = flat / flat[0]
    return [[float(z.real), float(z.imag)] for z in flat]


def nbgrader_source(lesson_path: Path, references_dir: Path) -> NotebookNode:
    """The lesson authored for nbgrader: a hidden-test cell (the question's points, all or
    nothing) after the last answer cell of each question, holding the reference values."""
    lesson = load_lesson(lesson_path)
    stored = json.loads(next(references_dir.glob("references-*.json")).read_text())["references"]
    nb = nbformat.read(str(lesson_path), as_version=4)
    cells = list(nb.cells)
    for question in reversed(lesson.questions):
        last = max(i for i, cell in enumerate(cells)
                   if is_answer(cell) and nbgrader(cell).get("grade_id") == question.id)
        rtol = float(question.params.get("rtol", 1e-3))
        roots, scaled = question.kind == "roots", question.kind == "polynomial"
        references = {name: _reference_numbers(stored[question.id][name], roots, scaled)
                      for name in question.answers}
        source = TEST_CELL.format(qid=question.id, references=references, roots=roots,
                                  scaled=scaled, rtol=max(rtol, 1e-6))
        cells.insert(last + 1, nbformat.v4.new_code_cell(source, metadata={"nbgrader": {
            "grade": True, "solution": False, "locked": True, "points": question.points,
            "grade_id": f"test_{question.id}", "schema_version": 3}}))
    nb.cells = cells
    return nb


def time_nbgrader(lesson_path: Path, references_dir: Path, paths: Sequence[Path],
                  course: Path) -> float:
    """Seconds for ``nbgrader autograde`` over the same submissions' answers."""
    python = nbgrader_python()
    nbgrader_cli = python.with_name("nbgrader")
    assignment = "ps1"
    (course / "source" / assignment).mkdir(parents=True)
    nbformat.write(nbgrader_source(lesson_path, references_dir),
                   str(course / "source" / assignment / "lesson.ipynb"))
    (course / "nbgrader_config.py").write_text(
        "c = get_config()\n"
        f"c.CourseDirectory.root = {str(course)!r}\n"
        "c.CourseDirectory.course_id = 'bench'\n"
        f"c.Execute.timeout = {CELL_TIMEOUT}\n"
        "c.Execute.allow_errors = True\n")
    env = _env(HOME=str(course), JUPYTER_CONFIG_DIR=str(course / ".jupyter"),
               PATH=f"{python.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    _run([str(nbgrader_cli), "generate_assignment", assignment, "--force"], cwd=course, env=env)
    released = nbformat.read(str(course / "release" / assignment / "lesson.ipynb"), as_version=4)
    for path in paths:
        answers = {nbgrader(c).get("grade_id"): c.source
                   for c in nbformat.read(str(path), as_version=4).cells if is_answer(c)}
        submission = nbformat.from_dict(json.loads(nbformat.writes(released)))
        for cell in submission.cells:
            if is_answer(cell) and nbgrader(cell).get("grade_id") in answers:
                cell.source = answers[nbgrader(cell)["grade_id"]]
        target = course / "submitted" / path.stem / assignment
        target.mkdir(parents=True)
        nbformat.write(submission, str(target / "lesson.ipynb"))
    seconds = _run([str(nbgrader_cli), "autograde", assignment], cwd=course, env=env)
    graded = list((course / "autograded").glob(f"*/{assignment}/lesson.ipynb"))
    if len(graded) != len(paths):
        raise SystemExit(f"bench: nbgrader autograded {len(graded)} of {len(paths)} notebooks")
    return seconds


OURS = "rootlocus-grader --jobs 2 (fork server)"
FIGURES = "rootlocus-grader --jobs 2 --figures"
FLOOR = "floor: plain nbclient, 2 at a time"
NBGRADER = "nbgrader autograde (serial)"
TARGET_THROUGHPUT = 8.0
TARGET_FLOOR = 0.4


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=40, help="submissions (default 40)")
    parser.add_argument("--lesson", type=Path, default=LESSON, help="lesson notebook")
    parser.add_argument("--rounds", type=int, default=3,
                        help="rounds of the grader's two modes and the floor, run in turn "
                             "(default 3)")
    parser.add_argument("--skip", nargs="*", default=[], choices=("nbgrader", "fresh", "figures"),
                        help="leave out these peers")
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.n < 1:
        parser.error("--n and --rounds must be at least 1")
    load = os.getloadavg()
    work = Path(tempfile.mkdtemp(prefix="rlg-bench-"))
    rows: dict[str, list[float]] = {}
    drawn: dict[str, list[int]] = {FIGURES: [], FLOOR: []}
    try:
        references = work / "references"
        paths = submissions(args.lesson, references, work, args.n)
        subs = paths[0].parent
        for index in range(args.rounds):   # in turn, so that drift of the machine hits all
            rows.setdefault(OURS, []).append(time_grader(
                args.lesson, subs, references, work / f"fork-{index}", "fork"))
            if "figures" not in args.skip:
                rows.setdefault(FIGURES, []).append(time_grader(
                    args.lesson, subs, references, work / f"figures-{index}", "fork",
                    ["--figures"], drawn=drawn[FIGURES] if index == 0 else None))
            floor_dir = work / f"floor-{index}"
            floor_dir.mkdir()
            rows.setdefault(FLOOR, []).append(time_floor(
                paths, floor_dir, drawn=drawn[FLOOR] if index == 0 else None))
        if "fresh" not in args.skip:
            rows["rootlocus-grader --jobs 2 --backend fresh"] = [time_grader(
                args.lesson, subs, references, work / "fresh", "fresh")]
        if "nbgrader" not in args.skip:
            rows[NBGRADER] = [time_nbgrader(args.lesson, references, paths, work / "course")]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    per = {name: [seconds / args.n for seconds in runs] for name, runs in rows.items()}
    print(f"grading {args.n} submissions of {args.lesson.name} on {os.cpu_count()} cores "
          f"(wall-clock seconds per notebook, median of the rounds run; load average before: "
          f"{load[0]:.2f}, after: {os.getloadavg()[0]:.2f})")
    for name, runs in per.items():
        each = "" if len(runs) == 1 else "   rounds: " + ", ".join(f"{r:.3f}" for r in runs)
        print(f"  {name:<45} {np.median(runs):7.3f} s{each}")
    if drawn[FIGURES]:
        same = drawn[FIGURES] == drawn[FLOOR]          # both in the submissions' order
        print(f"  PNG images in the executed notebooks (first round): --figures "
              f"{sum(drawn[FIGURES])}, floor {sum(drawn[FLOOR])} "
              f"({'the same count in every notebook' if same else 'NOT like for like'})")
    floor = np.median(per[FLOOR])
    for mode in (OURS, FIGURES):
        if mode not in per:
            continue
        ours = np.median(per[mode])
        print(f"  {mode}:")
        if NBGRADER in per:
            print(f"    throughput vs nbgrader: {per[NBGRADER][0] / ours:.2f}x "
                  f"(target >= {TARGET_THROUGHPUT:g})")
        ratios = [mine / theirs for mine, theirs in zip(per[mode], per[FLOOR])]
        print(f"    seconds per notebook vs the floor: {ours / floor:.2f}x (target <= "
              f"{TARGET_FLOOR:g}); round by round: {', '.join(f'{r:.2f}' for r in ratios)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
