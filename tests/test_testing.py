"""formac.testing: its strategies generate every head and shape of the
kernel, assert_equal_terms passes on equal terms and fails, with the point
and both values, on different ones; and properties written with them."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

from formac import (
    FormacEvalError,
    deriv,
    evaluate,
    expand,
    fn,
    impl,
    linear,
    mul,
    num,
    parse,
    postorder,
    replace,
    sub,
    sym,
)
from formac.core.functions import FUNCTIONS
from formac.testing import (
    FUNCTION_NAMES,
    NoPointInDomain,
    TermsDiffer,
    assert_equal_terms,
    elementary_functions,
    implicit_functions,
    kernels,
    kernels_in,
    names,
    numbers,
    polynomials,
    powers,
    rational_functions,
    terms,
)

REPO = Path(__file__).resolve().parents[1]
A, B, T, X, Y = (sym(n) for n in "ABTXY")


def budget(n: int):
    """n derandomised examples: the same run every time."""
    return settings(max_examples=n, derandomize=True, database=None, deadline=None,
                    suppress_health_check=list(HealthCheck))


def shapes(t) -> set[str]:
    """The heads and shapes of the data model (formac.core.term) found in ``t``."""
    out = set()
    for n in postorder(t):
        h, a = n.head, n.args
        out.add(h)
        if h == "NUM":
            out.add(f"NUM {type(a[0]).__name__}")
        elif h == "SYM" and a[1]:
            out.add(f"SYM with {len(a[1])} subscript(s)")
        elif h == "FN":
            out.add(f"FN {a[0]}")
        elif h == "IMPL":
            out.add(f"IMPL of {len(a) - 2} argument(s)")
            if any(a[1]):
                out.add("IMPL derivative kernel")
            if a[0].args[1]:
                out.add("IMPL of a subscripted name")
            if any(x.head not in ("SYM", "NUM") for x in a[2:]):
                out.add("IMPL of a compound argument")
        elif h == "POW":
            out.add("POW symbolic" if a[1].head != "NUM" else "POW fractional")
        elif h == "MUL":
            out.add(f"MUL coefficient {type(a[0]).__name__}")
            for b, e in a[1]:
                if type(e) is Fraction:
                    out.add("MUL fractional exponent")
                if e < 0:
                    out.add("MUL negative exponent")
                if b.head == "NUM":
                    out.add("MUL number base")
                if b.head == "ADD":
                    out.add("MUL sum factor")
        elif h == "ADD":
            if a[0] != 0:
                out.add("ADD constant")
            for _, c in a[1]:
                out.add(f"ADD coefficient {type(c).__name__}")
    return out


# the functions that are function terms (SQRT(X) is the power X**(1/2), no FN)
FN_NAMES = {name for name, sp in FUNCTIONS.items() if sp.power is None}

EVERY_SHAPE = (
    {"NUM", "SYM", "FN", "IMPL", "POW", "MUL", "ADD", "NUM int", "NUM Fraction", "NUM float",
     "SYM with 1 subscript(s)", "SYM with 2 subscript(s)", "IMPL of 1 argument(s)",
     "IMPL of 2 argument(s)", "IMPL derivative kernel", "IMPL of a subscripted name",
     "IMPL of a compound argument", "POW symbolic", "POW fractional",
     "MUL coefficient int", "MUL coefficient Fraction", "MUL coefficient float",
     "MUL fractional exponent", "MUL negative exponent", "MUL number base", "MUL sum factor",
     "ADD constant", "ADD coefficient int", "ADD coefficient Fraction", "ADD coefficient float"}
    | {f"FN {name}" for name in FN_NAMES}
)


def collected(strategy, n: int) -> set[str]:
    """The shapes seen in ``n`` derandomised draws of ``strategy``."""
    seen: set[str] = set()

    @settings(budget(n), phases=[Phase.generate])  # (nothing to shrink: draws are only read)
    @given(strategy)
    def draw(t):
        seen.update(shapes(t))

    draw()
    return seen


# ---- the strategies --------------------------------------------------------------------

@pytest.mark.slow
def test_terms_generate_every_head_and_shape_of_the_kernel():
    # exact terms, and floats mixed in by products and sums
    floats = st.builds(lambda c, t, u: c * t + u, numbers(floats=True), terms(), terms())
    missing = EVERY_SHAPE - collected(st.one_of(terms(), floats), 600)
    assert not missing


def test_without_floats_terms_are_exact():
    seen = collected(terms(), 100)
    assert not {s for s in seen if "float" in s}
    assert {"NUM Fraction", "POW symbolic", "IMPL derivative kernel"} <= seen


@pytest.mark.slow
def test_function_names_are_every_function_of_the_kernel():
    assert set(FUNCTION_NAMES) == set(FUNCTIONS)
    assert {f"FN {n}" for n in FN_NAMES} <= collected(elementary_functions(), 300)


def test_the_leaf_strategies():
    assert collected(numbers(), 60) == {"NUM", "NUM int", "NUM Fraction"}
    assert "NUM float" in collected(numbers(floats=True), 60)
    assert collected(names(), 60) == {"SYM", "SYM with 1 subscript(s)",
                                      "SYM with 2 subscript(s)"}
    seen = collected(implicit_functions(), 100)
    assert {"IMPL derivative kernel", "IMPL of a subscripted name", "IMPL of 2 argument(s)"} <= seen
    tops: set[str] = set()

    @budget(100)
    @given(kernels())
    def draw(k):
        tops.add(k.head)

    draw()
    assert tops == {"SYM", "FN", "IMPL"}


def test_polynomials_have_no_negative_or_fractional_powers():
    seen = collected(polynomials(), 100)
    assert {"MUL sum factor", "ADD constant", "NUM Fraction"} <= seen
    assert not {"MUL negative exponent", "MUL fractional exponent", "POW", "FN", "IMPL"} & seen


def test_rational_functions_have_quotients():
    assert "MUL negative exponent" in collected(rational_functions(), 100)


def test_powers_are_symbolic_or_fractional():
    seen = collected(powers(), 100)
    assert {"POW symbolic", "POW fractional", "MUL fractional exponent",
            "MUL number base"} <= seen


@budget(100)
@given(terms())
def test_every_generated_term_reads_back_from_its_printed_form(e):
    # a property written with formac.testing: the printers and the parser agree
    assert parse(linear(e)) is e


def test_kernels_in_lists_names_functions_and_implicit_functions_once():
    q1 = impl(sym("Q"), [T], (1,))
    found = kernels_in(parse("A*SIN(A) + Q(1).(T)*A + X(2)"), parse("A + SIN(A)"))
    assert sorted(map(linear, found)) == ["A", "Q(1).(T)", "SIN(A)", "T", "X(2)"]
    # inner kernels first: A before SIN(A), T before Q(1).(T)
    assert found.index(A) < found.index(fn("SIN", A)) and found.index(T) < found.index(q1)


# ---- assert_equal_terms: what passes ----------------------------------------------------

def test_equal_terms_in_different_forms_pass():
    assert_equal_terms(expand(parse("(A+B)**3")), parse("(A+B)**3"))  # exact values
    assert_equal_terms(parse("SIN(X)**2 + COS(X)**2"), 1)  # floats, within the tolerance
    assert_equal_terms("(A+B)/(A*B)", "1/A + 1/B")  # text is read with formac.parse
    assert_equal_terms(deriv(parse("Q.(T)**2"), T), "2*Q.(T)*Q(1).(T)")
    assert_equal_terms("F.(A+B, T)", "F.(B+A, T)")  # an implicit function of its arguments


def test_the_derivative_of_every_function_matches_a_table_of_calculus():
    # d/dX of each function of X, and the partial derivatives of ATAN2(Y, X) in
    # Y and in X, written from a calculus table in forms of our own (not the
    # kernel's DERIVATIVES or PARTIALS), checked where the function is defined.
    # ATAN2(Y, X) is ATAN(Y/X) plus a constant (0 or +-PI) on each half-plane
    # X > 0, X < 0, so its partials are those of ATAN(Y/X):
    # (1/X)/(1+(Y/X)**2) and -(Y/X**2)/(1+(Y/X)**2).
    table = {
        "SIN": ["COS(X)"], "COS": ["-SIN(X)"], "TAN": ["1/COS(X)**2"], "EXP": ["EXP(X)"],
        "LOG": ["1/X"], "SQRT": ["1/(2*SQRT(X))"], "ATAN": ["1/(1+X**2)"],
        "ASIN": ["1/SQRT(1-X**2)"], "ACOS": ["-1/SQRT(1-X**2)"], "SINH": ["COSH(X)"],
        "COSH": ["SINH(X)"], "TANH": ["1/COSH(X)**2"], "ABS": ["ABS(X)/X"],
        "ATAN2": ["(1/X)/(1+(Y/X)**2)", "-(Y/X**2)/(1+(Y/X)**2)"],
    }
    assert set(table) == set(FUNCTIONS)
    atoms = {1: [X], 2: [Y, X]}
    # compound arguments for the chain rule, and their derivatives in T
    inner = {1: [("A*T**2+1", "2*A*T")], 2: [("B*T-1", "B"), ("A*T**2+1", "2*A*T")]}
    for name, partials in table.items():
        n = FUNCTIONS[name].nargs
        assert len(partials) == n, name
        for v, d in zip(atoms[n], partials, strict=True):
            assert_equal_terms(deriv(fn(name, *atoms[n]), v), d)
        # and through the chain rule: the sum of each partial derivative at the
        # arguments times the derivative of its argument
        args = [parse(a) for a, _ in inner[n]]
        pairs = [t for v, a in zip(atoms[n], args, strict=True) for t in (v, a)]
        chain = [replace(parse(d), *pairs) * parse(da)
                 for d, (_, da) in zip(partials, inner[n], strict=True)]
        assert_equal_terms(deriv(fn(name, *args), T), sum(chain[1:], chain[0]))


def test_terms_are_compared_on_their_common_domain():
    # SQRT(X) has no value for X < 0: those points are skipped
    assert_equal_terms(parse("SQRT(X)**2"), X)
    assert_equal_terms(parse("X**(1/2)*X**(1/2)"), X)


# ---- assert_equal_terms: what fails, and how it says so ----------------------------------

def test_different_terms_fail_with_the_point_and_both_values():
    a, b = parse("(A+B)**2"), parse("A**2+B**2")
    with pytest.raises(TermsDiffer) as info:
        assert_equal_terms(a, b)
    err = info.value
    point = err.point
    assert set(point) == {A, B}
    assert all(type(v) is Fraction and v != 0 and abs(v) <= 2 for v in point.values())
    # the values are those of the two terms at that point (worked out here by hand)
    pa, pb = point[A], point[B]
    assert err.values == ((pa + pb) ** 2, pa**2 + pb**2)
    text = str(err)
    assert f"A = {pa}, B = {pb}" in text
    assert "a = (A+B)**2" in text and "b = A**2+B**2" in text
    assert f"= {(pa + pb) ** 2}" in text and f"= {pa**2 + pb**2}" in text
    assert "(exact values)" in text


def test_a_float_difference_beyond_the_tolerance_fails_and_says_by_how_much():
    a, b = parse("SIN(X)**2 + COS(X)**2"), parse("1.000001")
    with pytest.raises(TermsDiffer, match=r"floats: the difference 1e-06 exceeds rel_tol=1e-09"):
        assert_equal_terms(a, b)
    assert_equal_terms(a, b, rel_tol=1e-5)  # the tolerance is the caller's to choose
    with pytest.raises(TermsDiffer):
        assert_equal_terms(parse("1.0"), parse("1.0+1E-12"), rel_tol=0, abs_tol=0)


def test_an_implicit_function_and_its_derivative_are_different_functions():
    with pytest.raises(TermsDiffer):
        assert_equal_terms("Q(1).(T)", "Q.(T)")
    with pytest.raises(TermsDiffer):
        assert_equal_terms("Q.(A)", "Q.(B)")
    with pytest.raises(TermsDiffer):
        assert_equal_terms("U(1).(T)", "U(2).(T)")


def test_too_few_points_in_the_domain_is_its_own_failure():
    with pytest.raises(NoPointInDomain, match=r"only 0 of 160 random points"):
        assert_equal_terms(parse("LOG(-A**2-1)"), 0)
    with pytest.raises(NoPointInDomain, match=r"of 5 random points"):
        assert_equal_terms("ASIN(A+3)", "ASIN(A+3) + SIN(B)**2 + COS(B)**2 - 1", max_tries=5)


def test_the_points_are_the_same_in_every_run_whatever_the_hash_seed():
    code = ("from formac.testing import assert_equal_terms\n"
            "try:\n    assert_equal_terms('Q.(A)*X(2)+SIN(B)', 'Q.(A)*X(2)+COS(B)')\n"
            "except AssertionError as e:\n    print(e)\n")
    outs = set()
    for seed in ("0", "1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed,
               "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env=env, timeout=60, check=True)
        outs.add(proc.stdout)
    assert len(outs) == 1 and "the terms differ at" in outs.pop()
    # a seed of one's own gives other points, the same ones every time

    def point(seed):
        with pytest.raises(TermsDiffer) as info:
            assert_equal_terms("A", "B", seed=seed)
        return info.value.point

    assert point(1) == point(1) != point(2)


def test_import_formac_does_not_import_hypothesis():
    code = "import sys, formac; print('hypothesis' in sys.modules, 'formac.testing' in sys.modules)"
    env = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=60, check=True)
    assert proc.stdout.split() == ["False", "False"]


# ---- properties written with formac.testing -------------------------------------------------

def equal(a, b) -> None:
    """assert_equal_terms, dropping the example when the terms have (almost)
    no common domain."""
    try:
        assert_equal_terms(a, b)
    except NoPointInDomain:
        assume(False)


@pytest.mark.slow
@budget(150)
@given(terms(), terms(), kernels())
def test_deriv_obeys_the_product_rule(f, g, x):
    equal(deriv(f * g, x), f * deriv(g, x) + deriv(f, x) * g)


@pytest.mark.slow
@budget(150)
@given(terms(), kernels())
def test_deriv_commutes_with_expand(e, x):
    equal(deriv(expand(e), x), deriv(e, x))


@budget(150)
@given(terms())
def test_expand_keeps_the_value(e):
    equal(expand(e), e)


@budget(80)
@given(st.sampled_from(FUNCTION_NAMES), polynomials(depth=2), polynomials(depth=2))
def test_each_function_of_a_polynomial_differentiates_by_the_chain_rule(name, p, q):
    # d f(p)/dA = f'(p) * dp/dA, with f' the derivative at the atom X; for a
    # function of two arguments, d f(p, q)/dA = f_1(p, q) * dp/dA + f_2(p, q) * dq/dA,
    # with f_1 and f_2 its partial derivatives at the atoms (X, Y)
    # (polynomials() draws neither X nor Y, so X and Y are replaced one after the other)
    args = [p, q][:FUNCTIONS[name].nargs]
    assume(not all(a.is_number for a in args))
    atoms = [X, Y][:len(args)]
    pairs = [t for v, a in zip(atoms, args, strict=True) for t in (v, a)]
    chain = [mul(replace(deriv(fn(name, *atoms), v), *pairs), deriv(a, A))
             for v, a in zip(atoms, args, strict=True)]
    equal(deriv(fn(name, *args), A), sum(chain[1:], chain[0]))


def test_a_property_finds_a_wrong_derivative_rule(monkeypatch):
    # a plausible one-character slip in the table: d ATAN(a) = 1/(1-a**2)
    deriv_module = importlib.import_module("formac.ops.deriv")
    monkeypatch.setitem(deriv_module.DERIVATIVES, "ATAN",
                        lambda a: (1 - a**2) ** -1)
    with pytest.raises(TermsDiffer):
        assert_equal_terms(deriv(fn("ATAN", X), X), "1/(1+X**2)")


# ---- defects of the kernel these strategies found, and fixed ----------------------------

def test_a_negative_float_to_a_fractional_power_is_no_internal_error():
    # the principal value of (-2.0)**(1/2) is complex: the power stays a factor,
    # as (-2)**(1/2) does (it was folded in Python floats to a complex number,
    # which num() refused with a TypeError)
    t = parse("(-2.0)**(1/2)")
    assert all(type(n.args[0]) is not complex for n in postorder(t) if n.head == "NUM")
    assert t.head == "MUL" and t.args == (1, ((num(-2.0), Fraction(1, 2)),))


@pytest.mark.slow
def test_terms_with_floats_generate_every_head_and_shape_of_the_kernel():
    assert not EVERY_SHAPE - collected(terms(floats=True), 1000)


def test_eval_of_a_negative_float_root_is_not_real():
    # as for an exact base: no real value
    for x in (-2.0, -2):
        with pytest.raises(FormacEvalError, match="not real"):
            evaluate(parse("X**(1/2)"), {"X": x})


def test_eval_of_an_overflowing_function_is_a_formac_error():
    # e**1000 is about 10**434, beyond the largest float (about 1.8*10**308)
    with pytest.raises(FormacEvalError, match=r"EXP\(1000\)"):
        evaluate(parse("EXP(X)"), {"X": 1000})
    with pytest.raises(FormacEvalError, match="too large for a float"):
        evaluate(parse("X**Y"), {"X": 10, "Y": 400.0})
    assert evaluate(parse("EXP(X)"), {"X": 700}) == pytest.approx(1.0142320547350045e304)


def test_a_product_with_a_float_sum_factor_reads_back():
    # a float sum gives up its sign to the product's coefficient (floats are not
    # divided), so -1*(0.5+0.5*A)*(1-A) and (-0.5-0.5*A)*(1-A) are one term
    e = mul(num(-1), parse("0.5+0.5*A"), sub(1, A))
    assert parse(linear(e)) is e
    assert mul(parse("-0.5-0.5*A"), sub(1, A)) is e
    assert e.args[0] == -1 and type(e.args[0]) is int

