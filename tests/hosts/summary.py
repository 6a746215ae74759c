"""Print what a grading run found for each submission, from its ``--out`` directory.

    python3 tests/hosts/summary.py OUT

One block per submission: its status, the limits the grader says held, its points and each
question's status, and the lines its attack printed (``fork refused after ...``, ``memory
hogs ended with ...``, ``FILL-REPORT ...``), read as text from the executed notebook the
grader wrote (the results are the grader's own JSON; nothing is evaluated).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

MARKERS = ("fork refused after", "memory hogs ended with", "one 8 GiB block", "FILL-REPORT")


def _printed(executed: Path) -> list[str]:
    if not executed.is_file():
        return []
    notebook = json.loads(executed.read_text())
    lines = []
    for cell in notebook.get("cells", []):
        for output in cell.get("outputs", []):
            text = output.get("text", "")
            text = "".join(text) if isinstance(text, list) else str(text)
            lines += [line for line in text.splitlines() if line.startswith(MARKERS)]
    return lines


def summary(out: Path) -> list[str]:
    """The lines describing every result under ``out/results``."""
    lines = []
    for path in sorted((out / "results").glob("*.json")):
        result = json.loads(path.read_text())
        questions = result.get("questions", {})
        lines.append(f"summary: {path.stem}: {result['status']}, {result['total']:g}/"
                     f"{result['max']:g} points in {result['seconds']:.0f} s; "
                     f"limits: {result.get('limits', '')}")
        lines += [f"summary:   {qid}: {q['status']} {q['points']:g}"
                  + (f" ({q['message'][:160]})" if q["status"] != "passed" else "")
                  for qid, q in questions.items()]
        if result.get("message"):
            lines.append(f"summary:   message: {result['message'][:300]}")
        lines += [f"summary:   printed: {line[:300]}"
                  for line in _printed(out / "executed" / f"{path.stem}.ipynb")]
    feedback = sorted(p.stem for p in (out / "feedback").glob("*.html")
                      if "Limits while it ran:" in p.read_text())
    lines.append(f"summary: feedback pages naming the limits: {', '.join(feedback) or 'none'}")
    return lines


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: summary.py OUT")
    print("\n".join(summary(Path(sys.argv[1]))), flush=True)
