"""The library's demo: derive Delta_Lon(s), apply Evans' rules to the lecture's quartic, draw both loci.

Run it as ``python -m rootlocus.demo [--out DIR]`` (``python3 kit.py demo`` does, then grades the
demo class). It prints

1. Delta_Lon(s) = det(sI - F) derived from the stability derivatives, coefficient by coefficient;
2. the modes of the lecture's example quartic (phugoid and short period);
3. Evans' rules for k = a0 and for k = a1 of that quartic, for k > 0 and k < 0;

and writes ``DIR/locus_k_a0.png`` and ``DIR/locus_k_a1.png`` (both signs on each).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import sympy

from .aircraft import characteristic_polynomial, example_quartic, longitudinal_matrix
from .evans import evans_rules
from .modes import longitudinal_modes
from .openloop import OpenLoop
from .plot import root_locus_plot
from .split import split
from .symbols import s

#: The generic quartic's coefficients, as symbols to split on.
a0, a1, a2, a3 = sympy.symbols("a0 a1 a2 a3")


def lecture_loops() -> dict[str, OpenLoop]:
    """The open loops of k = a0 and k = a1, split from the generic quartic and filled in with the lecture's numbers.

    Examples
    --------
    >>> loops = lecture_loops()
    >>> loops["a1"].num.as_expr(), loops["a1"].den.as_expr()
    (s, s**4 + 257*s**3/100 + 242*s**2/25 + 29/200)
    """
    generic = sympy.Poly(s**4 + a3 * s**3 + a2 * s**2 + a1 * s + a0, s)
    numbers = dict(zip((a3, a2, a1, a0), example_quartic().all_coeffs()[1:]))
    loops = {}
    for name, parameter in (("a0", a0), ("a1", a1)):
        d, n = split(generic, parameter)
        loops[name] = OpenLoop(num=n.as_expr().subs(numbers), den=d.as_expr().subs(numbers))
    return loops


def _print_delta_lon() -> None:
    delta = characteristic_polynomial(longitudinal_matrix())
    print("Delta_Lon(s) = det(sI - F), derived from the stability derivatives (L_q = D_q = 0, level flight):")
    for power, coefficient in zip(range(delta.degree(), -1, -1), delta.all_coeffs()):
        print(f"  s^{power}: {sympy.expand(coefficient)}")
    print("  (the s^2 coefficient carries -M_alpha: the lecture's first printing, +M_alpha, is a misprint)")


def _print_modes() -> None:
    quartic = example_quartic()
    found = longitudinal_modes(quartic)
    print(f"\nThe lecture's example quartic: {quartic.as_expr()}")
    for name, mode in (("phugoid", found.phugoid), ("short period", found.short_period)):
        print(f"  {name:>12}: omega_n = {mode.natural_frequency:.4g} rad/s, zeta = {mode.damping_ratio:.4g},"
              f" period = {mode.period:.3g} s")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the demo; returns the process exit status."""
    parser = argparse.ArgumentParser(prog="python -m rootlocus.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out"), help="folder for the figures (default: out)")
    args = parser.parse_args(argv)

    _print_delta_lon()
    _print_modes()
    args.out.mkdir(parents=True, exist_ok=True)
    for name, loop in lecture_loops().items():
        print(f"\nEvans' rules for k = {name}:")
        print(evans_rules(loop).summary())
        handle = root_locus_plot(loop, title=f"Root locus of the lecture's quartic for k = {name}")
        path = args.out / f"locus_k_{name}.png"
        handle.figure.savefig(path, dpi=120)
        print(f"  figure: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
