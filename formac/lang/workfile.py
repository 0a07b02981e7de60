"""SAVE's secondary storage: one work file per run.

FORMAC kept SAVEd expressions on disk so that core held only what was in
use.  :class:`WorkFile` does the same with one temporary file: each SAVE
appends a value's one-line form and gets back its place ``(offset, size)``;
:meth:`WorkFile.read` reads a place back.  The file is made on the first
append and removed by :meth:`WorkFile.close` (or when the owner is garbage,
through ``weakref.finalize``).  Text whose name is rebound stays in the file
until then: a run's file grows by what it SAVEs.
"""

from __future__ import annotations

import errno
import os
import tempfile
import weakref

__all__ = ["WorkFile"]


def _remove(fd: int, path: str) -> None:
    os.close(fd)
    try:
        os.remove(path)
    except OSError:  # pragma: no cover - already gone
        pass


class WorkFile:
    """The work file of one run (see the module docstring).  It is written and
    read through its descriptor, without a buffer: each SAVE is one write to
    the operating system, and each read one ``pread`` at its place."""

    def __init__(self) -> None:
        self.path: str | None = None  # None until the first append
        self._fd: int | None = None
        self._finalizer = None
        self._size = 0  # bytes written so far

    def append(self, text: str) -> tuple[int, int]:
        """Write ``text`` at the end of the file; return its place."""
        if self._fd is None:
            # (writes go to the end: reads use pread, which leaves the position alone)
            self._fd, self.path = tempfile.mkstemp(prefix="formac-save-", suffix=".txt")
            self._finalizer = weakref.finalize(self, _remove, self._fd, self.path)
            self._size = 0
        data = text.encode("utf-8")
        offset = self._size
        view = memoryview(data)
        while view:  # (a regular file takes it all at once, but write() may say less)
            n = os.write(self._fd, view)
            if n == 0:  # pragma: no cover - a full disk raises ENOSPC instead
                raise OSError(errno.ENOSPC, "SAVE's work file takes no more data", self.path)
            view = view[n:]
        self._size += len(data)
        return offset, len(data)

    def read(self, place: tuple[int, int]) -> str:
        """The text at ``place`` (as :meth:`append` returned it)."""
        offset, size = place
        return _pread(self._fd, size, offset).decode("utf-8")

    def flush(self) -> None:
        """Nothing to do: nothing is buffered (kept so callers need not know)."""

    def close(self) -> None:
        """Remove the file (a closed WorkFile can be appended to again)."""
        if self._finalizer is not None:
            self._finalizer()
        self.path = None
        self._fd = None
        self._finalizer = None


def _seek_read(fd: int, size: int, offset: int) -> bytes:  # (Windows has no os.pread)
    os.lseek(fd, offset, os.SEEK_SET)
    data = os.read(fd, size)
    os.lseek(fd, 0, os.SEEK_END)  # back to the end, where the next append writes
    return data


# ``size`` bytes of the file at ``offset``: os.pread where there is one (POSIX)
_pread = getattr(os, "pread", _seek_read)
