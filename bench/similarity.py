"""Precision and recall of the similarity report on classes built from lesson 1.

Each class has honest students (four independently written correct solutions per question,
any two students sharing the written solution of at most two of the seven questions) and
seven copiers: four copy every answer cell, three copy 5, 4 and 3 questions and write the rest
from other solutions; every copy has its helper variables renamed, its statements reordered
where the dependencies allow, and a comment added (``tests/integrity/class_fixture.py``).

A pair counts as *copied* when the two share copied code (copier and source, or two copiers
of one source); the script prints, for several thresholds, precision and recall over all
copied pairs and over those sharing at least 4 copied questions, summed over the seeds, and
the time per class.

Usage::

    .venv/bin/python bench/similarity.py [--seeds 5] [--honest 10]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "integrity"))

from class_fixture import (ANSWERS, LESSON, QUESTIONS, build_class, copied_pairs,  # noqa: E402
                           released_lesson, submission)
from rootlocus_grader.integrity.similarity import (answer_document, similarity_report,  # noqa: E402
                                                   starter_document)

THRESHOLDS = (0.4, 0.5, 0.6, 0.7, 0.8)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--honest", type=int, default=10)
    args = parser.parse_args()
    released = released_lesson()
    starter = starter_document(nbformat.read(LESSON, as_version=4), ANSWERS)
    counts = {t: {"tp": 0, "fp": 0, "fn": 0, "tp4": 0, "fn4": 0} for t in THRESHOLDS}
    seconds, honest_max, pairs_seen = [], 0.0, 0
    for seed in range(args.seeds):
        members = build_class(honest=args.honest, seed=seed)
        truth = copied_pairs(members)
        documents = {m.name: answer_document(submission(released, m.cells), list(QUESTIONS))
                     for m in members}
        start = time.perf_counter()
        report = similarity_report(documents, boilerplate=starter)
        seconds.append(time.perf_counter() - start)
        pairs_seen += len(report.pairs)
        for pair in report.pairs:
            key = frozenset((pair.first, pair.second))
            if key not in truth:
                honest_max = max(honest_max, pair.score)
            for threshold in THRESHOLDS:
                flagged, copied = pair.score >= threshold, key in truth
                row = counts[threshold]
                row["tp"] += flagged and copied
                row["fp"] += flagged and not copied
                row["fn"] += copied and not flagged
                if copied and truth[key] >= 4:
                    row["tp4"] += flagged
                    row["fn4"] += not flagged
    print(f"{args.seeds} classes of {len(members)} submissions ({pairs_seen} pairs); "
          f"{sum(seconds) / len(seconds):.2f} s per class; highest honest pair {honest_max:.2f}")
    print("threshold  precision  recall (all copied pairs)  recall (>= 4 questions copied)")
    for threshold, row in counts.items():
        flagged = row["tp"] + row["fp"]
        precision = row["tp"] / flagged if flagged else 1.0
        recall = row["tp"] / (row["tp"] + row["fn"])
        recall4 = row["tp4"] / (row["tp4"] + row["fn4"])
        print(f"{threshold:9.2f}  {precision:9.3f}  {recall:6.3f} ({row['tp']}/{row['tp'] + row['fn']})"
              f"{'':13}{recall4:6.3f} ({row['tp4']}/{row['tp4'] + row['fn4']})")


if __name__ == "__main__":
    main()
