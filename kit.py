#!/usr/bin/env python3
"""Set up rootlocus-kit's virtual environment and run one of its jobs.

Usage (needs nothing but ``python3`` >= 3.11)::

    python3 kit.py demo     # set up .venv, then run the kit's main job (writes out/)
    python3 kit.py test     # set up .venv with the test extra, then run the whole test suite
    python3 kit.py lab      # set up .venv with JupyterLab, then open the student notebooks
    python3 kit.py lab --instructor   # ... or open lessons/, the notebooks with the solutions
    python3 kit.py bench    # set up .venv, then run the benchmarks in bench/

Each job creates ``.venv`` beside this file on first use and reinstalls the kit
into it whenever ``pyproject.toml`` changes. Extra arguments after the job name
are passed on (to pytest for ``test``, for example ``python3 kit.py test -m 'not kernel'``);
``test`` with no arguments runs the whole suite on two pytest-xdist workers where the machine
has two cores, with arguments it runs what they say in one process.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
PYTHON = VENV / "bin" / "python"
LAB_VENV = ROOT / ".venv-lab"
"""JupyterLab's environment, apart from the grader's: with JupyterLab installed, ``import
nbformat`` builds a grammar at import time and costs the grader seconds at every start."""

PYTEST_NO_TESTS_COLLECTED = 5

INSTALLER = "uv>=0.5,<1"
"""The installer each environment gets from pip first: it fills the environment from its own
cache (kept per user, like pip's) in a fraction of pip's time."""


def _install_fingerprint(extras: tuple[str, ...]) -> str:
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes())
    digest.update(",".join(sorted(extras)).encode())
    return digest.hexdigest()


def ensure_environment(extras: tuple[str, ...], where: Path = VENV) -> None:
    """Create the environment ``where`` (``.venv`` by default) and install the kit with
    ``extras`` into it unless already done.

    The kit goes in with uv (installed into the environment by pip), compiled to bytecode
    at install time: a kernel that compiles what it imports keeps nothing in a read-only
    sandbox or under ``PYTHONDONTWRITEBYTECODE``, and pays for it at every start. The kit's
    own modules are compiled by :func:`compile_sources`, at every call.
    """
    if sys.version_info < (3, 11):
        sys.exit(f"rootlocus-kit needs Python >= 3.11; this is {sys.version.split()[0]}.")
    python = where / "bin" / "python"
    stamp = where / ".rootlocus-kit-installed"
    wanted = _install_fingerprint(extras)
    if not (python.exists() and stamp.exists() and stamp.read_text().strip() == wanted):
        if not python.exists():
            print(f"kit: creating {where.relative_to(ROOT)} ...", flush=True)
            venv.EnvBuilder(with_pip=True).create(where)
        target = "." + (f"[{','.join(extras)}]" if extras else "")
        print(f"kit: installing rootlocus-kit{target[1:]} into {where.relative_to(ROOT)} ...",
              flush=True)
        _run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
              INSTALLER])
        _run([str(python), "-m", "uv", "pip", "install", "--quiet", "--python", str(python),
              "--compile-bytecode", "--editable", target])
        stamp.write_text(wanted + "\n")
    compile_sources(python, where / ".rootlocus-kit-compiled")


SOURCES = (ROOT / "lib", ROOT / "autograder")
"""Where the kit's own packages are. They are installed editable, so the installer compiles
none of their modules."""


def compile_sources(python: Path, stamp: Path) -> None:
    """Write the bytecode of the kit's own modules (``__pycache__``, git-ignored) with
    ``python`` whenever one of them changed since ``stamp`` was written.

    Python writes none where ``PYTHONDONTWRITEBYTECODE`` is set (as in many container and CI
    images) or the checkout is read-only (the grader's sandbox), and a kernel would compile
    the course library again at every start.
    """
    newest = str(max(path.stat().st_mtime_ns
                     for source in SOURCES for path in source.rglob("*.py")))
    if stamp.exists() and stamp.read_text().strip() == newest:
        return
    if _run([str(python), "-m", "compileall", "-q", *map(str, SOURCES)]) == 0:
        stamp.write_text(newest + "\n")


def _run(command: list[str], env: dict[str, str] | None = None) -> int:
    completed = subprocess.run(command, cwd=ROOT, env=env)
    if completed.returncode != 0 and command[1:3] in (["-m", "pip"], ["-m", "uv"]):
        sys.exit(f"kit: '{' '.join(command)}' failed with exit code {completed.returncode}.")
    return completed.returncode


def _job_env(where: Path = VENV) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{where / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return env


def demo(args: list[str]) -> int:  # noqa: ARG001 - the demo takes no arguments
    """The main job: the library's demo (figures in out/), then the grader's demo class (reports in out/grading/)."""
    ensure_environment(())
    out = ROOT / "out"
    code = _run([str(PYTHON), "-m", "rootlocus.demo", "--out", str(out)], env=_job_env())
    if code != 0:
        return code
    print(flush=True)
    return _run([str(VENV / "bin" / "rootlocus-grader"), "demo", "--out", str(out)],
                env=_job_env())


def test(args: list[str]) -> int:
    """Run the test suite; where Chromium is installed (or in CI) JupyterLab's environment is
    set up too, for the browser tests, which find it through ``ROOTLOCUS_LAB_PYTHON``."""
    ensure_environment(("test",))
    env = _job_env()
    if shutil.which("chromium") or os.environ.get("CI") == "true":
        ensure_environment(("lab",), LAB_VENV)
        env["ROOTLOCUS_LAB_PYTHON"] = str(LAB_VENV / "bin" / "python")
    code = _run([str(PYTHON), "-m", "pytest", *(args or _whole_suite())], env=env)
    if code == PYTEST_NO_TESTS_COLLECTED:
        print("kit: pytest collected no tests; a test run that tests nothing is a failure.",
              file=sys.stderr)
        return 1
    return code


def _whole_suite() -> list[str]:
    """pytest's arguments for the whole suite: on a machine with two cores or more, two
    pytest-xdist workers, the tests of one file on one worker and the tests that share the
    host's users, cgroups and ``/dev/shm`` on one worker (``tests/support.py``)."""
    return ["-n", "2", "--dist", "loadgroup"] if (os.cpu_count() or 1) >= 2 else []


STUDENT = ROOT / "student"
"""The student workspace: the released lessons, built on first use (git-ignored)."""

STUDENT_CACHE = ROOT / ".student-cache"
"""Private to the build: the cached proof that each solution scores 100 % (git-ignored)."""


def lab(args: list[str]) -> int:
    """Open JupyterLab on the student notebooks (``student/``, built or refreshed first), or
    with ``--instructor`` on ``lessons/``, the notebooks with the solutions."""
    ensure_environment(("lab",), LAB_VENV)
    jupyter = str(LAB_VENV / "bin" / "jupyter")
    env = _job_env(LAB_VENV)
    if "--instructor" in args:
        rest = [a for a in args if a != "--instructor"]
        return _run([jupyter, "lab", str(ROOT / "lessons"), *rest], env=env)
    code = _run([str(LAB_VENV / "bin" / "python"), "-m", "rootlocus_grader.author.workspace",
                 str(ROOT / "lessons"), str(STUDENT), "--cache", str(STUDENT_CACHE)], env=env)
    if code != 0:
        return code
    return _run([jupyter, "lab", str(STUDENT), *args], env=env)


def bench(args: list[str]) -> int:
    ensure_environment(())
    scripts = sorted((ROOT / "bench").glob("*.py")) if not args else [ROOT / a for a in args]
    worst = 0
    for script in scripts:
        print(f"kit: running {script.relative_to(ROOT)}", flush=True)
        worst = max(worst, _run([str(PYTHON), str(script)], env=_job_env()))
    return worst


JOBS = {"demo": demo, "test": test, "lab": lab, "bench": bench}


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in JOBS:
        print(__doc__, file=sys.stderr)
        print(f"kit: name one job of: {', '.join(JOBS)}.", file=sys.stderr)
        return 2
    return JOBS[argv[0]](argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
