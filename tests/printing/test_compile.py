"""The generated code really compiles and computes what the numpy code does.

The deck is Appendix B (49 X(J,K) and Y(2)) plus two statements long enough to
be split (W, a 330-term sum; V = MR*W; L, two products each too long for
its cards), one with rational coefficients (P,
which is also checked against the formula computed here by hand, so ``1/3``
written as an integer division, 0, would fail), and Z with the two-argument
ATAN2 and ACOS (the states are in [-1, 1], so ACOS(SQ/2) is defined).  gfortran
compiles it as a SUBROUTINE
with a generated driver program, single precision with ``-std=legacy`` and
double with ``-std=f2008``; gcc compiles the C function, called through
ctypes.  Both are run at random states and compared with the numpy printer's
function.  Without the compilers these tests skip, except in CI (CI=true),
where they fail.
"""

from __future__ import annotations

import ctypes
import subprocess
from functools import lru_cache

import numpy as np
import pytest

from formac import parse
from formac.numeric.routine import compile_function
from formac.printing import c as c_printer
from formac.printing import cse as cse_mod
from formac.printing import fortran
from formac.printing.names import Namer
from tests.printing.helpers import (
    assert_close,
    compiler,
    long_sum,
    magnitude,
    rotor_assignments,
    two_long_terms,
)

STATES = 3


RATIONAL = "MR/3+2*B(1)**2/7-B(2)*R(3)/(3*MR)+(B(3)+R(1))**2/5"


def deck():
    return [*rotor_assignments(), ("W", long_sum()), ("V", parse("MR") * long_sum()),
            ("L", two_long_terms()), ("P", parse(RATIONAL)),
            ("Z", parse("ATAN2(B(1), -CQ) + ACOS(SQ/2)"))]


def rational_by_hand(vals) -> float:
    """P of the deck, computed in Python floats from its formula (not by formac)."""
    def v(text):
        return vals[parse(text)]

    mr, b1, b2, b3, r1, r3 = (v(x) for x in ("MR", "B(1)", "B(2)", "B(3)", "R(1)", "R(3)"))
    return mr / 3 + 2 * b1**2 / 7 - b2 * r3 / (3 * mr) + (b3 + r1) ** 2 / 5


def check_rational(got: float, vals, rtol: float) -> None:
    want = rational_by_hand(vals)
    assert abs(got - want) <= rtol * max(1.0, abs(want)), f"P = {got}, by hand {want}"


def states(variables):
    """Random values for every input leaf, ``STATES`` times."""
    rng = np.random.default_rng(1977)
    out = []
    for _ in range(STATES):
        vals = {}
        for v in variables:
            if not v.output:
                for t in v.leaves.values():
                    vals[t] = float(rng.uniform(-1.0, 1.0))
        out.append(vals)
    return out


@lru_cache(maxsize=1)
def _numpy_routine():
    return compile_function(deck())


def expected(vals):
    """Per output leaf: (numpy value, error scale)."""
    routine = _numpy_routine()
    results = routine.call_terms(vals)
    out = {}
    for v, value in zip(routine.outputs, results, strict=True):
        for idx, t in v.leaves.items():
            got = value[tuple(i - 1 for i in idx)] if idx else value
            rhs = {cse_mod.lhs_term(lhs): r for lhs, r in deck()}[t]
            out[t] = (float(got), magnitude(rhs, vals))
    return out


def _literal(x: float, double: bool) -> str:
    return f"{x:.17E}".replace("E", "D") if double else f"{x:.9E}"


def _driver(variables, all_vals, double: bool) -> tuple[str, list]:
    kind = "DOUBLE PRECISION" if double else "REAL"
    fmt = "'(ES26.17E3)'" if double else "'(ES16.8E2)'"
    names = [fortran.element(v.ident, v.dims) for v in variables]
    lines = ["      PROGRAM DRIVER", "      IMPLICIT NONE"]
    lines += fortran.cards([f"{kind} ", *",".join(names).replace(",", ",\x00").split("\x00")])
    order = []
    for vals in all_vals:
        for v in variables:
            if not v.output:
                for idx, t in v.leaves.items():
                    name = fortran.element(v.ident, idx)
                    lines.append(f"      {name} = {_literal(vals[t], double)}")
        args = [v.ident for v in variables]
        lines += fortran.cards(["CALL ROTOR(", *",".join(args).replace(",", ",\x00").split("\x00"),
                                ")"])
        for v in variables:
            if v.output:
                for idx, t in v.leaves.items():
                    lines.append(f"      WRITE(*,{fmt}) {fortran.element(v.ident, idx)}")
                    order.append(t)
    lines.append("      END")
    assert all(len(x) <= 72 for x in lines)
    return "\n".join(lines) + "\n", order


def _run(cmd, cwd):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, f"{' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr}"
    return r


@pytest.mark.slow
@pytest.mark.parametrize("cse", [False, True], ids=["plain", "cse"])
@pytest.mark.parametrize("double", [False, True], ids=["single", "double"])
def test_gfortran_compiles_and_agrees(tmp_path, double, cse):
    gfortran = compiler("gfortran")
    variables = cse_mod.plan(deck(), Namer("fortran")).variables
    all_vals = states(variables)
    (tmp_path / "rotor.f").write_text(fortran.subroutine(deck(), double=double, cse=cse))
    driver, order = _driver(variables, all_vals, double)
    (tmp_path / "driver.f").write_text(driver)
    std = "-std=f2008" if double else "-std=legacy"
    r = _run([gfortran, "-ffixed-form", std, "-Wall", "-o", "rotor", "rotor.f", "driver.f"],
             tmp_path)
    assert "Warning" not in r.stderr, r.stderr
    out = _run([str(tmp_path / "rotor")], tmp_path).stdout.split()
    assert len(out) == len(order)
    rtol = 1e-12 if double else 1e-5
    per_state = len(order) // STATES
    for k, vals in enumerate(all_vals):
        want = expected(vals)
        for i in range(per_state):
            t = order[k * per_state + i]
            value, scale = want[t]
            assert_close(float(out[k * per_state + i]), value, scale, rtol, f"state {k}: {t}")
        check_rational(float(out[k * per_state + order.index(parse("P"))]), vals, 10 * rtol)


@pytest.mark.parametrize("cse", [False, True], ids=["plain", "cse"])
def test_c_compiles_and_agrees(tmp_path, cse):
    gcc = compiler("gcc")
    src = c_printer.function(deck(), cse=cse)
    (tmp_path / "rotor.c").write_text(src)
    r = _run([gcc, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-shared", "-fPIC",
              "-o", "librotor.so", "rotor.c", "-lm"], tmp_path)
    assert r.stderr == "", r.stderr
    lib = ctypes.CDLL(str(tmp_path / "librotor.so"))
    variables = cse_mod.plan(deck(), Namer("c")).variables
    for vals in states(variables):
        checked = False
        args, outs = [], []
        for v in variables:
            if v.dims:
                a = np.zeros(v.dims)
                if not v.output:
                    for idx, t in v.leaves.items():
                        a[tuple(i - 1 for i in idx)] = vals[t]
                args.append(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
                outs.append((v, a))
            elif v.output:
                a = np.zeros(1)
                args.append(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
                outs.append((v, a))
            else:
                args.append(ctypes.c_double(vals[v.leaves[()]]))
        lib.rotor.restype = None
        lib.rotor(*args)
        want = expected(vals)
        for v, a in outs:
            if not v.output:
                continue
            for idx, t in v.leaves.items():
                got = a[tuple(i - 1 for i in idx)] if idx else a[0]
                value, scale = want[t]
                assert_close(float(got), value, scale, 1e-12, f"C {t}")
                if t is parse("P"):
                    check_rational(float(got), vals, 1e-12)
                    checked = True
        assert checked
