"""The instructor's integrity page: similar answer code side by side, and copied values.

One self-contained HTML file (no script, no external resource). Every text that came from a
submission or a roster (names, code, verdicts) is escaped with :func:`html.escape`, so a
notebook cannot inject markup into the instructor's browser. The page is for the instructor
only; nothing of it goes into a student's feedback.

Examples
--------
>>> from rootlocus_grader.integrity.similarity import similarity_report
>>> report = similarity_report({"<b>ann</b>": "x = f(a, b) + g(c, d) * h(e)\\n",
...                             "bob": "y = f(p, q) + g(r, s) * h(t)\\n"},
...                            boilerplate="", common_fraction=1.0)
>>> text = integrity_page("Lesson 1", report, ())
>>> "&lt;b&gt;ann&lt;/b&gt;" in text and "<b>ann</b>" not in text
True
"""

from __future__ import annotations

import html
from collections.abc import Sequence

from rootlocus_grader.integrity.copied_values import CopiedValues, Source
from rootlocus_grader.integrity.similarity import PairSimilarity, SimilarityReport, matched_lines

#: Most pairs listed in the ranking table (the flagged ones are always shown side by side).
LISTED_PAIRS = 50

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
.flag { background: #fde8e8; }
.pair { display: grid; grid-template-columns: 1fr 1fr; gap: 1em; margin-bottom: 2em; }
pre { margin: 0; font-size: 12px; line-height: 1.35; overflow-x: auto; background: #fafafa;
      border: 1px solid #ddd; padding: 0.4em; }
.line { display: block; white-space: pre; }
.line.match { background: #fff0a8; }
.no { color: #999; display: inline-block; width: 3.5em; user-select: none; }
"""


def integrity_page(title: str, report: SimilarityReport | None,
                   copied: Sequence[CopiedValues]) -> str:
    """The HTML page of a class's integrity findings.

    Parameters
    ----------
    title
        The lesson's title.
    report
        The similarity ranking of the answer cells, or None to leave that part out.
    copied
        Copied-values findings (:func:`rootlocus_grader.integrity.copied_values.class_copied_values`).

    Returns
    -------
    str
        A complete HTML document.
    """
    parts = ["<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\">",
             f"<title>Integrity report: {_e(title)}</title><style>{_STYLE}</style></head><body>",
             f"<h1>Integrity report: {_e(title)}</h1>",
             "<p>For the instructor only. A high score or a copied-values finding is a reason "
             "to look at the work, not a verdict.</p>"]
    if copied:
        parts.append(_copied_section(copied))
    elif report is None:
        parts.append("<h2>Copied values</h2><p>No submission fits another student's variant "
                     "better than its own.</p>")
    if report is not None:
        parts.append(_similarity_section(report))
    parts.append("</body></html>")
    return "\n".join(parts)


def _copied_section(copied: Sequence[CopiedValues]) -> str:
    rows = []
    for finding in copied:
        evidence = "<br>".join(
            f"{_e(item.question_id)} {_e(item.name)}: own variant: {_e(item.own)}; "
            f"the other variant: {_e(item.other)}" for item in finding.evidence)
        sources = "<br>".join(f"{_e(source.student)}: {_source_evidence(source, finding)}"
                              for source in finding.sources)
        rows.append(f"<tr><td>{_e(finding.student)}</td><td>{sources}</td>"
                    f"<td>{finding.fits_source} of {finding.compared} (own: {finding.fits_own})"
                    f"</td><td>{evidence}</td></tr>")
    return ("<h2>Copied values</h2><p>Submissions whose answers fit another student's airplane "
            "better than their own. Every student who has that airplane is named, with how many "
            "of the fitting answers are exactly the values they handed in.</p><table><tr>"
            "<th>submission of</th><th>fits the variant of</th><th>answers that fit it</th>"
            "<th>evidence</th></tr>" + "".join(rows) + "</table>")


def _source_evidence(source: Source, finding: CopiedValues) -> str:
    """What tells one student of the fitting airplane from the others, in words."""
    if source.handed_in is None:
        return "(their own submission was not compared)"
    if not source.handed_in:
        return "handed in nothing that was compared"
    return f"handed in the same values for {source.same_values} of the {finding.fits_source}"


def _similarity_section(report: SimilarityReport) -> str:
    flagged = report.flagged
    rows = []
    for pair in report.pairs[:max(LISTED_PAIRS, len(flagged))]:
        mark = " class=\"flag\"" if pair.score >= report.threshold else ""
        rows.append(f"<tr{mark}><td>{pair.score:.2f}</td><td>{_e(pair.first)}</td>"
                    f"<td>{pair.share_first:.2f}</td><td>{_e(pair.second)}</td>"
                    f"<td>{pair.share_second:.2f}</td></tr>")
    parts = [f"<h2>Similar answer code</h2><p>{len(report.documents)} submissions, "
             f"{len(report.pairs)} pairs; {len(flagged)} at or above the threshold "
             f"{report.threshold:.2f}. The score of a pair is the larger of the two shares of "
             "fingerprinted answer code found in the other submission (names, strings, comments "
             "and layout ignored; the released starter code and code most of the class shares "
             "do not count).</p>",
             "<table><tr><th>score</th><th>student</th><th>share</th><th>student</th>"
             "<th>share</th></tr>" + "".join(rows) + "</table>"]
    for pair in flagged:
        parts.append(_side_by_side(report, pair))
    return "\n".join(parts)


def _side_by_side(report: SimilarityReport, pair: PairSimilarity) -> str:
    columns = []
    for name, matches, share in ((pair.first, pair.matches_first, pair.share_first),
                                 (pair.second, pair.matches_second, pair.share_second)):
        document = report.documents[name]
        marked = matched_lines(document, matches)
        lines = "".join(
            f"<span class=\"line{' match' if number in marked else ''}\"><span class=\"no\">"
            f"{number + 1}</span>{_e(text)}</span>"
            for number, text in enumerate(document.split("\n")))
        columns.append(f"<div><h4>{_e(name)} ({share:.0%} matched)</h4><pre>{lines}</pre></div>")
    return (f"<h3>{_e(pair.first)} and {_e(pair.second)}: score {pair.score:.2f}</h3>"
            f"<div class=\"pair\">{''.join(columns)}</div>")


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


__all__ = ["LISTED_PAIRS", "integrity_page"]
