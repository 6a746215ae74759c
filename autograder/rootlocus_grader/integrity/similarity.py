"""Copied code: a class-wide similarity ranking of the answer cells, for the instructor.

Variants stop copied numbers, not copied code: the grader re-executes each notebook, so a
friend's cells recompute the right answers for any airplane. This module compares what the
students wrote in their answer cells (the code cells whose metadata marks them as answers,
:func:`rootlocus_grader.prepare.sanitize.is_answer`) across a whole class, with the winnowing
fingerprints of copydetect (the idea behind MOSS):

1. each submission's answer cells of the lesson's questions become one document, question by
   question (:func:`answer_document`);
2. copydetect tokenizes it with pygments and replaces every variable, function and class name
   by one letter each and every string by another, and drops comments and whitespace, so
   renaming variables or reformatting changes nothing; it hashes every k-gram of the result
   and keeps the winnowed minima: a set of fingerprints that does not depend on the order of
   the lines;
3. fingerprints of the released starter code (the stubs of the student notebook) are
   *boilerplate* and never count, and so are fingerprints found in more than
   ``common_fraction`` of the class (idioms that everyone writes, as MOSS does with ``-m``);
4. every pair of students gets the share of each one's fingerprinted code that the other has;
   the pair's score is the larger share (a copier who added code of their own still shows).

:func:`similarity_report` returns the ranked :class:`PairSimilarity` values with, for each
pair, the character ranges of each document that match, and
:mod:`rootlocus_grader.integrity.page` draws them side by side. Nothing here runs the
submissions' code: they are read as text only.

Examples
--------
>>> docs = {"ann": "roots = np.roots(np.polyadd(den_a1, gain * np.asarray(num_a1)))\\n"
...                "zeta = -roots.real / np.abs(roots)\\n",
...         "bob": "# mine\\nr = np.roots(np.polyadd(den_a1, k * np.asarray(num_a1)))\\n"
...                "zeta = -r.real / np.abs(r)\\n",
...         "cy": "import math\\nprint(math.pi * math.sqrt(2.0) * 100 / 9.81)\\n"}
>>> report = similarity_report(docs, boilerplate="", common_fraction=1.0)
>>> [(p.first, p.second, round(p.score, 2)) for p in report.pairs]
[('ann', 'bob', 1.0), ('ann', 'cy', 0.0), ('bob', 'cy', 0.0)]
"""

from __future__ import annotations

import io
import itertools
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from nbformat import NotebookNode

from rootlocus_grader.author.release import strip_solution
from rootlocus_grader.errors import IntegrityError
from rootlocus_grader.prepare.sanitize import is_answer, nbgrader

#: Characters of filtered code per fingerprinted k-gram (copydetect's noise threshold): shorter
#: common runs never count as a match.
NOISE = 25
#: Matches at least this long (filtered characters) are always found (copydetect's guarantee
#: threshold); the winnowing window is GUARANTEE - NOISE + 1.
GUARANTEE = 30
#: A fingerprint found in more than this share of the class is an idiom, not evidence.
COMMON_FRACTION = 0.5
#: The score from which a pair is flagged for the instructor (see the README for how it was
#: measured).
THRESHOLD = 0.6

_FILE = "answers.py"


@dataclass(frozen=True)
class PairSimilarity:
    """How much of two students' answer code matches.

    Attributes
    ----------
    first, second
        The two students, in sorted order.
    share_first, share_second
        The share of each one's fingerprinted code found in the other's (0 ... 1).
    score
        ``max(share_first, share_second)``, the rank of the pair.
    matches_first, matches_second
        (start, end) character ranges of each document that match the other document.
    """

    first: str
    second: str
    share_first: float
    share_second: float
    score: float
    matches_first: tuple[tuple[int, int], ...]
    matches_second: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class SimilarityReport:
    """Every pair of a class, most similar first, and the documents that were compared.

    Attributes
    ----------
    documents
        Student -> the answer document compared (as :func:`answer_document` made it).
    pairs
        Every pair of students, by decreasing score, then by names.
    threshold
        The score from which a pair is flagged.
    """

    documents: Mapping[str, str]
    pairs: tuple[PairSimilarity, ...]
    threshold: float

    @property
    def flagged(self) -> tuple[PairSimilarity, ...]:
        """The pairs whose score reaches the threshold."""
        return tuple(pair for pair in self.pairs if pair.score >= self.threshold)


def answer_document(notebook: NotebookNode, question_ids: Sequence[str]) -> str:
    """The answer cells of ``question_ids`` in a notebook, as one Python text, question by question.

    Each question's cells (in notebook order) follow a comment line naming it; a question
    without an answer cell contributes its comment line only. Other cells are left out.

    Examples
    --------
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> answer = new_code_cell("x = 1", metadata={"nbgrader": {"solution": True, "grade_id": "q1"}})
    >>> print(answer_document(new_notebook(cells=[new_code_cell("y = 2"), answer]), ["q1", "q2"]))
    # ---- q1
    x = 1
    # ---- q2
    """
    by_question: dict[str, list[str]] = {qid: [] for qid in question_ids}
    for cell in notebook.cells:
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell) and isinstance(grade_id, str) and grade_id in by_question:
            source = cell.source if isinstance(cell.source, str) else "".join(cell.source)
            by_question[grade_id].append(source.rstrip("\n"))
    parts = []
    for qid in question_ids:
        parts.append(f"# ---- {qid}")
        parts.extend(by_question[qid])
    return "\n".join(parts)


def starter_document(lesson: NotebookNode, answers: Mapping[str, Sequence[str]]) -> str:
    """The released starter code of a lesson's answer cells (what every student starts from).

    It is the text of the answer cells after :func:`rootlocus_grader.author.release.strip_solution`,
    laid out as :func:`answer_document` lays out a submission.

    Examples
    --------
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> cell = new_code_cell("F = 1\\n### BEGIN SOLUTION\\nx = F + 1\\n### END SOLUTION",
    ...                      metadata={"nbgrader": {"solution": True, "grade_id": "q1"}})
    >>> print(starter_document(new_notebook(cells=[cell]), {"q1": ("x",)}))
    # ---- q1
    F = 1
    x = ...  # your answer here
    """
    released = []
    for cell in lesson.cells:
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell) and isinstance(grade_id, str) and grade_id in answers:
            stub = strip_solution(cell.source, tuple(answers[grade_id]),
                                  where=f"the answer cell of {grade_id!r}")
            copy = NotebookNode({**cell, "source": stub})
            released.append(copy)
    return answer_document(NotebookNode({"cells": released}), list(answers))


def similarity_report(documents: Mapping[str, str], *, boilerplate: str,
                      noise: int = NOISE, guarantee: int = GUARANTEE,
                      common_fraction: float = COMMON_FRACTION,
                      threshold: float = THRESHOLD) -> SimilarityReport:
    """Rank every pair of documents by how much of their code matches.

    Parameters
    ----------
    documents
        Student -> answer document (at least two).
    boilerplate
        Code every student was given (:func:`starter_document`); its fingerprints never count.
    noise, guarantee
        copydetect's thresholds, in characters of filtered code: matches shorter than
        ``noise`` never count, matches of ``guarantee`` or more are always found.
    common_fraction
        A fingerprint present in more than this share of the documents (and in at least three)
        is treated as boilerplate.
    threshold
        The score from which a pair is flagged.

    Returns
    -------
    SimilarityReport

    Raises
    ------
    IntegrityError
        For fewer than two documents or thresholds out of range.
    """
    if len(documents) < 2:
        raise IntegrityError(f"a similarity report needs at least two submissions, got "
                             f"{len(documents)}; give the folder of the whole class")
    if not 1 <= noise <= guarantee:
        raise IntegrityError(f"noise {noise} and guarantee {guarantee} must satisfy "
                             "1 <= noise <= guarantee")
    if not 0.0 < common_fraction <= 1.0:
        raise IntegrityError(f"common_fraction is {common_fraction}; give a share in (0, 1]")
    if not 0.0 < threshold <= 1.0:
        raise IntegrityError(f"threshold is {threshold}; give a score in (0, 1]")
    window = guarantee - noise + 1
    base = sorted(_fingerprint(boilerplate, noise, 1, []).hashes) if boilerplate.strip() else []
    first_pass = {name: _fingerprint(text, noise, window, base) for name, text in documents.items()}
    counts = Counter(h for fingerprint in first_pass.values() for h in fingerprint.hashes)
    limit = max(2, int(common_fraction * len(documents)))
    common = sorted(h for h, count in counts.items() if count > limit)
    excluded = np.array(sorted(set(base) | set(common)), dtype=np.int64)
    prints = ({name: _fingerprint(text, noise, window, excluded) for name, text in documents.items()}
              if common else first_pass)
    from copydetect import compare_files

    pairs = []
    for first, second in itertools.combinations(sorted(documents), 2):
        _, (share_first, share_second), (slices_first, slices_second) = compare_files(
            prints[first], prints[second])
        share_first, share_second = float(share_first), float(share_second)
        pairs.append(PairSimilarity(
            first=first, second=second, share_first=share_first, share_second=share_second,
            score=max(share_first, share_second),
            matches_first=_ranges(slices_first), matches_second=_ranges(slices_second)))
    pairs.sort(key=lambda pair: (-pair.score, pair.first, pair.second))
    return SimilarityReport(documents=dict(documents), pairs=tuple(pairs), threshold=threshold)


def matched_lines(document: str, matches: Sequence[tuple[int, int]]) -> frozenset[int]:
    """The 0-based numbers of the lines of ``document`` that a match touches.

    Examples
    --------
    >>> sorted(matched_lines("a = 1\\nb = 2\\nc = 3", [(6, 9)]))
    [1]
    """
    starts = [0]
    for position, character in enumerate(document):
        if character == "\n":
            starts.append(position + 1)
    lines: set[int] = set()
    for start, end in matches:
        first = int(np.searchsorted(starts, start, side="right")) - 1
        last = int(np.searchsorted(starts, max(start, end - 1), side="right")) - 1
        lines.update(range(first, last + 1))
    return frozenset(lines)


def _fingerprint(text: str, noise: int, window: int, boilerplate):  # type: ignore[no-untyped-def]
    # copydetect imports matplotlib.pyplot: load it only when a report is made
    from copydetect import CodeFingerprint

    return CodeFingerprint(_FILE, noise, window, boilerplate=boilerplate, filter=True,
                           language="python", fp=io.StringIO(text))


def _ranges(slices) -> tuple[tuple[int, int], ...]:  # type: ignore[no-untyped-def]
    array = np.asarray(slices)
    if array.ndim != 2 or array.shape[1] == 0:
        return ()
    return tuple((int(start), int(end)) for start, end in zip(array[0], array[1]))


__all__ = ["NOISE", "GUARANTEE", "COMMON_FRACTION", "THRESHOLD", "PairSimilarity",
           "SimilarityReport", "answer_document", "starter_document", "similarity_report",
           "matched_lines"]
