"""Temporaries from the DAG, their order and names, and operation counts."""

from __future__ import annotations

import re

import numpy as np
import pytest

from formac import NoRuleError, parse
from formac.numeric.routine import compile_function
from formac.printing import c as c_printer
from formac.printing import cse, fortran, numpy_code, pli
from formac.printing.fortran import dialect
from formac.printing.infix import Renderer
from formac.printing.names import Namer
from tests.conftest import assert_same_for_every_hash_seed
from tests.printing.helpers import rotor_assignments


def ops(text):
    r = Renderer(dialect(Namer("fortran")))
    r.tokens(parse(text))
    return r.ops


@pytest.mark.parametrize(
    ("text", "adds", "mults", "divs", "calls"),
    [
        ("A+B-C", 2, 0, 0, 0),
        ("-A-B", 2, 0, 0, 0),  # a unary minus and a subtraction
        ("-A+B", 1, 0, 0, 0),
        ("-A*B", 1, 1, 0, 0),
        ("-2*A*B", 0, 2, 0, 0),  # the sign folds into the constant
        ("2*A*B/(C*D**2)", 0, 4, 1, 0),
        ("X**2", 0, 1, 0, 0),
        ("X**3", 0, 2, 0, 0),
        ("X**4", 0, 2, 0, 0),
        ("X**5", 0, 3, 0, 0),
        ("1/X", 0, 0, 1, 0),
        ("1/3*X", 0, 1, 0, 0),
        ("SIN(A)+SQRT(B)+A**(1/3)+A**N", 3, 0, 0, 4),
        ("MR*(A+B)*(C-D)", 2, 2, 0, 0),
    ],
)
def test_operation_counts(text, adds, mults, divs, calls):
    o = ops(text)
    assert (o.adds, o.mults, o.divs, o.calls) == (adds, mults, divs, calls)


def test_power_mults():
    assert [cse.power_mults(n) for n in range(1, 9)] == [0, 1, 2, 2, 3, 3, 4, 3]


def _rotor_fortran(cse_on):
    return fortran.subroutine(list(rotor_assignments()), cse=cse_on)


def test_rotor_counts_and_shape():
    text = _rotor_fortran(True)
    temps = re.findall(r"^      (T\d+) = ", text, re.M)
    assert temps == [f"T{i}" for i in range(1, len(temps) + 1)]  # T1, T2, ... in order
    assert "      X(2,1) = X(1,2)" in text  # symmetric entries: one node, computed once
    assert "      X(7,7) = X(5,5)" in text
    sched = cse.schedule(list(rotor_assignments()), cse=True)
    plain = cse.schedule(list(rotor_assignments()), cse=False)
    assert len(sched.temp_names) == len(temps)
    assert len(plain.steps) == 50 and not plain.temps
    with_, without = _counts(text)
    assert with_.operations < without.operations
    # SymPy 1.14's cse of the same 50 expressions needs 235 operations
    # (benchmarks/codegen.py); the DAG temporaries must not need more.
    assert with_.operations <= 235


def _counts(text):
    found = re.findall(r"(\d+) ADDS/SUBTRACTS, (\d+) MULTIPLIES, (\d+) DIVIDES, (\d+) "
                       r"FUNCTION CALLS,\s*C?\s*(\d+) ASSIGNMENTS", text)
    assert len(found) == 2
    return [cse.OpCount(*map(int, f)) for f in found]


def test_counts_agree_across_languages():
    deck = list(rotor_assignments())
    for on in (False, True):
        f = _counts(fortran.subroutine(deck, cse=on))
        want = [x.text().upper() for x in f]
        for src in (c_printer.function(deck, cse=on), numpy_code.function_source(deck, cse=on),
                    pli.procedure(deck, cse=on)):
            flat = " ".join(src.upper().split())
            for w in want:
                assert w in flat


_ROTOR_ROUTINES = """
from formac.printing import fortran, numpy_code
from tests.conftest import assert_same_for_every_hash_seed
from tests.printing.helpers import rotor_assignments
deck = list(rotor_assignments())
print(fortran.subroutine(deck, double=True, cse=True))
print(numpy_code.function_source(deck, cse=True))
"""


@pytest.mark.slow
def test_deterministic():
    # the temporaries of the Appendix B deck, named and ordered the same in fresh
    # processes whatever PYTHONHASHSEED, and the same as in this one
    out = assert_same_for_every_hash_seed(_ROTOR_ROUTINES).decode()
    deck = list(rotor_assignments())
    here = (fortran.subroutine(deck, double=True, cse=True) + "\n"
            + numpy_code.function_source(deck, cse=True) + "\n")
    assert out == here
    assert "      T1 = " in out and out.count(" = ") > 100


def test_derivative_kernels_stay_atomic():
    deck = [("Z", parse("SIN(Q(1).(T))*Q(1).(T)+U(3)(1).(T)**2*Q(1).(T)")),
            ("W", parse("COS(Q(1).(T))*U(3)(1).(T)+SIN(Q(1).(T))"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      T1 = SIN(QD1T)" in text
    assert not re.search(r"T\d+ = (QD1T|UD1T\(3\))$", text, re.M)


def test_powers_are_shared():
    deck = [("Z", parse("A*SQ**2+B*SQ**2")), ("W", parse("C*SQ**2+A*B"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      T1 = SQ**2" in text


def test_products_reuse_temporaries():
    deck = [("Z", parse("SIN(CQ*R)+COS(CQ*R)")), ("W", parse("A*CQ*R+B*CQ*R*S"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      T1 = CQ*R" in text
    assert "      W = T1*(A+B*S)" in text  # (its common factor taken out)


@pytest.mark.parametrize(("deck", "printed", "counts"), [
    # A*X+A*Y = A*(X+Y): one multiplication instead of two
    ([("Z", "A*X+A*Y+B")], ["      Z = A*(X+Y)+B"], (2, 1, 0)),
    # A out of all three terms, then B out of two of them
    ([("Z", "A*B*X+A*B*Y+A*C")], ["      Z = A*(B*(X+Y)+C)"], (2, 2, 0)),
    # the minus comes out with the factor: one subtraction is a unary minus
    ([("Z", "-A*X-A*Y")], ["      Z = -A*(X+Y)"], (2, 1, 0)),
    # a coefficient is a factor of its term: 2*A+A*B is A*(2+B), one
    # multiplication instead of two; a float 1.0 is printed, so it counts too
    ([("Z", "2*A+A*B")], ["      Z = A*(2+B)"], (1, 1, 0)),
    ([("Z", "1.0*A+A*B")], ["      Z = A*(1.0+B)"], (1, 1, 0)),
    # a common divisor: one division
    ([("Z", "X/A+Y/A+B")], ["      Z = (X+Y)/A+B"], (2, 0, 1)),
    # a term computed for P stays whole: A is not taken out of P's A*X
    ([("P", "A*X"), ("Z", "A*X+A*Y")], ["      P = A*X", "      Z = P+A*Y"], (1, 2, 0)),
    # the sum P inside Q stays whole (U is not taken out of U*V); the rest
    # is factored
    ([("P", "U*V-W*S"), ("Q", "U*V-W*S+A*U*B+A*W*C")],
     ["      P = -S*W+U*V", "      Q = P+A*(B*U+C*W)"], (3, 5, 0)),
    # a power stays a power inside: A*(X**2+Y) is X*X and A*(...), 2
    # multiplications instead of 3 (A*X**2 two, A*Y one)
    ([("Z", "A*X**2+A*Y")], ["      Z = A*(X**2+Y)"], (1, 2, 0)),
    # the content of the sum left comes out of it: A*(X+2/3*Y) would be
    # 1/3*A*(3*X+2*Y), 4 multiplications (1/3*A, *(...), 3*X, 2*Y) where
    # A*X+2/3*A*Y needs 3 (A*X; 2/3*A, *Y): A is not taken out
    ([("Z", "A*X+2/3*A*Y")], ["      Z = A*X+2./3.*A*Y"], (1, 3, 0)),
    # a content that is each term's coefficient: 1/2*A*(X+Y) is 2
    # multiplications, 1/2*A*X+1/2*A*Y 4
    ([("Z", "A*X/2+A*Y/2")], ["      Z = 1./2.*A*(X+Y)"], (1, 2, 0)),
    # a tie: 1/2*A*(X+2*Y) is 3 multiplications (1/2*A, *(...), 2*Y), as
    # many as 1/2*A*X+A*Y (2 and 1); a factor that saves nothing is left in
    ([("Z", "A*X/2+A*Y")], ["      Z = 1./2.*A*X+A*Y"], (1, 3, 0)),
    # A (in two terms, first) is left in: A*(B*X+2/3*Y) would be
    # 1/3*A*(3*B*X+2*Y), 2 multiplications more where it saves 1; then B
    # (in two terms, one of them holding A too) is taken out: 2/3*A*Y two
    # multiplications, B*(A*X+W) two (A*B*X two, 2/3*A*Y two, B*W one without)
    ([("Z", "A*B*X+2/3*A*Y+B*W")], ["      Z = 2./3.*A*Y+B*(A*X+W)"], (2, 4, 0)),
    # the sum inside a function of a factored sum is factored too: adds X+Y,
    # U+V and one more; multiplications A*(...) and B*(...) (4 without CSE)
    ([("Z", "A*X+A*Y+SIN(B*U+B*V)")], ["      Z = A*(X+Y)+SIN(B*(U+V))"], (3, 2, 0)),
    # and a product of sums, a term of a factored sum: A*(X+Y) one
    # multiplication, B*C*(U+V)*(U+W) three (7 without CSE, 6 if the product
    # were left as it was); adds X+Y, U+V, U+W and one more
    ([("Z", "A*X+A*Y+(B*U+B*V)*(C*U+C*W)")], ["      Z = A*(X+Y)+B*C*(U+W)*(U+V)"],
     (4, 4, 0)),
    # and the base of a power: one multiplication, A*(...) (2 without CSE)
    ([("Z", "(A*X+A*Y)**N")], ["      Z = (A*(X+Y))**N"], (1, 1, 0)),
])
def test_common_factors_of_sums_are_taken_out(deck, printed, counts):
    deck = [(lhs, parse(rhs)) for lhs, rhs in deck]
    text = fortran.subroutine(deck, cse=True)
    assert [line for line in text.splitlines() if " = " in line] == printed
    adds, mults, divs = counts
    assert f"C       {adds} ADDS/SUBTRACTS, {mults} MULTIPLIES, {divs} DIVIDES" in text
    # the same values as the code without CSE, at random points
    rng = np.random.default_rng(5)
    fast, plain = (compile_function(deck, cse=c) for c in (True, False))
    for _ in range(3):
        vals = {leaf: float(rng.uniform(0.5, 2)) for v in fast.variables if not v.output
                for leaf in v.leaves.values()}
        for got, want in zip(fast.call_terms(vals), plain.call_terms(vals), strict=True):
            assert got == pytest.approx(want, rel=1e-13)


def test_nodes_reading_assigned_names_are_not_temporaries():
    deck = [("Z", parse("A+B")), ("W", parse("SIN(Z+A)+COS(Z+A)+SIN(A+B)"))]
    text = fortran.subroutine(deck, cse=True)
    (w,) = [line for line in text.splitlines() if line.startswith("      W = ")]
    calls = sorted(re.findall(r"(SIN|COS)\(([^()]*)\)", w))
    assert calls == [("COS", "A+Z"), ("SIN", "A+Z"), ("SIN", "Z")]
    assert "T1" not in text  # Z+A reads Z: computed where it is used


@pytest.mark.parametrize("single", [False, True])
@pytest.mark.parametrize(("deck", "name"), [
    ([("Z", "W+1"), ("W", "A")], "W"),
    ([("Z", "Z+1")], "Z"),  # the statement that assigns it reads it
    # read inside W*B, which the third statement shares: named where first read
    ([("Z", "W*B+1"), ("W", "A"), ("V", "W*B+2")], "W"),
    # the second statement shares A*B with the first, and reads W besides
    ([("Z", "A*B"), ("V", "SIN(A*B)+W"), ("W", "A")], "W"),
])
def test_read_before_assignment(deck, name, single):
    with pytest.raises(NoRuleError, match=f"^{name} is read before the routine assigns it$"):
        cse.schedule([(lhs, parse(rhs)) for lhs, rhs in deck], cse=True, single=single)


@pytest.mark.parametrize("deck", [
    [("Z", "A"), ("Z", "Z+1")],  # reading after is fine
    [("W", "A"), ("Z", "W*B+1"), ("V", "W*B+2")],  # W*B shared, after W's assignment
])
def test_read_after_assignment(deck):
    steps = cse.schedule([(lhs, parse(rhs)) for lhs, rhs in deck], cse=True).steps
    assert [str(s.target) for s in steps if s.target is not None] == [lhs for lhs, _ in deck]


def test_temporaries_avoid_names_in_use():
    deck = [("Z", parse("SIN(A+B)+COS(A+B)+T1"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      TT1 = A+B" in text


def test_every_printer_ends_with_counts():
    deck = [("Z", parse("SIN(A+B)+COS(A+B)"))]
    for src in (fortran.subroutine(deck), c_printer.function(deck), pli.procedure(deck),
                numpy_code.function_source(deck)):
        flat = src.upper()
        assert "OPERATION COUNT WITH CSE" in flat and "OPERATION COUNT WITHOUT CSE" in flat
        assert flat.index("WITHOUT CSE") > max(flat.rfind(" Z = "), flat.rfind("Z = "))


def test_inverted_and_sum_covers_compute_the_same():
    from formac import evaluate

    deck = [("Z", parse("SIN(B*C)+A/(B*C)+COS(A+B)")),
            ("W", parse("(A+B+C)**2/(B*C**2)+EXP(A+B-D)"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      T1 = B*C" in text and "A/T1" in text
    assert re.search(r"T\d+ = A\+B$", text, re.M)
    routine = compile_function(deck, cse=True)
    vals = {parse(k): v for k, v in {"A": 0.7, "B": 1.3, "C": -0.4, "D": 0.2}.items()}
    z, w = routine.call_terms(vals)
    assert z == pytest.approx(evaluate(deck[0][1], vals, exact=False), rel=1e-14)
    assert w == pytest.approx(evaluate(deck[1][1], vals, exact=False), rel=1e-14)


def test_a_sum_with_a_constant_reuses_an_equal_sum():
    # A+B is a temporary; 1+A+B has the same terms and a constant, so it is
    # 1+T1: adds 1 (T1) + 1 (Z) + 1 (W) with CSE, 1 + 1 + 1 + 2 without
    deck = [("Z", parse("SIN(A+B)+COS(A+B)")), ("W", parse("EXP(A+B+1)"))]
    text = fortran.subroutine(deck, cse=True)
    assert "      T1 = A+B" in text and "      W = EXP(1+T1)" in text
    _, (with_cse, without) = fortran.generate(deck, cse=True)
    assert (with_cse.adds, without.adds) == (3, 5)


def test_sum_parts():
    # the parts of a sum, magnitudes with their signs and what each costs;
    # the renderer's own count is left as it was
    r = Renderer(dialect(Namer("fortran")))
    assert r.sum_parts(parse("2-A*B")) == [
        (False, ["2"], cse.OpCount()), (True, ["A", "*", "B"], cse.OpCount(mults=1))]
    assert r.ops == cse.OpCount()
    # a non-sum is one part: A*B, one multiplication
    assert r.sum_parts(parse("A*B")) == [(False, ["A", "*", "B"], cse.OpCount(mults=1))]
    assert r.ops == cse.OpCount()
    # a sum that is a temporary is one part, its name, unless expanded
    s = parse("A+B*C")
    r = Renderer(dialect(Namer("fortran")), {s: "T1"})
    assert r.sum_parts(s) == [(False, ["T1"], cse.OpCount())]
    assert r.sum_parts(s, expand=True) == [
        (False, ["A"], cse.OpCount()), (False, ["B", "*", "C"], cse.OpCount(mults=1))]
    assert r.ops == cse.OpCount()
    # likewise a product that is a temporary, one multiplication expanded
    p = parse("B*C")
    r = Renderer(dialect(Namer("fortran")), {p: "T2"})
    assert r.sum_parts(p) == [(False, ["T2"], cse.OpCount())]
    assert r.sum_parts(p, expand=True) == [(False, ["B", "*", "C"], cse.OpCount(mults=1))]


def test_plan_defaults():
    # without cse and single the chosen schedule has no temporaries, and the
    # other one none either: Z+A reads Z, which the routine assigns
    deck = [("Z", parse("A+B")), ("W", parse("SIN(Z+A)+COS(Z+A)"))]
    pl = cse.plan(deck, Namer("fortran"))
    assert pl.cse is False and pl.chosen.temp_names == [] and pl.other.temp_names == []
    # in single-assignment form Z+A is one temporary of the CSE schedule
    pl = cse.plan(deck, Namer("fortran"), single=True)
    assert pl.chosen.temp_names == [] and len(pl.other.temp_names) == 1
