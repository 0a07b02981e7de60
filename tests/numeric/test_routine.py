"""The compiled numpy routine (formac.numeric.routine): the printer's code for
random terms agrees with EVAL, for one state and for batches."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from formac import FormacEvalError, evaluate, fn, impl, num, sym
from formac.numeric.routine import compile_function
from tests.printing.helpers import assert_close, magnitude, rotor_assignments

T = sym("T")
LEAVES = [sym("A"), sym("B"), sym("C"), sym("X", (1,)), sym("X", (3,)), sym("Y", (2, 1)),
          impl(sym("Q"), [T], (1,)), impl(sym("U", (2,)), [T], (1,)), impl(sym("P"), [T])]
NUMBERS = [num(n) for n in (-3, -2, -1, 1, 2, 5)] + [num(Fraction(1, 3)), num(Fraction(-5, 2)),
                                                     num(0.75)]


def _extend(sub):
    pair = st.tuples(sub, sub)
    return st.one_of(
        pair.map(lambda p: p[0] + p[1]),
        pair.map(lambda p: p[0] - p[1]),
        pair.map(lambda p: p[0] * p[1]),
        st.tuples(sub, st.integers(2, 3)).map(lambda p: p[0] ** p[1]),
        st.tuples(sub, st.sampled_from(LEAVES), st.integers(1, 2)).map(
            lambda p: p[0] / p[1] ** p[2]),  # leaves are in [0.5, 2]: never 0
        pair.map(lambda p: p[0] / (1 + p[1] ** 2)),
        sub.map(lambda x: fn("SIN", x)),
        sub.map(lambda x: fn("COS", x)),
        sub.map(lambda x: fn("ATAN", x)),
        pair.map(lambda p: fn("ATAN2", p[0], p[1])),
        # ACOS away from +-1, where one ulp of its argument is a large error
        sub.map(lambda x: fn("ACOS", fn("TANH", x) / 2)),
        sub.map(lambda x: fn("EXP", fn("SIN", x))),
        sub.map(lambda x: fn("SQRT", 2 + fn("COS", x))),
        sub.map(lambda x: (1 + x ** 2) ** Fraction(1, 3)),
        sub.map(lambda x: (2 + fn("SIN", x)) ** sym("A")),
    )


TERMS = st.recursive(st.sampled_from(LEAVES + NUMBERS), _extend, max_leaves=14)
VALUES = st.lists(st.floats(0.5, 2.0), min_size=len(LEAVES), max_size=len(LEAVES))


def _check(term, floats, cse):
    values = dict(zip(LEAVES, floats, strict=True))
    try:
        want = evaluate(term, values, exact=False)
    except (FormacEvalError, OverflowError):
        assume(False)
    scale = magnitude(term, values)
    assume(np.isfinite(scale) and scale < 1e200)
    routine = compile_function([("Z", term)], name="f", cse=cse)
    (got,) = routine.call_terms(values)
    assert_close(float(got), float(want), scale, 1e-12, str(term))
    return routine, values, got


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(TERMS, VALUES)
def test_random_terms_match_eval(term, floats):
    _check(term, floats, cse=False)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(TERMS, VALUES)
def test_random_terms_match_eval_with_cse(term, floats):
    _check(term, floats, cse=True)


@pytest.mark.slow
@settings(max_examples=50, deadline=None)
@given(TERMS, VALUES)
def test_batches_match_one_state(term, floats):
    routine, values, _ = _check(term, floats, cse=True)
    batch = {t: np.array([v, v * 1.25, v * 0.8]) for t, v in values.items()}
    (gb,) = routine.call_terms(batch)
    gb = np.broadcast_to(gb, (3,))
    for k in range(3):
        one = {t: float(a[k]) for t, a in batch.items()}
        (g1,) = routine.call_terms(one)
        assert gb[k] == pytest.approx(float(g1), rel=1e-13, abs=1e-300)


def test_rotor_one_state_and_batch():
    deck = list(rotor_assignments())
    routine = compile_function(deck, cse=True)
    rng = np.random.default_rng(0)
    leaves = [t for v in routine.inputs for t in v.leaves.values()]
    n = 5
    batch = {t: rng.uniform(-1, 1, n) for t in leaves}
    X, Y = routine.call_terms(batch)
    assert X.shape == (7, 7, n) and Y.shape == (2, n)
    for k in range(n):
        one = {t: float(a[k]) for t, a in batch.items()}
        x1, y1 = routine.call_terms(one)
        assert x1.shape == (7, 7) and y1.shape == (2,)
        np.testing.assert_allclose(X[..., k], x1, rtol=1e-14, atol=1e-15)
        for (lhs, rhs) in deck:
            ref = evaluate(rhs, one, exact=False)
            idx = tuple(int(i) - 1 for i in lhs[2:-1].split(","))
            got = (x1 if lhs[0] == "X" else y1)[idx]
            assert_close(float(got), ref, magnitude(rhs, one), 1e-12, lhs)
        assert y1[0] == 0.0  # never assigned
    # one state given as numpy arrays (the fast path turns them into lists)
    args = routine.arguments({t: float(a[0]) for t, a in batch.items()})
    x2, _ = routine(*args)
    np.testing.assert_allclose(x2, X[..., 0], rtol=1e-14, atol=1e-15)
