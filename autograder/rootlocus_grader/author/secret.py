"""The course secret: the key from which every student's airplane is drawn.

Students' variants come from HMAC-SHA256 of their roster id under this secret
(:func:`rootlocus.variants.variant_for`), so whoever holds it can compute every student's
airplane: it stays with the instructor. It lives in a file of its own, readable by its owner
alone (mode 0600), made once per course with ``rootlocus-grader secret --out course.secret``
and given to ``release`` and ``grade`` with ``--secret course.secret``. Nothing the grader writes
(a release, a result, a feedback page, a Gradescope bundle) contains it.

Examples
--------
>>> import pathlib, tempfile
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> path = make_secret(folder / "course.secret")
>>> oct(path.stat().st_mode & 0o777), len(read_secret(path))
('0o600', 64)
>>> make_secret(path)
Traceback (most recent call last):
...
rootlocus_grader.errors.SecretError: the course secret file ... exists already; keep it (every student's airplane is drawn from it) or remove it yourself to start a new course
"""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path

from rootlocus.variants import MIN_SECRET_BYTES
from rootlocus_grader.errors import SecretError

#: Random bytes in a new secret (written as twice as many hexadecimal digits).
SECRET_BYTES = 32


def make_secret(path: str | Path) -> Path:
    """Write a new random course secret to ``path`` (mode 0600), refusing to overwrite a file.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    SecretError
        If ``path`` exists or cannot be written.
    """
    target = Path(path)
    try:
        descriptor = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        raise SecretError(f"the course secret file {str(target)!r} exists already; keep it "
                          "(every student's airplane is drawn from it) or remove it yourself "
                          "to start a new course") from None
    except OSError as error:
        raise SecretError(f"the course secret file {str(target)!r} cannot be written "
                          f"({error.strerror or error}); give a path in a folder you own") from None
    with os.fdopen(descriptor, "w", encoding="ascii") as handle:
        os.fchmod(handle.fileno(), 0o600)          # whatever the umask
        handle.write(secrets.token_hex(SECRET_BYTES) + "\n")
    return target


def read_secret(path: str | Path) -> str:
    """The course secret kept in ``path`` (surrounding white space removed).

    Raises
    ------
    SecretError
        If the file is missing or unreadable, readable or writable by other users (not the
        owner's group), empty, or shorter than :data:`rootlocus.variants.MIN_SECRET_BYTES`.
    """
    source = Path(path)
    where = f"the course secret file {str(source)!r}"
    make = "make one with rootlocus-grader secret --out course.secret"
    try:
        mode = source.stat().st_mode
        raw = source.read_bytes()
    except FileNotFoundError:
        raise SecretError(f"{where} does not exist; {make}") from None
    except OSError as error:
        raise SecretError(f"{where} cannot be read ({error.strerror or error})") from None
    if not stat.S_ISREG(mode):
        raise SecretError(f"{where} is not a regular file; {make}")
    if mode & (stat.S_IROTH | stat.S_IWOTH):
        raise SecretError(f"{where} is readable or writable by every user of this machine "
                          f"(mode {oct(mode & 0o777)}); run chmod 600 on it, and make a new one "
                          "if students could have read it")
    try:
        text = raw.decode("utf-8").strip()
    except UnicodeDecodeError:
        raise SecretError(f"{where} is not text; {make}") from None
    if not text:
        raise SecretError(f"{where} is empty; {make}")
    if len(text.encode("utf-8")) < MIN_SECRET_BYTES:
        raise SecretError(f"{where} holds {len(text.encode('utf-8'))} bytes, fewer than "
                          f"{MIN_SECRET_BYTES}: students could guess it; {make}")
    return text


__all__ = ["SECRET_BYTES", "make_secret", "read_secret"]
