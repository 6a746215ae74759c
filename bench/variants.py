"""Time the release of a lesson to a class with an airplane per student.

Run with ``.venv/bin/python bench/variants.py [--students 300] [--jobs 2]``.
It builds a lesson with a ``[variants]`` table of the course's default family (lesson 1, whose
``flight-condition`` cell is reduced to the one line defining ``condition`` if the lesson has
no table yet) in a temporary directory and measures, in one run:

1. the peer: one reference run of the lesson's nominal airplane, the single-variant release's
   own cost (:func:`rootlocus_grader.run.pipeline.reference_answers`), timed on its second run
   (the first also starts the fork server);
2. drawing every student's airplane alone (:func:`rootlocus_grader.author.variants.class_variants`,
   the story checked once per distinct draw), for the record: the release below draws again,
   while its first airplanes run;
3. the whole release of the class (:func:`rootlocus_grader.run.pipeline.release_class`, as
   ``release --roster --secret --jobs`` runs it, with an empty reference cache): every
   airplane drawn, its solution run and scored, its blank notebook executed, and every
   student's notebook written.

It prints each part's seconds, the wall time per distinct airplane (solution and blank) and
its ratio to the peer, and the load average at the start and the end (the one figure whose
absolute seconds matter: run it while the machine is otherwise idle). Run as root on a host
with the cgroup v1 ``cpuacct`` hierarchy, it also counts the CPU time of everything it
started (this process, the fork server and every kernel) in a cgroup of its own, removed at
the end: CPU seconds per airplane, and the class's CPU time over the machine's cores, the
least wall time the class could take if nothing else ran. It measures, it asserts nothing.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import tempfile
import time
from pathlib import Path

import nbformat

from rootlocus.variants import default_family
from rootlocus_grader.author.variants import VARIANT_CELL_ID, class_variants, load_variants, variant_key
from rootlocus_grader.prepare.sanitize import nbgrader
from rootlocus_grader.run.pipeline import GradeOptions, load_lesson, reference_answers, release_class
from rootlocus_grader.run.roster import read_roster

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


CPUACCT = Path("/sys/fs/cgroup/cpuacct")


@contextlib.contextmanager
def cpu_meter():
    """Yield a function giving the CPU seconds used so far by this process and everything it
    starts from now on (a cpuacct cgroup of its own), or None where that cannot be made."""
    group = CPUACCT / f"rootlocus-bench-variants-{os.getpid()}"
    try:
        group.mkdir()
        (group / "cgroup.procs").write_text(str(os.getpid()))
    except OSError:
        with contextlib.suppress(OSError):
            group.rmdir()
        yield None
        return
    try:
        yield lambda: int((group / "cpuacct.usage").read_text()) / 1e9
    finally:
        from rootlocus_grader.judge.limited import close_shared_server
        from rootlocus_grader.sandbox.forkserver import close_shared_servers

        close_shared_servers()             # the fork server and the check server end here
        close_shared_server()
        with contextlib.suppress(OSError):
            (CPUACCT / "cgroup.procs").write_text(str(os.getpid()))
        for _ in range(300):               # until the last of their processes has exited
            try:
                group.rmdir()
                break
            except OSError:
                time.sleep(0.1)
        else:
            print(f"the cgroup {group} could not be removed yet: rmdir it once it is empty")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, default=300)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="rootlocus-bench-variants-") as scratch, \
            cpu_meter() as cpu:
        root = Path(scratch)
        lesson = load_lesson(build(root))
        family = load_variants(lesson.spec_path)
        assert family is not None
        students = [f"student{i:04d}" for i in range(args.students)]
        roster_file = root / "roster.csv"
        roster_file.write_text("student_id,name,email,section\n" + "".join(
            f"{s},Student {s[7:]},{s}@example.edu,A\n" for s in students))
        roster = read_roster(roster_file)
        options = GradeOptions()

        runs = []
        for attempt in range(2):          # the first run also starts the fork server
            used = cpu() if cpu is not None else 0.0
            began = time.perf_counter()
            reference_answers(lesson, options, root / f"peer{attempt}")
            runs.append(time.perf_counter() - began)
        peer = runs[1]
        peer_cpu = f", {cpu() - used:.1f} s of CPU" if cpu is not None else ""
        print(f"1. peer, one reference run of the nominal airplane: {peer:.1f} s{peer_cpu} "
              f"(the first, starting the fork server: {runs[0]:.1f} s)")

        began = time.perf_counter()
        variants = class_variants(students, SECRET, family)
        draws = time.perf_counter() - began
        distinct = len({variant_key(v) for v in variants.values()})
        print(f"2. airplanes of {len(students)} students alone: {draws:.1f} s "
              f"({draws / len(students):.3f} s each), {distinct} distinct")

        load = os.getloadavg()[0]
        used = cpu() if cpu is not None else 0.0
        began = time.perf_counter()
        done = release_class(lesson, roster, SECRET, root / "release", options,
                             cache_dir=root / "cache", jobs=args.jobs)
        total = time.perf_counter() - began
        per = total / done.variants
        print(f"3. release of the class, {args.jobs} at a time (load average {load:.1f} as it "
              f"began): {total:.1f} s for {len(done.notebooks)} notebooks, {done.variants} "
              f"airplanes each with its solution scored and its blank run; {per:.2f} s of wall "
              f"time per airplane = {per / peer:.2f}x the peer")
        if cpu is not None:
            spent = cpu() - used
            print(f"   CPU time of the release: {spent:.1f} s, {spent / done.variants:.2f} s per "
                  f"airplane; over {os.cpu_count()} cores: {spent / os.cpu_count():.0f} s "
                  "(the least wall time with the machine to itself)")
        print(f"class of {len(students)}: {total:.0f} s ({total / 60:.1f} min), target "
              f"{TARGET_S:.0f} s")
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
