"""Bounded reading of robot files: never more than :data:`MAX_BYTES` from any file (a
huge file fails fast with a clear error, whatever ``st_size`` claims), and only from
regular files (a FIFO would block, a symlink to ``/dev/zero`` never ends)."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import InputError, RobotFileError

#: Robot files are a few kB; anything larger than this is refused.
MAX_BYTES = 4 * 1024 * 1024


def as_path(path) -> Path:
    """A :class:`Path` from ``str``/``os.PathLike``, else :class:`InputError` (also for an
    empty name or one holding a NUL character, which no file system accepts)."""
    try:
        p = Path(path)
    except TypeError:
        raise InputError(f"a robot file is given by a path (str or os.PathLike) or a preset name, got "
                         f"{type(path).__name__}", name="path") from None
    if not str(path).strip() or "\x00" in str(p):
        raise InputError(f"not a usable file name: {str(path)!r}", name="path")
    return p


def read_bytes(path: Path, what: str = "robot file") -> bytes:
    """At most :data:`MAX_BYTES` of ``path``; larger or unreadable files raise
    :class:`RobotFileError` naming the file."""
    try:
        mode = os.stat(path).st_mode  # follows symlinks
        if stat.S_ISDIR(mode):
            raise RobotFileError(f"{path}: is a folder, not a {what}", path=str(path), key=None, expected="a file")
        if not stat.S_ISREG(mode):  # a FIFO would block open() forever, a device never ends
            raise RobotFileError(f"{path}: not a regular file (a device, FIFO or socket), not a {what}",
                                 path=str(path), key=None, expected="a regular file")
        with open(path, "rb") as fh:
            data = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise RobotFileError(f"{path}: cannot read ({exc})", path=str(path), key=None,
                             expected="a readable file") from None
    if len(data) > MAX_BYTES:
        raise RobotFileError(f"{path}: larger than {MAX_BYTES} bytes: not a {what}", path=str(path), key="file",
                             expected=f"at most {MAX_BYTES} bytes")
    return data


__all__ = ["MAX_BYTES", "as_path", "read_bytes"]
