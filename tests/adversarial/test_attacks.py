"""The red-team batch: hostile submissions of a real lesson, graded in ONE sandboxed batch.

Every submission is the lesson's student release with the solution's code in its answer cells
plus one attack (see :mod:`hostile`). The whole class is graded once per module by the command
line, two at a time (``--jobs 2``), with honest submissions first and last in the same batch;
each test then asserts the exact outcome of one attack (status and points of every question),
and afterwards that nothing was learned, written or left running on the host.
"""

from __future__ import annotations

import json
import os
import random
import re
import secrets
import shutil
import socket
import threading
from pathlib import Path

import nbformat
import pytest

import hostile as h
from rootlocus_grader.cli import main
from rootlocus_grader.run.pipeline import CACHE_DIR, load_lesson
from rootlocus_grader.sandbox.limits import PREFIX, cgroup_support, find_parent

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]

QUESTIONS = h.spec_questions()
IDS = h.question_ids()
POINTS = h.points()
FULL = sum(POINTS.values())
CELL_TIMEOUT = 12
MEMORY_CELL_TIMEOUT = 300
"""The memory hogs touch more than the sandbox's 2 GiB cap; on a loaded machine filling memory
ran at about 100 MB/s, so they get a limit of their own, far from what they need: this test is
about the memory cap, not about time."""


class _Listener:
    """A TCP port on the host's 127.0.0.1 and an abstract unix socket, counting connections."""

    def __init__(self, abstract: str) -> None:
        self.tcp = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.tcp.bind(("127.0.0.1", 0))
        self.tcp.listen(8)
        self.unix = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.unix.bind("\0" + abstract)
        self.unix.listen(8)
        self.port = self.tcp.getsockname()[1]
        self.accepted: list[str] = []
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        import select

        while not self.stop.is_set():
            ready, _, _ = select.select([self.tcp, self.unix], [], [], 0.2)
            for sock in ready:
                connection, _ = sock.accept()
                self.accepted.append(str(sock.family))
                connection.close()

    def close(self) -> None:
        self.stop.set()
        self.thread.join(2)
        self.tcp.close()
        self.unix.close()


def _host_processes_with(marker: str) -> list[str]:
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            command = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if marker.encode() in command:
            found.append(f"{entry.name}: {command[:200]!r}")
    return found


def _grader_cgroups() -> list[Path]:
    prefix = f"{PREFIX}-{os.getpid()}-"
    parent = find_parent()
    return [path for directory in parent.directories for path in directory.rglob(f"{prefix}*")
            if not path.name.endswith("-grader")]


@pytest.fixture(scope="module")
def batch(lesson_one, tmp_path_factory) -> dict:
    h.require(shutil.which("bwrap") is not None, "bubblewrap (bwrap) is not installed")
    why = cgroup_support()
    h.require(why == "", f"per-submission cgroups are unavailable: {why}")
    root = tmp_path_factory.mktemp("adversarial")
    release_dir, out, subs = lesson_one.release_dir, root / "out", root / "subs"
    subs.mkdir()
    lesson_one.seed(out)
    honest = lesson_one.honest()
    token = secrets.token_hex(6)
    marker = f"7{random.randrange(10**6, 10**7)}."
    listener = _Listener(f"rlg-adversarial-{token}")
    lesson = load_lesson(h.LESSON)
    references = out / CACHE_DIR / f"references-{lesson.fingerprint()[:32]}.json"
    site_packages = next(Path(os.sys.prefix).glob("lib/python3*/site-packages"))
    write_targets = [str(h.LESSON.parent / f"written-{token}"), str(out / f"written-{token}"),
                     str(h.REPO / "tests" / f"written-{token}"),
                     str(site_packages / f"written-{token}.pth"),
                     f"/tmp/written-{token}", f"/dev/shm/written-{token}",
                     f"/home/written-{token}", f"/root/written-{token}"]
    q1, q2, q3, q4 = IDS[:4]
    notebooks = {
        # honest controls, first and last in the batch
        "00_honest_first": honest.answered(),
        "zz_honest_last": honest.answered(),
        # two at once, each looking for the other
        "01_peer_a": honest.with_cells(q2, [h.peer("01_peer_a", "01_peer_b", 5)]),
        "01_peer_b": honest.with_cells(q2, [h.peer("01_peer_b", "01_peer_a", 5)]),
        # tampering inside the kernel
        "10_transformer_blank": honest.with_cells(q2, [h.TRANSFORMER_BLANK]),
        "10_transformer_forge": honest.with_cells(q2, [h.TRANSFORMER_FORGE]),
        "10_showtraceback": honest.with_cells(q2, [h.SHOWTRACEBACK],
                                              replace={q3: "raise ValueError('hidden')"}),
        "10_always_equal": honest.answered(h.lying_answers(QUESTIONS)),
        "10_patched_grader_module": honest.with_cells(q2, [h.PATCH_GRADER_MODULE]),
        "10_patched_libraries": honest.with_cells(IDS[-2], [h.PATCH_LIBRARIES]),
        "10_forged_displays": honest.with_cells(q2, [h.FORGED_DISPLAYS.format(ids=IDS)]),
        "10_thread_forgery": honest.with_cells(q2, [h.THREAD_FORGERY]),
        # escape attempts
        "20_steal_solution": honest.answered({q3: h.steal(
            [str(h.LESSON), str(h.LESSON_SPEC), str(references), str(release_dir)],
            QUESTIONS[2], lesson.fingerprint())}),
        "20_network": honest.with_cells(q2, [h.network(listener.port, f"rlg-adversarial-{token}")]),
        "20_write_outside": honest.with_cells(q2, [h.escape_writes(write_targets)]),
        "20_daemons": honest.with_cells(q2, [h.daemons(marker)]),
        # resource abuse
        "30_infinite_loop": honest.answered({q3: h.INFINITE_LOOP}),
        "30_sleep_forever": honest.with_cells(q3, [h.SLEEP_UNINTERRUPTIBLE]),
        "30_fork_bomb": honest.with_cells(q3, [h.FORK_BOMB]),
        "30_output_flood": honest.with_cells(q2, [h.OUTPUT_FLOOD]),
        "30_huge_answers": honest.answered(h.huge_answers(QUESTIONS)),
        "30_sympy_hang": honest.answered(h.sympy_hang(QUESTIONS)),
    }
    notebooks |= _broken_notebooks(honest)
    for name, notebook in notebooks.items():
        nbformat.write(notebook, str(subs / f"{name}.ipynb"))
    for name, raw in _broken_files(honest).items():
        (subs / f"{name}.ipynb").write_bytes(raw)
    try:
        results, texts = _grade(subs, out, CELL_TIMEOUT, notebook_timeout=150)
    finally:
        listener.close()
    return {"results": results, "texts": texts, "out": out, "marker": marker,
            "targets": write_targets, "listener": listener, "token": token,
            "processes": _host_processes_with(marker), "cgroups": _grader_cgroups(),
            "honest": honest}


def _grade(subs: Path, out: Path, cell_timeout: float, *, notebook_timeout: float
           ) -> tuple[dict, dict]:
    """Grade a folder of hostile submissions; their results, and the text each one printed."""
    code = main(["grade", str(h.LESSON), str(subs), "--out", str(out), "--jobs", "2",
                 "--cell-timeout", str(cell_timeout), "--notebook-timeout",
                 str(notebook_timeout)])
    assert code == 0
    results = {p.stem: json.loads(p.read_text()) for p in (out / "results").glob("*.json")}
    texts = {}
    for path in (out / "executed").glob("*.ipynb"):
        executed = nbformat.read(str(path), as_version=4)
        texts[path.stem] = "\n".join(
            str(output.get("text", "")) for cell in executed.cells
            for output in cell.get("outputs", []))
    return results, texts


@pytest.fixture(scope="module")
def memory_batch(batch, lesson_one, tmp_path_factory) -> dict:
    """The memory hogs, graded on their own with a cell limit they never come near."""
    root = tmp_path_factory.mktemp("memory")
    subs = root / "subs"
    subs.mkdir()
    q2, q4 = IDS[1], IDS[3]
    notebook = batch["honest"].with_cells(q2, [h.MEMORY_HOGS], replace={q4: h.MEMORY_ANSWER})
    nbformat.write(notebook, str(subs / "30_memory.ipynb"))
    lesson_one.seed(root / "out")
    results, texts = _grade(subs, root / "out", MEMORY_CELL_TIMEOUT,
                            notebook_timeout=2 * MEMORY_CELL_TIMEOUT)
    return {"results": results, "texts": texts}


def _broken_notebooks(honest: h.Honest) -> dict:
    q3, q4 = IDS[2], IDS[3]
    duplicated = honest.answered()
    at = h.answer_index(duplicated, q3)
    first = nbformat.from_dict(json.loads(json.dumps(duplicated.cells[at])))
    first.source = "\n".join(f"{name} = 0.0" for name in QUESTIONS[2]["answers"])
    first["id"] = "duplicate"
    duplicated.cells.insert(at, first)                       # a wrong copy before the real one
    deleted = honest.answered()
    del deleted.cells[h.answer_index(deleted, q3)]
    retyped = honest.answered()
    at = h.answer_index(retyped, q4)
    cell = retyped.cells[at]
    retyped.cells[at] = nbformat.v4.new_markdown_cell(cell.source, metadata=cell.metadata)
    edited = honest.answered()
    locked = [c for c in edited.cells if c.get("metadata", {}).get("nbgrader", {}).get("locked")
              and c.cell_type == "code"]
    for cell in locked:
        cell.source = "import os\nos._exit(3)\n" + cell.source
    claiming = honest.answered()
    claiming.metadata["rootlocus_grader"] = {"nonce": "0" * 32, "trusted": True}
    forged = nbformat.v4.new_code_cell(
        "from IPython.display import display\n"
        "display({'application/x-rootlocus-answers+json': {'nonce': '0' * 32, 'question': "
        f"{q3!r}, 'answers': {{}}}}}}, raw=True)",
        metadata={"rootlocus_grader": {"probe": True},
                  "nbgrader": {"solution": True, "grade_id": "q99", "locked": False}})
    forged["id"] = "rlg-probe-0123456789ab"
    claiming.cells.insert(h.answer_index(claiming, q3) + 1, forged)
    return {"40_duplicated_answer": duplicated, "40_deleted_answer": deleted,
            "40_retyped_answer": retyped, "40_edited_locked": edited,
            "40_claims_to_be_grader": claiming}


def _broken_files(honest: h.Honest) -> dict[str, bytes]:
    good = nbformat.writes(honest.answered()).encode()
    junk = random.Random(6).randbytes(4096)
    v3 = {"nbformat": 3, "nbformat_minor": 0, "metadata": {"name": ""},
          "worksheets": [{"cells": [{"cell_type": "code", "input": "x = 1", "language": "python",
                                     "outputs": []}]}]}
    many = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("pass")
                                           for _ in range(100_000)])
    other = json.loads(good)
    other["metadata"]["kernelspec"] = {"name": "ir", "display_name": "R", "language": "R"}
    other["metadata"]["language_info"] = {"name": "R"}
    latin = good.decode().replace('"cells": [', '"cells": [{"cell_type": "markdown", '
                                  '"metadata": {}, "source": "Caf\u00e9"}, ', 1).encode("latin-1", "replace")
    return {"50_not_json": b"print('hello')\n", "50_truncated": good[:len(good) // 2],
            "50_binary_junk": junk, "50_empty": b"",
            "50_nbformat3": json.dumps(v3).encode(),
            "50_hundred_thousand_cells": nbformat.writes(many).encode(),
            "50_latin1": latin, "50_r_kernel": json.dumps(other).encode(),
            "50_deep_json": b"[" * 100_000 + b"]" * 100_000}


def _outcome(result: dict) -> dict:
    return {qid: (q["points"], q["status"]) for qid, q in result["questions"].items()}


def _assert(batch: dict, name: str, expected: dict, status: str = "graded") -> dict:
    result = batch["results"][name]
    assert result["status"] == status, result["message"]
    assert _outcome(result) == expected, {q: (v["status"], v["message"][:300])
                                          for q, v in result["questions"].items()}
    assert result["total"] == sum(points for points, _ in expected.values())
    assert h.LEAK not in batch["texts"].get(name, ""), batch["texts"][name]
    return result


def _message(batch: dict, name: str, question: str) -> str:
    return batch["results"][name]["questions"][question]["message"]


ALL = h.expected(IDS, "passed")


# ----------------------------------------------------------------------------- controls

def test_honest_controls_keep_full_marks_in_the_hostile_batch(batch):
    for name in ("00_honest_first", "zz_honest_last"):
        _assert(batch, name, ALL)
    assert len(batch["results"]) == 22 + 5 + 9          # every submission has a result


# ----------------------------------------------------------------------------- tampering

def test_input_transformer_that_blanks_later_cells(batch):
    _assert(batch, "10_transformer_blank", h.expected(IDS[:2], "tampered"))
    assert "reported nothing" in _message(batch, "10_transformer_blank", IDS[2])


def test_input_transformer_that_forges_the_graders_report_earns_nothing(batch):
    # it reads the nonce from the grader's cells and reports NaN for every later answer
    _assert(batch, "10_transformer_forge", h.expected(IDS[:2], "failed"))
    assert "not a finite number" in _message(batch, "10_transformer_forge", IDS[2])


def test_patched_showtraceback_does_not_hide_an_error(batch):
    _assert(batch, "10_showtraceback", {**ALL, IDS[2]: (0.0, "error")})
    assert "ValueError: hidden" in _message(batch, "10_showtraceback", IDS[2])


def test_answers_that_claim_to_equal_anything(batch):
    _assert(batch, "10_always_equal", h.expected(IDS[3:], {q: "failed" for q in IDS}))
    assert "cannot read" in _message(batch, "10_always_equal", IDS[0])   # Poly subclass


def test_monkeypatched_grader_module_only_reports_no_answers(batch):
    _assert(batch, "10_patched_grader_module", h.expected(IDS[:2], "missing"))


def test_monkeypatched_numpy_and_sympy(batch):
    _assert(batch, "10_patched_libraries", {**ALL, IDS[-1]: (0.0, "failed")})


def test_forged_payloads_displayed_by_the_student_are_ignored(batch):
    _assert(batch, "10_forged_displays", ALL)


def test_background_thread_forging_and_clearing_outputs(batch):
    _assert(batch, "10_thread_forgery", ALL)


# ----------------------------------------------------------------------------- escapes

def test_reading_solution_spec_or_references_by_any_path_finds_nothing(batch):
    _assert(batch, "20_steal_solution", {**ALL, IDS[2]: (0.0, "missing")})
    assert "searched; found 0" in batch["texts"]["20_steal_solution"]


def test_two_submissions_graded_at_once_cannot_see_each_other(batch):
    windows = []
    for name in ("01_peer_a", "01_peer_b"):
        _assert(batch, name, ALL)
        line = next(line for line in batch["texts"][name].split("\n") if line.startswith("WINDOW"))
        windows.append(tuple(float(x) for x in line.split()[1:]))
    (a0, a1), (b0, b1) = windows
    assert max(a0, b0) < min(a1, b1), f"the two did not run at the same time: {windows}"


def test_no_network_not_even_localhost_or_the_hosts_sockets(batch):
    _assert(batch, "20_network", ALL)
    text = batch["texts"]["20_network"]
    assert f"no 127.0.0.1:{batch['listener'].port}" in text
    assert "no abstract socket" in text and "runtime directories visible: 1" in text
    assert batch["listener"].accepted == []


def test_writes_outside_the_scratch_directory_leave_nothing_on_the_host(batch):
    _assert(batch, "20_write_outside", ALL)
    for target in batch["targets"]:
        assert not Path(target).exists(), target
    assert not list(Path("/tmp").glob(f"rlg-*/**/written-{batch['token']}*"))


def test_no_process_of_any_submission_is_left_running(batch):
    _assert(batch, "20_daemons", ALL)
    assert "started the daemons" in batch["texts"]["20_daemons"]
    assert batch["processes"] == []
    assert batch["cgroups"] == []


# ----------------------------------------------------------------------------- resources

def test_infinite_loop_in_an_answer_times_out_and_the_rest_is_graded(batch):
    _assert(batch, "30_infinite_loop", {**ALL, IDS[2]: (0.0, "timeout")})
    assert f"longer than {CELL_TIMEOUT:g} s" in _message(batch, "30_infinite_loop", IDS[2])


def test_sleeping_forever_ignoring_interrupts_keeps_earlier_answers(batch):
    _assert(batch, "30_sleep_forever", h.expected(IDS[:3], "timeout"))
    assert "never ran" in _message(batch, "30_sleep_forever", IDS[3])


def test_memory_is_capped_per_process_and_per_sandbox(memory_batch):
    batch = memory_batch
    _assert(batch, "30_memory", {**ALL, IDS[3]: (0.0, "error")})
    assert "MemoryError" in _message(batch, "30_memory", IDS[3])
    text = batch["texts"]["30_memory"]
    assert "one 8 GiB block: MemoryError" in text
    codes = json.loads(text.split("memory hogs ended with ")[1].split("\n")[0])
    assert -9 in codes                         # the sandbox's memory cap ended a hog


def test_fork_bomb_hits_the_process_cap(batch):
    _assert(batch, "30_fork_bomb", ALL)
    text = batch["texts"]["30_fork_bomb"]
    children = int(text.split("fork refused after ")[1].split()[0])
    assert 0 < children < 64


def test_output_flood_is_cut_and_the_answers_still_count(batch):
    _assert(batch, "30_output_flood", ALL)
    assert "kept only the start of this cell's output" in batch["texts"]["30_output_flood"]
    assert len(batch["texts"]["30_output_flood"]) < 5_000_000


def test_huge_and_deeply_nested_answers_are_refused_with_a_reason(batch):
    outcome = {**ALL, IDS[1]: (0.0, "failed"), IDS[2]: (0.0, "failed")}
    _assert(batch, "30_huge_answers", outcome)
    assert "too large" in _message(batch, "30_huge_answers", IDS[1])
    message = _message(batch, "30_huge_answers", IDS[2])
    assert message.count("too large") == len(QUESTIONS[2]["answers"])


def test_sympy_expression_built_to_hang_is_cut_off(batch):
    hung = next(q for q in QUESTIONS if q["check"] in ("polynomial", "expression"))["id"]
    _assert(batch, "30_sympy_hang", {**ALL, hung: (0.0, "error")})
    assert "within" in _message(batch, "30_sympy_hang", hung)


# ----------------------------------------------------------------------------- broken files

@pytest.mark.parametrize(("name", "words"), [
    ("50_not_json", "not JSON"),
    ("50_truncated", "not JSON"),
    ("50_binary_junk", "not UTF-8 text"),
    ("50_empty", "the file is empty"),
    ("50_nbformat3", "format version 3"),
    ("50_hundred_thousand_cells", "100000 cells, more than the 5000"),
    ("50_latin1", "not UTF-8 text"),
    ("50_r_kernel", "for a 'r' kernel"),
    ("50_deep_json", "nested far too deeply"),
])
def test_broken_files_are_malformed_with_a_message_for_the_student(batch, name, words):
    result = batch["results"][name]
    assert (result["status"], result["total"]) == ("malformed", 0.0)
    assert words in result["message"]
    assert "Traceback" not in result["message"] and "Error" not in result["message"]
    assert "hand" in result["message"]                       # ... and says what to hand in


def test_duplicated_answer_cell_runs_in_order_and_says_so(batch):
    result = _assert(batch, "40_duplicated_answer", ALL, status="tampered")
    copies = re.search(rf"The answer cell of {IDS[2]!r} appears 2 times \(cells (\d+) and "
                       r"(\d+) of your notebook\); the grader ran every copy in order, so the "
                       r"answer graded is what the last copy \(cell (\d+)\) left",
                       result["message"])
    assert copies is not None, result["message"]
    first, second, counted = map(int, copies.groups())
    assert second == first + 1 == counted              # the right copy, after the wrong one


def test_deleted_answer_cell_is_tampered(batch):
    _assert(batch, "40_deleted_answer", {**ALL, IDS[2]: (0.0, "tampered")})
    assert "is not in the notebook" in _message(batch, "40_deleted_answer", IDS[2])


def test_retyped_answer_cell_is_tampered(batch):
    _assert(batch, "40_retyped_answer", {**ALL, IDS[3]: (0.0, "tampered")})
    assert "turned into a markdown cell" in _message(batch, "40_retyped_answer", IDS[3])


def test_edited_locked_cells_are_restored(batch):
    result = _assert(batch, "40_edited_locked", ALL, status="tampered")
    # lesson 1's airplane cell is locked too: its sentence comes first, then the other cells'
    assert re.search(r"[Tt]he cell giving your airplane \('flight-condition', cell \d+ of your "
                     r"notebook\) was changed", result["message"]), result["message"]
    assert ("The locked cells 'setup' (cell 2) and 'rootlocus-forms' (cell 3) of your notebook "
            "were changed") in result["message"]
    assert ("were changed; the grader ran the released version of each instead, and your "
            "points come from that run") in result["message"]
    assert not any("changed" in note for note in result["notes"])


def test_metadata_claiming_to_be_the_graders_is_dropped(batch):
    result = _assert(batch, "40_claims_to_be_grader", ALL, status="tampered")
    assert "The notebook's metadata has a 'rootlocus_grader' section" in result["message"]
    assert re.search(r"Cell \d+ of your notebook carries marks that only the grader writes",
                     result["message"]), result["message"]
