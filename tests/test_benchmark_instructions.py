"""The workloads of benchmarks/instructions.py still run (without valgrind):
the script counts instructions of code kept as text, which nothing else
would notice breaking when the API changes."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

from formac.core.term import Term

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "instructions.py"


def _module():
    spec = importlib.util.spec_from_file_location("bench_instructions", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MOD = _module()


@pytest.mark.parametrize("name", list(MOD.WORKLOADS))
def test_workload_runs(name, monkeypatch):
    _, _, code = MOD.WORKLOADS[name]
    monkeypatch.setitem(os.environ, "FORMAC_REPS", "1")
    namespace: dict = {}
    exec(compile(MOD.setup() + code, f"<{name}>", "exec"), namespace)
    if "src" in namespace:  # the Appendix A workloads read the script
        assert "ROTOR1" in namespace["src"]
    else:  # the kernel workloads keep their input (and the steps a result)
        assert isinstance(namespace.get("keep", namespace.get("e")), Term)
