"""A Gradescope autograder bundle for one lesson, and the grading it does inside Gradescope.

:func:`write_bundle` writes the zip file Gradescope takes as a programming assignment's
autograder. Its root holds Gradescope's two entry points and what they need::

    setup.sh            installs Python >= 3.11 and bubblewrap, then the kit into /opt/rootlocus-kit
    run_autograder      grades /autograder/submission into /autograder/results/results.json
    rootlocus_kit-*.whl the kit, built from this checkout
    lesson/NAME.ipynb   the released (student) notebook: locked cells are restored from it
    lesson/NAME.checks.toml
    lesson/references.json   the reference answers, precomputed here from the solution
    bundle.json         the lesson's name, the run options, and each locked cell's time
                        limit (derived from the solution's own cell times, as grade does)

The solution notebook itself is not in the bundle. The references are read only by the grader:
the submission runs in the kit's sandbox, which shows its kernel no file of ``/autograder``
(and ``setup.sh`` makes them readable by root alone).

A lesson with an airplane per student (``[variants]`` in its check spec) is bundled with the
class roster and the course secret: the secret draws each student's airplane here, and the
bundle holds, instead of ``lesson/NAME.ipynb`` and ``lesson/references.json``::

    lesson/released/N/NAME.ipynb   the released notebook(s), before an airplane is written in
    lesson/airplanes.json          every distinct airplane: its values, which released notebook
                                   it goes into, its references (the solution, run here for
                                   that airplane, scored full marks)
    lesson/students.json           each roster student's id, e-mail and airplane number

and never the secret. On Gradescope the submitter comes from
``/autograder/submission_metadata.json`` (:mod:`rootlocus_grader.author.submitters`); their
airplane is written into the released notebook as their release had it
(:func:`~rootlocus_grader.author.variants.with_variant`), the submission's locked cells are
restored from it, and its answers are judged against that airplane's references. A submitter
not on the roster, or a group whose members have different airplanes, gets 0 points and a
message saying why, and nothing is run.

:func:`gradescope_results` turns a graded submission into Gradescope's ``results.json``: one
test per question, with the question's ``visibility`` from the check spec, partial credit said
in the test's output, and the grader's own log kept from students (``stdout_visibility``).

Examples
--------
>>> from rootlocus_grader.report.records import QuestionResult, SubmissionResult
>>> q1 = QuestionResult("q1", 1.0, 2.0, "partial", "one of two values is right", "")
>>> result = SubmissionResult("submission", "a.ipynb", "graded", "", (q1,), (), 1.0, 2.0)
>>> data = gradescope_results(result, {"q1": "after_due_date"})
>>> test = data["tests"][0]
>>> test["visibility"], test["status"], test["score"], test["max_score"]
('after_due_date', 'failed', 1.0, 2.0)
>>> test["output"].splitlines()[0]
'Partial credit: 1 of 2 points.'
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import IO, Any, TextIO

from rootlocus_grader.errors import BundleError

BUNDLE_FORMAT = 1
"""The version of ``bundle.json`` that :func:`grade_in_gradescope` reads."""

ROOT_VARIABLE = "ROOTLOCUS_AUTOGRADER_ROOT"
"""Environment variable naming the autograder root for ``run_autograder`` (default
``/autograder``, Gradescope's); set it to run the bundle elsewhere, as the tests do."""

PYTHON_VARIABLE = "ROOTLOCUS_KIT_PYTHON"
"""Environment variable naming the Python that has the kit (default the one ``setup.sh``
installs, ``/opt/rootlocus-kit/bin/python``)."""

KIT_PREFIX = "/opt/rootlocus-kit"

SETUP_SH = """#!/usr/bin/env bash
# Gradescope runs this once, when it builds the autograder's image: it installs the kit.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SOURCE="$(cd "$(dirname "$0")" && pwd)"
apt-get update
apt-get install -y --no-install-recommends bubblewrap python3 python3-venv python3-pip
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null \\
            && "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        PYTHON="$candidate"
        break
    fi
done
if [ -z "$PYTHON" ]; then
    apt-get install -y --no-install-recommends python3.11 python3.11-venv
    PYTHON=python3.11
fi
"$PYTHON" -m venv {prefix}
{prefix}/bin/pip install --no-cache-dir "$SOURCE"/{wheel}
chmod 700 "$SOURCE/lesson"
chmod 600 {private}
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Gradescope runs this for every submission: grade it into results/results.json.
ROOT="${{{root}:-/autograder}}"
PYTHON="${{{python}:-{prefix}/bin/python}}"
exec "$PYTHON" -m rootlocus_grader.author.bundle "$ROOT"
"""


def _checkout() -> Path:
    """The root of the kit's checkout this package runs from."""
    import rootlocus_grader

    root = Path(rootlocus_grader.__file__).resolve().parents[2]
    if not (root / "pyproject.toml").is_file() or not (root / "lib" / "rootlocus").is_dir():
        raise BundleError(f"the kit at {root} is not a checkout (no pyproject.toml beside lib/); "
                          "build the bundle from a clone of rootlocus-kit")
    return root


def build_wheel(target: Path) -> Path:
    """Build the kit's wheel from this checkout into ``target``; return its path.

    The sources are copied to a temporary directory first, so the build leaves nothing in
    the checkout.

    Raises
    ------
    BundleError
        When pip cannot build the wheel (its output is in the message).
    """
    root = _checkout()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".ipynb_checkpoints")
    with tempfile.TemporaryDirectory(prefix="rootlocus-wheel-") as scratch:
        tree = Path(scratch) / "rootlocus-kit"
        tree.mkdir()
        for name in ("pyproject.toml", "README.md"):
            shutil.copy2(root / name, tree / name)
        shutil.copytree(root / "lib" / "rootlocus", tree / "lib" / "rootlocus", ignore=ignore)
        shutil.copytree(root / "autograder" / "rootlocus_grader",
                        tree / "autograder" / "rootlocus_grader", ignore=ignore)
        target.mkdir(parents=True, exist_ok=True)
        done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                               "--disable-pip-version-check", "--wheel-dir", str(target),
                               str(tree)], capture_output=True, text=True)
        if done.returncode != 0:
            raise BundleError(f"pip could not build the kit's wheel: {done.stderr.strip()[-2000:]}")
    wheels = sorted(target.glob("rootlocus_kit-*.whl"))
    if not wheels:
        raise BundleError(f"pip reported success but wrote no rootlocus_kit wheel in {target}")
    return wheels[-1]


def _add(archive: zipfile.ZipFile, name: str, data: bytes, mode: int) -> None:
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.external_attr = (0o100000 | mode) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    archive.writestr(info, data)


def _class_files(lesson: Any, options: Any, roster: Any, secret: str, cache: Path, jobs: int,
                 say: Callable[[str], None]) -> list[tuple[str, bytes, int]]:
    """The lesson's files of a bundle with an airplane per student (see the module's text)."""
    import nbformat

    from rootlocus_grader.author.submitters import (AIRPLANES_FILE, STUDENTS_FILE,
                                                    airplane_rows, student_rows)
    from rootlocus_grader.author.variants import (class_variants, load_variants, variant_key,
                                                  variant_values)
    from rootlocus_grader.run.pipeline import Releases, variant_references

    family = load_variants(lesson.spec_path)
    variants = class_variants([s.student_id for s in roster.students], secret, family)
    keys, number = airplane_rows(variants)
    say(f"gradescope: running the solution of {lesson.path.name} for each of the {len(keys)} "
        f"airplanes of {len(roster.students)} students ...")
    references = variant_references(lesson, list(variants.values()), options, cache, jobs=jobs)
    first: dict[str, Any] = {}
    for variant in variants.values():
        first.setdefault(variant_key(variant), variant)
    releases = Releases(lesson)
    templates: dict[int, tuple[int, str]] = {}      # id of a built release -> its number, text
    airplanes = []
    for key in keys:
        built = releases.base(references[key])
        if id(built) not in templates:
            templates[id(built)] = (len(templates), nbformat.writes(built))
        airplanes.append({
            "values": variant_values(first[key]),
            "released": f"released/{templates[id(built)][0]}/{lesson.path.name}",
            "references": references[key].encoded,
            "cell_limits": dict(references[key].cell_limits),
        })
    files = [(f"lesson/{lesson.spec_path.name}", lesson.spec_path.read_bytes(), 0o644)]
    files += [(f"lesson/released/{i}/{lesson.path.name}", text.encode(), 0o644)
              for i, text in templates.values()]
    files.append((f"lesson/{AIRPLANES_FILE}",
                  json.dumps({"airplanes": airplanes}).encode(), 0o600))
    files.append((f"lesson/{STUDENTS_FILE}",
                  json.dumps(student_rows(roster, number), indent=1).encode(), 0o600))
    return files


def write_bundle(lesson: Any, out: Path, options: Any, *, roster: Any = None,
                 secret: str | None = None, jobs: int = 1, cache_dir: Path | None = None,
                 progress: IO[str] | None = None) -> Path:
    """Write the Gradescope autograder zip of ``lesson`` to ``out``.

    Parameters
    ----------
    lesson
        The lesson (:func:`rootlocus_grader.run.pipeline.load_lesson`).
    out
        The zip file to write (its folder is created).
    options
        How to run the solution here and the submissions on Gradescope
        (:class:`~rootlocus_grader.run.pipeline.GradeOptions`).
    roster, secret
        For a lesson with an airplane per student (``[variants]`` in its check spec), and only
        for one: the class roster (:class:`~rootlocus_grader.run.roster.Roster`) and the course
        secret (:func:`~rootlocus_grader.author.secret.read_secret`) the students' releases were
        drawn with. The secret is not written into the bundle.
    jobs
        Solutions run at a time, one per airplane.
    cache_dir
        A grading output directory whose private reference cache may be used and filled (as
        ``release --cache`` does); ``None`` computes the references in a temporary directory.
    progress
        Where to say what is happening (the solution runs here first), or ``None``.

    Raises
    ------
    ReleaseError
        When the solution does not score full marks, for any airplane (nothing is written).
    BundleError
        When the wheel cannot be built, or the roster and secret are missing for a lesson with
        variants or given for a lesson without.
    """
    import nbformat

    from rootlocus_grader.author.variants import load_variants
    from rootlocus_grader.run.pipeline import reference_answers, released_notebook

    def say(text: str) -> None:
        if progress is not None:
            print(text, file=progress, flush=True)

    per_student = load_variants(lesson.spec_path) is not None
    if per_student and (roster is None or secret is None):
        raise BundleError(f"lesson {lesson.name!r} gives every student an airplane of their own "
                          "([variants] in its check spec), so its autograder needs the class "
                          "roster and the course secret the notebooks were released with: give "
                          "--roster ROSTER.csv and --secret FILE")
    if not per_student and (roster is not None or secret is not None):
        raise BundleError(f"lesson {lesson.name!r} has no [variants] table in its check spec, so "
                          "every student has the same notebook; build its autograder without "
                          "--roster and --secret")
    with tempfile.TemporaryDirectory(prefix="rootlocus-bundle-") as scratch:
        cache = cache_dir if cache_dir is not None else Path(scratch) / "cache"
        config: dict[str, Any] = {
            "format": BUNDLE_FORMAT, "lesson": lesson.name,
            "options": {"sandbox": options.sandbox, "backend": options.backend,
                        "cell_timeout": options.limits.cell_timeout,
                        "notebook_timeout": options.limits.notebook_timeout,
                        "memory_mb": options.limits.memory_mb},
        }
        if per_student:
            files = _class_files(lesson, options, roster, secret, cache, jobs, say)
            config["per_student"] = True
            private = " ".join(f'"$SOURCE/{name}"' for name, _, mode in files if mode == 0o600)
        else:
            say(f"gradescope: running the solution of {lesson.path.name} ...")
            references = reference_answers(lesson, options, cache)
            config["cell_limits"] = dict(references.cell_limits)
            released = nbformat.writes(released_notebook(lesson, references))
            files = [(f"lesson/{lesson.path.name}", released.encode(), 0o644),
                     (f"lesson/{lesson.spec_path.name}", lesson.spec_path.read_bytes(), 0o644),
                     ("lesson/references.json", json.dumps(references.encoded).encode(), 0o600)]
            private = '"$SOURCE/lesson/references.json"'
        say("gradescope: building the kit's wheel ...")
        wheel = build_wheel(Path(scratch) / "wheel")
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(f".{out.name}.partial")
        partial.touch(mode=0o600)           # it holds the reference answers: private, as the
        os.chmod(partial, 0o600)            # grader's reference cache is
        with zipfile.ZipFile(partial, "w") as archive:
            _add(archive, "setup.sh", SETUP_SH.format(prefix=KIT_PREFIX, wheel=wheel.name,
                                                      private=private).encode(), 0o755)
            _add(archive, "run_autograder", RUN_AUTOGRADER.format(
                root=ROOT_VARIABLE, python=PYTHON_VARIABLE, prefix=KIT_PREFIX).encode(), 0o755)
            _add(archive, wheel.name, wheel.read_bytes(), 0o644)
            _add(archive, "bundle.json", (json.dumps(config, indent=2) + "\n").encode(), 0o644)
            for name, data, mode in files:
                _add(archive, name, data, mode)
        partial.replace(out)
    return out


def gradescope_results(result: Any, visibility: Mapping[str, str]) -> dict[str, Any]:
    """Gradescope's ``results.json`` for one graded submission.

    Parameters
    ----------
    result
        The :class:`~rootlocus_grader.report.records.SubmissionResult`.
    visibility
        Question id -> its ``visibility`` from the check spec.
    """
    from rootlocus_grader.report.gradebook import Row
    from rootlocus_grader.report.gradescope import gradescope_json

    data = gradescope_json(Row(result), visibility)
    data["stdout_visibility"] = "hidden"
    return data


def _failure(message: str) -> dict[str, Any]:
    return {"score": 0.0, "output": message, "stdout_visibility": "hidden", "tests": []}


def _submission(folder: Path, lesson_name: str) -> tuple[Path | None, str]:
    """The notebook to grade in Gradescope's submission folder, and a note about the choice."""
    found = sorted(path for path in folder.rglob("*.ipynb")
                   if path.is_file() and not path.is_symlink()
                   and ".ipynb_checkpoints" not in path.parts)
    if not found:
        return None, ""
    named = [path for path in found if path.name == f"{lesson_name}.ipynb"]
    chosen = named[0] if named else found[0]
    note = ""
    if len(found) > 1:
        note = (f"Your submission has {len(found)} notebooks; {chosen.name} was graded. Submit "
                "only the lesson's notebook.")
    return chosen, note


def _own_airplane(root: Path, lesson_dir: Path) -> tuple[Path, Any, Any]:
    """For a bundle with an airplane per student: the submitter's released notebook (their
    airplane written in) with its path, and their airplane's references.

    Raises
    ------
    SubmitterError
        When the submitter is not on the bundled roster, or a group's members have different
        airplanes (the message is for the student and the instructor).
    """
    import nbformat

    from rootlocus_grader.author.submitters import (AIRPLANES_FILE, STUDENTS_FILE, airplane_of,
                                                    read_submitters)
    from rootlocus_grader.author.variants import variant_from_values, with_variant
    from rootlocus_grader.run.pipeline import References

    try:
        metadata = json.loads((root / "submission_metadata.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        metadata = None
    users = read_submitters(metadata)
    rows = json.loads((lesson_dir / STUDENTS_FILE).read_text(encoding="utf-8"))
    airplane = json.loads((lesson_dir / AIRPLANES_FILE).read_text(encoding="utf-8"))[
        "airplanes"][airplane_of(rows, users)]
    path = lesson_dir / airplane["released"]
    released = with_variant(nbformat.read(str(path), as_version=4),
                            variant_from_values(airplane["values"]))
    references = References.from_encoded(airplane["references"], airplane["cell_limits"])
    return path, released, references


def grade_in_gradescope(root: Path) -> dict[str, Any]:
    """Grade the submission of a Gradescope autograder laid out under ``root``.

    ``root/source`` is the unpacked bundle, ``root/submission`` the student's files and, for a
    lesson with an airplane per student, ``root/submission_metadata.json`` says who submitted;
    the results are returned (and written by :func:`main` to ``root/results/results.json``).
    """
    import nbformat

    from rootlocus_grader.author.spec import load_spec
    from rootlocus_grader.errors import SubmitterError
    from rootlocus_grader.run.pipeline import (
        Batch,
        GradeOptions,
        Lesson,
        References,
        grade_notebook,
    )
    from rootlocus_grader.sandbox.plan import ResourceLimits

    source = root / "source"
    config = json.loads((source / "bundle.json").read_text())
    if config.get("format") != BUNDLE_FORMAT:
        raise BundleError(f"bundle.json has format {config.get('format')!r}; this kit reads "
                          f"format {BUNDLE_FORMAT}: write the bundle again with this kit")
    name = str(config["lesson"])
    spec_path = source / "lesson" / f"{name}.checks.toml"
    spec = load_spec(spec_path)
    if config.get("per_student") is True:
        try:
            released_path, released, references = _own_airplane(root, source / "lesson")
        except SubmitterError as error:
            return _failure(str(error))
    else:
        released_path = source / "lesson" / f"{name}.ipynb"
        released = nbformat.read(str(released_path), as_version=4)
        references = References.from_encoded(
            json.loads((source / "lesson" / "references.json").read_text()),
            config["cell_limits"])
    run = config["options"]
    options = GradeOptions(sandbox=run["sandbox"], backend=run["backend"],
                           limits=ResourceLimits(cell_timeout=run["cell_timeout"],
                                                 notebook_timeout=run["notebook_timeout"],
                                                 memory_mb=run["memory_mb"]))
    lesson = Lesson(path=released_path, spec_path=spec_path, notebook=released, spec=spec)
    batch = Batch(lesson=lesson, released=released, references=references, options=options,
                  checks={q.id: q.check for q in spec.questions})
    path, note = _submission(root / "submission", name)
    if path is None:
        return _failure(f"No notebook was found in your submission; upload your {name}.ipynb "
                        "(the released notebook with your answers).")
    result = grade_notebook(batch, path.read_bytes(), name="submission",
                            source=str(path.relative_to(root / "submission")))
    data = gradescope_results(result, {q.id: q.visibility for q in spec.questions})
    if note:
        data["output"] = f"{note}\n{data['output']}"
    return data


def main(argv: list[str] | None = None, *, stdout: TextIO | None = None) -> int:
    """``run_autograder``: grade ``ROOT/submission`` into ``ROOT/results/results.json``.

    Whatever happens, a ``results.json`` is written: a fault of the autograder itself (no
    sandbox on the machine, a kernel that cannot start) gives 0 points with a message saying
    the autograder failed, and its details on stdout, which only the instructor sees.
    """
    import traceback

    stdout = stdout if stdout is not None else sys.stdout
    args = list(sys.argv[1:] if argv is None else argv)
    root = Path(args[0] if args else "/autograder")
    try:
        data = grade_in_gradescope(root)
        code = 0
    except Exception as error:  # noqa: BLE001 - every failure must still leave a results.json
        traceback.print_exc(file=stdout)
        data = _failure("The autograder itself failed on this submission, so it could not be "
                        f"graded ({type(error).__name__}); your instructor can see the details. "
                        "Resubmitting will not help until the autograder is fixed.")
        code = 1
    results = root / "results"
    results.mkdir(parents=True, exist_ok=True)
    (results / "results.json").write_text(json.dumps(data, indent=2) + "\n")
    print(f"score {data.get('score')}: {data.get('output', '')}", file=stdout)
    return code


__all__ = ["BUNDLE_FORMAT", "PYTHON_VARIABLE", "ROOT_VARIABLE", "build_wheel",
           "grade_in_gradescope", "gradescope_results", "main", "write_bundle"]


if __name__ == "__main__":
    sys.exit(main())
