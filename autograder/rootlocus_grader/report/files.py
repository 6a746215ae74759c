"""Write report files atomically, with the permissions the process's umask asks for.

A report is written to a temporary file in its own directory and moved over its target with
``os.replace``, so an interrupted run never leaves half a file. ``tempfile.mkstemp`` creates
that temporary file with mode 0600 whatever the umask; :func:`write_atomic` gives it the mode a
plain ``open()`` would have given (``0666 & ~umask``) before the move, so teaching assistants
and a course web server can read the feedback when the umask lets them. Private files (the
reference cache) ask for ``private=True`` and stay 0600.

Examples
--------
>>> import tempfile
>>> target = Path(tempfile.mkdtemp()) / "page.html"
>>> write_atomic(target, "<p>hello</p>")
True
>>> oct(target.stat().st_mode & 0o777) == oct(0o666 & ~current_umask())
True
>>> write_atomic(target, "<p>hello</p>")     # same bytes: the file is left as it is
False
"""

from __future__ import annotations

import os
import re
import tempfile
import threading
from pathlib import Path

_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process's umask (read from ``/proc/self/status`` where it is shown, else by setting
    and restoring it under a lock).

    Examples
    --------
    >>> 0 <= current_umask() <= 0o777
    True
    """
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return mask


def file_mode(*, private: bool = False) -> int:
    """The mode a new report file gets: ``0600`` when private, else ``0666 & ~umask``.

    Examples
    --------
    >>> oct(file_mode(private=True))
    '0o600'
    """
    return 0o600 if private else 0o666 & ~current_umask()


def write_atomic(path: Path, data: str | bytes, *, private: bool = False,
                 only_if_changed: bool = True) -> bool:
    """Write ``data`` to ``path`` through a temporary file in the same directory and
    ``os.replace``, with :func:`file_mode`.

    Parameters
    ----------
    path
        The target file (its directory is created when missing).
    data
        Text (written as UTF-8) or bytes.
    private
        Give the file mode 0600 (for the private reference cache).
    only_if_changed
        Leave an existing file that already holds exactly ``data`` untouched (its time stamps
        keep saying when it was really written).

    Returns
    -------
    bool
        Whether the file was written.
    """
    payload = data.encode("utf-8") if isinstance(data, str) else data
    if only_if_changed:
        try:
            if path.read_bytes() == payload:
                return False
        except OSError:
            pass
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            os.fchmod(stream.fileno(), file_mode(private=private))
            stream.write(payload)
        os.replace(temporary, path)
    except OSError as error:
        Path(temporary).unlink(missing_ok=True)
        if error.filename is None:      # a failed write names no file: name the target
            raise OSError(error.errno, error.strerror, str(path)) from error
        raise
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return True


_ESCAPED = frozenset('%/\\:*?"<>|~')
_SURROGATES = re.compile("[\ud800-\udfff]+")
NAME_BYTES = 150
"""The longest escaped name kept whole (UTF-8 bytes); a file name may have 255, and the report
files add a suffix and the temporary files of :func:`write_atomic` a prefix and a suffix."""


_TABLE = {**{ord(char): f"%{ord(char):02X}" for char in _ESCAPED},
          **{code: f"%{code:02X}" for code in (*range(0x20), 0x7F)}}


def _escape_surrogate(match: re.Match[str]) -> str:
    """Undecodable bytes of a file name (surrogates) as their %XX escapes."""
    return "".join(f"%{byte:02X}" for byte in match.group().encode("utf-8", "surrogatepass"))


def file_name(text: str) -> str:
    """A file name for ``text`` (a student id, a question id, a path): injective, stable, and
    readable.

    Unicode stays as it is; ``%``, path separators, characters some file systems refuse,
    control characters and a leading dot are percent-escaped (``%`` itself too, so different
    texts never meet), and a name longer than :data:`NAME_BYTES` keeps its start and ends in
    ``~`` and a SHA-256 prefix of the whole text (``~`` is escaped elsewhere, so a hashed name
    never equals a short one).

    Examples
    --------
    >>> file_name("zoë"), file_name("bob smith"), file_name("bob_smith"), file_name("a/b")
    ('zoë', 'bob smith', 'bob_smith', 'a%2Fb')
    >>> file_name("100%"), file_name(".hidden"), file_name("")
    ('100%25', '%2Ehidden', '%')
    >>> long = file_name("é" * 200)
    >>> len(long.encode()) <= NAME_BYTES, long.count("~"), long == file_name("é" * 201)
    (True, 1, False)
    """
    import hashlib

    if not text:
        return "%"
    escaped = _SURROGATES.sub(_escape_surrogate, text.translate(_TABLE))
    if escaped.startswith("."):
        escaped = "%2E" + escaped[1:]
    if len(escaped.encode("utf-8")) <= NAME_BYTES:
        return escaped
    digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:32]
    budget = NAME_BYTES - len(digest) - 1
    head, used = [], 0
    for char in escaped:
        size = len(char.encode("utf-8"))
        if used + size > budget:
            break
        head.append(char)
        used += size
    kept = "".join(head)
    cut = kept.rfind("%")
    if cut >= len(kept) - 2 and cut != -1:       # never end inside a %XX escape
        kept = kept[:cut]
    return f"{kept}~{digest}"
