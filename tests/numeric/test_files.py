"""The one atomic writer, and the numeric layer's numpy-free parts."""

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from formac.numeric.files import write_atomic

REPO = Path(__file__).resolve().parents[2]


def test_text_bytes_permissions_and_folders(tmp_path):
    path = tmp_path / "new" / "folder" / "out.txt"
    old = os.umask(0o027)
    try:
        write_atomic(path, "A+B\n", parents=True)
    finally:
        os.umask(old)
    assert path.read_text() == "A+B\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640  # what open() would give, not 0o600
    write_atomic(path, b"\x89PNG\r\n", mode=0o604)
    assert path.read_bytes() == b"\x89PNG\r\n" and stat.S_IMODE(path.stat().st_mode) == 0o604
    with pytest.raises(FileNotFoundError):
        write_atomic(tmp_path / "missing" / "x.txt", "x")


@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()])
def test_a_failed_write_keeps_the_old_file_whole(tmp_path, monkeypatch, error):
    path = tmp_path / "out.txt"
    write_atomic(path, "old text\n")

    def fail(*args):
        raise error

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(type(error)):
        write_atomic(path, "new text\n")
    assert path.read_text() == "old text\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]  # no temporary left


def test_import_formac_and_the_writer_load_no_numpy():
    code = ("import sys, formac, formac.numeric, formac.numeric.files, formac.numeric.status, "
            "formac.numeric.labels\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'scipy'))\n"
            "assert not bad, bad\n"
            "assert callable(formac.numeric.write_atomic)\n")
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
