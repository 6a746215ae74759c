"""Time the release of a lesson to a class with an airplane per student.

Run with ``.venv/bin/python bench/variants.py [--students 300] [--sample N] [--jobs 2]``.
It builds a lesson with a ``[variants]`` table of the course's default family (lesson 1, whose
``flight-condition`` cell is reduced to the one line defining ``condition`` if the lesson has
no table yet) in a temporary directory and measures, in one run:

1. drawing every student's airplane (:func:`rootlocus_grader.author.variants.class_variants`,
   the story checked once per distinct draw);
2. the peer: one reference run of the lesson's nominal airplane, the single-variant release's
   own cost (:func:`rootlocus_grader.run.pipeline.reference_answers`), timed on its second run
   (the first also starts the fork server);
3. the references of ``--sample`` distinct variants (all of them by default), ``--jobs`` at a
   time through the fork server (:func:`rootlocus_grader.run.pipeline.variant_references`);
4. the blank notebooks executed before release
   (:func:`rootlocus_grader.run.pipeline.require_clean_blanks`), and writing every notebook.

It prints each part's seconds, the cost per variant (wall time of step 3 over the variants
run) and its ratio to the peer, and the time for the whole class: measured when every variant
was run, else extrapolated from the sample (said so). It measures, it asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import nbformat

from rootlocus.variants import default_family
from rootlocus_grader.author.variants import (VARIANT_CELL_ID, class_variants, load_variants,
                                              variant_key, with_variant)
from rootlocus_grader.prepare.sanitize import nbgrader
from rootlocus_grader.report.files import file_name
from rootlocus_grader.run.pipeline import (GradeOptions, StudentRelease, load_lesson,
                                           reference_answers, released_notebook,
                                           require_clean_blanks, variant_references)

LESSON = Path(__file__).resolve().parents[1] / "lessons" / "01_modes_of_motion.ipynb"
SECRET = "the benchmark's course secret, not a real one"
TARGET_S = 600.0


def _decimal(value) -> str:  # noqa: ANN001 - a sympy Rational
    from rootlocus.variants import decimal_text

    return decimal_text(value)


def build(folder: Path) -> Path:
    """The lesson to release: lesson 1 as it is if its spec has a [variants] table, else a
    copy with the default family's table and a flight-condition cell defining only condition."""
    spec = LESSON.with_name(LESSON.name.replace(".ipynb", ".checks.toml"))
    if load_variants(spec) is not None:
        return LESSON
    notebook = nbformat.read(str(LESSON), as_version=4)
    (position,) = [i for i, cell in enumerate(notebook.cells)
                   if nbgrader(cell).get("grade_id") == VARIANT_CELL_ID]
    given = notebook.cells[position]
    lines = given.source.split("\n")
    rest = nbformat.v4.new_code_cell("\n".join(lines[1:]).split("\n\n", 1)[1],
                                     metadata={"nbgrader": {"locked": True, "solution": False,
                                                            "grade": False,
                                                            "grade_id": "flight-matrices",
                                                            "schema_version": 3}})
    given.source = lines[0]
    notebook.cells.insert(position + 1, rest)
    table = "\n[variants]\n" + "".join(
        f'{g.symbol.name} = {{ low = "{_decimal(g.low)}", high = "{_decimal(g.high)}", '
        f'step = "{_decimal(g.step)}" }}\n' for g in default_family().ranges)
    target = folder / LESSON.name
    nbformat.write(notebook, str(target))
    (folder / spec.name).write_text(spec.read_text() + table)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, default=300)
    parser.add_argument("--sample", type=int, default=0,
                        help="distinct variants whose references are computed (0: all)")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="rootlocus-bench-variants-") as scratch:
        root = Path(scratch)
        lesson = load_lesson(build(root))
        family = load_variants(lesson.spec_path)
        assert family is not None
        students = [f"student{i:04d}" for i in range(args.students)]
        options = GradeOptions()

        began = time.perf_counter()
        variants = class_variants(students, SECRET, family)
        draws = time.perf_counter() - began
        distinct = {variant_key(v): v for v in variants.values()}
        print(f"1. airplanes of {len(students)} students: {draws:.1f} s "
              f"({draws / len(students):.3f} s each), {len(distinct)} distinct")

        runs = []
        for attempt in range(2):          # the first run also starts the fork server
            began = time.perf_counter()
            reference_answers(lesson, options, root / f"peer{attempt}")
            runs.append(time.perf_counter() - began)
        peer = runs[1]
        print(f"2. peer, one reference run of the nominal airplane: {peer:.1f} s "
              f"(the first, starting the fork server: {runs[0]:.1f} s)")

        sample = list(distinct.values())[:args.sample or len(distinct)]
        began = time.perf_counter()
        references = variant_references(lesson, sample, options, root / "cache",
                                        jobs=args.jobs)
        refs = time.perf_counter() - began
        per = refs / len(sample)
        print(f"3. references of {len(sample)} variants, {args.jobs} at a time: {refs:.1f} s, "
              f"{per:.1f} s per variant = {per / peer:.2f}x the peer")

        began = time.perf_counter()
        releases = {}
        for student, variant in variants.items():
            key = variant_key(variant)
            if key in references:
                releases[student] = StudentRelease(
                    variant, with_variant(released_notebook(lesson, references[key]), variant),
                    references[key])
        blanks = require_clean_blanks(lesson, releases, options, jobs=args.jobs)
        blank_s = time.perf_counter() - began
        began = time.perf_counter()
        for student, release in releases.items():
            (root / "release").mkdir(exist_ok=True)
            (root / "release" / f"{file_name(student)}.ipynb").write_text(
                nbformat.writes(release.released))
        written = time.perf_counter() - began
        scale = len(students) / max(1, len(releases))
        print(f"4. {blanks} blank notebooks executed: {blank_s:.1f} s; {len(releases)} "
              f"notebooks written: {written:.1f} s")
        total = draws + refs * len(distinct) / len(sample) + blank_s + written * scale
        how = "measured" if len(sample) == len(distinct) else (
            f"extrapolated from {len(sample)} of {len(distinct)} variants")
        print(f"class of {len(students)}: {total:.0f} s ({total / 60:.1f} min, {how}); "
              f"target {TARGET_S:.0f} s; of it airplanes {draws / total:.0%}, references "
              f"{refs * len(distinct) / len(sample) / total:.0%}")
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
