"""The canonical-form check (formac.core.check), rule by rule.

Each broken term below is built with the raw constructor ``make`` and breaks
one rule; the expected reason is the rule's.  With the check switched on
(``FORMAC_CHECK_CANONICAL=1``, as in one of CI's runs) ``make`` itself refuses
it; otherwise ``check_canonical`` does.  The names (``CK_*``) are used by no
other test, so no other test can meet these terms in the intern table.
"""

from __future__ import annotations

import os
import subprocess
import sys
from fractions import Fraction

import pytest

from formac import parse
from formac.core import ONE, NotCanonicalError, check_canonical, check_tree, fn, impl, num, sym
from formac.core import term as term_module
from formac.core.check import check_expanded
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, make

HALF = Fraction(1, 2)
X, Y, Z, A, B, Q, T = (sym(f"CK_{n}") for n in "XYZABQT")
LO, HI = sorted((X, Y), key=lambda t: t.fid)  # (two atoms in canonical order)
XA, XB = X**A, X**B  # symbolic powers


def broken(head, args, why):
    """Build ``head(args)`` and expect the check to refuse it for ``why``; the
    term does not stay in the intern table (the switched-on check takes it out
    itself), so no later test can be handed it."""
    if term_module.CHECKING:
        with pytest.raises(NotCanonicalError, match=why):
            make(head, args)
        return
    t = make(head, args)
    try:
        with pytest.raises(NotCanonicalError, match=why):
            check_canonical(t)
    finally:
        for k, v in list(term_module._table.items()):
            if v is t:
                del term_module._table[k]


@pytest.mark.parametrize(("head", "args", "why"), [
    # products
    (MUL, (0, ((X, 1),)), "coefficient 0"),
    (MUL, (1, ((X, 1),)), r"1\*X is X"),
    (MUL, (2, ((X + Y, 1),)), "a number times one sum is distributed"),
    (MUL, (1, ((HI, 1), (LO, 1))), "not strictly sorted"),
    (MUL, (1, ((X, 1), (X, 2))), "not strictly sorted by fid .or not collected"),
    (MUL, (1, ((Z, 1), (X * Y, 1))), "a product is not a factor of a product"),
    (MUL, (1, ((LO, 0), (HI, 1))), r"X\*\*0 is 1"),
    (MUL, (1, ((num(8), HALF),)), "base is -1 or a prime, not 8"),
    (MUL, (1, ((num(2), Fraction(3, 2)),)), "strictly between 0 and 1"),
    (MUL, (3, ((num(2), 1), (X, 1))), "strictly between 0 and 1"),
    (MUL, (1, ((parse("2*CK_X+2*CK_Y"), 2),)), "primitive"),
    (MUL, (1, ((parse("2*CK_X+2*CK_Y"), HALF),)), "no positive content"),
    # a float sum gives up its sign (only): -0.5-0.5*X is -(0.5+0.5*X)
    (MUL, (1, tuple(sorted(((parse("-0.5-0.5*CK_X"), 1), (Y, 1)), key=lambda p: p[0].fid))),
     "primitive"),
    (MUL, (1, ((XA, 2),)), r"\(A\*\*N\)\*\*2 is A\*\*\(2\*N\)"),
    (MUL, (1, tuple(sorted(((XA, 1), (XB, 1)), key=lambda p: p[0].fid))), "two symbolic powers"),
    # sums
    (ADD, (0, ((X, 1),)), "a sum of one term is that term"),
    (ADD, (1, ((X, 0),)), "0\\*X is dropped"),
    (ADD, (1, ((num(2), 1),)), "a number or a sum is not a member"),
    (ADD, (1, ((X + Y, 1),)), "a number or a sum is not a member"),
    (ADD, (1, ((2 * X * Y, 1),)), "the coefficient 1"),
    (ADD, (1, ((HI, 1), (LO, 1))), "not strictly sorted by okey"),
    # function references
    (FN, ("SQRT", X), "is the power X"),
    (FN, ("SIN", num(0)), "exact value"),
    (FN, ("ABS", num(-3)), "exact value"),
    (FN, ("SIN", -X), "odd"),
    (FN, ("COS", -X - Y), "even"),
    (FN, ("SIN", num(0.5)), "folded to a float"),
    (FN, ("ATAN2", num(0), num(2)), "exact value"),  # the point (2, 0): angle 0
    (FN, ("ATAN2", num(1), num(0.5)), "folded to a float"),
    (FN, ("CK_NOSUCH", X), "unknown function"),
    (FN, ("SIN", X, Y), "takes 1 argument"),
    # symbolic powers
    (POW, (X, num(HALF)), "a numeric power is a product's pair"),
    (POW, (X * Y, num(2)), "a numeric power is a product's pair"),
    (POW, (X * Y, num(Fraction(3, 2))), "whole part split off"),
    (POW, (ONE, X), "1 to any power is 1"),
    (POW, (X, A + 1), r"numeric part is split off: X\*\*\(N\+1\) is X\*X\*\*N"),
    # implicit functions
    (IMPL, (Q, (0, 0), T), "one non-negative int order per argument"),
    (IMPL, (Q, (-1,), T), "one non-negative int order per argument"),
    (IMPL, (X + Y, (0,), T), "base of an implicit function is a name"),
])
def test_each_rule_is_checked(head, args, why):
    broken(head, args, why)


F1, F2 = sorted((sym("CK_F1"), sym("CK_F2")), key=lambda t: t.fid)  # (used here only)


@pytest.mark.parametrize(("head", "args", "why"), [
    # Fraction(1, 1) == 1 and hash(Fraction(1, 1)) == hash(1): a product holding it
    # would have the intern key of the canonical F1**2*F2 (the poisoning of a
    # whole session); every builder stores numbers one way, and the check says so
    (MUL, (1, ((F1, Fraction(2, 1)), (F2, 1))), "a Fraction with denominator 1"),
    (MUL, (Fraction(3, 1), ((F1, 2), (F2, 1))), "a Fraction with denominator 1"),
    (ADD, (Fraction(1, 1), ((F1, 1), (F2, 1))), "a Fraction with denominator 1"),
    (ADD, (1, ((F1, 1), (F2, Fraction(2, 1)))), "a Fraction with denominator 1"),
    (MUL, (True, ((F1, 2), (F2, 1))), "is a bool"),
])
def test_numbers_stored_another_way_are_refused(head, args, why):
    broken(head, args, why)


@pytest.mark.parametrize(("value", "why"), [
    (Fraction(4, 2), "a Fraction with denominator 1"),
    (True, "is a bool"),
])
def test_a_number_term_stored_another_way_is_refused(value, why):
    # (its key holds the value's type: it is not the term of the int it equals)
    broken(NUM, (value,), why)


def test_one_float_zero():
    # -0.0 == 0.0 and they hash alike, and a number term's key holds only the
    # type: -0.0 is stored as 0.0, so the two are one term
    z = make(NUM, (-0.0,))
    assert z is num(0.0) and str(z.args[0]) == "0.0"
    assert num(-0.0) is z


def test_canonical_terms_pass():
    for text in ["CK_X*(CK_X+CK_Y)", "2**(1/2)*3**(1/3)*CK_X**(1/2)", "CK_X*CK_X**CK_A*CK_Y",
                 "(-1)**(1/2)+1", "SIN(CK_X)**2+COS(-CK_X)", "(CK_X*CK_Y)**(1/2)",
                 "1.5*CK_X+2", "CK_Q.(CK_T)+CK_Q(1).(CK_T)**2"]:
        check_tree(parse(text))
    check_canonical(fn("ABS", X))
    check_canonical(impl(Q, [T], (2,)))


def test_check_expanded():
    check_expanded(parse("CK_X**2+CK_X*CK_Y+CK_X*(CK_X+CK_Y)**(1/2)"))
    with pytest.raises(NotCanonicalError, match="a sum is a factor to the power 1"):
        check_expanded(parse("CK_X*(CK_X+CK_Y)"))
    with pytest.raises(NotCanonicalError, match="to the power 2"):
        check_expanded(parse("SIN((CK_X+CK_Y)**2)+1"))


def _run(code: str, setting: str | None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "FORMAC_CHECK_CANONICAL"}
    if setting is not None:
        env["FORMAC_CHECK_CANONICAL"] = setting
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          check=False)


PROBE = """
from formac import sym
from formac.core import term
from formac.core.check import NotCanonicalError
x, y = sym("X"), sym("Y")
print(term.make.__qualname__)
try:
    t = term.make(term.MUL, (2, ((x + y, 1),)))  # a number times one sum, not distributed
    print("made", t.args[0])
except NotCanonicalError as e:
    print("refused:", e)
    # and not handed out later: the same key builds (and is refused) again
    try:
        term.make(term.MUL, (2, ((x + y, 1),)))
    except NotCanonicalError:
        print("refused again")
"""


def test_the_environment_variable_switches_the_check_on():
    on = _run(PROBE, "1")
    assert on.returncode == 0, on.stderr
    lines = on.stdout.splitlines()
    assert lines[0] == "_checking.<locals>.make"
    assert lines[1].startswith("refused: not canonical (a number times one sum is distributed)")
    assert lines[2] == "refused again"


@pytest.mark.parametrize("setting", [None, "", "0"])
def test_off_the_raw_constructor_is_the_plain_function(setting):
    # nothing is wrapped and nothing checked: the check costs nothing when off
    off = _run(PROBE, setting)
    assert off.returncode == 0, off.stderr
    assert off.stdout.splitlines() == ["make", "made 2"]
