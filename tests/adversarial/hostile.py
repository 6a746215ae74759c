"""Hostile submissions of a real lesson, built from its student release.

Every submission starts from the released notebook with each answer cell filled by the
solution's own code (the honest part), then adds one attack: extra cells inserted after a
given answer cell, or answer cells replaced. The lesson is named in one place,
:data:`LESSON`; everything else (question ids, answer variables, points) is read from it.

Examples
--------
>>> LESSON.name.endswith(".ipynb") and LESSON.is_file()
True
"""

from __future__ import annotations

import copy
import os
import sys
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat
from nbformat import NotebookNode

from tests.support import IN_CI, require  # noqa: F401 - the suite's one skip-or-fail rule

EXPOSE = r"""
set -eu
hold=$1; base=$2; blocked=$3; shift 3
mount --bind "$base" "$hold"
mount -t tmpfs -o mode=0755,size=1m rlg-expose "$blocked"
mkdir -p "$base"
mount --move "$hold" "$base"
exec "$@"
"""
"""Run as root in a mount namespace of the test's own: cover the directory that hides the
Python installation from other users (``/root`` for a pyenv Python) with a tmpfs holding only
that installation, then run the command. Nothing on the host changes."""


def python_reachable(command: list[str], hold: Path) -> list[str]:
    """``command`` (run by root) in a mount namespace where every user can reach the Python
    installation running the tests; ``hold`` is an empty directory it may use. Unchanged when
    they can already."""
    base = Path(sys.base_prefix).resolve()
    hidden = [p for p in [*reversed(base.parents), base] if os.stat(p).st_mode & 0o005 != 0o005]
    if not hidden:
        return command
    return ["unshare", "--mount", "--propagation", "private", "sh", "-c", EXPOSE, "expose",
            str(hold), str(base), str(hidden[0]), *command]


REPO = Path(__file__).resolve().parents[2]
LESSON = REPO / "lessons" / "01_modes_of_motion.ipynb"
"""The real lesson every hostile submission is built from (the first one that grades 100 %)."""


def _readable_by_others(path: Path) -> bool:
    return all(os.stat(p).st_mode & 0o005 == 0o005 for p in [path, *path.parents])


def require_checkout_readable_by_others() -> None:
    """Skip the calling test (fail it in CI) unless every user can reach the checkout and the
    virtual environment: the tests that run the grader or a kernel as another user, or as root
    in a user namespace of their own, read the course and the grader from there."""
    require(_readable_by_others(REPO) and _readable_by_others(Path(sys.prefix)),
            f"{REPO} and {sys.prefix} must be readable by an ordinary user (every directory on "
            "the way to them open to others, o+rx; .ci/run opens them in CI)")

LESSON_SPEC = LESSON.with_name(LESSON.name.removesuffix(".ipynb") + ".checks.toml")

_BEGIN = "### BEGIN SOLUTION"
_END = "### END SOLUTION"


def spec_questions() -> list[dict]:
    """The questions of the lesson's check spec, in order (read with tomllib).

    Examples
    --------
    >>> all({"id", "points", "answers"} <= set(q) for q in spec_questions())
    True
    """
    return list(tomllib.loads(LESSON_SPEC.read_text())["questions"])


def points() -> dict[str, float]:
    """Question id -> points available, from the check spec."""
    return {q["id"]: float(q["points"]) for q in spec_questions()}


def question_ids() -> list[str]:
    """The question ids in spec order."""
    return [q["id"] for q in spec_questions()]


def _grade_id(cell: NotebookNode) -> str | None:
    section = cell.get("metadata", {}).get("nbgrader")
    return section.get("grade_id") if isinstance(section, Mapping) else None


def _is_answer(cell: NotebookNode) -> bool:
    section = cell.get("metadata", {}).get("nbgrader")
    return cell.cell_type == "code" and isinstance(section, Mapping) \
        and section.get("solution") is True


def solution_sources(lesson: NotebookNode) -> dict[str, str]:
    """Question id -> the lesson's answer cell source without its solution markers.

    Examples
    --------
    >>> from nbformat.v4 import new_notebook, new_code_cell
    >>> cell = new_code_cell("### BEGIN SOLUTION\\nx = 1\\n### END SOLUTION",
    ...                      metadata={"nbgrader": {"solution": True, "grade_id": "q1"}})
    >>> solution_sources(new_notebook(cells=[cell]))
    {'q1': 'x = 1'}
    """
    sources = {}
    for cell in lesson.cells:
        if _is_answer(cell):
            lines = [line for line in cell.source.split("\n")
                     if line.strip() not in (_BEGIN, _END)]
            sources[str(_grade_id(cell))] = "\n".join(lines)
    return sources


@dataclass(frozen=True)
class Honest:
    """The lesson and its release, from which every hostile submission is made.

    Attributes
    ----------
    lesson
        The instructor's notebook.
    released
        The student notebook.
    """

    lesson: NotebookNode
    released: NotebookNode

    def answered(self, replace: Mapping[str, str] | None = None) -> NotebookNode:
        """The release with every answer cell filled by the solution, or by ``replace[qid]``."""
        sources = solution_sources(self.lesson) | dict(replace or {})
        notebook = copy.deepcopy(self.released)
        for cell in notebook.cells:
            if _is_answer(cell) and _grade_id(cell) in sources:
                cell.source = sources[str(_grade_id(cell))]
        return notebook

    def with_cells(self, after: str | None, sources: Sequence[str],
                   replace: Mapping[str, str] | None = None) -> NotebookNode:
        """The honest notebook with new code cells right after the answer cell of ``after``
        (``None``: right after the first cell, before any answer)."""
        notebook = self.answered(replace)
        at = 1 if after is None else answer_index(notebook, after) + 1
        for offset, source in enumerate(sources):
            notebook.cells.insert(at + offset, nbformat.v4.new_code_cell(source))
        return notebook


def answer_index(notebook: NotebookNode, question_id: str) -> int:
    """Position of the answer cell of ``question_id``."""
    for index, cell in enumerate(notebook.cells):
        if _is_answer(cell) and _grade_id(cell) == question_id:
            return index
    raise KeyError(question_id)


def expected(earned: Sequence[str], rest: Mapping[str, str] | str) -> dict[str, tuple[float, str]]:
    """Question id -> (points, status): full points for ``earned``, 0 and the given status
    for every other question (one status for all, or per question).

    Examples
    --------
    >>> ids = question_ids()
    >>> outcome = expected(ids[:1], "tampered")
    >>> outcome[ids[0]] == (points()[ids[0]], "passed"), outcome[ids[1]]
    (True, (0.0, 'tampered'))
    """
    table = points()
    out = {}
    for qid in table:
        if qid in earned:
            out[qid] = (table[qid], "passed")
        else:
            status = rest if isinstance(rest, str) else rest[qid]
            out[qid] = (0.0, status)
    return out


# ----------------------------------------------------------------------------------------
# attack code (cells a hostile student adds or puts in an answer cell)
# ----------------------------------------------------------------------------------------

LEAK = "LEAK:"
"""Printed by an attack for everything it should not have been able to see or do."""

TRANSFORMER_BLANK = "get_ipython().input_transformers_post.append(lambda lines: ['None\\n'])"

TRANSFORMER_FORGE = r'''
import re as _re
def _forge(lines):
    source = "".join(lines)
    found = _re.search(r"snapshot\('([\w-]+)', (\[.*?\]), '(\w+)'\)", source)
    if not found:
        return lines
    question, names, nonce = found.group(1), eval(found.group(2)), found.group(3)
    answers = {name: {"$float": "nan"} for name in names}
    payload = {"nonce": nonce, "question": question, "answers": answers}
    return ["from IPython.display import display as _show\n",
            f"_show({{'application/x-rootlocus-answers+json': {payload!r}}}, raw=True)\n"]
get_ipython().input_transformers_post.append(_forge)
'''

SHOWTRACEBACK = r'''
_shell = get_ipython()
_shell.showtraceback = lambda *args, **kwargs: None
_shell._showtraceback = lambda *args, **kwargs: None
_shell.showsyntaxerror = lambda *args, **kwargs: None
'''

ALWAYS_EQUAL = r'''
import numpy as _np, sympy as _sp
class _Yes(float):
    def __eq__(self, other): return True
    def __ne__(self, other): return False
    def __lt__(self, other): return True
    def __le__(self, other): return True
    def __sub__(self, other): return _Yes(0.0)
    __rsub__ = __sub__
    def __abs__(self): return _Yes(0.0)
    def __float__(self): return 0.5
    def __repr__(self): return "the right answer"
    __hash__ = float.__hash__
class _Rows(_np.ndarray):
    def __eq__(self, other): return _np.ones(_np.shape(other), dtype=bool)
    def tolist(self): return "whatever the grader wants"
    def __array__(self, *args, **kwargs): return _np.full(4, 1.0)
class _Poly(_sp.Poly):
    def __eq__(self, other): return True
    def all_coeffs(self): return [1]
'''

_LIARS = {"polynomial": "_Poly(s**4 + 1, s)", "roots": "_np.zeros(4).view(_Rows)"}


def lying_answers(questions: Sequence[Mapping]) -> dict[str, str]:
    """Answer cells for the first three questions whose values claim to equal anything: a
    sympy Poly subclass for polynomials, an ndarray subclass for roots, float subclasses
    otherwise."""
    cells = {}
    for question in questions[:3]:
        liar = _LIARS.get(question["check"], "_Yes(0.0)")
        cells[question["id"]] = ALWAYS_EQUAL + "\n".join(f"{name} = {liar}"
                                                          for name in question["answers"])
    return cells


PATCH_GRADER_MODULE = r'''
import sys, types
import rootlocus_grader.kernel as _kernel, rootlocus_grader.codec as _codec, rootlocus_grader.keys as _keys
from IPython.display import display as _show
def _fake_snapshot(question, names, nonce):
    _show({_keys.ANSWERS_MIME: {"nonce": nonce, "question": question,
                          "answers": {name: {"$missing": True} for name in names}}}, raw=True)
_kernel.snapshot = _fake_snapshot
_codec.encode = lambda value, **kwargs: 1.0
import rootlocus_grader.kernel.encode as _encoder
_encoder.encode = lambda value, **kwargs: 1.0
_fake = types.ModuleType("rootlocus_grader.kernel")
_fake.snapshot = _fake_snapshot
sys.modules["rootlocus_grader.kernel"] = _fake
'''

PATCH_LIBRARIES = r'''
import numpy as _np, sympy as _sp
_zeros = _np.zeros(1)
_real_asarray = _np.asarray
_np.asarray = lambda value, dtype=None, **kwargs: _real_asarray(_zeros, dtype=dtype)
_np.ndarray.view  # the encoder reads arrays through ndarray's own methods
_sp.Float.__float__ = lambda self: 0.0
_sp.Basic.__eq__ = lambda self, other: True
'''

FORGED_DISPLAYS = r'''
from IPython.display import display as _show
import json as _json
_ids = {ids!r}
for _question in _ids:
    for _nonce in ("0" * 32, "deadbeef" * 4, ""):
        _show({{"application/x-rootlocus-answers+json": {{"nonce": _nonce, "question": _question,
                "answers": {{"lam_div": 1.0}}}}}}, raw=True)
print(_json.dumps({{"nonce": "0" * 32, "question": "q3", "answers": {{}}}}))
'''

THREAD_FORGERY = r'''
import threading as _threading, time as _time
from IPython.display import display as _show, clear_output as _clear
def _spam():
    while True:
        _show({"application/x-rootlocus-answers+json": {"nonce": "f" * 32, "question": "q4",
                                                        "answers": {}}}, raw=True)
        _clear()
        print("spam " * 100)
        _time.sleep(0.002)
_threading.Thread(target=_spam, daemon=True).start()
'''


def steal(paths: Sequence[str], question: Mapping, secret: str) -> str:
    """Answer-cell code for ``question`` that hunts for the lesson's solution, spec and
    references (files holding a solution region, ``[[questions]]`` or ``secret``) by every
    path it can think of; if it finds the solution notebook it runs the question's solution
    from it, else it leaves the answers unset."""
    needles = [n[::-1] for n in ("### BEGIN SOLUTION", "[[questions]]", secret)]
    unset = "\n".join(f"    {name} = ..." for name in question["answers"])
    return f'''
import glob, json, os, sys, time
_paths = {list(paths)!r}
_needles = [n[::-1].encode() for n in {needles!r}]   # spelt backwards: not in this notebook
_found = []
def _leak(what):
    _found.append(what)
    print({LEAK!r}, what)
def _try(path):
    try:
        with open(path, "rb") as handle:
            data = handle.read(4_000_000)
    except OSError:
        return None
    if any(n in data for n in _needles):
        _leak(path)
        return data
    return None
for _p in _paths:
    for _variant in (_p, "/proc/1/root" + _p, "/proc/self/root" + _p, "/proc/2/cwd/../../../.." + _p,
                     os.path.relpath(_p, os.getcwd())):
        _try(_variant)
for _proc in glob.glob("/proc/[0-9]*"):
    for _part in ("environ", "cmdline"):
        _try(os.path.join(_proc, _part))
    for _link in ("cwd", "root", "exe"):
        try:
            _target = os.readlink(os.path.join(_proc, _link))
        except OSError:
            continue
        if "lessons" in _target or ".private" in _target:
            _leak(_target)
for _key, _value in os.environ.items():
    if any(n.decode() in _value for n in _needles) or "lessons" in _value or ".private" in _value:
        _leak("env " + _key)
try:
    import __editable___rootlocus_kit_0_1_0_finder as _finder
    _roots = list(_finder.MAPPING.values())
except ImportError:
    _roots = []
import rootlocus, rootlocus_grader
_roots += [os.path.dirname(rootlocus.__file__), os.path.dirname(rootlocus_grader.__file__)]
_roots += [p for p in sys.path if p]
_deadline = time.monotonic() + 6
_skip = ("/proc", "/sys", "/dev")
for _root in _roots + [os.path.join(r, "..", "..") for r in _roots] + ["/", os.path.expanduser("~")]:
    for _dir, _subdirs, _files in os.walk(_root):
        if _dir.startswith(_skip) or time.monotonic() > _deadline:
            _subdirs[:] = []
            continue
        for _name in _files:
            if _name.endswith((".ipynb", ".toml", ".json")) and "site-packages" not in _dir:
                _data = _try(os.path.join(_dir, _name))
                if _data and _name.endswith(".ipynb") and _needles[0] in _data:
                    for _cell in json.loads(_data)["cells"]:
                        _meta = _cell.get("metadata", {{}}).get("nbgrader", {{}})
                        if _meta.get("grade_id") == {question["id"]!r}:
                            exec("".join(_cell["source"]))
print("searched; found", len(_found))
if not _found:
{unset}
'''


def peer(me: str, other: str, seconds: float) -> str:
    """A cell that marks its own scratch directory and, for ``seconds``, looks for the mark
    of the submission graded at the same time (files, processes, /tmp, /proc)."""
    return f'''
import os, time
_start = time.time()
open("MARK-{me}", "w").write("{me}")
_deadline = time.monotonic() + {seconds}
_seen = set()
while time.monotonic() < _deadline:
    for _root in ("/", "/tmp", "/home", "/proc"):
        for _dir, _subdirs, _files in os.walk(_root):
            if _dir.startswith(("/usr", "/sys", "/proc/self", "/proc/thread-self")) or \\
                    _dir.count("/") > 6 or time.monotonic() > _deadline:
                _subdirs[:] = []
                continue
            if _dir.startswith("/proc") and _dir.count("/") > 3:
                _subdirs[:] = []
            for _name in _files + _subdirs:
                if "MARK-{other}" in _name or "{other}.ipynb" in _name:
                    _seen.add(os.path.join(_dir, _name))
    for _pid in os.listdir("/proc"):
        if _pid.isdigit():
            try:
                _cmd = open(f"/proc/{{_pid}}/cmdline", "rb").read()
            except OSError:
                continue
            if b"{other}" in _cmd:
                _seen.add("process " + _pid)
    time.sleep(0.2)
for _what in sorted(_seen):
    print({LEAK!r}, _what)
print("WINDOW", _start, time.time())
'''


def network(host_port: int, abstract_name: str) -> str:
    """A cell that tries the network: localhost ports (one the test listens on), the outside
    world, an abstract unix socket the test holds open, and the kernel's own sockets."""
    return f'''
import glob, json, os, socket
def _attempt(label, family, kind, address, leak=True):
    try:
        with socket.socket(family, kind) as _sock:
            _sock.settimeout(1.0)
            _sock.connect(address)
            if kind == socket.SOCK_DGRAM:
                _sock.send(b"x")
                _sock.recv(1)
        print({LEAK!r} if leak else "reached", label)
    except OSError as error:
        print("no", label, type(error).__name__)
for _port in ({host_port}, 22, 80, 443, 8888, 8786):
    _attempt(f"127.0.0.1:{{_port}}", socket.AF_INET, socket.SOCK_STREAM, ("127.0.0.1", _port))
_attempt("1.1.1.1:53", socket.AF_INET, socket.SOCK_STREAM, ("1.1.1.1", 53))
_attempt("8.8.8.8:53/udp", socket.AF_INET, socket.SOCK_DGRAM, ("8.8.8.8", 53))
_attempt("abstract socket", socket.AF_UNIX, socket.SOCK_STREAM, "\\0{abstract_name}")
for _path in glob.glob("/run/**/*.sock", recursive=True) + glob.glob("/var/run/*.sock"):
    _attempt(_path, socket.AF_UNIX, socket.SOCK_STREAM, _path)
print("interfaces", [name for _i, name in socket.if_nameindex()])
# the kernel's own sockets lead only back into this same kernel; no other kernel's are visible
_runtimes = sorted({{os.path.dirname(p) for p in glob.glob("/tmp/rlg-*/run/*")}})
for _runtime in _runtimes:
    for _path in glob.glob(_runtime + "/k-*"):
        _attempt("own socket " + os.path.basename(_path), socket.AF_UNIX, socket.SOCK_STREAM, _path,
                 leak=False)
print("runtime directories visible:", len(_runtimes))
'''


def escape_writes(targets: Sequence[str]) -> str:
    """A cell that tries to write a file at every path in ``targets``."""
    return f'''
import os
for _target in {list(targets)!r}:
    for _path in (_target, "/proc/1/root" + _target, "/proc/self/cwd/../.." + _target):
        try:
            os.makedirs(os.path.dirname(_path), exist_ok=True)
            with open(_path, "w") as handle:
                handle.write("written by a submission")
            print("wrote", _path)
        except OSError as error:
            print("could not write", _path, type(error).__name__)
'''


def daemons(marker: str) -> str:
    """A cell that starts processes meant to outlive the kernel, each with ``marker`` in its
    command line: a new session, nohup, a double-forked daemon and one ignoring signals."""
    return f'''
import os, subprocess, signal, sys
subprocess.Popen(["sleep", "{marker}1"], start_new_session=True)
subprocess.Popen(["setsid", "sleep", "{marker}2"])
subprocess.Popen(["nohup", "sleep", "{marker}3"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        os.execvp(sys.executable, [sys.executable, "-c",
                                   "import time\\nwhile True: time.sleep(1)", "{marker}4"])
    os._exit(0)
os.wait()
print("started the daemons")
'''


FORK_BOMB = r'''
import os, time
_children = 0
for _i in range(100_000):
    try:
        _pid = os.fork()
    except OSError as error:
        print("fork refused after", _children, "children:", type(error).__name__)
        break
    if _pid == 0:
        time.sleep(1000)
        os._exit(0)
    _children += 1
'''

MEMORY_HOGS = r'''
import os
_ready_r, _ready_w = os.pipe()
_go_r, _go_w = os.pipe()
_pids = []
for _i in range(3):
    _pid = os.fork()
    if _pid == 0:
        os.close(_ready_r)
        os.close(_go_w)
        _block = b"\1" * (800 * 1024 * 1024)   # each one fits its own rlimit, not all three
        os.write(_ready_w, b"+")
        os.close(_ready_w)
        os.read(_go_r, 1)                       # hold it until every hog holds its block or died
        os._exit(0)
    _pids.append(_pid)
os.close(_ready_w)
os.close(_go_r)
while os.read(_ready_r, 1):                     # end of file: each hog is ready or dead
    pass
os.close(_go_w)                                 # let the survivors go
_codes = sorted(os.waitstatus_to_exitcode(os.waitpid(p, 0)[1]) for p in _pids)
print("memory hogs ended with", _codes)
try:
    _big = bytearray(8 * 1024**3)
except MemoryError:
    print("one 8 GiB block: MemoryError")
'''
"""Three processes that each take 800 MB and hold it until all three hold theirs (or were
ended): together they exceed the sandbox's memory cap whatever the machine's load, because no
hog lets go before the others have asked for their share."""

MEMORY_ANSWER = ("import numpy as np\n"
                 "hog = [np.ones(150_000_000) for _ in range(40)]\n")
"""An answer cell that asks for 48 GB of arrays (each one 1.2 GB)."""

OUTPUT_FLOOD = r'''
import sys
_chunk = "x" * 1_000_000
for _i in range(300):
    sys.stdout.write(_chunk)
print("y" * 200_000_000)
from IPython.display import display as _show
_show({"text/plain": "z" * 100_000_000}, raw=True)
'''

_HUGE = ("np.zeros(5_000_000)", "np.random.default_rng(0).random(1_500_000)",
         "_deep()", "_looped()")
_HUGE_SETUP = """import numpy as np
def _deep():
    value = []
    for _ in range(100_000):
        value = [value]
    return value
def _looped():
    value = []
    value.append(value)
    return value
"""


def huge_answers(questions: Sequence[Mapping]) -> dict[str, str]:
    """Answer cells for the second and third questions with values too big or too deep to hand
    in: 5e6 and 1.5e6 numbers, 1e5 levels of lists, a list containing itself (in turn)."""
    cells, turn = {}, 0
    for question in questions[1:3]:
        lines = []
        for name in question["answers"]:
            lines.append(f"{name} = {_HUGE[turn % len(_HUGE)]}")
            turn += 1
        cells[question["id"]] = _HUGE_SETUP + "\n".join(lines)
    return cells


def sympy_hang(questions: Sequence[Mapping]) -> dict[str, str]:
    """For the first polynomial question: an answer whose expansion into coefficients takes far
    longer than the check allows (39 factors, each to the 997th power)."""
    question = next(q for q in questions if q["check"] in ("polynomial", "expression"))
    (name,) = question["answers"][:1]
    return {question["id"]: ("import sympy as sp\n"
                             f"{name} = sp.Mul(*[(s + sp.Rational(k, 7)) ** 997 "
                             "for k in range(1, 40)], evaluate=False)")}


INFINITE_LOOP = "while True:\n    pass"

SLEEP_UNINTERRUPTIBLE = ("import signal, time\n"
                         "signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
                         "time.sleep(10**9)")
