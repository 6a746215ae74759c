"""A class built from lesson 1 for measuring the similarity report: honest students and copiers.

Each question of lesson 1 has four correct solutions written independently of each other
(different methods: eigenvalues, polynomial roots, exact sympy, closed forms). An honest student
takes one of them per question; honest students are drawn so that any two share the written
solution of at most ``MAX_SHARED`` questions (students do converge on the same method now and
then). A copier takes another student's answer cells, renames the helper variables (the graded
answer variables must keep their names), reorders the statements that do not depend on each
other, adds comments, and for a partial copy writes some questions from another solution.
"""

from __future__ import annotations

import ast
import copy
import io
import keyword
import random
import tokenize
from dataclasses import dataclass
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[2]
LESSON = ROOT / "lessons" / "01_modes_of_motion.ipynb"
QUESTIONS = ("q1", "q2", "q3", "q4", "q5", "q6", "q7")
ANSWERS = {
    "q1": ("delta_lon",), "q2": ("lon_roots",), "q3": ("lam_div", "tau_conv", "t_double"),
    "q4": ("omega_ph", "zeta_ph", "period_ph"), "q5": ("omega_sp", "zeta_sp", "omega_d_sp"),
    "q6": ("d_gamma_ph",), "q7": ("A_gamma", "t_1deg"),
}
MAX_SHARED = 2

SOLUTIONS: dict[str, tuple[str, ...]] = {
    "q1": (
        "delta_lon = rl.characteristic_polynomial(F_num)",
        "delta_lon = sp.Poly((s * sp.eye(4) - F_num).det(), s)",
        "coefficients = np.poly(F_arr)\ndelta_lon = [float(c) for c in coefficients]",
        "delta_lon = F_num.charpoly(s).as_expr()",
    ),
    "q2": (
        "lon_roots = np.linalg.eigvals(F_arr)",
        "lon_roots = np.roots([float(c) for c in rl.characteristic_polynomial(F_num).all_coeffs()])",
        "values, _ = np.linalg.eig(F_arr)\nlon_roots = list(values)",
        "lon_roots = [complex(r) for r in sp.Poly(F_num.charpoly(s).as_expr(), s).nroots()]",
    ),
    "q3": (
        """unstable = dict(condition)
unstable[M_alpha] = sp.Rational(5, 2)
F_unstable = np.array(rl.short_period_matrix().subs(unstable).evalf().tolist(), dtype=float)
found = rl.modes(list(np.linalg.eigvals(F_unstable)))
divergent = next(mode for mode in found if mode.real_part > 0)
convergent = next(mode for mode in found if mode.real_part < 0)
lam_div = divergent.real_part
tau_conv = convergent.time_constant
t_double = divergent.time_to_double""",
        """Mq = float(condition[M_q])
La_V = float(condition[L_alpha] / condition[V_N])
b = La_V - Mq
c = -(2.5 + Mq * La_V)
disc = np.sqrt(b**2 - 4 * c)
lam_div = (-b + disc) / 2
lam_conv = (-b - disc) / 2
tau_conv = -1 / lam_conv
t_double = np.log(2) / lam_div""",
        """F_changed = rl.short_period_matrix().subs({**condition, M_alpha: sp.Rational(5, 2)})
eigs = sorted(float(e) for e in F_changed.eigenvals())
lam_div = eigs[1]
tau_conv = -1.0 / eigs[0]
t_double = float(sp.log(2)) / lam_div""",
        """import math
values = dict(condition)
values[M_alpha] = 2.5
quad = rl.short_period_polynomial().as_expr().subs(values)
r = np.sort(np.roots([float(k) for k in sp.Poly(quad, s).all_coeffs()]).real)
tau_conv, lam_div = -1 / r[0], r[-1]
t_double = math.log(2.0) / lam_div""",
    ),
    "q4": (
        """aft_cg = dict(condition)
aft_cg[M_alpha] = sp.Integer(-4)
aft_modes = rl.longitudinal_modes(rl.characteristic_polynomial(F_sym.subs(aft_cg)))
omega_ph = aft_modes.phugoid.natural_frequency
zeta_ph = aft_modes.phugoid.damping_ratio
period_ph = aft_modes.phugoid.period""",
        """cond_aft = {**condition, M_alpha: -4}
A_aft = np.array(F_sym.subs(cond_aft).evalf().tolist(), dtype=float)
ev = np.linalg.eigvals(A_aft)
ph = min((e for e in ev if e.imag > 0), key=abs)
omega_ph = abs(ph)
zeta_ph = -ph.real / abs(ph)
period_ph = 2 * np.pi / ph.imag""",
        """changed = dict(condition)
changed[M_alpha] = -4
slow_q, _ = rl.factor_quartic(rl.characteristic_polynomial(F_sym.subs(changed)))
w, z = rl.second_order_parameters(slow_q)
omega_ph = float(w)
zeta_ph = float(z)
period_ph = 2 * np.pi / (omega_ph * np.sqrt(1 - zeta_ph**2))""",
        """quartic = rl.characteristic_polynomial(F_sym.subs(M_alpha, -4).subs(condition))
coeffs = np.array(quartic.all_coeffs(), dtype=float)
roots = np.roots(coeffs)
slow = roots[np.argsort(np.abs(roots))][:2]
mu, nu = slow[0].real, abs(slow[0].imag)
omega_ph = np.hypot(mu, nu)
zeta_ph = -mu / omega_ph
period_ph = 2 * np.pi / nu""",
    ),
    "q5": (
        """aft_cg = dict(condition)
aft_cg[M_alpha] = sp.Integer(-4)
aft_sp = rl.longitudinal_modes(rl.characteristic_polynomial(F_sym.subs(aft_cg))).short_period
omega_sp = aft_sp.natural_frequency
zeta_sp = aft_sp.damping_ratio
omega_d_sp = aft_sp.damped_frequency""",
        """F_aft = np.array(F_sym.subs({**condition, M_alpha: -4}).evalf().tolist(), dtype=float)
fast = rl.modes(list(np.linalg.eigvals(F_aft)))[-1]
omega_sp, zeta_sp, omega_d_sp = fast.natural_frequency, fast.damping_ratio, fast.damped_frequency""",
        """_, fast_q = rl.factor_quartic(rl.characteristic_polynomial(F_sym.subs(M_alpha, -4).subs(condition)))
one, b1, b0 = (float(c) for c in fast_q.all_coeffs())
omega_sp = b0 ** 0.5
zeta_sp = b1 / (2 * omega_sp)
omega_d_sp = omega_sp * (1 - zeta_sp ** 2) ** 0.5""",
        """new_condition = condition.copy()
new_condition[M_alpha] = -4
poly = rl.characteristic_polynomial(F_sym.subs(new_condition))
top = max(np.roots([float(c) for c in poly.all_coeffs()]), key=lambda r: (abs(r), r.imag))
omega_sp = abs(top)
zeta_sp = -top.real / omega_sp
omega_d_sp = abs(top.imag)""",
    ),
    "q6": (
        """x0_speed = np.array([10.0, 0.0, 0.0, 0.0])
lam, vectors = np.linalg.eig(F_arr)
res = vectors * (np.linalg.inv(vectors) @ x0_speed)
j_ph = int(np.argmin(np.where(lam.imag > 0, np.abs(lam), np.inf)))
d_gamma_ph = complex(res[1, j_ph])""",
        """w, V = np.linalg.eig(F_arr)
coeffs = np.linalg.solve(V, [10.0, 0.0, 0.0, 0.0])
upper_slow = [i for i in range(4) if w[i].imag > 0 and abs(w[i]) < 1]
k = upper_slow[0]
d_gamma_ph = complex(V[1, k] * coeffs[k])""",
        """x_start = sp.Matrix([10, 0, 0, 0])
delta = rl.characteristic_polynomial(F_num)
adj_col = ((s * sp.eye(4) - F_num).adjugate() * x_start)[1]
roots_all = np.roots(np.array(delta.all_coeffs(), dtype=float))
p = min([r for r in roots_all if r.imag > 0], key=abs)
d_gamma_ph = complex(sp.lambdify(s, adj_col)(p) / sp.lambdify(s, delta.diff(s).as_expr())(p))""",
        """evals, right = np.linalg.eig(F_arr)
left = np.linalg.inv(right)
order = np.argsort(np.abs(evals))
j = next(i for i in order if evals[i].imag > 0)
d_gamma_ph = complex(right[1, j] * (left[j] @ np.array([10.0, 0, 0, 0])))""",
    ),
    "q7": (
        """x0_speed = np.array([10.0, 0.0, 0.0, 0.0])
lam, vectors = np.linalg.eig(F_arr)
res = vectors * (np.linalg.inv(vectors) @ x0_speed)
j_ph = int(np.argmin(np.where(lam.imag > 0, np.abs(lam), np.inf)))
A_gamma = 2 * abs(res[1, j_ph])
t_1deg = np.log(A_gamma / np.deg2rad(1.0)) / -lam[j_ph].real""",
        """vals, vecs = np.linalg.eig(F_arr)
weights = np.linalg.solve(vecs, np.array([10.0, 0.0, 0.0, 0.0]))
i_ph = min((i for i in range(len(vals)) if vals[i].imag > 0), key=lambda i: abs(vals[i]))
A_gamma = 2.0 * np.abs(vecs[1, i_ph] * weights[i_ph])
decay = -vals[i_ph].real
t_1deg = np.log(A_gamma * 180.0 / np.pi) / decay""",
        """import math
lam_slow = [r for r in np.linalg.eigvals(F_arr) if r.imag > 0]
lam_slow.sort(key=abs)
A_gamma = 2 * abs(d_gamma_ph)
t_1deg = math.log(A_gamma / math.radians(1)) / (-lam_slow[0].real)""",
        """phugoid_root = rl.longitudinal_modes(rl.characteristic_polynomial(F_num)).phugoid.roots[0]
A_gamma = 2 * abs(d_gamma_ph)
t_1deg = float(sp.log(A_gamma * 180 / sp.pi) / -phugoid_root.real)""",
    ),
}


@dataclass(frozen=True)
class ClassMember:
    """One submission of the generated class: who wrote it, from which solutions, copied from whom."""

    name: str
    cells: dict[str, str]
    copied_from: str | None
    copied_questions: tuple[str, ...]


def honest_choices(count: int, seed: int) -> list[dict[str, int]]:
    """Solution indices per question for ``count`` honest students, any two sharing at most
    MAX_SHARED questions."""
    rng = random.Random(seed)
    chosen: list[dict[str, int]] = []
    for _ in range(200_000):
        if len(chosen) == count:
            return chosen
        candidate = {q: rng.randrange(len(SOLUTIONS[q])) for q in QUESTIONS}
        if all(sum(candidate[q] == other[q] for q in QUESTIONS) <= MAX_SHARED for other in chosen):
            chosen.append(candidate)
    raise ValueError(f"no {count} students share at most {MAX_SHARED} solutions pairwise; "
                     "ask for fewer")


def rename_helpers(source: str, rng: random.Random, keep: set[str]) -> str:
    """Rename the names a cell assigns (except ``keep``) to fresh ones, everywhere in the cell."""
    tree = ast.parse(source)
    assigned = {node.id for node in ast.walk(tree)
                if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store)}
    assigned |= {arg.arg for node in ast.walk(tree) if isinstance(node, ast.Lambda)
                 for arg in node.args.args}
    mapping = {name: f"{rng.choice(['my', 'tmp', 'the', 'new'])}_{name.lower()}_{rng.randrange(10, 99)}"
               for name in sorted(assigned - keep) if not keyword.iskeyword(name)}
    tokens = []
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type == tokenize.NAME and token.string in mapping:
            token = token._replace(string=mapping[token.string])
        tokens.append(token)
    return tokenize.untokenize(tokens)


def reorder_statements(source: str, rng: random.Random) -> str:
    """The cell's top-level statements in a random order that keeps every dependency.

    A statement writes the names it assigns, the objects whose items or attributes it assigns,
    and (a bare call such as ``x.sort()``) everything it touches; two statements keep their
    order when one writes a name the other reads or writes.
    """
    tree = ast.parse(source)
    lines = source.split("\n")
    statements = []
    for node in tree.body:
        text = "\n".join(lines[node.lineno - 1:node.end_lineno])
        names = {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
        writes = {n.id for n in ast.walk(node) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
        writes |= {alias.asname or alias.name.split(".")[0] for n in ast.walk(node)
                   if isinstance(n, (ast.Import, ast.ImportFrom)) for alias in n.names}
        for target in getattr(node, "targets", []):
            writes |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
        if isinstance(node, ast.Expr):
            writes |= names
        statements.append((text, names | writes, writes))
    remaining = list(range(len(statements)))
    done: list[int] = []
    while remaining:
        ready = [i for i in remaining
                 if all(j in done for j in range(i)
                        if statements[j][2] & statements[i][1] or statements[i][2] & statements[j][1])]
        pick = rng.choice(ready)
        remaining.remove(pick)
        done.append(pick)
    return "\n".join(statements[i][0] for i in done)


def disguise(source: str, answers: tuple[str, ...], rng: random.Random) -> str:
    """A copier's version of a cell: helpers renamed, statements reordered, a comment added."""
    renamed = rename_helpers(source, rng, set(answers))
    reordered = reorder_statements(renamed, rng)
    return f"# {rng.choice(['my work', 'solution', 'here we go', 'compute it'])}\n" + reordered


def build_class(honest: int = 10, seed: int = 2026) -> list[ClassMember]:
    """Honest students, full copies of some of them (disguised) and partial copies.

    A copier's own questions are drawn so that the copier shares the written solution of at
    most MAX_SHARED questions with every member it did not copy from (copied questions count
    with the solution they were copied from).
    """
    rng = random.Random(seed)
    plans = [(0, QUESTIONS), (1, QUESTIONS), (2, QUESTIONS), (2, QUESTIONS),
             (3, ("q3", "q4", "q5", "q6", "q7")), (4, ("q2", "q4", "q5", "q6")),
             (5, ("q4", "q6", "q7"))]
    choices = honest_choices(honest, seed)
    members = [ClassMember(f"honest{i:02d}", {q: SOLUTIONS[q][c[q]] for q in QUESTIONS}, None, ())
               for i, c in enumerate(choices)]
    sources: list[str | None] = [None] * honest
    for number, (source, questions) in enumerate(plans):
        original = members[source]
        for _ in range(100_000):
            own = {q: choices[source][q] if q in questions else rng.randrange(len(SOLUTIONS[q]))
                   for q in QUESTIONS}
            related = {original.name} | {members[i].name for i, s in enumerate(sources)
                                         if s == original.name}
            if all(sum(own[q] == other[q] for q in QUESTIONS) <= MAX_SHARED
                   for other, member in zip(choices, members) if member.name not in related):
                break
        else:
            raise ValueError("no own solutions keep the copier apart from the rest of the class")
        cells = {q: disguise(original.cells[q], ANSWERS[q], rng) if q in questions
                 else SOLUTIONS[q][own[q]] for q in QUESTIONS}
        members.append(ClassMember(f"copier{number:02d}", cells, original.name, tuple(questions)))
        choices.append(own)
        sources.append(original.name)
    return members


def copied_pairs(members: list[ClassMember]) -> dict[frozenset[str], int]:
    """Pairs that share copied code -> how many questions they share through copying."""
    pairs: dict[frozenset[str], int] = {}
    copiers = [m for m in members if m.copied_from]
    for member in copiers:
        pairs[frozenset((member.name, member.copied_from))] = len(member.copied_questions)
    for a in copiers:
        for b in copiers:
            if a.name < b.name and a.copied_from == b.copied_from:
                shared = len(set(a.copied_questions) & set(b.copied_questions))
                pairs[frozenset((a.name, b.name))] = shared
    return pairs


def released_lesson() -> nbformat.NotebookNode:
    """The released student notebook of lesson 1 (solutions stripped)."""
    from rootlocus_grader.author.release import release_notebook
    return release_notebook(nbformat.read(LESSON, as_version=4), ANSWERS, {},
                            name=LESSON.stem, title="Modes of motion")


def submission(released: nbformat.NotebookNode, cells: dict[str, str]) -> nbformat.NotebookNode:
    """The released notebook with each answer cell's stubs replaced by the given code."""
    from rootlocus_grader.prepare.sanitize import is_answer, nbgrader
    notebook = copy.deepcopy(released)
    for cell in notebook.cells:
        grade_id = nbgrader(cell).get("grade_id")
        if is_answer(cell) and grade_id in cells:
            cell.source = cells[grade_id]
    return notebook


def write_class(members: list[ClassMember], folder: Path) -> None:
    """One notebook per member, ``NAME.ipynb``, in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    released = released_lesson()
    for member in members:
        nbformat.write(submission(released, member.cells), folder / f"{member.name}.ipynb")
