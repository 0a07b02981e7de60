"""Shared test helpers: the paper's files, and the rule for a missing tool."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
PAPER = REPO / "examples" / "paper"


def paper_file(name: str) -> Path:
    """A file of ``examples/paper`` (the transcriptions of the paper's Appendix
    A program and Appendix B deck).  They are part of the repository, so a
    missing one fails the test, in CI and everywhere else."""
    path = PAPER / name
    if not path.is_file():
        pytest.fail(f"{path} is missing (the paper's files are part of the repository)")
    return path


def unavailable(msg: str):
    """A tool the test needs is missing: fail in CI (``CI=true``, where
    ``.ci/run`` installs it), skip with the reason elsewhere."""
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true but {msg}")
    pytest.skip(msg)


def appendix_b_statements() -> list[tuple[str, str]]:
    """``(lhs, rhs)`` text of every statement of appendix_b.f."""
    out = []
    for line in paper_file("appendix_b.f").read_text().splitlines():
        if not line.strip() or line[0] in "Cc*":
            continue
        lhs, rhs = line.split("=", 1)
        out.append((lhs.strip(), rhs.strip()))
    return out
