"""Execution pieces that need no kernel: the output cap and the sandbox command line."""

from __future__ import annotations

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus_grader.execute.notebook import (
    ANSWERS_MIME,
    IMAGE_CHARS_PER_CELL,
    OUTPUT_CHARS_PER_CELL,
    _GraderClient,
    joined_streams,
)
from rootlocus_grader.sandbox.plan import KernelPlan, ResourceLimits, bwrap_command


def _stream(text: str) -> dict:
    return {"msg_type": "stream", "header": {"msg_type": "stream"},
            "parent_header": {"msg_id": "m"}, "content": {"name": "stdout", "text": text}}


def test_a_flood_of_output_is_cut_to_the_cell_budget_with_a_note():
    nb = new_notebook(cells=[new_code_cell("print"), new_code_cell("probe")])
    client = _GraderClient(nb, None, frozenset({1}))  # type: ignore[arg-type]
    client.clear_before_next_output = False   # set by nbclient when a cell starts
    outs: list = []
    for _ in range(50):
        client.output(outs, _stream("x" * 10_000), None, 0)
    kept = sum(len(o.get("text", "")) for o in outs if o.get("name") == "stdout")
    assert 0.99 * OUTPUT_CHARS_PER_CELL <= kept <= OUTPUT_CHARS_PER_CELL   # JSON framing counts too
    assert "kept only the start" in outs[-1]["text"]
    probe_outs: list = []
    payload = {"msg_type": "display_data", "header": {"msg_type": "display_data"},
               "parent_header": {"msg_id": "m"},
               "content": {"data": {ANSWERS_MIME: {"pad": "y" * 10_000}}, "metadata": {}}}
    for _ in range(50):
        client.output(probe_outs, payload, None, 1)
    assert len(probe_outs) == 50          # the grader's own cells have a larger budget
    client.output(probe_outs, _stream("z"), None, 1)
    assert len(probe_outs) == 50          # ... and keep nothing but answer payloads


def _figure(png_chars: int, text: str = "<Figure size 1100x900 with 8 Axes>") -> dict:
    return {"msg_type": "display_data", "header": {"msg_type": "display_data"},
            "parent_header": {"msg_id": "m"},
            "content": {"data": {"image/png": "i" * png_chars, "text/plain": text},
                        "metadata": {}}}


def _client(figures: bool) -> _GraderClient:
    nb = new_notebook(cells=[new_code_cell("plot")])
    client = _GraderClient(nb, None, frozenset(), figures=figures)  # type: ignore[arg-type]
    client.clear_before_next_output = False
    return client


def test_with_figures_a_figure_larger_than_the_text_budget_is_kept_whole():
    outs: list = []
    _client(figures=True).output(outs, _figure(OUTPUT_CHARS_PER_CELL + 60_000), None, 0)
    assert [out["output_type"] for out in outs] == ["display_data"]
    assert len(outs[0]["data"]["image/png"]) == OUTPUT_CHARS_PER_CELL + 60_000


def test_without_figures_an_image_still_counts_as_text():
    outs: list = []
    _client(figures=False).output(outs, _figure(OUTPUT_CHARS_PER_CELL + 60_000), None, 0)
    assert [out["output_type"] for out in outs] == ["stream"]
    assert "kept only the start" in outs[0]["text"]


def test_with_figures_images_have_a_cell_budget_and_text_beside_them_counts_as_text():
    client, outs = _client(figures=True), []
    for _ in range(IMAGE_CHARS_PER_CELL // 500_000 + 2):
        client.output(outs, _figure(500_000), None, 0)
    shown = [out for out in outs if out["output_type"] == "display_data"]
    assert len(shown) == IMAGE_CHARS_PER_CELL // 500_000 - 1     # JSON quotes count too
    assert f"show {IMAGE_CHARS_PER_CELL} characters of images" in outs[-1]["text"]
    padded, outs = _client(figures=True), []    # a tiny image does not carry a flood of text
    padded.output(outs, _figure(10, text="t" * (OUTPUT_CHARS_PER_CELL + 1)), None, 0)
    assert [out["output_type"] for out in outs] == ["stream"]
    assert f"print {OUTPUT_CHARS_PER_CELL} characters" in outs[0]["text"]


def test_tmpfs_comes_before_binds_under_tmp_and_the_repository_is_not_bound():
    plan = KernelPlan(scratch=Path("/tmp/rlg-x/scratch"), runtime=Path("/tmp/rlg-x/run"),
                      limits=ResourceLimits(), python="/usr/bin/python3",
                      readonly=(Path("/opt/py"),))
    argv = bwrap_command(plan, bwrap="bwrap", connection_file="/tmp/rlg-x/run/k.json")
    tmpfs = next(i for i, a in enumerate(argv) if a == "--tmpfs" and argv[i + 1] == "/tmp")
    binds = [argv[i + 1] for i, a in enumerate(argv) if a in ("--bind", "--ro-bind")]
    assert all(argv.index(path) > tmpfs for path in binds if path.startswith("/tmp"))
    assert set(binds) == {"/usr", "/opt/py", "/tmp/rlg-x/run",
                          "/tmp/rlg-x/scratch/submission.ipynb"} | {
        p for p in binds if p in ("/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32")}
    assert "--unshare-all" in argv and "--die-with-parent" in argv and "--clearenv" in argv
    assert argv[argv.index("--uid") + 1] != "0"
    assert "JPY_PARENT_PID" not in argv


def test_pieces_of_one_stream_are_one_output_and_other_outputs_keep_their_place():
    nb = new_notebook(cells=[new_code_cell("print")])
    client = _GraderClient(nb, None, frozenset())  # type: ignore[arg-type]
    client.clear_before_next_output = False
    outs: list = []
    for piece in ("FILL-REPORT", " ", '{"shm": 1}\n'):
        client.output(outs, _stream(piece), None, 0)
    client.output(outs, {**_stream("oops\n"), "content": {"name": "stderr", "text": "oops\n"}},
                  None, 0)
    client.output(outs, _figure(10), None, 0)
    client.output(outs, _stream("after\n"), None, 0)
    outs = joined_streams(outs)
    assert [(o["output_type"], o.get("name"), o.get("text")) for o in outs] == [
        ("stream", "stdout", 'FILL-REPORT {"shm": 1}\n'), ("stream", "stderr", "oops\n"),
        ("display_data", None, None), ("stream", "stdout", "after\n")]
    many = joined_streams([nbformat.v4.new_output("stream", name="stdout", text="x")
                           for _ in range(20_000)])
    assert len(many) == 1 and many[0]["text"] == "x" * 20_000
