"""Shared test helpers: where the paper's files are."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def paper_file(name: str) -> Path:
    """A file of ``shared/paper`` (Appendix A/B transcriptions).

    Looked for in ``$FORMAC_PAPER_DIR``, then ``<repo>/../shared/paper`` (where
    CI puts it) and ``/work/shared/paper``.  Missing: the test fails in CI
    (``CI=true``) and is skipped, with the reason, on a developer's machine.
    """
    candidates = []
    if os.environ.get("FORMAC_PAPER_DIR"):
        candidates.append(Path(os.environ["FORMAC_PAPER_DIR"]))
    candidates += [REPO.parent / "shared" / "paper", Path("/work/shared/paper")]
    for d in candidates:
        if (d / name).is_file():
            return d / name
    msg = f"{name} not found in {', '.join(map(str, candidates))}"
    if os.environ.get("CI") == "true":
        pytest.fail(msg)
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
