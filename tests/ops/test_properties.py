"""Hypothesis properties of the kernel operations over random terms.

The terms come from :mod:`formac.testing`, built with formac's own
constructors.  Four families:

* polynomial terms (:func:`formac.testing.polynomials`) of a few atoms and
  subscripted names (``A``, ``B``, ``C``, ``X(1)``, ``X(2)``): sums, products,
  integer powers 0..4, negation, exact scaling, with a bound on the total
  degree so that EXPAND stays small;
* rational terms (:func:`formac.testing.rational_functions`): the same with
  negative powers and quotients;
* terms with functions (:func:`formac.testing.terms` over chosen leaves):
  smooth functions (``SIN``, ``COS``, ``ATAN``, ``TANH``, and ``ATAN2`` away
  from its cut) of such polynomials, nested too, the implicit functions
  ``Q.(T)``, ``U(3).(T)`` and the derivative kernels ``Q(1).(T)``,
  ``U(3)(1).(T)``;
* any term (:func:`formac.testing.terms`, also with floats, and
  :func:`formac.testing.powers`): every head and shape of the kernel, for the
  structural properties and for those checked with
  :func:`formac.testing.assert_equal_terms`.

Each property is checked by EXACT evaluation with :func:`formac.evaluate` at
random rational points (``Fraction`` values), or, for terms with functions,
in floats with a relative tolerance; structural properties compare terms
with ``is`` (terms are interned).  Every test is derandomised, so a run is
reproducible; the budgets keep the file within a few tens of seconds
(``FORMAC_PROPERTY_SCALE`` multiplies them, ``FORMAC_PROPERTY_RANDOM=1`` draws
random examples: both for longer bug hunts).
"""

from __future__ import annotations

import importlib
import math
import os
from fractions import Fraction
from functools import reduce

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from formac import (
    ONE,
    ZERO,
    ChainRules,
    FormacZeroDivisionError,
    Term,
    add,
    coeff,
    denominator,
    deriv,
    evaluate,
    expand,
    fn,
    highpow,
    impl,
    lowpow,
    mul,
    neg,
    num,
    numerator,
    parse,
    postorder,
    power,
    replace,
    sub,
    sym,
    testing,
)
from formac.core.canon import SumBuilder, add_seq, content, linear_combination, mul_seq
from formac.core.graph import children, rebuild, rebuild_mapped
from formac.core.term import sweep
from formac.errors import FormacError

replace_module = importlib.import_module("formac.ops.replace")
coeff_module = importlib.import_module("formac.ops.coeff")

# hundreds of hypothesis examples per test, seconds each: left out of the fast selection
pytestmark = pytest.mark.slow

# A longer bug hunt: ``FORMAC_PROPERTY_SCALE=20`` runs twenty times the examples,
# ``FORMAC_PROPERTY_RANDOM=1`` draws them at random instead of from the fixed seed.
SCALE = float(os.environ.get("FORMAC_PROPERTY_SCALE", "1"))
RANDOM = bool(os.environ.get("FORMAC_PROPERTY_RANDOM"))


def budget(n: int):
    """Hypothesis settings with ``n`` examples (times SCALE), derandomised."""
    return settings(derandomize=not RANDOM, deadline=None,
                    max_examples=max(1, int(n * SCALE)),
                    database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ---- atoms and implicit functions ----------------------------------------------------

A, B, C, S, T = (sym(x) for x in "ABCST")
X1, X2 = sym("X", (1,)), sym("X", (2,))
POLY_ATOMS = (A, B, C, X1, X2)

Q_NAME, U3_NAME = sym("Q"), sym("U", (3,))


def q_kernel(order: int) -> Term:
    """``Q.(T)`` (order 0) and its derivative kernels ``Q(n).(T)``."""
    return impl(Q_NAME, [T], (order,))


def u3_kernel(order: int) -> Term:
    """``U(3).(T)`` (order 0) and its derivative kernels ``U(3)(n).(T)``."""
    return impl(U3_NAME, [T], (order,))


TRIG_ATOMS = (A, B, T, X1, q_kernel(0), q_kernel(1), u3_kernel(0), u3_kernel(1))
MAX_ORDER = 4  # derivative kernels given values at float points


def trig_point(t: float, others: dict) -> dict:
    """Values at time ``t``: ``Q.(T) = exp(t/2)`` and ``U(3).(T) = 1 - exp(-t)``,
    with all their derivatives, plus the values of the other atoms."""
    vals = dict(others)
    vals[T] = t
    for n in range(MAX_ORDER + 1):
        vals[q_kernel(n)] = 0.5**n * math.exp(t / 2)
        vals[u3_kernel(n)] = (1 - math.exp(-t)) if n == 0 else -((-1) ** n) * math.exp(-t)
    return vals


# ---- strategies ----------------------------------------------------------------------
#
# The terms come from formac.testing, the strategies the project offers its users,
# drawn over this file's atoms so that every name has a value at the points below.

COEFFS = st.fractions(min_value=-3, max_value=3, max_denominator=4)
NONZERO = COEFFS.filter(lambda c: c != 0)
MAX_DEGREE = 8


def polys(depth: int = 4, atoms: tuple = POLY_ATOMS):
    """Random polynomial terms (integer powers 0..4) of ``atoms``."""
    return testing.polynomials(st.sampled_from(atoms), depth=depth, max_degree=MAX_DEGREE)


def rationals(depth: int = 4, atoms: tuple = POLY_ATOMS):
    """Random rational terms (negative powers and quotients too) of ``atoms``."""
    return testing.rational_functions(st.sampled_from(atoms), depth=depth, max_degree=MAX_DEGREE)


#: Functions that are smooth on the whole real line, with bounded values: central
#: differences of terms made of them are accurate wherever they are taken.
SMOOTH = ("SIN", "COS", "ATAN", "TANH")


def _trig_leaves():
    small = polys(1, (A, B, T, q_kernel(0)))
    return st.one_of(
        testing.numbers(bound=3, max_denominator=4),
        st.sampled_from(TRIG_ATOMS),
        testing.elementary_functions(small, SMOOTH),
        # ATAN2 with a second argument >= 2: smooth, far from the branch cut
        st.builds(lambda y, x: fn("ATAN2", y, 2 + x**2), small, small),
    )


def trigs(depth: int = 3):
    """Random terms with functions (smooth ones, and ATAN2 away from its cut),
    implicit functions and derivative kernels: formac.testing.terms over the
    atoms, implicit functions and derivative kernels of :data:`TRIG_ATOMS`."""
    return testing.terms(depth=depth, leaves=_trig_leaves(), functions=SMOOTH,
                         exponents=(0, 3),
                         operations=("add", "mul", "pow", "neg", "scale", "fn"))


FRACTION_VALUES = st.fractions(min_value=-3, max_value=3, max_denominator=7).filter(
    lambda v: v != 0)


def rational_points(atoms: tuple = POLY_ATOMS):
    """Random exact points: a nonzero ``Fraction`` for each atom."""
    return st.fixed_dictionaries(dict.fromkeys(atoms, FRACTION_VALUES))


FLOAT_VALUES = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False).map(
    lambda v: round(v, 3))


def float_points():
    """Random float points for the trigonometric family (T included)."""
    return st.tuples(FLOAT_VALUES, st.fixed_dictionaries(
        dict.fromkeys((A, B, X1), FLOAT_VALUES))).map(lambda p: trig_point(*p))


def exact(e: Term, point: dict):
    """EVAL(e) at an exact point; the example is rejected on a zero denominator."""
    try:
        return evaluate(e, point)
    except FormacZeroDivisionError:
        assume(False)


def replaced(e: Term, *pairs, **options) -> Term:
    """REPLACE; the example is rejected when the result divides by an exact zero
    (``REPLACE(B/A, A, 0)`` raises, as it should)."""
    try:
        return replace(e, *pairs, **options)
    except FormacZeroDivisionError:
        assume(False)


def close(x: float, y: float, scale: float = 1.0, tol: float = 1e-9) -> bool:
    return abs(x - y) <= tol * max(1.0, abs(x), abs(y), abs(scale))


def kernels_of(t: Term) -> list[Term]:
    """The atoms, function references and implicit functions in ``t``."""
    return [n for n in postorder(t) if n.head in ("SYM", "FN", "IMPL")]


def central_difference(f, x: float, h: float = 1e-3) -> float:
    """Fourth-order central difference of ``f`` at ``x``."""
    return (-f(x + 2 * h) + 8 * f(x + h) - 8 * f(x - h) + f(x - 2 * h)) / (12 * h)


# ---- EXPAND --------------------------------------------------------------------------

@budget(150)
@given(st.one_of(polys(), rationals()), rational_points())
def test_expand_keeps_the_exact_value(e, point):
    assert exact(expand(e), point) == exact(e, point)


@budget(60)
@given(trigs(), float_points())
def test_expand_keeps_the_value_of_trig_terms(e, point):
    assert close(evaluate(expand(e), point), evaluate(e, point))


def _check_expanded_form(x: Term) -> None:
    # a sum of monomials: no sum is a factor with a positive integer exponent,
    # and every function argument is itself in expanded form
    members = [m for m, _ in x.args[1]] if x.head == "ADD" else [x]
    for m in members:
        assert m.head != "ADD"
        if m.head == "MUL":
            for b, e in m.args[1]:
                assert not (b.head == "ADD" and type(e) is int and e > 0), x
    for n in postorder(x):
        args = n.args[1:] if n.head == "FN" else n.args[2:] if n.head == "IMPL" else ()
        for a in args:
            assert expand(a) is a, (n, a)


@budget(100)
@given(st.one_of(polys(), rationals(), trigs(), testing.terms()))
def test_expand_is_idempotent_and_a_normal_form(e):
    x = expand(e)
    assert expand(x) is x
    _check_expanded_form(x)


@budget(80)
@given(st.one_of(polys(2), trigs(2), testing.terms(depth=2)),
       st.one_of(polys(2), trigs(2), testing.terms(depth=2)))
def test_expand_is_a_ring_homomorphism(e1, e2):
    assert expand(e1 + e2) is expand(expand(e1) + expand(e2))
    assert expand(e1 * e2) is expand(expand(e1) * expand(e2))


@budget(80)
@given(st.one_of(polys(2), trigs(2)), st.one_of(polys(2), trigs(2)), polys(2))
def test_expand_reuses_earlier_expansions_exactly(e1, e2, p):
    # EXPAND remembers the polynomials of large subterms across calls (until a
    # sweep), in its own numbering of the kernels: expanding e1 and e2 first
    # must not change what expanding a term built from them gives
    both = (e1 * p + e2) * (e2 + A) + e1 ** 2
    sweep()
    alone = expand(both)
    sweep()
    expand(e1)
    expand(e2 * p)
    assert expand(both) is alone
    assert coeff(both, A) is coeff(alone, A)


# ---- COEFF, HIGHPOW, LOWPOW ----------------------------------------------------------

@budget(120)
@given(st.one_of(polys(), rationals(), trigs()), st.data())
def test_coeff_reassembles_the_expanded_form(e, data):
    x = expand(e)
    ks = kernels_of(x)
    assume(ks)
    k = data.draw(st.sampled_from(ks))
    lo, hi = lowpow(e, k), highpow(e, k)
    assert lo <= hi
    parts = [coeff(e, k, n) * k**n for n in range(lo, hi + 1)]
    assert expand(add_seq(parts)) is x


@budget(120)
@given(st.one_of(polys(), rationals(), trigs()), st.data())
def test_coeff_is_the_same_on_the_raw_and_the_expanded_form(e, data):
    x = expand(e)
    k = data.draw(st.sampled_from(kernels_of(x) or [A]))
    assert highpow(e, k) == highpow(x, k)
    assert lowpow(e, k) == lowpow(x, k)
    for n in range(lowpow(x, k) - 1, highpow(x, k) + 2):
        c = coeff(e, k, n)
        assert c is coeff(x, k, n)
        if n != 0:
            assert c is coeff(e, k**n)
        # a coefficient is free of its kernel
        assert highpow(c, k) == 0 == lowpow(c, k)


# ---- DERIV ---------------------------------------------------------------------------

@budget(80)
@given(polys(), rational_points(), st.sampled_from(POLY_ATOMS))
def test_deriv_matches_a_central_difference_on_polynomials(e, point, x):
    fpoint = {k: float(v) for k, v in point.items()}
    d = evaluate(deriv(e, x), fpoint, exact=False)

    def f(v):
        return evaluate(e, {**fpoint, x: v}, exact=False)

    fd = central_difference(f, fpoint[x])
    assert close(d, fd, f(fpoint[x]), tol=1e-6)


@budget(80)
@given(trigs(), float_points(), st.sampled_from([T, T, A, B, X1, q_kernel(0)]))
def test_deriv_matches_a_central_difference_on_trig_terms(e, point, x):
    d = evaluate(deriv(e, x), point)

    def f(v):
        if x is T:  # the implicit functions move with T
            return evaluate(e, trig_point(v, {a: point[a] for a in (A, B, X1)}))
        return evaluate(e, {**point, x: v})

    fd = central_difference(f, point[x])
    assert close(d, fd, f(point[x]), tol=1e-6)


@budget(80)
@given(st.one_of(polys(2), rationals(2)), st.one_of(polys(2), rationals(2)), COEFFS, COEFFS,
       rational_points(), st.sampled_from(POLY_ATOMS))
def test_deriv_is_linear(e1, e2, a, b, point, x):
    lhs = deriv(a * e1 + b * e2, x)
    rhs = a * deriv(e1, x) + b * deriv(e2, x)
    assert exact(lhs, point) == exact(rhs, point)


@budget(60)
@given(trigs(2), trigs(2), COEFFS, COEFFS, float_points())
def test_deriv_is_linear_on_trig_terms(e1, e2, a, b, point):
    lhs = evaluate(deriv(a * e1 + b * e2, T), point)
    rhs = evaluate(a * deriv(e1, T) + b * deriv(e2, T), point)
    assert close(lhs, rhs)


@budget(80)
@given(st.one_of(polys(2), rationals(2)), st.one_of(polys(2), rationals(2)),
       rational_points(), st.sampled_from(POLY_ATOMS))
def test_deriv_obeys_the_product_rule(e1, e2, point, x):
    lhs = deriv(e1 * e2, x)
    rhs = e1 * deriv(e2, x) + deriv(e1, x) * e2
    assert exact(lhs, point) == exact(rhs, point)


@budget(60)
@given(polys(), st.sampled_from(POLY_ATOMS), st.sampled_from(POLY_ATOMS))
def test_deriv_commutes_with_expand_and_mixed_partials_agree(e, x, y):
    assert expand(deriv(e, x)) is expand(deriv(expand(e), x))
    assert expand(deriv(deriv(e, x), y)) is expand(deriv(deriv(e, y), x))


@budget(60)
@given(polys(2, (S, C, A)), float_points())
def test_deriv_uses_chain_rules(e, point):
    # DIFF(S) = CHAIN(C*Q(1).(T)), DIFF(C) = CHAIN(-S*Q(1).(T)): S and C stand
    # for SIN(Q.(T)) and COS(Q.(T)); A does not depend on T.
    rules = ChainRules()
    rules.declare(S, C * q_kernel(1))
    rules.declare(C, -S * q_kernel(1))
    a = point[A]

    def values(t):
        p = trig_point(t, {A: a})
        p[S], p[C] = math.sin(p[q_kernel(0)]), math.cos(p[q_kernel(0)])
        return p

    t0 = point[T]
    d = evaluate(deriv(e, T, rules=rules), values(t0))
    fd = central_difference(lambda t: evaluate(e, values(t)), t0)
    assert close(d, fd, evaluate(e, values(t0)), tol=1e-6)
    # the same derivative with S, C spelled out as functions of Q.(T)
    spelled = replace(e, S, fn("SIN", q_kernel(0)), C, fn("COS", q_kernel(0)))
    assert close(evaluate(deriv(spelled, T), values(t0)), d)


# ---- COEFF_LIST: many kernels in one pass ---------------------------------------------

def kernel_lists(x: Term):
    """Lists of kernels of ``x`` and of other atoms, and integer powers of
    them (COEFF's second arguments), in any order, some repeated."""
    pool = (kernels_of(x) or [A]) + [A, X2]
    one = st.tuples(st.sampled_from(pool), st.sampled_from([1, 1, 2, -1])).map(
        lambda ke: ke[0] ** ke[1])
    return st.lists(one, min_size=1, max_size=5)


@budget(120)
@given(st.one_of(polys(), rationals(), trigs()), st.data())
def test_coeff_list_is_coeff_of_each_kernel_and_the_part_free_of_all(e, data):
    ks = data.draw(kernel_lists(expand(e)))
    cs, rest = coeff_module.coeff_list(e, ks)
    assert cs == [coeff(e, k) for k in ks]
    free = expand(e)
    for k in ks:
        kern, _ = coeff_module.kernel_and_power(k)
        free = coeff(free, kern, 0)
    assert rest is free
    assert (rest, *cs) == tuple(coeff_module.coeff_list_entry(e, i, ks)
                                for i in range(len(ks) + 1))


@budget(150)
@given(st.one_of(testing.terms(floats=True), polys(), rationals(), trigs()), st.data())
def test_coeff_list_splits_the_raw_form_as_it_splits_the_expanded_form(e, data):
    # a term not in expanded form is split off its expanded polynomial,
    # the expanded sum never built: the parts are the very terms the split of
    # EXPAND(e) gives (read off the expanded sum's members)
    try:
        x = expand(e)
    except FormacError:
        assume(False)
    assume(e is not x)  # (an expanded form is split off its members: that is the reference)
    ks = data.draw(kernel_lists(x))
    assert coeff_module.coeff_list(e, ks) == coeff_module.coeff_list(x, ks)


UDS = tuple(sym("UD", (k,)) for k in range(1, 4))


@budget(80)
@given(polys(3), st.lists(polys(2), min_size=3, max_size=3), rational_points())
def test_coeff_list_takes_a_linear_form_apart(r, cs, point):
    # e = r + c1*UD(1) + c2*UD(2) + c3*UD(3), r and the c's free of the UD's:
    # the split gives them back (expanded), and they reassemble e
    e = add_seq([r] + [c * u for c, u in zip(cs, UDS, strict=True)])
    got, rest = coeff_module.coeff_list(e, UDS)
    assert rest is expand(r)
    assert got == [expand(c) for c in cs]
    values = {**point, **{u: Fraction(k + 2, 3) for k, u in enumerate(UDS)}}
    assert exact(e, values) == exact(
        linear_combination([(rest, 1)] + [(c * u, 1) for c, u in zip(got, UDS, strict=True)]),
        values)


# ---- REPLACE_ALL: many targets at once ---------------------------------------------------

@budget(100)
@given(polys(), polys(2), polys(2), rational_points())
def test_replace_all_substitutes_every_target_at_once(e, pa, pb, point):
    # the values may hold the targets themselves: they are not looked at again
    r = replace_module.replace_all(e, A, pa, X1, pb)
    inner = {**point, A: exact(pa, point), X1: exact(pb, point)}
    assert exact(r, point) == exact(e, inner)


@budget(80)
@given(st.one_of(polys(), rationals(), trigs()), polys(2, (B, C)), polys(2, (B, C)))
def test_replace_all_of_kernels_by_values_free_of_them_is_replace_pair_by_pair(e, pa, pb):
    assert replace_module.replace_all(e, A, pa, X1, pb) is replace(e, A, pa, X1, pb)


# ---- SumBuilder: a sum collected in place ---------------------------------------------------

@budget(100)
@given(st.lists(st.one_of(polys(2), rationals(2), trigs(2), testing.terms(depth=2)),
                min_size=0, max_size=6), st.lists(COEFFS, min_size=6, max_size=6))
def test_a_sum_builder_gives_the_canonical_sum(parts, ks):
    b = SumBuilder()
    for x in parts:
        b.add(x)
    assert b.term() is add_seq(parts)
    half = len(parts) // 2
    b = SumBuilder()
    b.add_all(zip(parts[:half], ks, strict=False))
    first = b.term()  # reading the sum does not stop the collecting
    assert first is linear_combination(zip(parts[:half], ks, strict=False))
    for x, k in zip(parts[half:], ks[half:], strict=False):
        b.add(x, k)
    assert b.term() is linear_combination(zip(parts, ks, strict=False))


# ---- REPLACE -------------------------------------------------------------------------

@budget(100)
@given(st.one_of(polys(), rationals()), polys(2), rational_points(),
       st.sampled_from([A, X1]))
def test_replace_of_a_kernel_then_eval(e, p, point, k):
    r = replaced(e, k, p)
    assert exact(r, point) == exact(e, {**point, k: exact(p, point)})


@budget(60)
@given(trigs(), trigs(), trigs(2), st.sampled_from([A, X1]))
def test_replace_of_a_kernel_reuses_earlier_calls_exactly(e1, e2, p, k):
    # REPLACE remembers kernel substitutions across calls (until a sweep):
    # replacing in e1 first must not change what replacing in e1*e2 + e1 gives
    both = e1 * e2 + e1
    sweep()
    alone = replace(both, k, p)
    sweep()
    replace(e1, k, p)
    replace(e2, k, p)
    assert replace(both, k, p) is alone


@budget(60)
@given(trigs(), trigs(2), float_points())
def test_replace_of_an_atom_inside_functions(e, p, point):
    r = replaced(e, A, p)
    assert close(evaluate(r, point), evaluate(e, {**point, A: evaluate(p, point)}))


@budget(60)
@given(trigs(), float_points(), st.data())
def test_replace_of_a_function_or_derivative_kernel_by_an_atom(e, point, data):
    ks = [k for k in kernels_of(e) if k.head in ("FN", "IMPL")]
    assume(ks)
    k = data.draw(st.sampled_from(ks))
    r = replaced(e, k, S)
    assert close(evaluate(r, {**point, S: evaluate(k, point)}), evaluate(e, point))


@budget(100)
@given(st.one_of(polys(), rationals()), rational_points((B, C, X1, X2)), FRACTION_VALUES,
       st.booleans())
def test_replace_of_a_power_on_the_unit_circle(e, point, t, literal):
    # the paper's CQ**2 -> 1-SQ**2: at A = (1-t**2)/(1+t**2), S = 2t/(1+t**2)
    # A**2 == 1 - S**2 exactly, so replacing A**2 must not change the value
    a, s = (1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)
    assume(a != 0)
    point = {**point, A: a, S: s}
    r = replaced(e, A**2, 1 - S**2, literal=literal)
    assert exact(r, point) == exact(e, point)
    if not literal:  # the divisibility rule leaves no A**n with n >= 2
        assert all(not (b is A and ex >= 2) for n in postorder(r) if n.head == "MUL"
                   for b, ex in n.args[1])


@budget(80)
@given(st.one_of(polys(), rationals(), trigs()),
       st.sampled_from([A, X1, fn("SIN", A), fn("COS", A + B), q_kernel(0), q_kernel(1)]),
       st.integers(2, 3), st.one_of(polys(2), trigs(2)), st.booleans())
def test_replace_of_a_power_in_an_expanded_sum_is_the_general_walks(e, k, n, new, raw):
    # a sum of products of names is read off directly (_replace_power_in_sum):
    # the result must be the very term the general walk gives
    # (a replacement holding k**n again may never settle: both must say so)
    e = e if raw else expand(e)

    def outcome():
        try:
            return replace(e, k**n, new)
        except FormacError as err:
            return type(err), str(err)

    fast = outcome()
    direct = replace_module._replace_power_in_sum
    replace_module._replace_power_in_sum = lambda *a: None
    try:
        assert outcome() == fast
    finally:
        replace_module._replace_power_in_sum = direct


@budget(80)
@given(st.one_of(polys(), rationals()), polys(2, (B, C, X1)), rational_points((B, C, X1, X2)))
def test_replace_of_a_power_by_a_square(e, r, point):
    # replace A**2 by EXPAND(R**2) for R free of A, at a point with A = -R
    a = exact(r, point)
    assume(a != 0)
    point = {**point, A: -a}
    assert exact(replaced(e, A**2, expand(r * r)), point) == exact(e, point)


@budget(80)
@given(st.one_of(polys(), rationals()), polys(2, (B, C, X1)), rational_points((B, C, X1, X2)))
def test_replace_of_a_monomial_by_divisibility(e, p, point):
    # replace A*B by P (free of A) at a point where A*B == P
    point = {**point, A: exact(p, point) / point[B]}
    assume(point[A] != 0)
    assert exact(replaced(e, A * B, p), point) == exact(e, point)


@budget(60)
@given(polys(), polys(2), polys(2), rational_points())
def test_replace_is_sequential(e, p1, p2, point):
    r = replaced(e, A, p1, B, p2)
    assert r is replaced(replaced(e, A, p1), B, p2)
    inner = {**point, B: exact(p2, point)}
    assert exact(r, point) == exact(e, {**inner, A: exact(p1, inner)})


# ---- every head, compared with formac.testing.assert_equal_terms ---------------------

def equal(a: Term, b: Term) -> None:
    """``a`` and ``b`` are the same function (formac.testing.assert_equal_terms);
    the example is dropped when they have almost no common domain."""
    try:
        testing.assert_equal_terms(a, b)
    except testing.NoPointInDomain:
        assume(False)


@budget(100)
@given(testing.terms())
def test_expand_keeps_the_value_of_every_kind_of_term(e):
    equal(expand(e), e)


@budget(80)
@given(testing.terms(depth=2), testing.terms(depth=2), testing.numbers(), testing.numbers(),
       testing.kernels())
def test_deriv_is_linear_on_every_kind_of_term(e1, e2, a, b, x):
    equal(deriv(a * e1 + b * e2, x), a * deriv(e1, x) + b * deriv(e2, x))


@budget(80)
@given(testing.terms(), testing.kernels())
def test_replacing_a_kernel_by_a_new_name_and_back_gives_the_term(e, k):
    # a new name is a kernel like k: the canonical form does not tell them apart
    fresh = sym("FRESH")
    assert replace(replace(e, k, fresh), fresh, k) is e
    assert replace(e, k, fresh, fresh, k) is e


@budget(100)
@given(testing.terms())
def test_numerator_is_the_term_times_its_denominator(e):
    den = denominator(e)
    # the denominator holds only positive powers, and NUM(e) = e * DEN(e)
    for node in postorder(den):
        if node.head == "MUL":
            assert all(ex > 0 for _, ex in node.args[1] if type(ex) is not Term)
    equal(numerator(e), mul(e, den))


# ---- NUM and DEN ---------------------------------------------------------------------

@budget(80)
@given(rationals(), rational_points())
def test_numerator_over_denominator_is_the_term(e, point):
    den = exact(denominator(e), point)
    assume(den != 0)
    assert Fraction(exact(numerator(e), point)) / den == exact(e, point)


# ---- the one-line form ---------------------------------------------------------------

def _fn_of_several():
    # implicit functions of two arguments and their mixed derivative kernels
    return st.tuples(polys(1), polys(1), st.integers(0, 2), st.integers(0, 2)).map(
        lambda t: impl(sym("F"), [t[0], t[1]], (t[2], t[3])))


FLOAT_COEFFS = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False).map(num)

ANY_TERM = st.one_of(
    polys(), rationals(), trigs(),
    # every head and shape of the kernel: symbolic and fractional powers, every
    # function, implicit functions of compound arguments, floats
    testing.terms(), testing.terms(floats=True), testing.powers(),
    st.tuples(trigs(2), _fn_of_several(), rationals(2)).map(lambda t: t[0] * t[1] - t[2]),
    st.tuples(FLOAT_COEFFS, polys(2), trigs(1)).map(lambda t: t[0] * t[1] + t[2]),
    st.tuples(polys(2), st.integers(-3, 3).filter(bool), st.sampled_from([2, 3])).map(
        lambda t: power(add(t[0], 1) if t[0] is ZERO else t[0], Fraction(t[1], t[2]))),
)


@budget(150)
@given(ANY_TERM)
def test_negation_is_the_product_with_minus_one(e):
    assert neg(e) is mul_seq([num(-1), e])
    assert neg(neg(e)) is e


def _content_by_fractions(s: Term) -> Fraction:
    # the content of a sum, the long way: gcd of numerators over lcm of
    # denominators, with the sign of the leading coefficient
    const, pairs = s.args
    cs = [Fraction(c) for _, c in pairs] + ([Fraction(const)] if const != 0 else [])
    g, lcm = 0, 1
    for c in cs:
        g = math.gcd(g, c.numerator)
        lcm = lcm * c.denominator // math.gcd(lcm, c.denominator)
    k = Fraction(g, lcm)
    return -k if (const if const != 0 else pairs[0][1]) < 0 else k


@budget(150)
@given(st.one_of(polys(), rationals()))
def test_content_splits_a_sum_into_number_and_primitive_part(e):
    assume(e.head == "ADD")
    k, p = content(e)
    assert k == _content_by_fractions(e)
    assert mul_seq([num(k), p]) is e and content(p) == (1, p)


@budget(200)
@given(ANY_TERM)
def test_parse_reads_back_the_printed_form(e):
    assert parse(str(e)) is e


@budget(60)
@given(trigs(), st.sampled_from([T, A, q_kernel(0)]))
def test_parse_reads_back_derivatives_and_expansions(e, x):
    for t in (deriv(e, x), expand(e), deriv(expand(e), x)):
        assert parse(str(t)) is t


def test_parse_reads_back_a_derivative_kernel_next_to_a_subscripted_name():
    # was a bug: Q(1).(T) next to the subscripted name Q(2) printed as
    # 'Q(1).(T)', which reads back as the implicit function Q(1)
    for e in (q_kernel(1) + sym("Q", (2,)), q_kernel(1) * u3_kernel(0),
              impl(sym("U"), [T], (1,)) + u3_kernel(0), impl(X1, [T]) * impl(sym("X"), [T], (2,))):
        assert parse(str(e)) is e


def test_a_float_unit_coefficient_is_collected():
    # was a bug: 1.0*A counted as coefficient-free in a sum (1.0 == 1)
    assert num(1.0) * A + A is num(2.0) * A
    e = num(1.0) * A + B  # was printed 'A+B': the float was lost
    assert parse(str(e)) is e
    e = num(2.0) * (A + num(0.5) * B)  # the sum 2.0*A+1.0*B, was read back as 2.0*A+B
    assert parse(str(e)) is e


# ---- canonical form ------------------------------------------------------------------

@budget(100)
@given(st.lists(st.one_of(polys(2), trigs(2), testing.terms(depth=2, floats=True)),
                min_size=2, max_size=6), st.data())
def test_a_sum_does_not_depend_on_the_order_it_is_built_in(parts, data):
    shuffled = data.draw(st.permutations(parts))
    s = add_seq(parts)
    assert add_seq(shuffled) is s
    assert reduce(add, shuffled) is s
    assert reduce(add, reversed(parts)) is s


@budget(100)
@given(st.lists(st.one_of(polys(2), rationals(2), trigs(2), testing.terms(depth=2)),
                min_size=2, max_size=5), st.data())
def test_a_product_does_not_depend_on_order_or_grouping(parts, data):
    # (exact terms: with two sums with floats in them, which one takes the
    # coefficient in depends on the grouping, docs/canonical_forms.md)
    shuffled = data.draw(st.permutations(parts))
    p = mul_seq(parts)
    assert mul_seq(shuffled) is p
    assert reduce(mul, shuffled) is p
    assert reduce(mul, reversed(parts)) is p


def test_a_product_with_a_float_sum_factor_does_not_depend_on_how_it_is_grouped():
    # found by the property above with formac.testing.terms(floats=True): a number
    # times a sum with a float in it is distributed (2*(1.0+A) is 2.0+2*A), and a
    # product's coefficient goes into such a sum too, so every grouping is A*(2.0+2*A)
    s = num(1.0) + A
    want = mul_seq([A, num(2.0) + 2 * A])
    assert want.args[0] == 1
    assert mul(mul(2, s), A) is want
    assert mul_seq([num(2), s, A]) is want
    assert mul(2, mul(s, A)) is want
    assert mul(mul(A, 2), s) is want
    t = num(0.1) + B  # 3*0.1 is not 0.3: the coefficient is multiplied in, never divided out
    assert mul(mul(3, t), A) is mul_seq([num(3), A, t]) is mul(3, mul(t, A))


def test_a_product_does_not_depend_on_how_it_is_grouped():
    # was a bug: (2*(A+B))*C was C*(2*A+2*B) and 2*((A+B)*C) was 2*C*(A+B)
    ab = A + B
    assert (2 * ab) * C is 2 * (ab * C)
    assert sub(parse("2*(A+B)*C"), parse("2*C*(A+B)")) is ZERO
    assert parse("(A+B)*2*(A+B)") is parse("2*(A+B)**2")


@budget(100)
@given(st.one_of(polys(2), rationals(2), trigs(2), testing.terms(depth=2)),
       st.one_of(polys(2), rationals(2), trigs(2), testing.terms(depth=2)))
def test_group_laws(e1, e2):
    # (exact terms: with a float, e - e is the float 0.0)
    assert e1 - e1 is ZERO
    assert (e1 + e2) - e2 is e1
    assert e1 + e2 is e2 + e1
    assert e1 * e2 is e2 * e1
    if e1 is not ZERO:
        assert e1 * e1**-1 is ONE
        assert e1 / e1 is ONE


@budget(80)
@given(st.one_of(polys(2), rationals(2), trigs(2), testing.terms(depth=2), testing.powers()),
       st.integers(-2, 3), st.integers(-2, 3))
def test_powers_of_powers(e, m, n):
    assume(e is not ZERO or (m > 0 and n > 0))
    assert power(power(e, m), n) is power(e, m * n)


@budget(100)
@given(ANY_TERM)
def test_every_node_is_canonical(e):
    # the canonical constructors, applied to a node's own children, give the node
    for node in postorder(e):
        assert rebuild(node, list(children(node))) is node, node


def _from_scratch(node: Term, kids: list) -> Term:
    """``node`` with children ``kids``, built by the canonicalising constructors."""
    if node.head == "ADD":
        return add_seq([num(node.args[0])] + [mul_seq([num(c), k])
                                              for k, (_, c) in zip(kids, node.args[1],
                                                                   strict=True)])
    if node.head == "MUL":
        return mul_seq([num(node.args[0])] + [power(k, num(e))
                                              for k, (_, e) in zip(kids, node.args[1],
                                                                   strict=True)])
    return rebuild(node, kids)


@budget(150)
@given(ANY_TERM, st.data())
def test_rebuilding_with_new_children_is_canonical(e, data):
    # replace some nodes by others (0, numbers, a sum, products with and
    # without a coefficient, another kernel, floats): every node rebuilt from
    # the new children, by the fast paths of REPLACE and by the generic one,
    # is the term the constructors build from scratch
    nodes = postorder(e)
    # (the atoms themselves too: a child that becomes its sibling must merge with it)
    pool = [ZERO, A, B, C, B * C, A + B, 2 * A - 2 * B, num(3), fn("SIN", A), 3 * A * B,
            num(Fraction(-2, 3)), Fraction(1, 2) * C, num(2.5), num(0.0), 1.5 * A]
    chosen = data.draw(st.lists(st.sampled_from(nodes), max_size=3, unique=True))
    memo = {n: data.draw(st.sampled_from(pool)) for n in chosen}
    for node in nodes:
        if node in memo or node.head in ("SYM", "NUM"):
            continue
        kids = [memo.get(c, c) for c in children(node)]
        try:
            want = _from_scratch(node, kids)
        except FormacError as err:  # 0 in a denominator: both paths say so
            with pytest.raises(type(err)):
                rebuild(node, kids)
            with pytest.raises(type(err)):
                rebuild_mapped(node, memo.get)
            continue
        assert rebuild(node, kids) is want, node
        assert rebuild_mapped(node, memo.get) is want, node
