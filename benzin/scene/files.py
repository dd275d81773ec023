"""Reading input files safely: regular files only, size known before reading, one clear cause.

``open(path).read()`` on a FIFO blocks forever, on ``/dev/zero`` grows memory without bound, and a
folder, a device or a symlink loop all surface as confusing OS errors ("file not found" for a
folder, a file name printed twice). Every importer reads through here instead.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from ..errors import AssetError


def file_problem(path) -> str | None:
    """Why ``path`` cannot be read as an input file ("not found", "is a folder", ...), or None."""
    try:
        st = os.stat(path)
    except OSError as exc:
        return _os_cause(exc)
    except ValueError:  # an embedded NUL byte
        return "invalid file name"
    if stat.S_ISDIR(st.st_mode):
        return "is a folder, not a file"
    if not stat.S_ISREG(st.st_mode):
        device = stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
        kind = "FIFO" if stat.S_ISFIFO(st.st_mode) else "device" if device else "socket"
        return f"is a {kind}, not a regular file"
    return None


def _os_cause(exc: OSError) -> str:
    """The cause of an OSError without the file name (which the message already carries)."""
    if exc.errno == errno.ENOENT:
        return "file not found"
    if exc.errno == errno.ELOOP:
        return "symlink loop"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if exc.errno == errno.ENOTDIR:
        return "a parent of the path is not a folder"
    return exc.strerror or type(exc).__name__


def check_input_file(path, where=None) -> int:
    """Size of ``path`` in bytes after checking it is a readable regular file (else AssetError)."""
    problem = file_problem(path)
    if problem:
        raise AssetError(path, where, problem)
    return os.stat(path).st_size


def read_input_file(path, where=None, max_bytes: int | None = None, budget=None, label=None) -> bytes:
    """The bytes of a regular file, its size checked against ``max_bytes`` / ``budget`` first.

    Opened non-blocking so that a file swapped for a FIFO after the check still cannot hang; at
    most the size seen by ``fstat`` is read, so a growing file cannot exhaust memory either.
    ``label`` names the file in messages (default: ``path``).
    """
    label = path if label is None else label
    problem = file_problem(path)
    if problem:
        raise AssetError(label, where, problem)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise AssetError(label, where, _os_cause(exc)) from None
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise AssetError(label, where, "is not a regular file")
        size = st.st_size
        if max_bytes is not None and size > max_bytes:
            raise AssetError(label, where, f"file of {size} bytes is larger than the {max_bytes} bytes allowed here")
        if budget is not None:
            budget.charge(size, where, f"reading {Path(path).name}")
        try:
            return fh.read(size)
        except OSError as exc:
            raise AssetError(label, where, _os_cause(exc)) from None
