"""The sandbox of one student kernel: what it sees, its limits, and the bubblewrap command.

:func:`sandbox_mounts` describes the sandbox's file system view step by step; the fresh-kernel
backend renders it as a ``bwrap`` command line (:func:`bwrap_command`), the fork server's
children build it themselves (:mod:`rootlocus_grader.sandbox.jail`). A sandboxed kernel sees:

- a read-only view of the system (``/usr`` and the ``/bin``, ``/lib*``, ``/sbin`` links or
  directories, a few files of ``/etc``), of the Python installation and virtual environment
  running the grader, and of the kit's two import packages at their real paths;
- a home directory (its cwd) that is a private tmpfs of :data:`HOME_BYTES`, holding the
  submission notebook bound read-only from the host; everything the kernel writes there
  lives in memory, charged to the submission's memory cgroup, and is gone with the sandbox;
- a private runtime directory (a bind of a host directory, at the same path) holding the
  connection file and the IPC sockets through which the grader talks to it (it has no
  network at all: ``--unshare-all``); it is made read-only (:func:`sealed_paths`) once the
  kernel has bound its sockets, before any student code runs;
- a fresh ``/tmp`` (a tmpfs of :data:`TMP_BYTES`, mounted before anything under ``/tmp`` is
  bound) and a fresh ``/dev/shm`` (a tmpfs of :data:`SHM_BYTES`);
- nothing else writable: the root and ``/dev`` are read-only under bubblewrap, and in the
  fork backend the root is read-only and ``/dev`` a tmpfs of :data:`DEV_BYTES`.

Every place a submission can write is so a tmpfs with a size cap, which holds with or without
a memory cgroup: at most ``HOME_BYTES + TMP_BYTES + SHM_BYTES`` of files per submission.

So nothing a submission writes reaches the host's disk: even the kernel's own standard output
and error go down a pipe of which the grader keeps only the tail
(:class:`rootlocus_grader.execute.notebook.KernelLog`). With ``--sandbox none`` there is no sandbox
and none of this holds: the kernel's home is a host directory it may fill, and only the
per-file ``RLIMIT_FSIZE`` applies.

It does not see the repository's lessons, tests, check specs, the grader's output directory,
references or other submissions. It runs as uid/gid 1000 in its own user, pid, ipc, uts, cgroup
and network namespaces, dies with the grader (``--die-with-parent``), and every process it
starts dies with its pid namespace when the grader kills ``bwrap``. The kernel itself holds no
capability; under bubblewrap one helper process of the sandbox keeps ``CAP_SYS_ADMIN`` and
``CAP_SETPCAP`` (of the sandbox's user namespace only) until it has made the runtime
directory read-only (:mod:`rootlocus_grader.sandbox.launcher`).

Resource limits are set inside by :mod:`rootlocus_grader.sandbox.launcher`.

Examples
--------
>>> from pathlib import Path
>>> plan = KernelPlan(scratch=Path("/tmp/rlg/scratch"), runtime=Path("/tmp/rlg/run"),
...                   limits=ResourceLimits(), python="/usr/bin/python3", readonly=())
>>> argv = bwrap_command(plan, bwrap="/usr/bin/bwrap", connection_file="/tmp/rlg/run/k.json")
>>> argv[:2], "--unshare-all" in argv, argv.index("--tmpfs") < argv.index("/tmp/rlg/run")
(['/usr/bin/bwrap', '--die-with-parent'], True, True)
"""

from __future__ import annotations

import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from rootlocus_grader.errors import SandboxUnavailableError

SANDBOX_HOME = "/home/student"
SANDBOX_UID = 1000
SANDBOX_GID = 1000
SANDBOX_HOSTNAME = "sandbox"
TMP_BYTES = 256 * 1024 * 1024
"""Size cap of the sandbox's ``/tmp`` tmpfs."""
TMP_INODES = 8192
"""Inode cap of the sandbox's ``/tmp`` tmpfs (fork backend only: see :class:`Mount`)."""
HOME_BYTES = 128 * 1024 * 1024
"""Size cap of the sandbox's home tmpfs, the only other place a kernel may write."""
HOME_INODES = 8192
"""Inode cap of the sandbox's home tmpfs (fork backend only: see :class:`Mount`)."""
SHM_BYTES = 32 * 1024 * 1024
"""Size cap of the sandbox's ``/dev/shm`` tmpfs (POSIX shared memory and semaphores)."""
SHM_INODES = 1024
"""Inode cap of the sandbox's ``/dev/shm`` tmpfs (fork backend only: see :class:`Mount`)."""
IPC_LIMITS = (("kernel/shmmax", SHM_BYTES), ("kernel/shmall", SHM_BYTES // 4096),
              ("kernel/shmmni", 64), ("kernel/msgmni", 16))
"""System V IPC caps of the sandbox's own IPC namespace (``/proc/sys`` name, value; ``shmall``
in 4 KiB pages): its shared memory segments may hold :data:`SHM_BYTES` in all, as its
``/dev/shm`` may, and it may have 16 message queues (of 16 KiB each by default). They hold
without a memory cgroup. Fork backend only: under bubblewrap the IPC namespace belongs to a
user namespace the sandbox holds no capability in, so there only the memory cgroup bounds it."""
DEV_BYTES = 1024 * 1024
"""Size cap of the tmpfs holding the sandbox's ``/dev`` (its device nodes and links; fork
backend: under bubblewrap ``/dev`` is made read-only instead)."""
DEV_INODES = 128
"""Inode cap of the tmpfs holding the sandbox's ``/dev`` (fork backend)."""
TMPFS_MODE = 0o755
"""Permissions of the root of every tmpfs of the sandbox (owned by the sandbox's user)."""

_ETC_FILES = (
    "/etc/ld.so.cache",
    "/etc/ld.so.conf",
    "/etc/ld.so.conf.d",
    "/etc/alternatives",
    "/etc/fonts",
    "/etc/localtime",
    "/etc/mime.types",
    "/etc/matplotlibrc",
)
_SYSTEM_DIRS = ("/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32")


@dataclass(frozen=True)
class ResourceLimits:
    """Time and resource limits of one submission's kernel.

    Attributes
    ----------
    cell_timeout
        Wall-clock seconds one cell may run.
    notebook_timeout
        Wall-clock seconds the whole notebook may run.
    memory_mb
        Address space of each kernel process (RLIMIT_AS), in MiB.
    max_processes
        Processes the kernel may start (RLIMIT_NPROC; Linux does not enforce it for uid 0,
        where the sandbox's pid namespace still ends them all with the kernel).
    file_mb
        Largest file the kernel may write (RLIMIT_FSIZE), in MiB.
    cpu_cores
        CPU share of the whole sandbox, in cores (cgroup v2's ``cpu.max``; where there is no
        such cgroup only the CPU time of each process is capped).
    """

    cell_timeout: float = 60.0
    notebook_timeout: float = 300.0
    memory_mb: int = 2048
    max_processes: int = 64
    file_mb: int = 64
    cpu_cores: float = 1.0

    @property
    def cpu_seconds(self) -> int:
        """CPU-time limit of each kernel process: the notebook's wall-clock budget plus slack."""
        return int(self.notebook_timeout) + 30


@dataclass(frozen=True)
class KernelPlan:
    """Everything needed to start one kernel: its private directories and limits.

    Attributes
    ----------
    scratch
        Host directory holding only the submission notebook. Sandboxed, the kernel sees just
        that file, read-only, in its home (a tmpfs); with ``--sandbox none`` this directory is
        its home and cwd.
    runtime
        Host directory for the connection file and IPC sockets (same path inside; read-only
        for the kernel once it has bound its sockets).
    limits
        The submission's resource limits.
    python
        The Python executable that runs the kernel.
    readonly
        Host directories bound read-only at their own paths (Python installation, packages).
    figures
        True to let the kernel draw figures as images (see :func:`kernel_arguments`).
    notebook
        File name of the submission notebook in ``scratch`` (and in the kernel's home).
    user
        ``(uid, gid)`` the launcher switches to before the kernel starts (``--sandbox
        container`` run by root: :func:`container_user`); ``None``: the grader's own.
    """

    scratch: Path
    runtime: Path
    limits: ResourceLimits
    python: str
    readonly: tuple[Path, ...]
    figures: bool = False
    notebook: str = "submission.ipynb"
    user: tuple[int, int] | None = None


CONTAINER_UID = 65534
"""The host user (``nobody``) a kernel runs as with ``--sandbox container`` when the grader is
root: a user of its own, for which ``RLIMIT_NPROC`` holds and which owns no file of the grader."""


def container_user() -> tuple[int, int] | None:
    """``(uid, gid)`` of a ``--sandbox container`` kernel: :data:`CONTAINER_UID` when the
    grader is root, else ``None`` (the kernel keeps the grader's own user, which is not root).

    Examples
    --------
    >>> container_user() == (None if os.getuid() != 0 else (CONTAINER_UID, CONTAINER_UID))
    True
    """
    return (CONTAINER_UID, CONTAINER_UID) if os.getuid() == 0 else None


def require_reachable(paths: tuple[Path, ...], uid: int) -> None:
    """Check that user ``uid`` (not the owner) can enter and read every one of ``paths``.

    Raises
    ------
    SandboxUnavailableError
        Naming the first directory that keeps it out and what to do.

    Examples
    --------
    >>> require_reachable((Path("/usr"),), CONTAINER_UID)
    """
    for path in paths:
        for step in [*reversed(path.parents), path]:
            mode = step.stat().st_mode
            if mode & 0o005 != 0o005:
                raise SandboxUnavailableError(
                    f"--sandbox container runs the kernel as uid {uid}, which cannot enter "
                    f"{step} (mode {mode & 0o777:04o}) on the way to {path}; install Python and "
                    "the kit where every user may read them (for example /usr/local or /opt), "
                    f"or allow it with 'chmod o+rx {step}'")


def find_bwrap() -> str:
    """Return the path of the ``bwrap`` executable.

    Raises
    ------
    SandboxUnavailableError
        When bubblewrap is not on ``PATH``; the message says how to install it.
    """
    found = shutil.which("bwrap")
    if found is None:
        raise SandboxUnavailableError(
            "bubblewrap ('bwrap') is not installed, and the grader runs student code only inside "
            "its sandbox. Install it with 'apt-get install bubblewrap' (Debian/Ubuntu), or use "
            "the fork-server backend ('--backend fork', which builds its sandbox itself), or, on "
            "a machine where you trust every submission, pass '--sandbox none'."
        )
    return found


def python_roots() -> tuple[Path, ...]:
    """Directories the kernel needs read-only: the Python installation, the virtual environment
    and the real directories of the ``rootlocus`` and ``rootlocus_grader`` packages.

    Examples
    --------
    >>> import rootlocus_grader
    >>> Path(rootlocus_grader.__file__).resolve().parent in python_roots()
    True
    """
    import rootlocus
    import rootlocus_grader

    candidates = [Path(sys.base_prefix), Path(sys.base_exec_prefix), Path(sys.prefix),
                  Path(sys.exec_prefix),
                  Path(rootlocus.__file__).resolve().parent,
                  Path(rootlocus_grader.__file__).resolve().parent]
    roots: list[Path] = []
    for candidate in candidates:
        for path in (candidate, candidate.resolve()):
            if path.exists() and path not in roots:
                roots.append(path)
    return tuple(roots)


def kernel_environment(python: str, *, home: str, tmp: str) -> dict[str, str]:
    """The whole environment of a student kernel (nothing is inherited from the grader).

    Parameters
    ----------
    python
        The kernel's Python executable (its directory leads ``PATH``).
    home
        The kernel's home directory (and cwd).
    tmp
        A private temporary directory for IPython, Jupyter and matplotlib state.

    Examples
    --------
    >>> env = kernel_environment("/usr/bin/python3", home="/home/student", tmp="/tmp")
    >>> env["HOME"], env["MPLCONFIGDIR"], "JPY_PARENT_PID" in env
    ('/home/student', '/tmp/matplotlib', False)
    """
    return {
        "PATH": f"{Path(python).parent}:/usr/local/bin:/usr/bin:/bin",
        "HOME": home,
        "TMPDIR": tmp,
        "LANG": "C.UTF-8",
        "PYTHONNOUSERSITE": "1",
        "PYTHONDONTWRITEBYTECODE": "1",
        "IPYTHONDIR": f"{tmp}/ipython",
        "JUPYTER_RUNTIME_DIR": f"{tmp}/jupyter-runtime",
        "JUPYTER_CONFIG_DIR": f"{tmp}/jupyter-config",
        "JUPYTER_DATA_DIR": f"{tmp}/jupyter-data",
        "MPLCONFIGDIR": f"{tmp}/matplotlib",
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
    }


def launcher_command(plan: KernelPlan, connection_file: str, *,
                     sealed: tuple[str, ...]) -> list[str]:
    """The kernel command proper: the launcher, which sets the limits and starts ipykernel.

    Parameters
    ----------
    plan
        The kernel's plan (limits, Python, figures).
    connection_file
        The kernel's connection file.
    sealed
        Paths the launcher makes read-only once the kernel has bound its sockets
        (:func:`sealed_paths` in the sandbox; empty without one).

    Examples
    --------
    >>> plan = KernelPlan(scratch=Path("/s"), runtime=Path("/r"), limits=ResourceLimits(),
    ...                   python="/usr/bin/python3", readonly=())
    >>> argv = launcher_command(plan, "/r/k.json", sealed=("/r",))
    >>> argv[:3], argv[argv.index("--seal") + 1], argv[argv.index("--") + 1:][:2]
    (['/usr/bin/python3', '-m', 'rootlocus_grader.sandbox.launcher'], '/r', ['-f', '/r/k.json'])
    >>> "--seal" in launcher_command(plan, "/r/k.json", sealed=())
    False
    """
    limits = plan.limits
    seal = [part for path in sealed for part in ("--seal", path)]
    user = [] if plan.user is None else ["--user", f"{plan.user[0]}:{plan.user[1]}"]
    return [plan.python, "-m", "rootlocus_grader.sandbox.launcher",
            "--cpu-seconds", str(limits.cpu_seconds), "--memory-mb", str(limits.memory_mb),
            "--max-processes", str(limits.max_processes), "--file-mb", str(limits.file_mb),
            *seal, *user, "--", "-f", connection_file, *kernel_arguments(figures=plan.figures)]


def sealed_paths(plan: KernelPlan) -> tuple[str, ...]:
    """Paths of the sandbox the kernel may write only while it starts: the runtime directory,
    where it binds its IPC sockets (and ipykernel rewrites the connection file if it lacks
    anything) before any student code runs. Both backends make them read-only right after that.

    Examples
    --------
    >>> plan = KernelPlan(scratch=Path("/tmp/w/scratch"), runtime=Path("/tmp/w/run"),
    ...                   limits=ResourceLimits(), python="/usr/bin/python3", readonly=())
    >>> sealed_paths(plan)
    ('/tmp/w/run',)
    """
    return (str(plan.runtime),)


DISPLAY_TYPES = ("text/plain", "text/html", "text/markdown", "text/latex", "application/json",
                 "application/javascript")
"""Mime types a graded kernel computes for what it displays when figures are not drawn."""


def kernel_arguments(*, figures: bool) -> tuple[str, ...]:
    """IPython kernel options of a graded kernel (both backends pass them to ``IPKernelApp``).

    A graded kernel keeps no history database (``In``, ``Out``, ``_i`` and ``%history`` work
    as usual, from memory; only the SQLite file and the thread writing it are left out: the
    sandbox's home is gone after the run anyway). Nothing is judged from a picture (a figure
    is graded from its plotted data, read in the kernel), so by default a graded kernel also
    computes no image of anything it displays: ``display(fig)``, ``plt.show()`` and the inline
    backend's end-of-cell figures give only their ``text/plain`` form, and no figure is
    rasterised. matplotlib's inline backend stays on, so figures are still closed after every
    cell as in JupyterLab. ``figures=True`` keeps IPython's default display (PNG images in the
    executed notebook).

    Examples
    --------
    >>> kernel_arguments(figures=True)
    ('--HistoryManager.enabled=False',)
    >>> args = kernel_arguments(figures=False)
    >>> args[1:3], "image/png" in args
    (('--DisplayFormatter.active_types', 'text/plain'), False)
    """
    history = ("--HistoryManager.enabled=False",)
    if figures:
        return history
    return history + tuple(part for kind in DISPLAY_TYPES
                           for part in ("--DisplayFormatter.active_types", kind))


MountKind = Literal["ro-bind", "ro-bind-try", "bind", "symlink", "proc", "dev", "tmpfs"]


@dataclass(frozen=True)
class Mount:
    """One step of building the sandbox's file system view, in the order they are applied.

    Attributes
    ----------
    kind
        ``ro-bind`` / ``bind`` (a host path, read-only or writable; ``ro-bind-try`` skips a
        missing source), ``symlink`` (``source`` is the link's text), ``proc`` (a fresh
        ``/proc`` of the sandbox's pid namespace), ``dev`` (a minimal ``/dev``), ``tmpfs``.
    source
        Host path, or the text of a symlink; empty for ``proc``, ``dev`` and ``tmpfs``.
    target
        Path inside the sandbox.
    size
        Size cap of a ``tmpfs``, in bytes (0: none).
    inodes
        Inode cap of a ``tmpfs`` (its ``nr_inodes`` option; 0: none), which bounds how many
        files and directories it can hold. Only the fork backend applies it: bubblewrap 0.8
        has ``--size`` but no option for inodes, so under ``bwrap`` the number of files is
        bounded only by ``size`` (every non-empty file takes at least a page) and by the
        memory cgroup (empty files cost kernel memory charged to it).

    Examples
    --------
    >>> home = Mount("tmpfs", "", "/home/student", size=HOME_BYTES, inodes=HOME_INODES)
    >>> home.size // 2**20, home.inodes
    (128, 8192)
    """

    kind: MountKind
    source: str
    target: str
    size: int = 0
    inodes: int = 0


def sandbox_mounts(plan: KernelPlan) -> tuple[Mount, ...]:
    """The sandbox's file system view of one kernel, step by step (both backends build it).

    Mounts are applied in order, so the ``/tmp`` tmpfs comes before any bind under ``/tmp``
    (the runtime directory usually lives there), and the home tmpfs before the notebook
    bound into it.

    Examples
    --------
    >>> plan = KernelPlan(scratch=Path("/tmp/rlg/scratch"), runtime=Path("/tmp/rlg/run"),
    ...                   limits=ResourceLimits(), python="/usr/bin/python3", readonly=(),
    ...                   notebook="ann.ipynb")
    >>> for mount in sandbox_mounts(plan)[-4:]:
    ...     print(mount.kind, mount.source or "-", mount.target, mount.size, mount.inodes)
    tmpfs - /tmp 268435456 8192
    bind /tmp/rlg/run /tmp/rlg/run 0 0
    tmpfs - /home/student 134217728 8192
    ro-bind /tmp/rlg/scratch/ann.ipynb /home/student/ann.ipynb 0 0
    """
    mounts = [Mount("ro-bind", "/usr", "/usr")]
    for name in _SYSTEM_DIRS:
        path = Path(name)
        if path.is_symlink():
            mounts.append(Mount("symlink", os.readlink(path), name))
        elif path.is_dir():
            mounts.append(Mount("ro-bind", name, name))
    mounts += [Mount("ro-bind-try", name, name) for name in _ETC_FILES]
    mounts += [Mount("proc", "", "/proc"), Mount("dev", "", "/dev"),
               Mount("tmpfs", "", "/dev/shm", size=SHM_BYTES, inodes=SHM_INODES),
               Mount("tmpfs", "", "/tmp", size=TMP_BYTES, inodes=TMP_INODES)]
    mounts += [Mount("ro-bind", str(root), str(root)) for root in plan.readonly]
    mounts += [Mount("bind", str(plan.runtime), str(plan.runtime)),
               Mount("tmpfs", "", SANDBOX_HOME, size=HOME_BYTES, inodes=HOME_INODES),
               Mount("ro-bind", str(plan.scratch / plan.notebook),
                     f"{SANDBOX_HOME}/{plan.notebook}")]
    return tuple(mounts)


def _bwrap_arguments(mount: Mount) -> list[str]:
    """The ``bwrap`` options of one mount (a tmpfs's inode cap has none in bubblewrap 0.8).

    Examples
    --------
    >>> _bwrap_arguments(Mount("tmpfs", "", "/home/student", size=4096, inodes=16))
    ['--perms', '0755', '--size', '4096', '--tmpfs', '/home/student']
    >>> _bwrap_arguments(Mount("ro-bind", "/s/a.ipynb", "/home/student/a.ipynb"))
    ['--ro-bind', '/s/a.ipynb', '/home/student/a.ipynb']
    """
    if mount.kind in ("proc", "dev"):
        return [f"--{mount.kind}", mount.target]
    if mount.kind == "tmpfs":
        size = ["--size", str(mount.size)] if mount.size else []
        return ["--perms", f"{TMPFS_MODE:04o}", *size, "--tmpfs", mount.target]
    return [f"--{mount.kind}", mount.source, mount.target]


def bwrap_command(plan: KernelPlan, *, bwrap: str, connection_file: str) -> list[str]:
    """The full ``bwrap ... python -m rootlocus_grader.sandbox.launcher ...`` command of one kernel,
    with the view of :func:`sandbox_mounts`.

    The sandbox gets ``CAP_SYS_ADMIN`` and ``CAP_SETPCAP`` of its own user namespace and
    nothing else (a root grader's ``bwrap`` would otherwise keep every capability): the
    launcher needs the first to make the runtime directory read-only and the second to empty
    its bounding set, and its kernel process gives up every capability before it starts
    (:mod:`rootlocus_grader.sandbox.launcher`). The launcher is the sandbox's pid 1
    (``--as-pid-1``): bubblewrap's own init would stay in bubblewrap's mount namespace,
    where the runtime directory is writable, and the kernel could write there through
    ``/proc/1/root``.

    Examples
    --------
    >>> plan = KernelPlan(scratch=Path("/tmp/rlg/scratch"), runtime=Path("/tmp/rlg/run"),
    ...                   limits=ResourceLimits(), python="/usr/bin/python3", readonly=())
    >>> argv = bwrap_command(plan, bwrap="bwrap", connection_file="/tmp/rlg/run/k.json")
    >>> caps = argv.index("--cap-drop")
    >>> argv[caps:caps + 6]
    ['--cap-drop', 'ALL', '--cap-add', 'CAP_SYS_ADMIN', '--cap-add', 'CAP_SETPCAP']
    >>> "--as-pid-1" in argv, argv[argv.index("--seal") + 1]
    (True, '/tmp/rlg/run')
    """
    argv = [bwrap, "--die-with-parent", "--unshare-all", "--unshare-user",
            "--uid", str(SANDBOX_UID), "--gid", str(SANDBOX_GID), "--hostname", SANDBOX_HOSTNAME,
            "--cap-drop", "ALL", "--cap-add", "CAP_SYS_ADMIN", "--cap-add", "CAP_SETPCAP",
            "--as-pid-1", "--new-session", "--clearenv"]
    for mount in sandbox_mounts(plan):
        argv += _bwrap_arguments(mount)
    argv += ["--remount-ro", "/dev", "--remount-ro", "/", "--chdir", SANDBOX_HOME]
    for key, value in kernel_environment(plan.python, home=SANDBOX_HOME, tmp="/tmp").items():
        argv += ["--setenv", key, value]
    return argv + ["--", *launcher_command(plan, connection_file, sealed=sealed_paths(plan))]
