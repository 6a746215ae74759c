"""The kernel side: snapshot publishes one decodable message; the self-check speaks of form only."""

from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
import sympy

from rootlocus_grader import kernel
from rootlocus_grader.keys import ANSWERS_MIME
from rootlocus_grader.codec import MISSING, Unsupported, decode
from rootlocus_grader.errors import NotInKernelError


class FakeDisplay:
    def __init__(self) -> None:
        self.messages: list[dict] = []

    def publish(self, data, metadata=None, **kwargs):
        self.messages.append({"data": data, "metadata": metadata})


@pytest.fixture
def shell(monkeypatch):
    import IPython

    fake = SimpleNamespace(user_ns={}, display_pub=FakeDisplay())
    monkeypatch.setattr(IPython, "get_ipython", lambda: fake)
    return fake


class Explodes:
    def __repr__(self):
        raise RuntimeError("no")

    @property
    def __class__(self):
        raise RuntimeError("no")


def test_snapshot_publishes_one_message_with_only_the_mime_key(shell):
    s = sympy.Symbol("s")
    shell.user_ns.update(omega=0.124, poles=np.array([-1 + 2j, -1 - 2j]), den=s**2 + 2 * s + 5,
                         stub=..., weird=Explodes(), hidden="not asked for")
    assert kernel.snapshot("q1", ["omega", "poles", "den", "stub", "absent", "weird"], "n-123") \
        is None
    (message,) = shell.display_pub.messages
    assert list(message["data"]) == [ANSWERS_MIME]
    body = json.loads(json.dumps(message["data"][ANSWERS_MIME], allow_nan=False))
    assert body["nonce"] == "n-123" and body["question"] == "q1"
    answers = {name: decode(value) for name, value in body["answers"].items()}
    assert answers["omega"] == 0.124
    np.testing.assert_array_equal(answers["poles"], [-1 + 2j, -1 - 2j])
    assert answers["den"] == s**2 + 2 * s + 5
    assert answers["stub"] is MISSING and answers["absent"] is MISSING
    assert isinstance(answers["weird"], Unsupported)
    assert "hidden" not in answers


def test_snapshot_outside_a_kernel_raises(monkeypatch):
    import IPython

    monkeypatch.setattr(IPython, "get_ipython", lambda: None)
    with pytest.raises(NotInKernelError, match="inside a Jupyter"):
        kernel.snapshot("q1", ["x"], "n")


def test_kernel_module_imports_only_the_standard_library():
    code = ("import sys, rootlocus_grader.kernel; "
            "print(sorted(m for m in ('numpy', 'sympy', 'matplotlib', 'IPython', 'scipy') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


# -- the self-check ---------------------------------------------------------------------------

FORMS = {
    "q1": {"omega_ph": {"kind": "number"}, "zeta_ph": {"kind": "number"}},
    "q2": {"poles": {"kind": "roots", "count": 4, "complex": True}},
    "q3": {"den": {"kind": "polynomial", "degree": 4}},
    "q4": {"gains": {"kind": "gains"}, "roots": {"kind": "locus_roots", "columns": 4}},
    "q5": {"fig": {"kind": "figure"}},
    "q6": {"expr": {"kind": "expression", "symbols": ["s", "M_q"]}},
    "q7": {"segments": {"kind": "intervals", "count": 2}},
    "q8": {"z": {"kind": "complex"}},
}
POLES = list(np.roots([1.0, 2.57, 9.68, 0.202, 0.145]))


@pytest.fixture
def forms():
    kernel.register_forms(FORMS)
    yield
    kernel.register_forms({})


@pytest.mark.parametrize("question, value, words", [
    ("q1", 0.124, "looks right (a single real number)"),
    ("q1", [0.124], "not yet: a list of 1 item was given"),
    ("q1", 1 + 2j, "not yet: a complex number"),
    ("q1", ..., "not yet: no answer yet"),
    ("q1", {1, 2}, "cannot read a value of type builtins.set"),
    ("q2", POLES, "looks right (4 roots, in conjugate pairs)"),
    ("q2", np.array(POLES), "looks right (4 roots"),
    ("q2", POLES[:3], "3 roots given; the answer has 4"),
    ("q2", [POLES[0], POLES[0], POLES[2], POLES[3]], "conjugate pairs"),
    ("q3", [1, 2.57, 9.68, 0.202, 0.145], "polynomial of degree 4"),
    ("q3", [1, 2.57, 9.68], "degree 2 was given; the answer has degree 4"),
    ("q4", np.logspace(-3, 3, 50), "q4 (as gains): the form looks right (50 gains)"),
    ("q5", "figure", "not yet: a string was given"),
    ("q6", sympy.Symbol("s") + sympy.Symbol("Mq"), "uses Mq"),
    ("q6", sympy.Symbol("s") * sympy.Symbol("M_q"), "looks right (a sympy expression)"),
    ("q7", [[-np.inf, -2.55], [-0.21, 0.0]], "looks right (2 segments)"),
    ("q7", [-0.21, 0.0], "1 segments given"),
    ("q8", -1 + 2j, "looks right"),
    ("q9", 1, "there is no question 'q9'; the questions are q1, q2"),
])
def test_check_reports_the_form(forms, capsys, question, value, words):
    kernel.check(question, value)
    out = capsys.readouterr().out
    assert words.replace("; the questions", " in this notebook; the questions") in out \
        if question == "q9" else words in out
    assert out.count("\n") == 1


def test_check_never_reveals_values(forms, capsys):
    kernel.check("q2", [1.0, 2.0, 3.0, 4.0])
    out = capsys.readouterr().out
    assert "looks right" in out
    assert not any(f"{p.real:.3f}" in out for p in POLES)


def test_check_of_locus_roots_array(forms, capsys):
    roots = np.array([np.roots([1, 2.57, 9.68, 0.202, k]) for k in np.logspace(-3, 3, 20)])
    kernel.check("q4", roots)
    assert "20 rows of 4 roots" in capsys.readouterr().out
    kernel.check("q4", roots[:, :3])
    assert "give one row of 4 roots per gain" in capsys.readouterr().out


def test_check_of_a_figure(forms, capsys):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    try:
        kernel.check("q5", fig)
        assert "no plotted lines" in capsys.readouterr().out
        ax.plot([0.0, -1.0], [0.0, 1.0])
        kernel.check("q5", fig)
        assert "looks right (a figure with 1 plotted line(s))" in capsys.readouterr().out
    finally:
        plt.close(fig)


def test_check_without_forms_says_to_run_the_setup_cell(capsys):
    kernel.register_forms({})
    kernel.check("q1", 1.0)
    assert "run the notebook's setup cell" in capsys.readouterr().out


def test_check_works_in_plain_python():
    code = ("from rootlocus_grader import check\n"
            "from rootlocus_grader.kernel import register_forms\n"
            "register_forms({'q1': {'x': {'kind': 'number'}}})\n"
            "check('q1', 2.5)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("q1: the form looks right")


# -- in a real kernel -------------------------------------------------------------------------

@pytest.mark.kernel
def test_snapshot_in_a_real_kernel_is_decodable():
    import nbformat
    from nbclient import NotebookClient

    cells = [
        nbformat.v4.new_code_cell("import numpy as np, sympy\n"
                                  "s = sympy.Symbol('s')\n"
                                  "poles = np.roots([1.0, 2.57, 9.68, 0.202, 0.145])\n"
                                  "den = sympy.Poly(s**2 + 2*s + 5, s)\n"
                                  "class Liar(float):\n"
                                  "    def __repr__(self): return '0.0'\n"
                                  "omega = Liar(0.124)\n"
                                  "zeta = ...\n"),
        nbformat.v4.new_code_cell("from rootlocus_grader.kernel import snapshot\n"
                                  "snapshot('q1', ['poles', 'den', 'omega', 'zeta'], 'n0nce')"),
    ]
    notebook = nbformat.v4.new_notebook(cells=cells)
    NotebookClient(notebook, timeout=60, kernel_name="python3").execute()
    outputs = notebook.cells[1].outputs
    assert [o["output_type"] for o in outputs] == ["display_data"]
    assert list(outputs[0]["data"]) == [ANSWERS_MIME]
    body = outputs[0]["data"][ANSWERS_MIME]
    assert body["nonce"] == "n0nce" and body["question"] == "q1"
    answers = {name: decode(value) for name, value in body["answers"].items()}
    np.testing.assert_allclose(np.sort_complex(answers["poles"]),
                               np.sort_complex(np.roots([1.0, 2.57, 9.68, 0.202, 0.145])))
    assert answers["den"] == sympy.Poly(sympy.Symbol("s")**2 + 2 * sympy.Symbol("s") + 5)
    assert answers["omega"] == 0.124
    assert answers["zeta"] is MISSING
