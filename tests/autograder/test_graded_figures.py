"""Graded kernels draw no figure unless asked: every way a notebook shows a figure gives only its
text, on both backends, and ``figures=True`` brings the PNG images back, the same images from a
kernel forked by the fork server (whose zygote drew a figure before forking it) as from a fresh
one, and kept whole however large."""

from __future__ import annotations

import pytest
from nbformat.v4 import new_code_cell, new_notebook

from rootlocus_grader.execute.notebook import OUTPUT_CHARS_PER_CELL, execute_notebook
from rootlocus_grader.report.scrub import FIGURES_NOTE, executed_notebook
from rootlocus_grader.sandbox.plan import ResourceLimits
from rootlocus_grader.keys import FIGURES_DRAWN, GRADER_KEY

pytestmark = [pytest.mark.kernel, pytest.mark.sandbox]

CELLS = (
    "import matplotlib.pyplot as plt\nfrom IPython.display import display\nimport rootlocus as rl",
    "fig, ax = plt.subplots()\nax.plot([0, 1], [1, 0])\ndisplay(fig)",    # shown twice: here
    "plt.plot([1, 2])\nplt.show()",                                        # and at the cell's end
    "rl.root_locus_plot(rl.OpenLoop(num=rl.s + 3, den=rl.s * (rl.s + 1)), sign=1)",
    "len(plt.get_fignums())",
    "import numpy as np\n"
    "fig, axes = plt.subplots(4, 2, figsize=(11, 9), sharex='col', layout='constrained')\n"
    "t = np.linspace(0, 10, 1001)\n"
    "for k, ax in enumerate(axes.flat):\n"
    "    ax.plot(t, np.exp(-t / (k + 1)) * np.sin(3 * t), label=rf'$\\zeta_{k} = {k / 10:.1f}$')\n"
    "    ax.plot(t, np.cos(t + k), ':', label='other')\n"
    "    ax.set_ylabel(rf'$\\Delta x_{k}$ (rad)')\n"
    "    ax.legend(fontsize=8)\n"
    "fig.suptitle(r'Response to $\\Delta\\alpha(0) = 0.05$ rad, mode by mode')\n"
    "plt.show()",
)
SHOWING = (1, 2, 3, 5)
"""Cells that show a figure (display, show, a LocusPlot as the cell's value)."""
LARGE = 5
"""A cell whose figure's PNG is larger than a cell's text budget."""
IMAGES = {"image/png", "image/jpeg", "image/svg+xml", "application/pdf"}


@pytest.fixture(scope="module")
def runs() -> dict:
    nb = new_notebook(cells=[new_code_cell(source) for source in CELLS])
    limits = ResourceLimits(cell_timeout=30)
    return {(backend, figures): execute_notebook(nb, sandbox="bwrap", limits=limits,
                                                 backend=backend, figures=figures)
            for backend, figures in (("fork", False), ("fresh", False), ("fork", True),
                                     ("fresh", True))}


def _shown(execution, index: int) -> list[dict]:
    return [dict(out.get("data", {})) for out in execution.notebook.cells[index].outputs
            if out.output_type in ("display_data", "execute_result")]


@pytest.mark.parametrize("backend", ["fork", "fresh"])
def test_without_figures_every_figure_shows_as_text_only(runs, backend):
    execution = runs[(backend, False)]
    assert [run.status for run in execution.cells] == ["ok"] * len(CELLS)
    for index in SHOWING:
        shown = _shown(execution, index)
        assert shown, index
        assert all(set(data) == {"text/plain"} for data in shown), (index, shown)
    assert _shown(execution, 1)[0]["text/plain"] == "<Figure size 640x480 with 1 Axes>"
    assert len(_shown(execution, 1)) == 2 and len(_shown(execution, 2)) == 1
    assert _shown(execution, 4) == [{"text/plain": "0"}]     # still closed after every cell
    assert execution.notebook.metadata[GRADER_KEY] == {FIGURES_DRAWN: False}
    written = executed_notebook(execution.notebook)
    assert written.cells[0].source == FIGURES_NOTE and len(written.cells) == len(CELLS) + 1


@pytest.mark.parametrize("backend", ["fork", "fresh"])
def test_with_figures_the_same_cells_show_png_images(runs, backend):
    execution = runs[(backend, True)]
    assert [run.status for run in execution.cells] == ["ok"] * len(CELLS)
    for index in SHOWING:
        assert any("image/png" in data for data in _shown(execution, index)), index
    assert _shown(execution, 4) == [{"text/plain": "0"}]
    assert execution.notebook.metadata[GRADER_KEY] == {FIGURES_DRAWN: True}
    assert executed_notebook(execution.notebook).cells[0].source == CELLS[0]


def test_without_figures_no_cell_of_either_backend_holds_an_image(runs):
    for key in (("fork", False), ("fresh", False)):
        for cell in runs[key].notebook.cells:
            for out in cell.outputs:
                assert not IMAGES & set(out.get("data", {})), (key, out)


def test_with_figures_forked_and_fresh_kernels_draw_the_same_images_kept_whole(runs):
    forked, fresh = (runs[(backend, True)] for backend in ("fork", "fresh"))
    for index in SHOWING:
        mine = [data["image/png"] for data in _shown(forked, index) if "image/png" in data]
        theirs = [data["image/png"] for data in _shown(fresh, index) if "image/png" in data]
        assert mine and mine == theirs, index
    large = [data["image/png"] for data in _shown(forked, LARGE)]
    assert len(large) == 1 and len(large[0]) > OUTPUT_CHARS_PER_CELL
    assert not [out for out in forked.notebook.cells[LARGE].outputs if out.output_type == "stream"]
