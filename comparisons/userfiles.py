"""Reading the files users name (scenarios, timelines, CSV samples) without trusting them.

Only regular files are read, and at most one byte past a size limit: a FIFO with no writer,
a device such as /dev/zero behind a link, a folder or a link loop is refused in one line
(`InputError` naming the field) instead of hanging or growing memory without bound. File
names made from input (solver names in reproducer folders) go through `path_component`.
"""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

from comparisons.errors import InputError

MAX_FILE_BYTES = 1_000_000
"""Largest scenario file accepted, bytes."""

_OPEN_FLAGS = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
"""Non-blocking, so that opening a FIFO with no writer returns at once (then refused)."""
_NOT_REGULAR = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
                (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                (stat.S_ISSOCK, "a socket"))


def read_text(path: str | Path, field: str = "path", limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most `limit` bytes. Anything else (a FIFO, a
    device such as /dev/zero behind a link, a folder, a link loop) is refused without
    blocking: the file is opened non-blocking, checked with fstat, and read to at most one
    byte past the limit."""
    try:
        fd = os.open(path, _OPEN_FLAGS)
    except OSError as err:
        raise InputError(field, f"cannot read {path}: {err.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in _NOT_REGULAR if test(mode)), "not a file")
            raise InputError(field, f"{path} is {kind}, not a regular file")
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit + 1)
    except OSError as err:
        raise InputError(field, f"cannot read {path}: {err.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise InputError(field, f"{path} is larger than the limit of {limit} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(field, f"{path} is not UTF-8 text") from None


def path_component(text: str) -> str:
    """A file name made from input text (a solver name with its options, say): letters,
    digits, `-`, `_` and inner `.` kept, anything else `_`, and when that changed the text, a
    short hash of it appended so that two names never share a folder; never `.`, `..`, empty,
    a separator or a colon."""
    safe = "".join(ch if ch.isascii() and (ch.isalnum() or ch in "-_.") else "_"
                   for ch in text[:80]).strip(".")
    if safe and safe == text:
        return safe
    digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
    return f"{safe or '_'}-{digest}"
