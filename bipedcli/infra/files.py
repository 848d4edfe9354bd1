"""Reading input files (every reader of bipedcli opens them here): each must be a regular file, checked with ``os.stat`` before it is opened.

A FIFO would block in ``open()``, ``/dev/zero`` would be hashed or parsed forever, a folder gives a
confusing error: :func:`check_input` refuses them in one line, :func:`open_regular` (and
:func:`read_bytes` / :func:`read_text`) open with ``O_NONBLOCK`` and check again on the descriptor, so
a file swapped for a FIFO between the check and the open cannot block either.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from bipedcli.infra.errors import BipedError

_KIND = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


class NotRegularFile(OSError):
    """An input path that exists but is not a regular file (an OSError, so readers that skip unreadable files skip it)."""


def _kind(mode: int) -> str:
    return next((name for test, name in _KIND if test(mode)), "not a regular file")


def regular(path) -> Path:
    """``path`` if it is a regular file (links followed); FileNotFoundError, NotRegularFile or OSError otherwise. Opens nothing."""
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise NotRegularFile(errno.EINVAL, f"not a regular file ({_kind(st.st_mode)})", os.fsdecode(path))
    return Path(path)


def open_regular(path, mode: str = "rb", encoding: str | None = None):
    """Open a regular file for reading (never a FIFO or device: stat first, then O_NONBLOCK and fstat)."""
    regular(path)
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise NotRegularFile(errno.EINVAL, f"not a regular file ({_kind(st.st_mode)})", os.fsdecode(path))
        os.set_blocking(fd, True)
        return os.fdopen(fd, mode, encoding=encoding if "b" not in mode else None)
    except BaseException:
        os.close(fd)
        raise


def read_bytes(path) -> bytes:
    with open_regular(path) as fh:
        return fh.read()


def read_text(path, encoding: str | None = None) -> str:
    with open_regular(path, "r", encoding=encoding) as fh:
        return fh.read()


def check_input(path, what: str = "input file") -> Path:
    """``path`` as a Path if it is a regular file, else one line BipedError (``WHAT not found: PATH`` if missing)."""
    try:
        return regular(path)
    except FileNotFoundError:
        raise BipedError(f"{what} not found: {shown(path)}") from None
    except OSError as exc:
        raise BipedError(f"{what} {shown(path)} is {exc.strerror}" if isinstance(exc, NotRegularFile)
                         else f"cannot read {what} {shown(path)}: {exc.strerror}") from None


def shown(path) -> str:
    """A path as text that can always be printed (bytes that are not UTF-8 shown as \\xNN)."""
    s = os.fspath(path)
    if isinstance(s, bytes):
        s = os.fsdecode(s)
    try:
        return s.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    except UnicodeEncodeError:  # a surrogate that is no escaped byte
        return s.encode("utf-8", "backslashreplace").decode("utf-8")
