"""The grader's side inside a student's kernel: publish answers, and the student's self-check.

This module runs in the untrusted kernel, so it imports only the standard library (and the
stdlib-only :mod:`rootlocus_grader.codec.schema` and :mod:`rootlocus_grader.kernel.encode`); numpy, sympy and matplotlib are looked at only if
the notebook already imported them. It never sees a reference value or a check:

* :func:`snapshot` is called by the cell the grader appends after each answer cell. It reads
  the named variables from the user namespace, encodes them with
  :func:`rootlocus_grader.kernel.encode.encode` and publishes one ``display_data`` message whose only
  key is :data:`~rootlocus_grader.keys.ANSWERS_MIME`. The grader reads nothing else out of the kernel.
* :func:`register_forms` (called by the released notebook's locked setup cell) and
  :func:`check` (called by the student) give feedback on the FORM of an answer only: its
  type, count, shape, real or complex, conjugate pairs. Whether the value is right is told
  by the grader, later.

Examples
--------
>>> register_forms({"q1": {"omega_ph": {"kind": "number"}},
...                 "q2": {"poles": {"kind": "roots", "count": 2, "complex": True}}})
>>> check("q1", 0.124)
q1: the form looks right (a single real number). Whether the value is right is for the grader to say.
>>> check("q2", [-0.0084 + 0.124j, -0.0084 + 0.124j])
q2: the form looks right (2 roots; but look again: the complex roots do not come in conjugate pairs (a + bj together with a - bj), as the roots of a polynomial with real coefficients do). Whether the value is right is for the grader to say.
>>> check("q9", 1)
q9: there is no question 'q9' in this notebook; the questions are q1, q2
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from typing import Any

from rootlocus_grader.codec.schema import Limits
from rootlocus_grader.kernel.encode import encode
from rootlocus_grader.errors import NotInKernelError
from rootlocus_grader.keys import ANSWERS_MIME


PAYLOAD_BYTES = 6_000_000
"""JSON bytes one snapshot may publish, shared equally by its answers; a larger answer is sent
as ``{"$too_large": ...}`` (the grader keeps at most 8 000 000 characters of its own cell)."""

_FORMS: dict[str, dict[str, dict[str, Any]]] = {}
"""The form hints of this notebook (the self-check's only state, set by :func:`register_forms`)."""


def payload(question_id: str, names: Sequence[str], nonce: str,
            namespace: Mapping[str, Any]) -> dict[str, Any]:
    """The data :func:`snapshot` publishes: the named variables of ``namespace``, encoded.

    A variable that is absent or still ``...`` encodes as ``{"$missing": true}``.

    Examples
    --------
    >>> payload("q1", ["omega_ph", "zeta_ph"], "n0nce", {"omega_ph": 0.124, "zeta_ph": ...})
    {'nonce': 'n0nce', 'question': 'q1', 'answers': {'omega_ph': 0.124, 'zeta_ph': {'$missing': True}}}
    """
    answers = {}
    share = Limits(max_json_bytes=PAYLOAD_BYTES // max(1, len(names)))
    for name in names:
        answers[str(name)] = encode(namespace.get(name, Ellipsis), limits=share)
    return {"nonce": str(nonce), "question": str(question_id), "answers": answers}


def snapshot(question_id: str, names: Sequence[str], nonce: str) -> None:
    """Publish the answers to ``question_id`` as one ``display_data`` message of type :data:`~rootlocus_grader.keys.ANSWERS_MIME`.

    Parameters
    ----------
    question_id
        The question (``grade_id``) whose answers these are.
    names
        The answer variables, read from the IPython user namespace.
    nonce
        The grader's nonce for this run, echoed back so the grader can tell its own
        messages from forged ones.

    Raises
    ------
    NotInKernelError
        When there is no running IPython shell to publish to.
    """
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    if shell is None:
        raise NotInKernelError("snapshot() publishes answers to the notebook's front end; call "
                               "it inside a Jupyter (IPython) kernel")
    data = payload(question_id, list(names), nonce, shell.user_ns)
    shell.display_pub.publish(data={ANSWERS_MIME: data}, metadata={})


def register_forms(forms: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> None:
    """Set the form hints :func:`check` compares with (question id -> answer -> form).

    The release writes the call into a locked setup cell; the forms come from
    ``rootlocus_grader.author.spec.forms`` and hold kinds, counts and shapes, never values.
    A new call replaces all earlier forms.

    Examples
    --------
    >>> register_forms({"q3": {"asymptotes": {"kind": "angles", "count": 3}}})
    >>> check("q3", [60, 180])
    q3: not yet: 2 angles given; the answer has 3
    """
    _FORMS.clear()
    for question_id, answers in dict(forms).items():
        _FORMS[str(question_id)] = {str(name): dict(form) for name, form in dict(answers).items()}


def check(question_id: str, value: Any) -> None:
    """Print whether ``value`` has the right FORM for question ``question_id`` (never its value).

    For a question with several answers the value is compared with each answer's form.
    Works in a kernel and in plain Python; it only prints.

    Examples
    --------
    >>> register_forms({"q4": {"den": {"kind": "polynomial", "degree": 4}}})
    >>> check("q4", [1, 2.57, 9.68, 0.202])
    q4: not yet: a polynomial of degree 3 was given; the answer has degree 4
    >>> check("q4", ...)
    q4: not yet: no answer yet (the variable is still ...)
    """
    question_id = str(question_id)
    if question_id not in _FORMS:
        if not _FORMS:
            print(f"{question_id}: no self-check forms are registered; run the notebook's setup "
                  "cell at the top first")
        else:
            print(f"{question_id}: there is no question {question_id!r} in this notebook; the "
                  f"questions are {', '.join(_FORMS)}")
        return
    encoded = encode(value)
    answers = _FORMS[question_id]
    reports = {name: form_report(form, encoded) for name, form in answers.items()}
    distinct = {report for report in reports.values()}
    if len(distinct) == 1:
        ((good, text),) = distinct
        lines = [_line(question_id, good, text)]
    elif any(good for good, _ in reports.values()):
        lines = [_line(f"{question_id} (as {name})", good, text)
                 for name, (good, text) in reports.items() if good]
    else:
        lines = [_line(f"{question_id} (as {name})", good, text)
                 for name, (good, text) in reports.items()]
    print("\n".join(lines))


def _line(label: str, good: bool, text: str) -> str:
    if good:
        return (f"{label}: the form looks right ({text}). Whether the value is right is for "
                "the grader to say.")
    return f"{label}: not yet: {text}"


# ----------------------------------------------------------------------------------------
# reading the form of an encoded value (pure, stdlib only)
# ----------------------------------------------------------------------------------------

def _marker(encoded: Any) -> str | None:
    if isinstance(encoded, dict) and len(encoded) == 1:
        key = next(iter(encoded))
        if key == "$missing":
            return "no answer yet (the variable is still ...)"
        if key == "$unsupported":
            return f"the grader cannot read a value of type {encoded[key]}"
        if key == "$too_large":
            return f"the value is too large to hand in ({encoded[key]})"
    return None


def _subtrees(tree: Any) -> list[Any]:
    """The trees below a node ``[name, [args...]]``, or the trees of an argument list."""
    if not isinstance(tree, list) or not tree:
        return []
    if isinstance(tree[0], str):
        return [arg for part in tree[1:] if isinstance(part, list) for arg in part]
    return list(tree)


def _tree_has(tree: Any, node: str) -> bool:
    if isinstance(tree, list) and tree and tree[0] == node:
        return True
    return any(_tree_has(sub, node) for sub in _subtrees(tree))


def _tree_symbols(tree: Any) -> set[str]:
    if isinstance(tree, list) and len(tree) == 2 and tree[0] == "Symbol":
        return {str(tree[1])}
    return set().union(*(_tree_symbols(sub) for sub in _subtrees(tree)))


def _tree_degree(tree: Any) -> int | None:
    """The degree of an expression tree as a polynomial in its one symbol (an upper bound: terms
    that cancel are not noticed), or None when it is not a polynomial (a negative or symbolic
    power of the symbol, a function of it).

    Examples
    --------
    >>> s = ["Symbol", "s"]
    >>> _tree_degree(["Add", [["Pow", [s, ["Integer", "2"]]], ["Integer", "1"]]])
    2
    >>> _tree_degree(["Pow", [s, ["Integer", "-1"]]]) is None
    True
    """
    if not isinstance(tree, list) or not tree:
        return None
    node = tree[0]
    if node == "Symbol":
        return 1
    if not _tree_symbols(tree):
        return 0
    args = tree[1] if len(tree) == 2 and isinstance(tree[1], list) else []
    if node in ("Add", "Mul"):
        degrees = [_tree_degree(arg) for arg in args]
        if any(d is None for d in degrees):
            return None
        return (max(degrees, default=0) if node == "Add" else sum(degrees))  # type: ignore[arg-type]
    if node == "Pow" and len(args) == 2:
        base, exponent = _tree_degree(args[0]), args[1]
        if base is None or not (isinstance(exponent, list) and len(exponent) == 2
                                and exponent[0] == "Integer" and isinstance(exponent[1], str)
                                and exponent[1].isdigit()):
            return None
        return base * int(exponent[1])
    return None


def _number(encoded: Any) -> tuple[str, complex | None] | None:
    """("real" | "complex", value or None when symbolic) for a number, else None."""
    if isinstance(encoded, bool):
        return None
    if isinstance(encoded, float):
        return "real", complex(encoded)
    if isinstance(encoded, int):
        return "real", complex(encoded) if abs(encoded) < 2**1023 else None
    if not isinstance(encoded, dict) or len(encoded) != 1:
        return None
    key, body = next(iter(encoded.items()))
    if key == "$float":
        return "real", None
    if key == "$complex" and isinstance(body, list) and len(body) == 2:
        parts = [b if isinstance(b, (int, float)) else math.nan for b in body]
        return ("real" if parts[1] == 0 else "complex"), complex(parts[0], parts[1])
    if key == "$array" and isinstance(body, dict) and body.get("shape") == [] and \
            body.get("dtype") in ("int", "float", "complex"):
        data = body.get("data")
        if body.get("dtype") == "complex" and isinstance(data, list) and len(data) == 1:
            return _number({"$complex": data[0]})
        return ("complex" if body.get("dtype") == "complex" else "real"), None
    if key == "$sympy":
        if _tree_symbols(body):
            return None
        return ("complex" if _tree_has(body, "I") else "real"), None
    return None


def _is_zero(encoded: Any) -> bool:
    """Whether an encoded number is a literal zero in any of its encodings: 0 and -0.0, a
    complex, a 0-d array, a sympy Integer or Float."""
    if isinstance(encoded, bool):
        return False
    if isinstance(encoded, (int, float)):
        return encoded == 0
    if not isinstance(encoded, dict) or len(encoded) != 1:
        return False
    key, body = next(iter(encoded.items()))
    if key == "$complex":
        return isinstance(body, list) and len(body) == 2 and all(
            isinstance(part, (int, float)) and not isinstance(part, bool) and part == 0
            for part in body)
    if key == "$array":
        if not isinstance(body, dict) or body.get("shape") != []:
            return False
        data = body.get("data")
        if not isinstance(data, list) or len(data) != 1:
            return False
        return _is_zero({"$complex": data[0]} if body.get("dtype") == "complex" else data[0])
    if key == "$sympy" and isinstance(body, list) and len(body) == 2 and \
            body[0] in ("Integer", "Float") and isinstance(body[1], str):
        try:
            return float(body[1]) == 0
        except ValueError:
            return False
    return False


def _items(encoded: Any) -> list[Any] | None:
    """The elements of a list or 1-d array (encoded like scalars), else None."""
    if isinstance(encoded, list):
        return encoded
    if isinstance(encoded, dict) and set(encoded) == {"$array"}:
        body = encoded["$array"]
        if isinstance(body, dict) and isinstance(body.get("shape"), list) and \
                len(body["shape"]) == 1:
            data = body.get("data", [])
            if body.get("dtype") == "complex":
                return [{"$complex": pair} for pair in data]
            return list(data)
    return None


def _real_number(encoded: Any) -> bool:
    number = _number(encoded)
    return number is not None and number[0] == "real"


def _beyond_doubles(encoded: Any) -> bool:
    """An integer no float can hold (the grader reads it as no number at all)."""
    if type(encoded) is not int:
        return False
    try:
        float(encoded)
    except OverflowError:
        return True
    return False


def _pair(encoded: Any) -> bool:
    """A segment [lo, hi]: two real numbers, as a list or a 1-d array of two."""
    items = _items(encoded)
    return items is not None and len(items) == 2 and all(
        _real_number(i) and not _beyond_doubles(i) for i in items)


def _segments(encoded: Any) -> list[Any] | None:
    """The segments of an intervals answer (a bare pair, a list of pairs, a (k, 2) array),
    else None."""
    if _pair(encoded):
        return [encoded]
    if isinstance(encoded, dict) and set(encoded) == {"$array"}:
        body = encoded["$array"]
        shape = body.get("shape") if isinstance(body, dict) else None
        if isinstance(shape, list) and len(shape) == 2 and shape[1] == 2 and \
                body.get("dtype") in ("int", "float", "complex"):
            data = body.get("data", [])
            if body.get("dtype") == "complex":
                if any(not isinstance(p, list) or len(p) != 2 or p[1] != 0 for p in data):
                    return None
                data = [p[0] for p in data]
            return [data[i:i + 2] for i in range(0, len(data), 2)]
        return None
    if isinstance(encoded, list) and all(_pair(item) for item in encoded):
        return list(encoded)
    return None


def _end(encoded: Any) -> float | None:
    """A segment end as a float, when it is a plain number (else None: its value is symbolic)."""
    number = _number(encoded)
    if number is None or number[1] is None:
        if isinstance(encoded, dict) and encoded.get("$float") in ("inf", "-inf"):
            return math.inf if encoded["$float"] == "inf" else -math.inf
        if isinstance(encoded, dict) and encoded.get("$sympy") in (["oo"], ["-oo"]):
            return math.inf if encoded["$sympy"] == ["oo"] else -math.inf
        return None
    return number[1].real


def _merged_count(segments: list[Any]) -> int:
    """How many segments remain once overlapping ones are merged, as the grader merges them
    (the count as given when an end is symbolic)."""
    pairs = []
    for segment in segments:
        ends = [_end(item) for item in (_items(segment) or [])]
        if len(ends) != 2 or any(e is None or e != e for e in ends):
            return len(segments)
        pairs.append(sorted(ends))
    merged: list[list[float]] = []
    for lo, hi in sorted(pairs):
        if merged and lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return len(merged)


def _describe(encoded: Any) -> str:
    if isinstance(encoded, bool):
        return "a True/False value"
    if isinstance(encoded, str):
        return "a string"
    if isinstance(encoded, list):
        return f"a list of {len(encoded)} item{'' if len(encoded) == 1 else 's'}"
    if isinstance(encoded, dict) and len(encoded) == 1:
        key, body = next(iter(encoded.items()))
        if key == "$array" and isinstance(body, dict):
            return f"an array of shape {tuple(body.get('shape', ()))}"
        return {"$dict": "a dict", "$sympy": "a sympy expression", "$poly": "a sympy Poly",
                "$figure": "a figure", "$complex": "a complex number"}.get(key, "a value")
    return "a number"


def _conjugate_pairs(values: list[complex]) -> bool:
    scale = max((abs(v) for v in values), default=1.0) or 1.0
    pending = [v for v in values if abs(v.imag) > 1e-9 * scale]
    while pending:
        v = pending.pop()
        partner = min(range(len(pending)), key=lambda i: abs(pending[i] - v.conjugate()),
                      default=None)
        if partner is None or abs(pending[partner] - v.conjugate()) > 1e-6 * scale:
            return False
        pending.pop(partner)
    return True


def form_report(form: Mapping[str, Any], encoded: Any) -> tuple[bool, str]:
    """Compare an encoded answer with a form hint: (looks right?, words for the student).

    Examples
    --------
    >>> form_report({"kind": "number"}, {"$complex": [1.0, 2.0]})
    (False, 'a complex number was given; this question wants a real number')
    >>> form_report({"kind": "number"}, [0.5]), form_report({"kind": "number", "singleton": True}, [0.5])
    ((False, 'a list of 1 item was given; this question wants a single number'), (True, 'a single real number'))
    >>> form_report({"kind": "locus_roots", "columns": 4},
    ...             {"$array": {"dtype": "complex", "shape": [50, 4], "data": []}})
    (True, '50 rows of 4 roots')
    """
    problem = _marker(encoded)
    if problem:
        return False, problem
    kind = form.get("kind")
    if kind in ("number", "complex"):
        items = _items(encoded) if form.get("singleton") else None
        if items is not None and len(items) == 1:   # the text allows a one-element list
            encoded = items[0]
        number = _number(encoded)
        if number is None:
            return False, f"{_describe(encoded)} was given; this question wants a single number"
        if kind == "number" and number[0] == "complex":
            return False, "a complex number was given; this question wants a real number"
        return True, "a single real number" if number[0] == "real" else "a single number"
    if kind in ("roots", "angles", "gains"):
        items = _items(encoded)
        if items is None and kind == "angles" and _number(encoded) is not None:
            items = [encoded]
        if items is None:
            return False, f"{_describe(encoded)} was given; give a list (or 1-d array) of numbers"
        numbers = [_number(item) for item in items]
        if any(n is None for n in numbers):
            return False, "some items are not numbers"
        count = form.get("count")
        noun = {"roots": "roots", "angles": "angles", "gains": "gains"}[kind]
        if count is not None and len(items) != count:
            return False, f"{len(items)} {noun} given; the answer has {count}"
        if kind in ("angles", "gains") and any(n[0] == "complex" for n in numbers if n):
            return False, f"the {noun} must be real numbers"
        if kind == "roots":
            values = [n[1] for n in numbers if n and n[1] is not None]
            if len(values) == len(items) and not _conjugate_pairs(values):
                return True, (f"{len(items)} roots; but look again: the complex roots do not "
                              "come in conjugate pairs (a + bj together with a - bj), as the "
                              "roots of a polynomial with real coefficients do")
            return True, f"{len(items)} roots" + (", in conjugate pairs" if any(
                n[0] == "complex" for n in numbers if n) else "")
        return True, f"{len(items)} {noun}"
    if kind == "polynomial":
        if isinstance(encoded, dict) and set(encoded) == {"$poly"}:
            coeffs = encoded["$poly"].get("coeffs", [])
            if _tree_symbols(coeffs):
                return False, "the Poly has symbols in its coefficients; use numbers"
            degree = len(coeffs) - 1
        elif isinstance(encoded, dict) and set(encoded) == {"$sympy"}:
            names = _tree_symbols(encoded["$sympy"])
            if len(names) > 1:
                return False, (f"the expression has the symbols {', '.join(sorted(names)[:5])}; "
                               "a polynomial here has one variable, s, and numbers")
            degree = _tree_degree(encoded["$sympy"])
            if degree is None:
                return False, "the expression is not a polynomial in its variable"
        else:
            items = _items(encoded)
            if items is None:
                return False, (f"{_describe(encoded)} was given; give coefficients (highest "
                               "power first), a sympy Poly or an expression in s")
            if not all(_number(item) is not None for item in items):
                return False, "some coefficients are not numbers"
            while items and _is_zero(items[0]):   # leading zeros, as the judge trims them
                items = items[1:]
            degree = len(items) - 1
        if form.get("degree") is not None and degree != form["degree"]:
            return False, (f"a polynomial of degree {degree} was given; the answer has degree "
                           f"{form['degree']}")
        return True, f"a polynomial of degree {degree}"
    if kind == "expression":
        if not (isinstance(encoded, dict) and set(encoded) & {"$sympy", "$poly"}):
            return False, f"{_describe(encoded)} was given; this question wants a sympy expression"
        names = _tree_symbols(encoded.get("$sympy", []))
        allowed = form.get("symbols")
        if allowed is not None and not names <= set(allowed):
            return False, (f"the expression uses {', '.join(sorted(names - set(allowed)))}; "
                           f"the symbols to use are {', '.join(allowed)}")
        return True, "a sympy expression"
    if kind == "intervals":
        items = _segments(encoded)
        if items is None:
            if any(_beyond_doubles(end) for segment in (_items(encoded) or [])
                   for end in ([segment] if _beyond_doubles(segment) else _items(segment) or [])):
                return False, ("a segment end is beyond the range of floats (about 1.8e308); "
                               "write an unbounded end as -oo or oo (or -math.inf, math.inf)")
            return False, "give the segments as a list of [lo, hi] pairs of real numbers"
        given = _merged_count(items)
        count = form.get("count")
        if count is not None and given != count:
            return False, f"{given} segments given (after merging overlapping ones); the answer has {count}"
        return True, f"{given} segments"
    if kind == "locus_roots":
        columns = form.get("columns")
        body = encoded.get("$array") if isinstance(encoded, dict) else None
        if isinstance(body, dict) and isinstance(body.get("shape"), list):
            shape = body["shape"]
        elif isinstance(encoded, list) and all(isinstance(row, list) for row in encoded):
            shape = [len(encoded), len(encoded[0]) if encoded else 0]
        else:
            return False, f"{_describe(encoded)} was given; give a 2-d array, one row per gain"
        if len(shape) != 2 or columns not in (None, shape[1]):
            return False, (f"an array of shape {tuple(shape)} was given; give one row of "
                           f"{columns} roots per gain")
        return True, f"{shape[0]} rows of {shape[1]} roots"
    if kind == "figure":
        if not (isinstance(encoded, dict) and set(encoded) == {"$figure"}):
            return False, f"{_describe(encoded)} was given; give the matplotlib Figure"
        lines = [line for ax in encoded["$figure"].get("axes", []) for line in ax.get("lines", [])]
        if not any(line.get("x") for line in lines):
            return False, "the figure has no plotted lines or points"
        return True, f"a figure with {len(lines)} plotted line(s)"
    return False, f"this question's form ({kind!r}) is unknown to this version of the self-check"


__all__ = ["check", "form_report", "payload", "register_forms", "snapshot"]
