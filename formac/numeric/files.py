"""The one atomic writer of the project (numpy-free).

:func:`write_atomic` writes through a temporary file in the target's folder
and :func:`os.replace`, so a reader sees either the old file or the whole new
one: a run that fails, or is interrupted, midway never leaves a half-written
file in place of a good one.
"""

from __future__ import annotations

import os
import tempfile

__all__ = ["write_atomic"]


def write_atomic(path, data: str | bytes, mode: int | None = None, *,
                 parents: bool = False) -> None:
    """Write ``data`` (text, or bytes) to ``path`` atomically.

    Parameters
    ----------
    path : str or path-like
        The file to (re)place.
    data : str or bytes
        Text is written as UTF-8 with ``"\\n"`` line ends.
    mode : int, optional
        The new file's permissions; by default those a plain ``open()`` would
        give it (0o666 less the umask; a temporary file alone would be 0o600).
    parents : bool
        Make the folder (and its parents) first when it does not exist
        (otherwise a missing folder is an OSError, as for ``open()``).
    """
    folder = os.path.dirname(os.path.abspath(path))
    if parents:
        os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".formac-", suffix=".tmp", dir=folder)
    try:
        if isinstance(data, bytes):
            f = os.fdopen(fd, "wb")
        else:
            f = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
        with f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _umask_mode() if mode is None else mode)
        os.replace(tmp, path)
    except BaseException:  # also KeyboardInterrupt: never leave the temporary behind
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def _umask_mode() -> int:
    umask = os.umask(0o022)  # (the umask can only be read by setting it)
    os.umask(umask)
    return 0o666 & ~umask
