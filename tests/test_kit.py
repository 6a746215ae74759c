"""kit.py's jobs, without installing anything: which commands ``lab`` and ``test`` run."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def kit(monkeypatch):
    spec = importlib.util.spec_from_file_location("kit", ROOT / "kit.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ran: list[list[str]] = []
    monkeypatch.setattr(module, "ensure_environment", lambda extras, where=None: None)
    monkeypatch.setattr(module, "_run", lambda command, env=None: ran.append(command) or 0)
    module.ran = ran
    return module


def test_lab_builds_the_student_notebooks_then_opens_them_not_the_lessons(kit):
    assert kit.lab([]) == 0
    build, lab = kit.ran
    assert build[1:3] == ["-m", "rootlocus_grader.author.workspace"]
    assert build[3:] == [str(ROOT / "lessons"), str(ROOT / "student"), "--cache",
                         str(ROOT / ".student-cache")]
    assert lab[1:] == ["lab", str(ROOT / "student")]


def test_lab_for_the_instructor_opens_the_lessons(kit):
    assert kit.lab(["--instructor", "--no-browser"]) == 0
    (lab,) = kit.ran
    assert lab[1:] == ["lab", str(ROOT / "lessons"), "--no-browser"]


def test_a_failed_build_opens_nothing(kit, monkeypatch):
    monkeypatch.setattr(kit, "_run", lambda command, env=None: kit.ran.append(command) or 1)
    assert kit.lab([]) == 1 and len(kit.ran) == 1



@pytest.mark.parametrize(("cores", "workers"), [(1, []), (2, ["-n", "2", "--dist", "loadgroup"]),
                                                 (16, ["-n", "2", "--dist", "loadgroup"])])
def test_the_whole_suite_runs_on_two_workers_where_there_are_two_cores(kit, monkeypatch,
                                                                        cores, workers):
    monkeypatch.setattr(kit.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(kit.shutil, "which", lambda name: None)
    monkeypatch.delenv("CI", raising=False)
    assert kit.test([]) == 0
    (pytest_run,) = kit.ran
    assert pytest_run[1:] == ["-m", "pytest", *workers]


def test_named_tests_run_in_one_process_as_asked(kit, monkeypatch):
    monkeypatch.setattr(kit.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(kit.shutil, "which", lambda name: None)
    monkeypatch.delenv("CI", raising=False)
    assert kit.test(["tests/lib", "-k", "plot"]) == 0
    (pytest_run,) = kit.ran
    assert pytest_run[1:] == ["-m", "pytest", "tests/lib", "-k", "plot"]


def test_the_kits_own_modules_are_compiled_again_only_when_one_changed(kit, tmp_path, monkeypatch):
    source = tmp_path / "lib" / "package"
    source.mkdir(parents=True)
    (source / "module.py").write_text("ANSWER = 42\n")
    monkeypatch.setattr(kit, "SOURCES", (tmp_path / "lib",))
    stamp = tmp_path / "compiled"
    kit.compile_sources(Path(sys.executable), stamp)
    kit.compile_sources(Path(sys.executable), stamp)
    (compiled,) = kit.ran
    assert compiled == [sys.executable, "-m", "compileall", "-q", str(tmp_path / "lib")]
    later = (source / "module.py").stat().st_mtime_ns + 10**9
    os.utime(source / "module.py", ns=(later, later))
    kit.compile_sources(Path(sys.executable), stamp)
    assert len(kit.ran) == 2


def test_a_failed_compile_is_tried_again_next_time(kit, tmp_path, monkeypatch):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "broken.py").write_text("def (:\n")
    monkeypatch.setattr(kit, "SOURCES", (tmp_path / "lib",))
    monkeypatch.setattr(kit, "_run", lambda command, env=None: kit.ran.append(command) or 1)
    kit.compile_sources(Path(sys.executable), tmp_path / "compiled")
    kit.compile_sources(Path(sys.executable), tmp_path / "compiled")
    assert len(kit.ran) == 2 and not (tmp_path / "compiled").exists()


def test_compiling_writes_the_bytecode_python_then_reads(kit, tmp_path, monkeypatch):
    source = tmp_path / "lib"
    source.mkdir()
    (source / "module.py").write_text("ANSWER = 42\n")
    monkeypatch.setattr(kit, "SOURCES", (source,))
    monkeypatch.setattr(kit, "_run",
                        lambda command, env=None: subprocess.run(command, check=False).returncode)
    kit.compile_sources(Path(sys.executable), tmp_path / "compiled")
    assert (source / "__pycache__" / f"module.{sys.implementation.cache_tag}.pyc").is_file()
    written = (source / "module.py").stat().st_mtime_ns
    assert (tmp_path / "compiled").read_text().strip() == str(written)
