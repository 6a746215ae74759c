"""Read the answers out of an executed notebook: only from the grader's own cells, only as JSON.

For every :class:`~rootlocus_grader.prepare.sanitize.Probe` the grader appended, the cell is found by
the id the grader gave it (never by position or by anything the student could set), and its
outputs must hold exactly one ``display_data`` whose only mime type is
:data:`ANSWERS_MIME`, with this run's nonce and the probe's question id. Each answer in it is
kept as the JSON data it is: decoding it (with the codec's whitelist decoder) is the judge's
work, done in a limited child (:mod:`rootlocus_grader.judge.bounded`), never in the grader's
own process.

Examples
--------
>>> import nbformat
>>> from nbformat.v4 import new_notebook, new_code_cell, new_output
>>> cell = new_code_cell("...")
>>> cell["id"] = "rlg-probe-1"
>>> cell.outputs = [new_output("display_data", data={ANSWERS_MIME: {
...     "nonce": "n0nce1", "question": "q1", "answers": {"x": 2.5}}})]
>>> from rootlocus_grader.prepare.sanitize import Probe
>>> probe = Probe("q1", ("x",), "rlg-probe-1", 0, ())
>>> read_probe(new_notebook(cells=[cell]), probe, "n0nce1")
Snapshot(question_id='q1', values={'x': 2.5}, problem='')
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from nbformat import NotebookNode

from rootlocus_grader.prepare.sanitize import Probe

from rootlocus_grader.keys import ANSWERS_MIME


@dataclass(frozen=True)
class Snapshot:
    """The answers one grader cell reported, or why there are none.

    Attributes
    ----------
    question_id
        The question.
    values
        Variable name -> its payload, JSON data as the kernel encoded it (``{"$missing": true}``
        when unset, or when the report does not name it). Empty when ``problem`` is set.
    problem
        Empty when the payload was read; otherwise a sentence saying what was wrong with the
        grader's cell (no payload, two payloads, wrong nonce ...).
    """

    question_id: str
    values: Mapping[str, Any] = field(default_factory=dict)
    problem: str = ""


def _payloads(cell: NotebookNode, nonce: str | None) -> list[Any]:
    """The answer payloads in ``cell`` that carry this run's nonce (``None``: any payload).

    Anything else of the answers' mime type is ignored: without the nonce it cannot be the
    grader's, and a notebook that publishes it from a background thread must not be able to
    spoil (or, by chance, race with) the grader's own report.
    """
    found = []
    for output in cell.get("outputs", []):
        if output.get("output_type") not in ("display_data", "execute_result"):
            continue
        data = output.get("data", {})
        if not isinstance(data, dict) or ANSWERS_MIME not in data:
            continue
        body = data[ANSWERS_MIME]
        if nonce is None or (isinstance(body, dict) and body.get("nonce") == nonce):
            # nbformat hands out NotebookNode (dict subclasses); the decoder takes plain JSON
            found.append((set(data), json.loads(json.dumps(body))))
    return found


def read_probe(notebook: NotebookNode, probe: Probe, nonce: str) -> Snapshot:
    """Read the answers the grader's cell ``probe`` published (still encoded).

    Parameters
    ----------
    notebook
        The executed notebook.
    probe
        The grader's cell to read.
    nonce
        This run's nonce; a payload without it is not the grader's.

    Returns
    -------
    Snapshot
    """
    cells = [cell for cell in notebook.cells if cell.get("id") == probe.cell_id]
    if len(cells) != 1:
        return Snapshot(probe.question_id, problem="the grader's cell after this answer is gone")
    payloads = _payloads(cells[0], nonce)
    if not payloads and _payloads(cells[0], None):
        return Snapshot(probe.question_id,
                        problem="the grader's cell after this answer reported nothing; what "
                                "appeared in it was not the grader's own report and was ignored")
    if not payloads:
        return Snapshot(probe.question_id,
                        problem="the grader's cell after this answer reported nothing (the "
                                "notebook changed how cells run, or removed the grader's module)")
    if len(payloads) > 1:
        return Snapshot(probe.question_id,
                        problem="the grader's cell after this answer reported more than once")
    keys, payload = payloads[0]
    if keys != {ANSWERS_MIME}:
        return Snapshot(probe.question_id,
                        problem="the grader's cell after this answer reported in an unexpected form")
    if payload.get("question") != probe.question_id \
            or not isinstance(payload.get("answers"), dict):
        return Snapshot(probe.question_id,
                        problem="the report of the grader's cell after this answer was not the "
                                "grader's own")
    answers: dict[str, Any] = payload["answers"]
    values = {name: answers.get(name, {"$missing": True}) for name in probe.names}
    return Snapshot(probe.question_id, values=values)
