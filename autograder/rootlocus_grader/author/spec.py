"""Check specs: the ``NAME.checks.toml`` file beside each lesson, read and validated.

A check spec lists the lesson's questions: which variables the student must set, how many
points they are worth and which comparator judges them (see :mod:`rootlocus_grader.judge.registry`)::

    format = 1
    title = "Modes of motion"

    [[questions]]
    id = "q1"                          # the grade_id of the answer cell: [a-z0-9_-]+
    points = 2
    answers = ["omega_ph", "zeta_ph"]  # variables the student sets
    check = "number"                   # comparator kind
    rtol = 1e-3                        # any other key is a parameter of the comparator
    hint = "Public hint shown in feedback."
    reveal = false                     # may feedback show the reference value?
    visibility = "visible"             # on Gradescope: visible, hidden, after_due_date,
                                       # after_published

A ``check = "locus"`` question also names ``system = ["num_var", "den_var"]`` (variables of
the solution notebook holding the open loop's coefficients, highest power first) and
``sign = 1`` or ``-1`` (default 1); its answers are ``[gains, roots]`` or ``[figure]``.

:func:`load_spec` reads and validates a spec into a frozen :class:`LessonSpec` whose
questions carry their built comparator; :func:`forms` derives, from the solution's
reference values, the form hints the student's self-check uses (never the values).

Examples
--------
>>> import tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "modes.checks.toml"
>>> _ = path.write_text('''
... format = 1
... title = "Modes of motion"
... [[questions]]
... id = "q1"
... points = 2
... answers = ["omega_ph"]
... check = "number"
... rtol = 1e-2
... ''')
>>> spec = load_spec(path)
>>> spec.questions[0].check
close_to(rtol=0.01, atol=0, singleton=False)
>>> forms(spec, {"q1": {"omega_ph": 0.124}})
{'q1': {'omega_ph': {'kind': 'number'}}}
"""

from __future__ import annotations

import keyword
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

from rootlocus_grader.judge.base import Check
from rootlocus_grader.judge.registry import build
from rootlocus_grader.errors import ReferenceValueError, SpecError

FORMAT = 1
"""The check-spec format version this module reads."""

QUESTION_ID = re.compile(r"[a-z0-9_-]+")
"""What a question id (the answer cell's ``grade_id``) may look like."""

_QUESTION_KEYS = ("id", "points", "answers", "check", "hint", "reveal", "system", "sign",
                  "visibility")
_TOP_KEYS = ("format", "title", "questions", "variants")

SINGLETON_KINDS = ("number", "complex")
"""The kinds whose questions may set ``singleton = true``: the text allows a one-element list
or 1-d array for the single number asked (angles, roots and the other kinds take lists)."""

VISIBILITIES = ("visible", "hidden", "after_due_date", "after_published")
"""What a question's ``visibility`` may be: when Gradescope shows its result to the student."""


@dataclass(frozen=True)
class Question:
    """One question of a check spec.

    Attributes
    ----------
    id
        The question id, equal to the ``grade_id`` of its answer cell.
    points
        Points for a fully right answer (positive).
    answers
        Names of the variables the student sets.
    kind
        The comparator kind (``"number"``, ``"locus"``, ...), a key of ``judge.registry.REGISTRY``.
    check
        The built comparator, ``judge.registry.build(kind, params)``.
    params
        The comparator parameters as written in the spec (read-only).
    hint
        Public hint shown in feedback ("" for none).
    reveal
        Whether feedback may show the reference value.
    system
        For a locus question, the solution's variables holding (num, den); else None.
    sign
        For a locus question, +1 (k >= 0) or -1 (k <= 0); else None.
    visibility
        When Gradescope shows the question's result to the student (one of
        :data:`VISIBILITIES`; default ``"visible"``).
    """

    id: str
    points: float
    answers: tuple[str, ...]
    kind: str
    check: Check
    params: Mapping[str, Any]
    hint: str
    reveal: bool
    system: tuple[str, str] | None
    sign: int | None
    visibility: str = "visible"


@dataclass(frozen=True)
class LessonSpec:
    """A validated check spec: its format version, title and questions (in file order)."""

    format: int
    title: str
    questions: tuple[Question, ...]

    def question(self, question_id: str) -> Question:
        """The question with this id.

        Raises
        ------
        KeyError
            If there is none (the message lists the ids).
        """
        for question in self.questions:
            if question.id == question_id:
                return question
        raise KeyError(f"no question {question_id!r}; the spec has "
                       f"{', '.join(q.id for q in self.questions)}")


def load_spec(path: str | Path) -> LessonSpec:
    """Read and validate a check spec.

    Parameters
    ----------
    path
        The ``NAME.checks.toml`` file.

    Returns
    -------
    LessonSpec

    Raises
    ------
    SpecError
        For a missing or unreadable file, TOML syntax (with line and column), an unknown
        format version, duplicate or malformed ids, non-positive points, empty or malformed
        answers, an unknown check kind or parameter, or a locus question without ``system``.
        The message names the file, the question and the key.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "bad.checks.toml"
    >>> _ = path.write_text('format = 1\\ntitle = "x"\\n[[questions]]\\nid = "Q 1"\\n')
    >>> load_spec(path)
    Traceback (most recent call last):
    ...
    rootlocus_grader.errors.SpecError: .../bad.checks.toml: question #1: key 'id': 'Q 1' is not a valid id (use lower-case letters, digits, _ and -)
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError(f"{path}: no such check spec; write NAME.checks.toml beside "
                        "NAME.ipynb") from None
    except (OSError, UnicodeDecodeError) as error:
        raise SpecError(f"{path}: cannot read the check spec ({error})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SpecError(f"{path}: TOML syntax error: {error}") from None
    return _spec(data, str(path))


def _spec(data: Mapping[str, Any], where: str) -> LessonSpec:
    unknown = sorted(set(data) - set(_TOP_KEYS))
    if unknown:
        raise SpecError(f"{where}: unknown top-level key {unknown[0]!r}; the keys are "
                        f"{', '.join(_TOP_KEYS)} (question keys belong under [[questions]])")
    version = data.get("format")
    if type(version) is not int or version != FORMAT:
        raise SpecError(f"{where}: key 'format': format {version!r} is not supported; this "
                        f"grader reads format = {FORMAT}")
    title = data.get("title")
    if type(title) is not str or not title.strip():
        raise SpecError(f"{where}: key 'title': give the lesson a title (a non-empty string)")
    tables = data.get("questions")
    if type(tables) is not list or not tables:
        raise SpecError(f"{where}: key 'questions': add at least one [[questions]] table")
    questions: list[Question] = []
    owners: dict[str, str] = {}
    for number, table in enumerate(tables, start=1):
        question = _question(table, f"{where}: question #{number}")
        label = f"{where}: question {question.id!r}"
        if any(q.id == question.id for q in questions):
            raise SpecError(f"{label}: key 'id': the id {question.id!r} is used twice")
        for name in question.answers:
            if name in owners:
                raise SpecError(f"{label}: key 'answers': {name!r} is already an answer of "
                                f"question {owners[name]!r}; each variable answers one question")
            owners[name] = question.id
        questions.append(question)
    return LessonSpec(format=version, title=title, questions=tuple(questions))


def _identifier(value: Any) -> bool:
    return type(value) is str and value.isidentifier() and not keyword.iskeyword(value)


def _question(table: Any, where: str) -> Question:
    if type(table) is not dict:
        raise SpecError(f"{where}: each entry of questions must be a table ([[questions]])")
    qid = table.get("id")
    if type(qid) is not str or not QUESTION_ID.fullmatch(qid):
        raise SpecError(f"{where}: key 'id': {qid!r} is not a valid id (use lower-case letters, "
                        "digits, _ and -)")
    where = f"{where.rsplit(': question', 1)[0]}: question {qid!r}"
    points = table.get("points")
    if type(points) not in (int, float) or not points > 0 or points == float("inf"):
        raise SpecError(f"{where}: key 'points': {points!r} is not a positive number of points")
    answers = table.get("answers")
    if type(answers) is not list or not answers:
        raise SpecError(f"{where}: key 'answers': list the variables the student sets, e.g. "
                        "answers = [\"omega_ph\"]")
    for name in answers:
        if not _identifier(name):
            raise SpecError(f"{where}: key 'answers': {name!r} is not a Python variable name")
    if len(set(answers)) != len(answers):
        raise SpecError(f"{where}: key 'answers': a variable is listed twice")
    kind = table.get("check")
    if type(kind) is not str:
        raise SpecError(f"{where}: key 'check': name the comparator kind, e.g. check = \"number\"")
    hint = table.get("hint", "")
    if type(hint) is not str:
        raise SpecError(f"{where}: key 'hint': the hint must be a string")
    reveal = table.get("reveal", False)
    if type(reveal) is not bool:
        raise SpecError(f"{where}: key 'reveal': must be true or false, not {reveal!r}")
    visibility = table.get("visibility", "visible")
    if visibility not in VISIBILITIES:
        raise SpecError(f"{where}: key 'visibility': {visibility!r} is not one of "
                        f"{', '.join(VISIBILITIES)}")
    system, sign = _locus_keys(table, kind, answers, where)
    params = {key: value for key, value in table.items() if key not in _QUESTION_KEYS}
    if "singleton" in params and kind not in SINGLETON_KINDS:
        raise SpecError(f"{where}: key 'singleton': only a question of kind "
                        f"{' or '.join(SINGLETON_KINDS)} (a single number) may read a "
                        f"one-element list as its answer; a {kind!r} answer is read as it is "
                        "given: remove the key")
    try:
        check = build(kind, params)
    except SpecError as error:
        key = next((k for k in params if repr(k) in str(error)), "check")
        raise SpecError(f"{where}: key {key!r}: {error}") from None
    return Question(id=qid, points=float(points), answers=tuple(answers), kind=kind, check=check,
                    params=MappingProxyType(dict(params)), hint=hint, reveal=reveal,
                    system=system, sign=sign, visibility=visibility)


def _locus_keys(table: Mapping[str, Any], kind: str, answers: list[str],
                where: str) -> tuple[tuple[str, str] | None, int | None]:
    if kind != "locus":
        for key in ("system", "sign"):
            if key in table:
                raise SpecError(f"{where}: key {key!r}: only a check = \"locus\" question has "
                                f"{key}")
        return None, None
    system = table.get("system")
    if type(system) is not list or len(system) != 2 or not all(map(_identifier, system)):
        raise SpecError(f"{where}: key 'system': a locus question needs system = [\"num_var\", "
                        "\"den_var\"], the solution's variables holding n(s) and d(s)")
    sign = table.get("sign", 1)
    if type(sign) is not int or sign not in (1, -1):
        raise SpecError(f"{where}: key 'sign': must be 1 (k >= 0) or -1 (k <= 0), not {sign!r}")
    if len(answers) not in (1, 2):
        raise SpecError(f"{where}: key 'answers': a locus question's answers are [gains, roots] "
                        "or [figure]")
    return (system[0], system[1]), sign


def forms(spec: LessonSpec, references: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Form hints for the student's self-check (``kernel.register_forms``), from the solution.

    Parameters
    ----------
    spec
        The lesson's check spec.
    references
        Question id -> variable name -> decoded reference value (for a locus question the
        ``system`` variables must be there).

    Returns
    -------
    dict
        Question id -> answer variable -> form, e.g. ``{"kind": "roots", "count": 4,
        "complex": True}``: kinds, counts, degrees and shapes only, never values. Plain
        literals, so that the release can write them into the notebook with ``repr``.

    Raises
    ------
    ReferenceValueError
        When a reference value is missing or does not fit its question's check.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "locus.checks.toml"
    >>> _ = path.write_text('''
    ... format = 1
    ... title = "Locus"
    ... [[questions]]
    ... id = "q5"
    ... points = 4
    ... answers = ["gains", "roots"]
    ... check = "locus"
    ... system = ["num", "den"]
    ... ''')
    >>> forms(load_spec(path), {"q5": {"num": [1.0], "den": [1.0, 2.57, 9.68, 0.202, 0.0]}})
    {'q5': {'gains': {'kind': 'gains'}, 'roots': {'kind': 'locus_roots', 'columns': 4}}}
    """
    out: dict[str, dict[str, Any]] = {}
    for question in spec.questions:
        values = references.get(question.id, {})
        if question.kind == "locus":
            assert question.system is not None and question.sign is not None
            num_name, den_name = question.system
            missing = [n for n in question.system if n not in values]
            if missing:
                raise ReferenceValueError(f"question {question.id!r}: the solution gives no "
                                          f"value for {', '.join(missing)}")
            form = question.check.form({"num": values[num_name], "den": values[den_name],
                                        "sign": question.sign})
            if len(question.answers) == 2:
                out[question.id] = {question.answers[0]: {"kind": "gains"},
                                    question.answers[1]: {"kind": "locus_roots",
                                                          "columns": form["order"]}}
            else:
                out[question.id] = {question.answers[0]: {"kind": "figure"}}
            continue
        per_answer: dict[str, Any] = {}
        for name in question.answers:
            if name not in values:
                raise ReferenceValueError(f"question {question.id!r}: the solution gives no "
                                          f"value for {name}")
            try:
                per_answer[name] = question.check.form(values[name])
            except ReferenceValueError as error:
                raise ReferenceValueError(f"question {question.id!r}, answer {name}: {error}") \
                    from None
        out[question.id] = per_answer
    return out


def spec_problems(path: str | Path) -> tuple[LessonSpec | None, list[str]]:
    """Read a check spec, collecting a problem for every question that is wrong.

    :func:`load_spec` stops at the first mistake; this goes on through every
    ``[[questions]]`` table, so that an author sees all of them at once.

    Returns
    -------
    (LessonSpec or None, list of str)
        The spec when it is valid (and no problems), else ``None`` and one message per
        problem, each naming the file, the question and the key.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "two.checks.toml"
    >>> _ = path.write_text('''format = 1
    ... title = "Two mistakes"
    ... [[questions]]
    ... id = "q1"
    ... points = 0
    ... answers = ["a"]
    ... check = "number"
    ... [[questions]]
    ... id = "q2"
    ... points = 1
    ... answers = ["b"]
    ... check = "number"
    ... rtl = 1e-3
    ... ''')
    >>> spec, problems = spec_problems(path)
    >>> spec is None, len(problems)
    (True, 2)
    >>> print(problems[1].split(": ", 1)[1])
    question 'q2': key 'rtl': check 'number' has no parameter 'rtl'; its parameters are: rtol, atol, singleton
    """
    try:
        return load_spec(path), []
    except SpecError as error:
        first = str(error)
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None, [first]
    tables = data.get("questions")
    problems: list[str] = []
    for number, table in enumerate(tables if type(tables) is list else [], start=1):
        try:
            _question(table, f"{path}: question #{number}")
        except SpecError as error:
            problems.append(str(error))
    if first not in problems:
        problems.insert(0, first)
    return None, problems


def rounding_error(figures: int) -> float:
    """The largest relative error of a value rounded to ``figures`` significant figures
    (half a unit in the last place of a mantissa of 1.000...: ``5 * 10**-figures``).

    Examples
    --------
    >>> rounding_error(4)
    0.0005
    """
    return 5.0 * 10.0 ** -figures


def tolerance_admits_figures(check: Check, figures: int) -> bool:
    """Whether ``check`` passes every answer rounded to ``figures`` significant figures.

    For the relative tolerances (``number``, ``complex``, ``roots``, ``intervals``) ``rtol``
    must cover :func:`rounding_error`; a polynomial is compared after dividing by its leading
    coefficient, so two rounding errors add up; an angle in degrees up to 360 rounded to
    ``figures`` figures is off by up to ``0.5 * 10**(3 - figures)`` degrees; a locus's
    ``tolerance`` is relative like ``rtol``. An expression is compared exactly: always True.

    Parameters
    ----------
    check
        A built comparator (a spec question's ``check``).
    figures
        How many significant figures the exercise asks for (positive).

    Raises
    ------
    ValueError
        When ``figures`` is not a positive integer.

    Examples
    --------
    >>> from rootlocus_grader.judge.registry import build
    >>> tolerance_admits_figures(build("number", {"rtol": 1e-4}), 4)
    False
    >>> tolerance_admits_figures(build("number", {"rtol": 1e-3}), 4)
    True
    >>> tolerance_admits_figures(build("angles", {"tol_deg": 0.5}), 3)
    True
    >>> tolerance_admits_figures(build("polynomial", {"rtol": 1e-3}), 4)
    True
    """
    if isinstance(figures, bool) or not isinstance(figures, int) or figures < 1:
        raise ValueError(f"figures must be a positive whole number of significant figures, not "
                         f"{figures!r}")
    slack = 1.0 - 1e-9  # 5e-4 written in a spec is 5e-4, not a hair below it
    error = rounding_error(figures)
    kind = check.kind
    if kind == "expression":
        return True
    if kind == "angles":
        return float(getattr(check, "tol_deg")) >= 0.5 * 10.0 ** (3 - figures) * slack
    if kind == "polynomial":
        return float(getattr(check, "rtol")) >= 2 * error * slack
    if kind == "locus":
        return float(getattr(check, "tolerance")) >= error * slack
    return float(getattr(check, "rtol")) >= error * slack


__all__ = ["FORMAT", "QUESTION_ID", "SINGLETON_KINDS", "VISIBILITIES", "LessonSpec", "Question", "forms",
           "load_spec", "rounding_error", "spec_problems", "tolerance_admits_figures"]
