"""Copied values: a submission whose answers fit another student's airplane better than its own.

With a variant per student, typed numbers copied from a friend are right for the friend's
flight condition and wrong for one's own. :func:`copied_values` judges one submission's
decoded answers against the references of every variant in the class, with the very
comparators of the lesson's check spec (``rootlocus_grader.judge.build``), and reports the
other airplane whose references the answers match better than the student's own, with the
evidence: each answer that is right for that other variant and wrong for the student's own.
Every other student who has that airplane is named (a :class:`Source` each), with what tells
them apart: whether they handed in, and how many of the copied answers are exactly the values
they handed in themselves.

Only *discriminating* answers count as evidence between two students: answers whose
references differ between their two variants (a symbolic answer that is the same for every
airplane says nothing about whose airplane it was computed for). A finding needs at least
``min_evidence`` such answers and more of them than the answers that fit the student's own
variant and not the other's. Findings are for the instructor's report only.

Examples
--------
>>> from rootlocus_grader.judge.registry import build
>>> from types import SimpleNamespace
>>> q1 = SimpleNamespace(id="q1", answers=("omega", "zeta"), kind="number",
...                      check=build("number", {"rtol": 1e-3}), system=None, sign=None)
>>> references = {"ann": {"q1": {"omega": 0.12, "zeta": 0.07}},
...               "bob": {"q1": {"omega": 0.15, "zeta": 0.05}}}
>>> finding = copied_values("ann", {"q1": {"omega": 0.15, "zeta": 0.05}}, references, [q1])
>>> finding.student, finding.source_ids, [(e.question_id, e.name) for e in finding.evidence]
('ann', ('bob',), [('q1', 'omega'), ('q1', 'zeta')])
>>> copied_values("bob", {"q1": {"omega": 0.15, "zeta": 0.05}}, references, [q1]) is None
True
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from rootlocus_grader import codec
from rootlocus_grader.errors import IntegrityError
from rootlocus_grader.kernel.encode import encode

#: Fewest discriminating answers that must fit another variant before a submission is reported.
MIN_EVIDENCE = 2


class QuestionLike(Protocol):
    """What is read of a check-spec question (``author.spec.Question`` has all of it)."""

    id: str
    answers: tuple[str, ...]
    kind: str
    check: Any
    system: tuple[str, str] | None
    sign: int | None


@dataclass(frozen=True)
class Evidence:
    """One answer that fits the other student's variant and not the student's own.

    Attributes
    ----------
    question_id, name
        The question and the answer variable (for a locus question, its answers joined by "+").
    own
        The comparator's verdict against the student's own reference.
    other
        Its verdict against the other student's reference.
    """

    question_id: str
    name: str
    own: str
    other: str


@dataclass(frozen=True)
class Source:
    """A student whose airplane a submission's answers fit, and what points to them.

    Attributes
    ----------
    student
        The student (their id, or the name the report gives them).
    handed_in
        Whether a submission of theirs was among the answers compared (None when the class's
        answers were not given).
    same_values
        Of the answers counted as evidence, how many are exactly (the same encoded value) what
        this student handed in: a copy of a friend's notebook carries the friend's own
        numbers, rounding and slips included.
    """

    student: str
    handed_in: bool | None
    same_values: int


@dataclass(frozen=True)
class CopiedValues:
    """A submission whose answers match another student's variant better than the student's own.

    Attributes
    ----------
    student
        Whose submission it is.
    sources
        Every other student with the airplane the answers fit, most same values first (then
        by id).
    fits_source, fits_own
        Discriminating answers (between the two variants) right for the source's variant and
        wrong for the student's own, and the other way round.
    compared
        How many discriminating answers there were between the two variants.
    evidence
        The answers counted in ``fits_source``, with both verdicts.
    """

    student: str
    sources: tuple[Source, ...]
    fits_source: int
    fits_own: int
    compared: int
    evidence: tuple[Evidence, ...]

    @property
    def source_ids(self) -> tuple[str, ...]:
        """The students of :attr:`sources`, in their order."""
        return tuple(source.student for source in self.sources)


@dataclass(frozen=True)
class _Unit:
    question: Any
    name: str
    names: tuple[str, ...]


def copied_values(student: str, answers: Mapping[str, Mapping[str, Any]],
                  class_references: Mapping[str, Mapping[str, Mapping[str, Any]]],
                  questions: Sequence[QuestionLike], *,
                  min_evidence: int = MIN_EVIDENCE,
                  class_answers: Mapping[str, Mapping[str, Mapping[str, Any]]] | None = None,
                  ) -> CopiedValues | None:
    """The students whose variant one submission's answers fit better than its own, if any.

    Parameters
    ----------
    student
        The submission's student (a key of ``class_references``).
    answers
        The submission's decoded answers: question id -> variable -> value (``codec.MISSING``
        or an unreadable marker for answers that cannot be judged).
    class_references
        Student -> that student's references (question id -> variable -> value, decoded), one
        entry per student of the class.
    questions
        The lesson's questions (``spec.questions``): ids, answer variables and comparators.
    min_evidence
        Fewest answers that must fit the other variant (and not the own one).
    class_answers
        Student -> the answers that student handed in (as ``answers``), for the
        :class:`Source` evidence of each student named; None leaves it unknown.

    Returns
    -------
    CopiedValues or None
        The other airplane with the most evidence (ties broken by the first id of its
        students) and every other student who has it, or None when no other variant fits
        better.

    Raises
    ------
    IntegrityError
        If the student has no references in ``class_references`` or ``min_evidence`` < 1.
    """
    _require(student, class_references, min_evidence)
    units = _units(questions)
    keys = {other: tuple(_key(unit, refs) for unit in units)
            for other, refs in class_references.items()}
    return _copied(student, answers, class_references, units, keys, min_evidence,
                   class_answers)


def _require(student: str, class_references: Mapping[str, Any], min_evidence: Any) -> None:
    if student not in class_references:
        raise IntegrityError(f"there are no references for student {student!r}; give the "
                             "references of every variant of the class, keyed by student id")
    if isinstance(min_evidence, bool) or not isinstance(min_evidence, int) or min_evidence < 1:
        raise IntegrityError(f"min_evidence is {min_evidence!r}; give a positive integer")


def _copied(student: str, answers: Mapping[str, Mapping[str, Any]],
            class_references: Mapping[str, Mapping[str, Mapping[str, Any]]],
            units: Sequence[_Unit], keys: Mapping[str, tuple[str, ...]],
            min_evidence: int,
            class_answers: Mapping[str, Mapping[str, Mapping[str, Any]]] | None,
            ) -> CopiedValues | None:
    own_refs = class_references[student]
    own_keys = keys[student]
    own = [_judge(unit, answers, own_refs) for unit in units]
    if sum(fraction < 1.0 for fraction, _ in own) < min_evidence:
        return None              # too few answers wrong for the own airplane to be evidence
    airplanes: dict[tuple[str, ...], list[str]] = {}
    for other in sorted(class_references):
        if other != student:
            airplanes.setdefault(keys[other], []).append(other)
    verdicts: dict[tuple[int, str], tuple[float, str]] = {}   # a reference judged once

    def verdict(index: int, refs: Mapping[str, Mapping[str, Any]], key: str) -> tuple[float, str]:
        if (index, key) not in verdicts:
            verdicts[index, key] = _judge(units[index], answers, refs)
        return verdicts[index, key]

    best: CopiedValues | None = None
    for airplane, students in airplanes.items():
        if airplane == own_keys:
            continue
        refs = class_references[students[0]]
        fits_source: list[Evidence] = []
        fitting: list[int] = []
        fits_own = compared = 0
        for index, unit in enumerate(units):
            if airplane[index] == own_keys[index]:
                continue
            compared += 1
            own_fraction, own_text = own[index]
            other_fraction, other_text = verdict(index, refs, airplane[index])
            if other_fraction >= 1.0 and own_fraction < 1.0:
                fits_source.append(Evidence(unit.question.id, unit.name, own_text, other_text))
                fitting.append(index)
            elif own_fraction >= 1.0 and other_fraction < 1.0:
                fits_own += 1
        if len(fits_source) < min_evidence or len(fits_source) <= fits_own:
            continue
        if best is not None and len(fits_source) - fits_own <= best.fits_source - best.fits_own:
            continue
        sources = sorted((_source(other, [units[i] for i in fitting], answers, class_answers)
                          for other in students),
                         key=lambda source: (-source.same_values, source.student))
        best = CopiedValues(student=student, sources=tuple(sources),
                            fits_source=len(fits_source), fits_own=fits_own, compared=compared,
                            evidence=tuple(fits_source))
    return best


def _source(other: str, units: Sequence[_Unit], answers: Mapping[str, Mapping[str, Any]],
            class_answers: Mapping[str, Mapping[str, Mapping[str, Any]]] | None) -> Source:
    if class_answers is None:
        return Source(other, None, 0)
    theirs = class_answers.get(other)
    if theirs is None:
        return Source(other, False, 0)
    same = sum(1 for unit in units
               if _handed_in(unit, answers) is not None
               and _handed_in(unit, answers) == _handed_in(unit, theirs))
    return Source(other, True, same)


def _handed_in(unit: _Unit, answers: Mapping[str, Mapping[str, Any]]) -> str | None:
    """An answer as canonical JSON of its encoded value (None when it is not there)."""
    values = answers.get(unit.question.id, {})
    got = [values.get(name, codec.MISSING) for name in unit.names]
    if any(value is codec.MISSING or isinstance(value, codec.Unsupported | codec.TooLarge)
           for value in got):
        return None
    return json.dumps([encode(value) for value in got], sort_keys=True)


def class_copied_values(class_answers: Mapping[str, Mapping[str, Mapping[str, Any]]],
                        class_references: Mapping[str, Mapping[str, Mapping[str, Any]]],
                        questions: Sequence[QuestionLike], *,
                        min_evidence: int = MIN_EVIDENCE) -> tuple[CopiedValues, ...]:
    """:func:`copied_values` for every submission of a class, findings only, by student
    (each :class:`Source` told from the class's own answers).

    Raises
    ------
    IntegrityError
        If a submission's student has no references.
    """
    for student in class_answers:
        _require(student, class_references, min_evidence)
    units = _units(questions)
    keys = {other: tuple(_key(unit, refs) for unit in units)
            for other, refs in class_references.items()}
    findings = (_copied(student, answers, class_references, units, keys, min_evidence,
                        class_answers)
                for student, answers in sorted(class_answers.items()))
    return tuple(finding for finding in findings if finding is not None)


def _units(questions: Sequence[QuestionLike]) -> list[_Unit]:
    units = []
    for question in questions:
        names = tuple(question.answers)
        if question.kind == "locus":
            units.append(_Unit(question, "+".join(names), names))
        else:
            units.extend(_Unit(question, name, (name,)) for name in names)
    return units


def _reference(unit: _Unit, refs: Mapping[str, Mapping[str, Any]]) -> Any:
    values = refs.get(unit.question.id, {})
    if unit.question.kind == "locus":
        num_name, den_name = unit.question.system
        return {"num": values.get(num_name), "den": values.get(den_name),
                "sign": int(unit.question.sign or 1)}
    return values.get(unit.name)


def _key(unit: _Unit, refs: Mapping[str, Mapping[str, Any]]) -> str:
    """The reference of ``unit`` in ``refs`` as canonical JSON (equal keys: equal references)."""
    return json.dumps(encode(_reference(unit, refs)), sort_keys=True)


def _judge(unit: _Unit, answers: Mapping[str, Mapping[str, Any]],
           refs: Mapping[str, Mapping[str, Any]]) -> tuple[float, str]:
    values = answers.get(unit.question.id, {})
    got = [values.get(name, codec.MISSING) for name in unit.names]
    if any(value is codec.MISSING or isinstance(value, codec.Unsupported | codec.TooLarge) for value in got):
        return 0.0, "not answered"
    answer = got[0] if len(got) == 1 else {"gains": got[0], "roots": got[1]}
    outcome = unit.question.check(answer, _reference(unit, refs))
    return float(outcome.fraction), str(outcome.message)


__all__ = ["MIN_EVIDENCE", "Evidence", "Source", "CopiedValues", "copied_values", "class_copied_values"]
