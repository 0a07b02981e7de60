"""Appendix A run unchanged by the interpreter, checked against Appendix B.

Three independent checks of the interpreter's results:

* every X(J,K) and Y(2) is the *same canonical term* as the statement parsed
  from the transcription of the punched deck (appendix_b.f);
* the same pairs agree when evaluated exactly at random rational points;
* all 49 X and all 7 Y (only Y(2) survives in the scan) agree numerically
  with the hand-written Newton-Euler/Kane reference in
  ``tests/rotor_example/newton_euler.py``, which uses no symbolic code.
"""

from __future__ import annotations

import io
import math
import os
import random
from fractions import Fraction

import numpy as np
import pytest

import formac
from formac.core.graph import postorder
from formac.core.term import SYM
from formac.lang.interp import Interpreter
from formac.lang.parser import parse_program
from tests.conftest import appendix_b_statements, paper_file
from tests.rotor_example.newton_euler import xy_newton_euler


@pytest.fixture(scope="module")
def session():
    src = paper_file("appendix_a.formac").read_text()
    out = io.StringIO()
    it = Interpreter(printer="linear", out=out)
    it.run(parse_program(src, "appendix_a.formac"))
    folder = it.workfile.path
    it.close()
    return it, out.getvalue(), folder


@pytest.fixture(scope="module")
def values(session):
    return session[0].values()


STATEMENTS = appendix_b_statements()  # (a missing file fails the collection)


def test_appendix_b_has_the_49_x_and_y2():
    names = [lhs for lhs, _ in appendix_b_statements()]
    assert names[:49] == [f"X({j},{k})" for j in range(1, 8) for k in range(1, 8)]
    assert names[49:] == ["Y(2)"]


@pytest.mark.parametrize(("lhs", "rhs"), STATEMENTS, ids=[s[0] for s in STATEMENTS])
def test_value_is_the_punched_statement(values, lhs, rhs):
    assert values[lhs] is formac.parse(rhs)


def _atoms(*terms):
    found = set()
    for t in terms:
        found.update(n for n in postorder(t) if n.head is SYM)
    return sorted(found, key=formac.linear)


@pytest.mark.parametrize(("lhs", "rhs"), STATEMENTS, ids=[s[0] for s in STATEMENTS])
def test_value_agrees_at_random_rational_points(values, lhs, rhs):
    got, want = values[lhs], formac.parse(rhs)
    rng = random.Random(lhs)
    for _ in range(3):
        point = {a: Fraction(rng.randint(-50, 50), rng.randint(1, 9)) for a in _atoms(got, want)}
        assert formac.evaluate(got, point) == formac.evaluate(want, point)


def _numeric_point(rng):
    q = rng.uniform(-math.pi, math.pi)
    params = {
        "MB": rng.uniform(1, 10), "MR": rng.uniform(1, 10),
        "BETA": [rng.uniform(1, 5) for _ in range(3)], "RHO": [rng.uniform(1, 5) for _ in range(3)],
        "B": [rng.uniform(-2, 2) for _ in range(3)], "R": [rng.uniform(-2, 2) for _ in range(3)],
        "F": [rng.uniform(-1, 1) for _ in range(3)], "T": [rng.uniform(-1, 1) for _ in range(3)],
    }
    u = [rng.uniform(-1, 1) for _ in range(7)]
    names = {"MB": params["MB"], "MR": params["MR"], "SQ": math.sin(q), "CQ": math.cos(q)}
    for key in ("BETA", "RHO", "B", "R", "F", "T"):
        for i in range(3):
            names[f"{key}({i + 1})"] = params[key][i]
    for i in range(7):
        names[f"U({i + 1})"] = u[i]
    point = {formac.parse(k): v for k, v in names.items()}
    return q, np.array(u), params, point


def test_all_x_and_y_match_the_newton_euler_reference(values):
    rng = random.Random(1977)
    for _ in range(3):
        q, u, params, point = _numeric_point(rng)
        x_ref, y_ref = xy_newton_euler(q, u, params)
        x = np.array([[formac.evaluate(values[f"X({j},{k})"], point, exact=False)
                       for k in range(1, 8)] for j in range(1, 8)])
        y = np.array([formac.evaluate(values[f"Y({j})"], point, exact=False)
                      for j in range(1, 8)])
        np.testing.assert_allclose(x, x_ref, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(y, y_ref, rtol=1e-10, atol=1e-10)


def test_outputs_in_script_order(session):
    it = session[0]
    printed = [lhs for lhs, _ in it.printed]
    punched = [lhs for lhs, _ in it.punched]
    xs = [f"X({j},{k})" for j in range(1, 8) for k in range(1, 8)]
    assert printed[:7] == [f"E({j})" for j in range(1, 8)]
    assert [p for p in printed[7:] if p.startswith("X")] == xs
    assert [p for p in printed if p.startswith("Y")] == [f"Y({j})" for j in range(1, 8)]
    assert [p for p in punched if p.startswith("X")] == xs
    assert len(it.outputs) == len(printed) + len(punched)


def test_linear_output_reads_back(session):
    it, text, _ = session
    lines = text.splitlines()
    assert len(lines) == 7 + 49 + 7
    for line, (lhs, value) in zip(lines, it.printed, strict=True):
        name, rhs = line.split(" = ", 1)
        assert name == lhs
        assert formac.parse(rhs) is value


def test_x_is_symmetric(values):
    for j in range(1, 8):
        for k in range(1, 8):
            assert values[f"X({j},{k})"] is values[f"X({k},{j})"]


def test_atomized_names_are_atoms_again_and_save_file_is_gone(session):
    it, _, folder = session
    bound = {formac.linear(k) for k in it.bindings}
    for gone in ("X(1,1)", "Y(2)", "XE(3)", "E(4)", "AB(1)", "TR(3)", "ALR(2)", "IR(1,2)",
                 "CR(3,3)"):
        assert gone not in bound
    for kept in ("P1(1)", "OB(1)", "VB(2)", "VR(3)"):  # never ATOMIZEd by the script
        assert kept in bound
    assert folder is not None  # SAVE(E(J)) used the work file ...
    assert not os.path.exists(folder)  # ... and close() removed it
    assert not it.saved


def test_every_chain_rule_declared(session):
    rules = session[0].rules
    assert len(rules) == 8  # DIFF(U(1..7)) and DIFF(Q)
    assert rules.get(formac.sym("U", (3,)))[1] is formac.sym("UD", (3,))
    assert formac.linear(rules.get(formac.sym("Q"))[1], {"U"}) == "U(4).(T)"
