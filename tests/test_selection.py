"""The fast selection (tests/conftest.py): ``python -m pytest`` leaves out the
tests marked ``slow``; ``--all``, ``CI=true`` or an ``-m`` brings them back;
the README's test command, which ``.ci/run`` runs, runs everything."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from tests.conftest import REPO

MODULE = "tests/core/test_deep.py"  # a module with slow and fast tests


def _collected(*args, ci: bool = False) -> set[str]:
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci:
        env["CI"] = "true"
    # (the project's addopts has -q, which with this -q lists files, not tests)
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                           "-o", "addopts=--import-mode=importlib", "-p", "no:cacheprovider",
                           MODULE, *args], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return {line for line in proc.stdout.splitlines() if "::" in line}


@pytest.mark.slow
def test_slow_tests_are_left_out_unless_asked_for():
    fast = _collected()
    everything = _collected("--all")
    slow = _collected("-m", "slow")
    assert fast and slow
    assert fast | slow == everything and not fast & slow
    assert _collected(ci=True) == everything  # CI runs the whole suite
    assert f"{MODULE}::test_nest_prints" in slow


def test_the_readme_test_command_is_what_ci_runs_and_runs_everything():
    readme = (REPO / "README.md").read_text()
    command = re.search(r"^python -m pip install -e '\.\[test\]' && .*$", readme, re.M).group()
    assert command.endswith("python -m pytest --all")
    ci = (REPO / ".ci" / "run").read_text()
    assert command.replace("pip install -e", "pip install -q -e") in ci.splitlines()
