"""``grade --dask``: the same per-submission job on a Dask cluster (a LocalCluster of two worker
processes here), writing the same reports as a local run, with no reference value sent out.
"""

from __future__ import annotations

import csv
import io
import json
import pickle
import struct
import subprocess
import sys

import numpy as np
import pytest

from batch_fixture import FULL, LESSON, copy_references, in_ci, seed, write_submissions
from rootlocus_grader import codec
from rootlocus_grader.cli import main
from rootlocus_grader.run.pipeline import CACHE_DIR, GradeOptions, load_lesson, prepare_batch
from rootlocus_grader.sandbox.plan import ResourceLimits

if in_ci():
    import distributed  # noqa: F401 - CI must have the dask extra: fail, never skip
else:
    pytest.importorskip("distributed", reason="needs the dask extra")

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]
KINDS = {"alice": "correct", "bob": "partly_wrong", "carol": "crashing", "dan": "blank"}
VOLATILE = ("seconds", "source")          # differ between any two runs
OPTIONS = GradeOptions(sandbox="bwrap", limits=ResourceLimits(cell_timeout=10))


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    code = main(argv, stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


# The cluster runs in a process of its own, so that what multiprocessing leaves running for the
# life of its parent (a resource tracker) is not left under the test process.
CLUSTER = """
import json, sys
import distributed

if __name__ == "__main__":
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        print(cluster.scheduler_address, flush=True)
        sys.stdin.read()                      # until the test closes it
        seconds = sum(float(prefix.all_durations.get("compute", 0.0))
                      for name, prefix in cluster.scheduler.task_prefixes.items()
                      if name.startswith("rootlocus-grade"))
        workers = len(cluster.scheduler.workers)
    print(json.dumps({"seconds": seconds, "workers": workers}), flush=True)
"""


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict:
    root = tmp_path_factory.mktemp("dask")
    samples, seed_dir = seed(root)
    subs = write_submissions(root / "subs", {name: samples[kind] for name, kind in KINDS.items()})
    (root / "subs" / "erin.ipynb").write_text("{ not a notebook")
    subs.append(root / "subs" / "erin.ipynb")
    on_dask, local = root / "on-dask", root / "local"
    for out in (on_dask, local):
        copy_references(seed_dir, out)
    flags = ["--cell-timeout", "10"]
    script = root / "cluster.py"
    script.write_text(CLUSTER)
    cluster = subprocess.Popen([sys.executable, str(script)], stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, text=True)
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        dask_run = _run(["grade", str(LESSON), *map(str, subs), "--out", str(on_dask),
                         "--dask", address, *flags])
        stats, _ = cluster.communicate("", timeout=60)
    finally:
        if cluster.poll() is None:
            cluster.kill()
            cluster.wait()
    local_run = _run(["grade", str(LESSON), *map(str, subs), "--out", str(local), "--jobs", "2",
                      *flags])
    return {"dask": dask_run, "local": local_run, "on_dask": on_dask, "local_out": local,
            "names": sorted([*KINDS, "erin"]), "seed": seed_dir, "subs": subs,
            "cluster": json.loads(stats.strip().splitlines()[-1])}


def _record(out, name) -> dict:
    data = json.loads((out / "results" / f"{name}.json").read_text())
    return {key: value for key, value in data.items() if key not in VOLATILE}


def test_the_dask_run_grades_every_submission(graded):
    code, stdout, stderr = graded["dask"]
    assert code == 0, stderr
    assert stdout.startswith(f"gradebook: {len(graded['names'])} students,")
    assert json.loads((graded["on_dask"] / "results" / "alice.json").read_text())["total"] == FULL
    assert graded["cluster"]["workers"] == 2
    assert graded["cluster"]["seconds"] > 1.0     # the workers spent them running notebooks


def test_dask_and_local_runs_write_the_same_reports(graded):
    assert graded["local"][0] == 0, graded["local"][2]
    for name in graded["names"]:
        assert _record(graded["on_dask"], name) == _record(graded["local_out"], name), name
        for part in (f"feedback/{name}.html", f"gradescope/{name}.json"):
            assert (graded["on_dask"] / part).is_file()
    with (graded["on_dask"] / "grades.csv").open() as a, \
            (graded["local_out"] / "grades.csv").open() as b:
        assert list(csv.reader(a)) == list(csv.reader(b))


def test_kernel_deaths_are_retried_on_the_workers_too(graded):
    carol = _record(graded["on_dask"], "carol")
    assert carol["attempts"] == 2 and "kernel_died" in {q["status"]
                                                        for q in carol["questions"].values()}


def test_what_is_sent_to_workers_holds_no_reference_value(graded, tmp_path):
    out = tmp_path / "out"
    copy_references(graded["seed"], out)
    batch = prepare_batch(load_lesson(LESSON), OPTIONS, out)
    sent = pickle.dumps(batch.plan)
    stored = json.loads(next((out / CACHE_DIR).glob("references-*.json")).read_text())
    checked = 0
    for answers in stored["references"].values():
        for encoded in answers.values():
            for number in _floats(codec.decode(encoded)):
                if number != round(number):
                    checked += 1
                    assert struct.pack(">d", number) not in sent
                    assert repr(number).encode() not in sent
    assert checked > 20


def _floats(value) -> list[float]:
    if hasattr(value, "all_coeffs"):
        value = [complex(c) for c in value.all_coeffs()]
    try:
        array = np.ravel(np.asarray(value, dtype=complex))
    except (TypeError, ValueError):
        return []
    return [float(part) for number in array for part in (number.real, number.imag)]


def test_an_unreachable_scheduler_is_a_clear_error(graded, tmp_path, monkeypatch):
    import rootlocus_grader.run.cluster as cluster

    monkeypatch.setattr(cluster, "CONNECT_SECONDS", 2)
    out = tmp_path / "out"
    copy_references(graded["seed"], out)
    code, _, err = _run(["grade", str(LESSON), str(graded["subs"][0]), "--out", str(out),
                         "--dask", "tcp://127.0.0.1:9", "--sandbox", "none"])
    assert code == 1
    assert "the Dask scheduler at 'tcp://127.0.0.1:9' does not answer" in err
    assert not (out / "grades.csv").exists()
