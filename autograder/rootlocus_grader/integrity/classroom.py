"""The similarity report of a whole class, from a folder of submissions to files for the instructor.

:func:`similarity_job` reads every notebook under the submissions folder as text (it runs
nothing), builds each one's answer document, ranks the pairs
(:func:`rootlocus_grader.integrity.similarity.similarity_report`) and writes, into the output
folder, ``similarity.html`` (the ranking, flagged pairs side by side) and ``similarity.json``
(every pair with its shares, and every file that was skipped with the reason).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from rootlocus_grader.errors import IntegrityError, MalformedSubmissionError
from rootlocus_grader.integrity.page import integrity_page
from rootlocus_grader.integrity.similarity import (THRESHOLD, SimilarityReport, answer_document,
                                                   similarity_report, starter_document)
from rootlocus_grader.prepare.sanitize import read_submission
from rootlocus_grader.run.roster import Roster

#: Largest submission read, in bytes (a notebook's answer code is small; outputs may not be).
MAX_BYTES = 50 * 1024 * 1024


@dataclass(frozen=True)
class SimilarityJob:
    """What :func:`similarity_job` did.

    Attributes
    ----------
    report
        The ranking.
    skipped
        (path relative to the submissions folder, reason) for each file not compared.
    html, json
        The files written.
    """

    report: SimilarityReport
    skipped: tuple[tuple[str, str], ...]
    html: Path
    json: Path


def roster_labels(submissions: Path, roster: Roster, lesson_file: str
                  ) -> tuple[dict[Path, str], dict[Path, str]]:
    """Who each notebook under ``submissions`` belongs to, by the roster (as ``grade`` finds
    it, :func:`rootlocus_grader.run.manifest.assign`).

    Returns
    -------
    (labels, reasons)
        Resolved path -> ``"Name (student id)"`` for each student's graded notebook, and
        resolved path -> why any other notebook is left out (not on the roster, a duplicate).
    """
    from rootlocus_grader.run.layouts import collect
    from rootlocus_grader.run.manifest import TO_GRADE, assign

    labels: dict[Path, str] = {}
    reasons: dict[Path, str] = {}
    for entry in assign(collect([submissions]), roster, lesson_file):
        where = entry.found.path.resolve()
        if entry.status == TO_GRADE:
            labels[where] = f"{entry.student_name} ({entry.student_id})"
        else:
            reasons[where] = entry.reason
    return labels, reasons


def similarity_job(lesson_path: Path, submissions: Path, out: Path, *,
                   threshold: float = THRESHOLD, roster: Roster | None = None) -> SimilarityJob:
    """Rank a class's submissions by similar answer code and write the instructor's report.

    Parameters
    ----------
    lesson_path
        The instructor's lesson notebook (its check spec beside it names the questions).
    submissions
        A folder of submitted notebooks; notebooks in sub-folders count too (one folder per
        student), each named by its path relative to this folder.
    out
        The folder for ``similarity.html`` and ``similarity.json`` (created if needed).
    threshold
        The score from which a pair is flagged.
    roster
        The class roster: students are then named ``"Name (student id)"`` as ``grade`` finds
        them (:func:`roster_labels`), and notebooks of anyone not on it are skipped.

    Raises
    ------
    IntegrityError
        If the submissions folder does not exist or holds fewer than two readable notebooks.
    LessonError, SpecError
        If the lesson or its check spec cannot be read.
    """
    from rootlocus_grader.run.pipeline import load_lesson

    lesson = load_lesson(lesson_path)
    if not submissions.is_dir():
        raise IntegrityError(f"{str(submissions)!r} is not a folder; give the folder holding the "
                             "class's submitted notebooks")
    question_ids = list(lesson.question_ids)
    documents: dict[str, str] = {}
    skipped: list[tuple[str, str]] = []
    labels, reasons = (roster_labels(submissions, roster, lesson.path.name) if roster is not None
                       else ({}, {}))
    for path in sorted(submissions.rglob("*.ipynb")):
        relative = path.relative_to(submissions).as_posix()
        if any(part.startswith(".") for part in path.relative_to(submissions).parts):
            continue
        if path.is_symlink() or not path.is_file():
            skipped.append((relative, "not a regular file (symbolic links are not followed)"))
            continue
        try:
            if path.stat().st_size > MAX_BYTES:
                skipped.append((relative, f"larger than {MAX_BYTES // (1024 * 1024)} MiB"))
                continue
            notebook = read_submission(path.read_bytes())
        except OSError as error:
            skipped.append((relative, f"unreadable ({error.strerror or error})"))
            continue
        except MalformedSubmissionError as error:
            skipped.append((relative, str(error)))
            continue
        if roster is not None and path.resolve() not in labels:
            skipped.append((relative, reasons.get(path.resolve(), "not on the roster")))
            continue
        name = labels[path.resolve()] if roster is not None else relative.removesuffix(".ipynb")
        documents[name] = answer_document(notebook, question_ids)
    if len(documents) < 2:
        raise IntegrityError(f"{str(submissions)!r} holds {len(documents)} readable notebook(s); "
                             "a similarity report compares at least two")
    report = similarity_report(documents, boilerplate=starter_document(lesson.notebook,
                                                                       lesson.answers),
                               threshold=threshold)
    out.mkdir(parents=True, exist_ok=True)
    html_path, json_path = out / "similarity.html", out / "similarity.json"
    html_path.write_text(integrity_page(lesson.title, report, ()), encoding="utf-8")
    json_path.write_text(json.dumps({
        "lesson": lesson.name, "threshold": threshold,
        "pairs": [{"first": p.first, "second": p.second, "score": round(p.score, 4),
                   "share_first": round(p.share_first, 4), "share_second": round(p.share_second, 4),
                   "flagged": p.score >= threshold} for p in report.pairs],
        "skipped": [{"path": path, "reason": reason} for path, reason in skipped],
    }, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return SimilarityJob(report=report, skipped=tuple(skipped), html=html_path, json=json_path)


__all__ = ["MAX_BYTES", "SimilarityJob", "similarity_job"]
