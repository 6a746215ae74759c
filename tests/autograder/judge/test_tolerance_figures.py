"""tolerance_admits_figures: a tolerance admits N-figure answers exactly when every value rounded
to N significant figures passes the check (tried on the worst case, a mantissa of 1.0005...)."""

from __future__ import annotations

import pytest

from rootlocus_grader.author.spec import rounding_error, tolerance_admits_figures
from rootlocus_grader.judge.registry import build


def _rounded(value: float, figures: int) -> float:
    return float(f"{value:.{figures - 1}e}")


@pytest.mark.parametrize("rtol, figures", [(1e-4, 4), (5e-4, 4), (1e-3, 4), (1e-3, 3),
                                           (5e-3, 3), (1e-6, 6), (1e-5, 6), (1e-2, 2)])
def test_number_tolerances_agree_with_rounding(rtol, figures):
    check = build("number", {"rtol": rtol})
    worst = 1.0 + 0.49999 * 10.0 ** (1 - figures)      # rounds down by almost half a unit
    passes = check(_rounded(worst, figures), worst).status == "passed"
    assert tolerance_admits_figures(check, figures) == passes


def test_the_lessons_four_figure_words_need_at_least_5e_4():
    assert rounding_error(4) == 5e-4
    assert not tolerance_admits_figures(build("number", {"rtol": 1e-4}), 4)
    assert tolerance_admits_figures(build("roots", {"rtol": 5e-4}), 4)
    assert not tolerance_admits_figures(build("polynomial", {"rtol": 5e-4}), 4)
    assert tolerance_admits_figures(build("angles", {"tol_deg": 0.05}), 4)
    assert not tolerance_admits_figures(build("angles", {"tol_deg": 0.01}), 4)
    assert tolerance_admits_figures(build("expression", {}), 1)


@pytest.mark.parametrize("figures", [0, -1, 2.5, True, "4"])
def test_figures_must_be_a_positive_whole_number(figures):
    with pytest.raises(ValueError, match="positive whole number"):
        tolerance_admits_figures(build("number", {}), figures)
