"""Shared test helpers: the paper's files, the rule for a missing tool, what
the command line prints for a script with an error, and runs in fresh
processes with different hash seeds; and the fast selection.

``python -m pytest`` runs the fast selection: every test but those marked
``slow`` (each takes seconds: long simulations, fuzzing, deep terms, large
property searches).  ``python -m pytest --all`` runs everything, as CI does
(``CI=true`` implies ``--all``); ``-m`` chooses as usual (``-m slow`` runs
only the slow ones).
"""

from __future__ import annotations

import importlib
import os
import re
import shutil
import subprocess
import sys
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


def importable(module: str, install: str):
    """The module ``module``, imported, or :func:`unavailable` saying how to
    ``install`` it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        unavailable(f"{module} is not installed ({install})")


def installed(program: str, without: str) -> str:
    """The path of ``program`` on PATH, or :func:`unavailable` saying what is
    not tested ``without`` it."""
    path = shutil.which(program)
    if path is None:
        unavailable(f"{program} is not installed: {without}")
    return path


def expected_report(path: Path) -> str:
    """What the command line prints for the invalid script ``path``: each
    ``FILE:LINE:COLUMN: ...`` line of its ``.err`` file (positions counted by
    hand), each followed by that line of the script and a caret under the
    column, built here from the script itself."""
    script = path.read_text().split("\n")
    out = []
    for entry in path.with_suffix(".err").read_text().splitlines():
        line, column = (int(x) for x in re.match(r"[^:]+:(\d+):(\d+): ", entry).groups())
        text = script[line - 1]
        assert "\t" not in text
        out += [entry, "    " + text, "    " + " " * (column - 1) + "^"]
    return "\n".join(out) + "\n"


def appendix_b_statements() -> list[tuple[str, str]]:
    """``(lhs, rhs)`` text of every statement of appendix_b.f."""
    out = []
    for line in paper_file("appendix_b.f").read_text().splitlines():
        if not line.strip() or line[0] in "Cc*":
            continue
        lhs, rhs = line.split("=", 1)
        out.append((lhs.strip(), rhs.strip()))
    return out


def outputs_for_hash_seeds(code: str, seeds=range(4)) -> dict[int, bytes]:
    """The standard output of ``python -c code`` run in a fresh process (in the
    repository's folder, so it imports this checkout) for each
    ``PYTHONHASHSEED`` of ``seeds``, side by side.  A run that fails, or prints
    nothing, fails the test."""
    procs = {}
    for seed in seeds:
        env = {**os.environ, "PYTHONHASHSEED": str(seed)}
        procs[seed] = subprocess.Popen([sys.executable, "-c", code], env=env, cwd=REPO,
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    outputs = {}
    for seed, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, f"PYTHONHASHSEED={seed}: {err.decode()}"
        assert out, f"PYTHONHASHSEED={seed} printed nothing"
        outputs[seed] = out
    return outputs


def assert_same_for_every_hash_seed(code: str, seeds=range(4)) -> bytes:
    """Run ``code`` as :func:`outputs_for_hash_seeds` does and check that every
    process printed the same bytes; return them."""
    outputs = outputs_for_hash_seeds(code, seeds)
    first_seed, first = next(iter(outputs.items()))
    for seed, out in outputs.items():
        assert out == first, f"PYTHONHASHSEED={seed} printed differently from {first_seed}"
    return first
