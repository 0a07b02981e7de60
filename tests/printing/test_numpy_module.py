"""Modules of functions with positional arguments (numpy_code.module): leaves
bound by position, computed quantities, shapes for one state and batches."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

from formac import NoRuleError, evaluate, parse, sym
from formac.printing import cse as cse_mod
from formac.printing.numpy_code import Function, Result, module

P = parse
T, Q, U, M = sym("T"), sym("Q"), sym("U"), sym("M")
TORQUE = sym("T", (1,))  # the torque T(1): another leaf than the time T


def run(mod, name, *args, namespace=None):
    ns = dict(namespace or {})
    exec(mod.source, ns)
    return ns[name](*args)


def simple(computed=(), entries=None, bindings=None):
    bindings = bindings or {T: "t", Q: "y[0]", U: "y[1]", M: "p[0]", TORQUE: "p[1]"}
    entries = entries or {(1,): P("T*Q + T(1)"), (2,): P("M*U")}
    dims = (max(i for i, in entries),)
    f = Function("f", ("t", "y", "p"), (Result("Z", dims, entries),), batch="y[0]")
    return module([f], bindings, computed)


def test_leaves_are_bound_by_position_and_time_is_not_the_torque():
    mod = simple()
    assert "    T = t\n" in mod.source and "    T_1 = p[1]\n" in mod.source
    (z,) = run(mod, "f", 2.0, [3.0, 5.0], [7.0, 11.0])
    # Z(1) = T*Q + T(1) = 2*3 + 11, Z(2) = M*U = 7*5; a vector of one state is a list
    assert z == [17.0, 35.0] and all(type(v) is float for v in z)


def test_a_batch_has_the_batch_axes_constant_entries_too():
    mod = simple(entries={(1,): P("Q*U"), (2,): P("M"), (3,): P("2")})
    (z,) = run(mod, "f", 0.0, np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]), [7.0, 0.0])
    assert z.shape == (3, 3)
    assert z.tolist() == [[4.0, 10.0, 18.0], [7.0, 7.0, 7.0], [2.0, 2.0, 2.0]]
    (z,) = run(mod, "f", 0.0, [1.0, 4.0], [7.0, 0.0])
    assert z == [4.0, 7.0, 2.0] and type(z[2]) is float  # the constant 2 written as 2.0


def test_computed_quantities_come_once_and_only_where_needed():
    computed = [(sym("S"), P("SIN(Q)")), (sym("S2"), P("S**2")), (sym("UNUSED"), P("COS(U)"))]
    mod = simple(computed, {(1,): P("S2 + S"), (2,): P("S2*M")})
    assert "    S = np.sin(Q)\n" in mod.source and "UNUSED" not in mod.source
    assert mod.source.count("np.sin") == 1
    (z,) = run(mod, "f", 0.0, [0.5, 0.0], [3.0, 0.0])
    s = math.sin(0.5)
    assert z == pytest.approx([s * s + s, 3 * s * s], rel=1e-15)


def test_names_that_are_no_python_or_clash_get_positional_locals():
    # y clashes with the argument y; E_1 and E(1) flatten to one name; A#B is no Python
    leaves = [sym("y"), sym("E_1"), sym("E", (1,)), sym("A#B"), sym("lambda")]
    bindings = {x: f"y[{i}]" for i, x in enumerate(leaves)}
    total = leaves[0] + 2 * leaves[1] + 3 * leaves[2] + 5 * leaves[3] + 7 * leaves[4]
    f = Function("f", ("t", "y", "p"), (Result("Z", (), {(): total}),), batch="y[0]")
    mod = module([f], bindings)
    for line in ("_L1 = y[0]", "E_1 = y[1]", "_L2 = y[2]", "_L3 = y[3]", "_L4 = y[4]"):
        assert f"    {line}\n" in mod.source
    (z,) = run(mod, "f", 0.0, [1.0, 10.0, 100.0, 1000.0, 10000.0], [])
    assert z == 1 + 20 + 300 + 5000 + 70000


def test_a_leaf_neither_bound_nor_computed_is_an_error():
    with pytest.raises(NoRuleError, match="f: MX is neither bound to an input nor computed"):
        simple(entries={(1,): P("MX*Q")})


def test_an_entry_outside_the_shape_is_an_error():
    f = Function("f", ("y",), (Result("Z", (2,), {(3,): P("Q")}),))
    with pytest.raises(NoRuleError, match=r"f: the entry \(3,\) of Z is outside its shape"):
        module([f], {Q: "y[0]"})


def test_the_math_namespace_replaces_np():
    calls = []

    def sin(x):
        calls.append(x)
        return math.sin(x)

    mod = simple([(sym("S"), P("SIN(Q)"))], {(1,): P("S"), (2,): P("S*U")})
    (z,) = run(mod, "f", 0.0, [0.25, 2.0], [0.0, 0.0],
               namespace={"np": types.SimpleNamespace(sin=sin)})
    assert calls == [0.25] and z[1] == pytest.approx(2 * math.sin(0.25), rel=1e-15)


def test_values_agree_with_eval_at_random_points():
    rng = np.random.default_rng(3)
    computed = [(sym("C"), P("COS(Q) + ATAN2(U, M)")), (sym("D"), P("C**2/(1 + U**2)"))]
    entries = {(1, 1): P("D*C - T"), (1, 2): P("SQRT(1 + D) * T(1)"),
               (2, 1): P("ACOS(TANH(C))"), (2, 2): P("(1 + C)**(1/3)")}
    f = Function("g", ("t", "y", "p"), (Result("X", (2, 2), entries),), batch="y[0]")
    mod = module([f], {T: "t", Q: "y[0]", U: "y[1]", M: "p[0]", TORQUE: "p[1]"}, computed)
    for _ in range(10):
        t, q, u, m, tq = rng.uniform(0.1, 1.0, 5)
        (x,) = run(mod, "g", t, [q, u], [m, tq])
        vals = {T: t, Q: q, U: u, M: m, TORQUE: tq}
        c = evaluate(computed[0][1], vals, exact=False)
        vals[sym("C")] = c
        vals[sym("D")] = evaluate(computed[1][1], vals, exact=False)
        want = [[evaluate(entries[i, k], vals, exact=False) for k in (1, 2)] for i in (1, 2)]
        np.testing.assert_allclose(x, want, rtol=1e-14)


def test_single_assignment_lets_nodes_that_read_computed_names_be_shared():
    s = sym("S")
    shared = P("(S + M)**2")
    pairs = [(s, P("SIN(Q)")), (sym("A"), shared * U), (sym("B"), shared + U)]
    # the general schedule may not share (S + M)**2: it reads the assigned S
    plain = cse_mod.schedule(pairs, cse=True)
    assert all(step.target is not None for step in plain.steps)
    single = cse_mod.schedule(pairs, cse=True, single=True)
    # S first, then the temporary T1 = (S + M)**2 that reads it, then A and B
    assert [(step.target, step.temp) for step in single.steps] == [
        (s, None), (None, "T1"), (sym("A"), None), (sym("B"), None)]
    assert single.steps[1].rhs is shared
    with pytest.raises(NoRuleError, match="assigned twice"):
        cse_mod.schedule([(s, P("Q")), (s, P("U"))], cse=True, single=True)
