"""What this host offers the sandbox, found by trying it (``rootlocus-grader doctor``).

Each probe returns a :class:`Finding`: what was looked at, whether it is there, what was found
and, when it is missing, what to do to get it. The probes try the real thing (a child process
that calls ``unshare(CLONE_NEWUSER)``, a ``bwrap`` that runs ``true``, the cgroup directory this
grader would use) rather than guess from version numbers: inside a container, a seccomp
profile or an AppArmor rule refuses user namespaces whatever the kernel supports.

Examples
--------
>>> Finding("bubblewrap", True, "/usr/bin/bwrap 0.8.0").line()
'ok  bubblewrap: /usr/bin/bwrap 0.8.0'
>>> print(Finding("cgroup", False, "none", "run as root").line())
no  cgroup: none
    -> run as root
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from rootlocus_grader.sandbox import linux
from rootlocus_grader.sandbox.limits import (
    CGROUP_ROOT,
    OTHERS_LEAF,
    V2_REQUIRED,
    CgroupParent,
    cgroup2_mounts,
    find_parent,
)

CONTAINER_ADVICE = ("in a container that grades one submission (such as a Gradescope "
                    "autograder) run 'rootlocus-grader grade --sandbox container ...'; elsewhere "
                    "allow unprivileged user namespaces (sysctl user.max_user_namespaces=15000, "
                    "kernel.unprivileged_userns_clone=1) or run the container with a seccomp "
                    "profile that permits unshare")


@dataclass(frozen=True)
class Finding:
    """One fact about the host.

    Attributes
    ----------
    topic
        What was looked at.
    ok
        Whether the sandbox has it.
    detail
        What was found.
    advice
        What to do to get it (empty when ``ok``).
    """

    topic: str
    ok: bool
    detail: str
    advice: str = ""

    def line(self) -> str:
        """The finding as ``doctor`` prints it."""
        text = f"{'ok' if self.ok else 'no'}  {self.topic}: {self.detail}"
        return text + (f"\n    -> {self.advice}" if self.advice and not self.ok else "")


def user_namespace_errno() -> int:
    """0 when a child process may make a user namespace, else the errno of its refusal."""
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        os._exit(min(linux.try_unshare(linux.CLONE_NEWUSER), 255))
    _pid, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status)


def user_namespaces() -> Finding:
    """Can this grader make user namespaces (both backends need them)?"""
    number = user_namespace_errno()
    if number == 0:
        limit = Path("/proc/sys/user/max_user_namespaces")
        most = limit.read_text().strip() if limit.exists() else "?"
        return Finding("user namespaces", True, f"allowed (user.max_user_namespaces = {most})")
    return Finding("user namespaces", False, linux.refusal_words(number), CONTAINER_ADVICE)


def bubblewrap() -> Finding:
    """Is ``bwrap`` installed, and does it run a command in new namespaces?"""
    found = shutil.which("bwrap")
    if found is None:
        return Finding("bubblewrap", False, "not installed (needed by --backend fresh)",
                       "apt-get install bubblewrap")
    try:
        done = subprocess.run([found, "--unshare-all", "--ro-bind", "/", "/", "true"],
                              capture_output=True, text=True, timeout=30)
        version = subprocess.run([found, "--version"], capture_output=True, text=True,
                                 timeout=30).stdout.strip()
    except (OSError, subprocess.TimeoutExpired) as error:
        return Finding("bubblewrap", False, f"{found} does not run ({error})", CONTAINER_ADVICE)
    if done.returncode != 0:
        return Finding("bubblewrap", False, f"{found} cannot make its namespaces: "
                       f"{done.stderr.strip()[:200]}", CONTAINER_ADVICE)
    return Finding("bubblewrap", True, f"{found} ({version})")


def _delegation_advice() -> str:
    if os.getuid() == 0:
        return ("as root the grader needs a cgroup v2 or v1 hierarchy with the memory and "
                "pids controllers; on a hybrid host boot with systemd.unified_cgroup_hierarchy=1")
    uid = os.getuid()
    return ("run the grader inside a cgroup delegated to you: 'systemd-run --user --scope -p "
            "Delegate=yes rootlocus-grader grade ...' (needs the systemd user manager: "
            f"'loginctl enable-linger {uid}' on a server), or as root 'systemd-run "
            f"--uid={uid} -p Delegate=yes --pipe --wait rootlocus-grader grade ...'; without it "
            "only rlimits and the size-capped tmpfs hold")


def cgroups(root: Path = CGROUP_ROOT) -> list[Finding]:
    """Which cgroup hierarchies are mounted, which controllers they offer this grader, and
    where it would make its submissions' cgroups."""
    found = []
    mountinfo = Path("/proc/self/mountinfo").read_text()
    unified = [m for m in cgroup2_mounts(mountinfo) if m == root or root in m.parents]
    usable = False
    if unified:
        offered = (unified[0] / "cgroup.controllers").read_text().split() \
            if (unified[0] / "cgroup.controllers").exists() else []
        usable = set(V2_REQUIRED) <= set(offered)
        found.append(Finding("cgroup v2", usable, f"mounted at {unified[0]}, controllers: "
                             f"{' '.join(offered) or 'none'}", "" if usable else
                             "the controllers are bound to cgroup v1: boot with "
                             "systemd.unified_cgroup_hierarchy=1 to move them to v2"))
    else:
        found.append(Finding("cgroup v2", False, f"not mounted at {root}",
                             "mount the unified hierarchy (systemd.unified_cgroup_hierarchy=1)"))
    legacy = [name for name in ("pids", "memory") if (root / name / "cgroup.procs").exists()]
    if legacy or not (unified and usable):
        found.append(Finding("cgroup v1", len(legacy) == 2,
                             f"hierarchies: {' '.join(legacy) or 'none'}",
                             "mount the pids and memory hierarchies, or use cgroup v2"))
    parent = find_parent(root)
    if isinstance(parent, CgroupParent):
        how = ""
        if parent.move_self:
            how = " (the grader moves itself into a leaf of its own first"
            if parent.others:
                how += (f", and the {len(parent.others)} other process(es) of that cgroup "
                        f"(pids {', '.join(map(str, parent.others[:8]))}), such as a wrapper "
                        f"shell, into {OTHERS_LEAF}: v2 hands controllers down only from a "
                        "cgroup without processes")
            how += ")"
        found.append(Finding("per-submission cgroups", True, parent.describe() + how))
    else:
        found.append(Finding("per-submission cgroups", False, parent, _delegation_advice()))
    return found


def rlimits() -> Finding:
    """Which rlimits hold for a kernel run by this grader."""
    parts = ["RLIMIT_AS, RLIMIT_FSIZE, RLIMIT_CPU"]
    hard = resource.getrlimit(resource.RLIMIT_NPROC)[1]
    if os.getuid() == 0:
        return Finding("rlimits", False, ", ".join(parts) + " hold; RLIMIT_NPROC does not "
                       "(Linux exempts uid 0, which a root grader's sandbox maps to)",
                       "as root the process cap comes from the cgroup; with --sandbox "
                       "container the kernel runs as uid 65534, for which it holds")
    limit = "unlimited" if hard == resource.RLIM_INFINITY else str(hard)
    return Finding("rlimits", True, ", ".join(parts) + f" and RLIMIT_NPROC (hard limit {limit}, "
                   "counted per sandbox: each has a user namespace of its own) hold")


def report(root: Path = CGROUP_ROOT) -> list[Finding]:
    """Every finding, in the order ``doctor`` prints them."""
    return [user_namespaces(), bubblewrap(), *cgroups(root), rlimits()]


__all__ = ["CONTAINER_ADVICE", "Finding", "bubblewrap", "cgroups", "report", "rlimits",
           "user_namespace_errno", "user_namespaces"]
