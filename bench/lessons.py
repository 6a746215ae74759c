"""Time every lesson notebook executed headless with nbclient, against a bare-kernel floor.

Run with ``python3 kit.py bench bench/lessons.py`` (or ``.venv/bin/python bench/lessons.py``).
Every lesson in ``lessons/`` is measured. Each has its own floor: a bare kernel importing the
course stack the lesson uses, executed the same way (the same kernel, started the same way, in
the same directory): a notebook of the lesson's first code cell (its imports and settings) and
one cell importing every module the rest of the lesson imports (the library imports most of its
modules on first use, and some cells import modules of their own). Those modules are found once,
before the rounds, by running the lesson untimed with a cell after its first that notes
``sys.modules`` and a last cell that lists what came since. So the floor pays the same kernel
start and the same imports as the lesson, and the ratio is what the lesson's own work costs on
top; the script prints the seconds of the floor's import cell too. In every round each lesson runs right after its floor, so that a
slow stretch of the machine hits both; the script prints each lesson's median seconds, its
floor's median, their ratio (target at most 1.5x) and the total against the course's targets
(under 60 s each, under 180 s for all on a 2-core machine). With ``--cells`` it also prints,
for each lesson, the seconds of its five slowest cells in the last run and what the kernel itself
charges for running that many cells at all: the seconds of the cells after the first in a notebook
of the first cell followed by one cell that only says ``pass`` for each other code cell, run in the
same round; and the kernel's CPU seconds after its first cell (user + system of the kernel process,
read from ``/proc`` by the benchmark between cells, so the kernel runs nothing extra), for the
lesson and for those ``pass`` cells: on a machine shared with others, CPU seconds move far less
from round to round than wall-clock seconds, so they show what a change to a lesson did.
``--rounds N`` sets the number of rounds (3).
It measures, it asserts nothing.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import nbformat
from nbclient import NotebookClient

LESSONS = Path(__file__).resolve().parents[1] / "lessons"
TARGET_EACH_S = 60.0
TARGET_ALL_S = 180.0
TARGET_FLOOR_RATIO = 1.5
ROUNDS = 3


NOTED = "_bench_modules_after_first_cell"
LATER_IMPORTS_CELL = """import importlib, sys
for _name in {names!r}:
    if _name not in sys.modules:   # most come with an earlier one's import
        try:
            importlib.import_module(_name)
        except ImportError:        # made under its name by another module, not importable alone
            pass"""


def first_cell_notebook(lesson: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """A notebook of the lesson's first code cell only (its imports), same kernel spec."""
    first = next(cell for cell in lesson.cells if cell.cell_type == "code")
    notebook = nbformat.v4.new_notebook()
    notebook.cells.append(nbformat.v4.new_code_cell(first.source))
    notebook.metadata = lesson.metadata
    return notebook


def imported_later(lesson: nbformat.NotebookNode) -> list[str]:
    """The modules the lesson imports after its first cell, in the order they came: the lesson
    is run once, untimed, with a cell after its first noting ``sys.modules`` and a last one
    listing what is new."""
    notebook = nbformat.from_dict(lesson)
    first = next(i for i, cell in enumerate(notebook.cells) if cell.cell_type == "code")
    notebook.cells.insert(first + 1, nbformat.v4.new_code_cell(
        f"import sys\n{NOTED} = list(sys.modules)"))
    notebook.cells.append(nbformat.v4.new_code_cell(
        "import json, sys\n"
        f"_before = set({NOTED})\n"
        "print(json.dumps([name for name in sys.modules if name not in _before]))"))
    NotebookClient(notebook, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(LESSONS)}}).execute()
    (listed,) = [output.text for output in notebook.cells[-1].outputs if output.get("name") == "stdout"]
    return [name for name in json.loads(listed) if not name.startswith("__")]


def floor_notebook(lesson: nbformat.NotebookNode, later: Sequence[str]) -> nbformat.NotebookNode:
    """The lesson's first code cell, then one cell importing the modules ``later``."""
    notebook = first_cell_notebook(lesson)
    notebook.cells.append(nbformat.v4.new_code_cell(LATER_IMPORTS_CELL.format(names=list(later))))
    return notebook


def cells_floor_notebook(lesson: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The lesson's first code cell followed by one ``pass`` cell for each of its other code cells."""
    notebook = first_cell_notebook(lesson)
    others = sum(cell.cell_type == "code" for cell in lesson.cells) - 1
    notebook.cells.extend(nbformat.v4.new_code_cell("pass") for _ in range(others))
    return notebook


def kernel_cpu_seconds(pid: int | None) -> float | None:
    """User + system CPU seconds of the process ``pid`` so far (all its threads), read from
    ``/proc`` by this process, so that the kernel runs nothing extra; None where there is none."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError, TypeError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run(notebook: nbformat.NotebookNode) -> tuple[float, list[tuple[float, int]], float | None]:
    """Seconds to execute ``notebook`` in a fresh kernel, (seconds, index) per cell, and the
    kernel's CPU seconds from the end of its first cell to the end of its last (None when the
    kernel's process cannot be read)."""
    cells: list[tuple[float, int]] = []
    starts: dict[int, float] = {}
    cpu: list[float | None] = []

    def on_execute(cell, cell_index):  # noqa: ANN001 - nbclient's hook signature
        starts[cell_index] = time.perf_counter()

    def on_executed(cell, cell_index, execute_reply):  # noqa: ANN001
        cells.append((time.perf_counter() - starts.pop(cell_index, time.perf_counter()), cell_index))
        cpu.append(kernel_cpu_seconds(getattr(client.km.provisioner, "pid", None)))

    client = NotebookClient(notebook, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(LESSONS)}},
                            on_cell_execute=on_execute, on_cell_executed=on_executed)
    started = time.perf_counter()
    client.execute()
    after_first = cpu[-1] - cpu[0] if cpu and None not in (cpu[0], cpu[-1]) else None
    return time.perf_counter() - started, cells, after_first


def main() -> None:
    show_cells = "--cells" in sys.argv[1:]
    rounds = int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv else ROUNDS
    lessons = sorted(LESSONS.glob("[0-9][0-9]_*.ipynb"))
    floor_times: dict[str, list[float]] = {path.stem: [] for path in lessons}
    lesson_times: dict[str, list[float]] = {path.stem: [] for path in lessons}
    cells_floor_times: dict[str, list[float]] = {path.stem: [] for path in lessons}
    other_cells: dict[str, int] = {}
    slowest: dict[str, list[tuple[float, int]]] = {}
    lesson_cpu: dict[str, list[float]] = {path.stem: [] for path in lessons}
    cells_floor_cpu: dict[str, list[float]] = {path.stem: [] for path in lessons}
    later = {path.stem: imported_later(nbformat.read(path, as_version=4)) for path in lessons}
    later_import_times: dict[str, list[float]] = {path.stem: [] for path in lessons}
    for _ in range(rounds):
        for path in lessons:
            lesson = nbformat.read(path, as_version=4)
            seconds, floor_cells, _ = run(floor_notebook(lesson, later[path.stem]))
            floor_times[path.stem].append(seconds)
            later_import_times[path.stem].append(max(floor_cells, key=lambda pair: pair[1])[0])
            if show_cells:
                empty = cells_floor_notebook(lesson)
                other_cells[path.stem] = len(empty.cells) - 1
                _, empty_cells, empty_cpu = run(empty)
                cells_floor_times[path.stem].append(sum(t for t, index in empty_cells if index))
                if empty_cpu is not None:
                    cells_floor_cpu[path.stem].append(empty_cpu)
            seconds, cells, cpu = run(lesson)
            lesson_times[path.stem].append(seconds)
            if cpu is not None:
                lesson_cpu[path.stem].append(cpu)
            slowest[path.stem] = sorted(cells, reverse=True)[:5]
    print("floor of each lesson: a fresh kernel running the lesson's first cell (its imports) and a "
          "cell importing the modules the lesson imports later")
    print(f"{'lesson':<32} {'seconds':>8} {'floor':>7} {'x floor':>8}   rounds (lesson / floor)")
    total = 0.0
    for name, times in lesson_times.items():
        seconds, floor = statistics.median(times), statistics.median(floor_times[name])
        total += seconds
        flag = "" if seconds / floor <= TARGET_FLOOR_RATIO else f"   above {TARGET_FLOOR_RATIO}x"
        pairs = ", ".join(f"{t:.2f}/{f:.2f}" for t, f in zip(times, floor_times[name]))
        print(f"{name:<32} {seconds:8.2f} {floor:7.2f} {seconds / floor:8.2f}   {pairs}{flag}")
        print(f"    the floor's imports of {len(later[name])} modules the lesson imports after its first "
              f"cell: {statistics.median(later_import_times[name]):.2f} s")
        if show_cells:
            print("    slowest cells: " + ", ".join(f"[{i}] {t:.2f} s" for t, i in slowest[name]))
            others, empty = other_cells[name], statistics.median(cells_floor_times[name])
            print(f"    the kernel's own cost of {others} more cells: {empty:.2f} s "
                  f"({others} cells that only pass, after the first)")
            if lesson_cpu[name] and cells_floor_cpu[name]:
                print(f"    kernel CPU after the first cell: {statistics.median(lesson_cpu[name]):.2f} s "
                      f"(rounds {', '.join(f'{c:.2f}' for c in lesson_cpu[name])}); for the cells "
                      f"that only pass {statistics.median(cells_floor_cpu[name]):.2f} s")
    print(f"{'all lessons':<32} {total:8.2f}                    ({total / TARGET_ALL_S:.2f} of the "
          f"{TARGET_ALL_S:.0f} s target; each under {TARGET_EACH_S:.0f} s)")


if __name__ == "__main__":
    main()
