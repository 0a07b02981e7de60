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

import os
import tempfile
import weakref

__all__ = ["WorkFile"]


def _remove(f, path: str) -> None:
    f.close()
    try:
        os.remove(path)
    except OSError:  # pragma: no cover - already gone
        pass


class WorkFile:
    """The work file of one run (see the module docstring)."""

    def __init__(self) -> None:
        self.path: str | None = None  # None until the first append
        self._f = None
        self._finalizer = None
        self._size = 0  # bytes written so far
        self._at_end = True  # the file's position is its end (no read since the last append)

    def append(self, text: str) -> tuple[int, int]:
        """Write ``text`` at the end of the file; return its place."""
        if self._f is None:
            fd, self.path = tempfile.mkstemp(prefix="formac-save-", suffix=".txt")
            self._f = os.fdopen(fd, "w+b")
            self._finalizer = weakref.finalize(self, _remove, self._f, self.path)
            self._size = 0
            self._at_end = True
        data = text.encode("utf-8")
        if not self._at_end:  # (a seek would also flush what is buffered: only after a read)
            self._f.seek(0, os.SEEK_END)
            self._at_end = True
        offset = self._size
        self._f.write(data)
        self._size += len(data)
        return offset, len(data)

    def read(self, place: tuple[int, int]) -> str:
        """The text at ``place`` (as :meth:`append` returned it)."""
        offset, size = place
        self._at_end = False
        self._f.seek(offset)
        return self._f.read(size).decode("utf-8")

    def flush(self) -> None:
        if self._f is not None:
            self._f.flush()

    def close(self) -> None:
        """Remove the file (a closed WorkFile can be appended to again)."""
        if self._finalizer is not None:
            self._finalizer()
        self.path = None
        self._f = None
        self._finalizer = None
