"""Shared test helpers: where the paper's files are; and the fast selection.

``python -m pytest`` runs the fast selection: every test but those marked
``slow`` (each takes seconds: long simulations, fuzzing, deep terms, large
property searches).  ``python -m pytest --all`` runs everything, as CI does
(``CI=true`` implies ``--all``); ``-m`` chooses as usual (``-m slow`` runs
only the slow ones).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def pytest_addoption(parser):
    parser.addoption("--all", action="store_true",
                     help="run the slow tests too (CI=true does; by default they are left out)")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes seconds; left out unless --all, CI=true "
                                       "or -m chooses it")


def run_everything(config) -> bool:
    """True when the slow tests run: ``--all``, ``CI=true``, or an ``-m``."""
    return bool(config.getoption("--all") or os.environ.get("CI") == "true"
                or config.option.markexpr)


def pytest_collection_modifyitems(config, items):
    if run_everything(config):
        return
    slow = [item for item in items if item.get_closest_marker("slow")]
    if slow:
        items[:] = [item for item in items if not item.get_closest_marker("slow")]
        config.hook.pytest_deselected(items=slow)
        config._formac_slow = len(slow)


def pytest_terminal_summary(terminalreporter, config):
    n = getattr(config, "_formac_slow", 0)
    if n:
        terminalreporter.write_line(f"{n} slow tests left out of this fast selection; "
                                    "python -m pytest --all runs them too")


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
