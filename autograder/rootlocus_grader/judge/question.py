"""Judge the answers of one question from their payloads: decode, read, compare (a pure function).

This is the work that touches student data. :mod:`rootlocus_grader.judge.bounded` runs it in a
child of the limited check server, under the submission's time and memory budget; tests call it
directly. The references come already read (:meth:`~rootlocus_grader.judge.base.Check.read_reference`,
done once per batch on the grader's side).

Examples
--------
>>> from rootlocus_grader.judge.registry import build
>>> check = build("number", {"rtol": 1e-3})
>>> wants = [check.read_reference(0.124), check.read_reference(0.5)]
>>> judge_encoded(check, False, ("a", "b"), [0.1241, {"$missing": True}], wants, False, False)
{'results': [[1.0, 'a: correct'], [0.0, 'b: not set (still ...)']], 'curves': None, 'seconds': ...}
>>> judge_encoded(check, False, ("a",), [{"$sympy": ["os.system"]}], wants[:1], False, False)["results"][0][1][:45]
'a: the grader could not read this value (symp'
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from rootlocus_grader.codec import MISSING, FigureData, decode
from rootlocus_grader.errors import PayloadError
from rootlocus_grader.judge.base import Check

PICTURE_POINTS = 200_000
"""Most points of a student's locus drawn in the feedback figure (more are left out)."""


class _Unreadable:
    def __init__(self, reason: str) -> None:
        self.reason = reason


def is_missing(encoded: Any) -> bool:
    """True for the payload of an answer left unset (``{"$missing": true}``).

    Examples
    --------
    >>> is_missing({"$missing": True}), is_missing(1.0)
    (True, False)
    """
    return isinstance(encoded, dict) and len(encoded) == 1 and encoded.get("$missing") is True


def _decoded(encoded: Any) -> Any:
    if is_missing(encoded):
        return MISSING
    try:
        return decode(encoded)
    except PayloadError as error:
        return _Unreadable(str(error))


def _unusable(name: str, value: Any) -> str | None:
    if value is MISSING:
        return f"{name}: not set (still ...)"
    if isinstance(value, _Unreadable):
        return f"{name}: the grader could not read this value ({value.reason})"
    return None


def curves(value: Any) -> list[list[list[float]]]:
    """The curves of a locus answer for the feedback figure: the lines of a figure, or the
    columns of a 2-D array of roots, as ``[x, y]`` lists (at most :data:`PICTURE_POINTS`)."""
    if isinstance(value, FigureData):
        lines = [(np.asarray(line.x, float), np.asarray(line.y, float))
                 for axes in value.axes for line in axes.lines]
    elif isinstance(value, np.ndarray) and value.ndim == 2 and value.dtype.kind in "iufc":
        roots = value.astype(complex)
        lines = [(roots[:, j].real, roots[:, j].imag) for j in range(roots.shape[1])]
    else:
        return []
    out, left = [], PICTURE_POINTS
    for x, y in lines:
        if left <= 0:
            break
        out.append([x[:left].tolist(), y[:left].tolist()])
        left -= len(x)
    return out


def judge_encoded(check: Check, locus: bool, names: Sequence[str], encoded: Sequence[Any],
                  wants: Sequence[Any], reveal: bool, picture: bool) -> dict[str, Any]:
    """Decode and judge the answers ``names`` of one question.

    Parameters
    ----------
    check
        The question's comparator.
    locus
        True for a locus question: its answers (gains and roots, or a figure) are judged
        together, against ``wants[0]``.
    names
        The answer variables.
    encoded
        Their payloads, as the kernel sent them (JSON data).
    wants
        The read references, one per answer (one for a locus question).
    reveal
        Whether messages may show reference values.
    picture
        True to return the curves of the last answer for the feedback figure.

    Returns
    -------
    dict
        ``{"results": [[fraction, message], ...], "curves": [[x, y], ...] or None, "seconds": t}``
        (JSON-able; ``t`` is the time it took, which the submission's budget is charged).
    """
    began = time.monotonic()
    values = [_decoded(obj) for obj in encoded]
    results: list[list[Any]] = []
    if locus:
        problems = [p for p in (_unusable(n, v) for n, v in zip(names, values)) if p]
        if problems:
            results.append([0.0, "; ".join(problems)])
        else:
            answer = (values[0] if len(values) == 1
                      else {"gains": values[0], "roots": values[1]})
            outcome = check.judge(answer, wants[0], reveal=reveal)
            results.append([outcome.fraction, f"{' and '.join(names)}: {outcome.message}"])
    else:
        usable = [i for i, (n, v) in enumerate(zip(names, values)) if _unusable(n, v) is None]
        verdicts = dict(zip(usable, check.judge_group([values[i] for i in usable],
                                                      [wants[i] for i in usable], reveal=reveal)))
        for i, (name, value) in enumerate(zip(names, values)):
            problem = _unusable(name, value)
            if problem is not None:
                results.append([0.0, problem])
            else:
                results.append([verdicts[i].fraction, f"{name}: {verdicts[i].message}"])
    return {"results": results, "curves": curves(values[-1]) if picture else None,
            "seconds": time.monotonic() - began}


__all__ = ["PICTURE_POINTS", "curves", "is_missing", "judge_encoded"]
