"""PUNCH_F: column-exact golden cards, the card rules, numbers and names.

Golden files live in tests/data/fortran/; set FORMAC_REGEN_GOLDEN=1 to rewrite
them after a deliberate change (and review the diff).
"""

from __future__ import annotations

import itertools
import os
import re
import subprocess
from fractions import Fraction
from pathlib import Path

import pytest

import formac
from formac import NoRuleError, num, parse, sym
from formac.errors import FormacEvalError
from formac.printing import fortran
from tests.printing.helpers import compiler, long_sum, rotor_assignments, two_long_terms

DATA = Path(__file__).resolve().parent.parent / "data" / "fortran"


def _rotor(lhs):
    return dict(rotor_assignments())[lhs]


def _misc():
    return parse("1/3*A+SIN(2)+2**(1/2)+A**(2/3)+1.5E-7*B-Q(1).(T)*U(3)(1).(T)/(A*B**2)"
                 "+3000000000*C-2/7+COS(Q.(T))**2+SQRT(A+B)+LOG(A)/EXP(B)")


CASES = {
    "x11.f": lambda: fortran.statement_cards("X(1,1)", _rotor("X(1,1)")),
    "x23.f": lambda: fortran.statement_cards("X(2,3)", _rotor("X(2,3)")),
    "x33_double.f": lambda: fortran.statement_cards("X(3,3)", _rotor("X(3,3)"), double=True),
    "x55.f": lambda: (fortran.statement_cards("X(5,5)", _rotor("X(5,5)"))
                      + fortran.statement_cards("X(1,5)", _rotor("X(1,5)"))),
    "misc_single.f": lambda: fortran.statement_cards("Z", _misc()),
    "misc_double.f": lambda: fortran.statement_cards("Z", _misc(), double=True),
    "long_split.f": lambda: fortran.statement_cards("W", long_sum()),
    "long_product.f": lambda: fortran.statement_cards("V", parse("MR") * long_sum()),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_cards(name):
    got = "\n".join(CASES[name]()) + "\n"
    path = DATA / name
    if os.environ.get("FORMAC_REGEN_GOLDEN") == "1":
        path.write_text(got)
    assert got == path.read_text()


def test_golden_subroutine_x_cse():
    xs = [(lhs, t) for lhs, t in rotor_assignments() if lhs.startswith("X")]
    got = fortran.subroutine(xs, name="ROTORX", cse=True)
    path = DATA / "rotor_x_cse.f"
    if os.environ.get("FORMAC_REGEN_GOLDEN") == "1":
        path.write_text(got)
    assert got == path.read_text()


def test_several_terms_too_long_for_the_cards_are_partial_results():
    """Each product of U is too long for 20 cards: the second is the partial
    result S1 (declared), the first is computed in U, then U = U+S1."""
    deck = fortran.subroutine([("U", two_long_terms())])
    lines = deck.splitlines()
    check_deck(lines)
    assert "      REAL S1" in lines
    starts = [line[6:line.index(" = ")] for line in lines if line[:6] == "      " and " = " in line]
    assert starts[0] == "S1" and starts.count("S1") >= 2 and starts[-1] == "U"
    assert "      U = U+S1" in lines
    with pytest.raises(NoRuleError, match="2 terms that are each too long"):
        fortran.statement_cards("U", two_long_terms())  # (loose cards: no partial results)


def check_deck(lines, max_cont=19):
    """Every card: <= 72 columns; comments start with C; a statement's first
    card has blank columns 1-6; continuation cards have blank 1-5 and a mark
    other than blank or 0 in column 6; at most 19 continuations."""
    cont = 0
    for line in lines:
        assert len(line) <= 72, line
        assert line == line.rstrip()
        if line[:1] in ("C", "c", "*"):
            continue
        assert line[:5] == "     ", line
        if line[5] in " 0":
            assert line[5] == " " and line[6] != " ", line
            cont = 0
        else:
            cont += 1
            assert cont <= max_cont, line


@pytest.mark.parametrize("double", [False, True])
def test_every_card_legal(double):
    lines = []
    for lhs, t in rotor_assignments():
        lines += fortran.statement_cards(lhs, t, double)
    lines += fortran.statement_cards("W", long_sum(), double)
    lines += fortran.statement_cards("V", parse("MR") * long_sum(), double)
    check_deck(lines)
    for cse in (False, True):
        deck = fortran.subroutine([*rotor_assignments(), ("W", long_sum())],
                                  double=double, cse=cse)
        check_deck(deck.splitlines())


def test_continuation_and_splitting():
    cards = fortran.statement_cards("W", long_sum())
    starts = [c for c in cards if c[5] == " "]
    assert starts[0].startswith("      W = 24*")
    assert len(starts) >= 2 and all(s.startswith("      W = W+") for s in starts[1:])
    assert len(cards) > 20
    # the split statements add up to the whole: re-read the cards
    text = ""
    for c in cards:
        text += ("\n" + c[6:]) if c[5] == " " else c[6:]
    parts = [s.split(" = ", 1)[1] for s in text.strip().split("\n")]
    total = parse(parts[0])
    for p in parts[1:]:
        assert p.startswith("W+")
        total = total + parse(p[2:])
    assert total is long_sum()


def test_long_product_computes_the_sum_first():
    cards = fortran.statement_cards("V", parse("MR") * long_sum())
    assert cards[-1] == "      V = MR*V"


def test_two_huge_factors_need_a_temporary_as_loose_statements():
    # loose cards declare nothing, so they cannot hold a partial result
    with pytest.raises(NoRuleError, match="temporar"):
        fortran.statement_cards("V", long_sum() * (long_sum() + parse("Q")))


def test_a_subroutine_computes_two_huge_factors_in_partial_results(tmp_path):
    """(s**4 expanded) * (s**4 expanded + Q) * MR, s = B(1)+...+SQ: each
    factor needs more than 19 continuation cards, so the subroutine computes
    one in V and the other in a partial result S1, every statement on legal
    cards; gfortran compiles it and it gives s**4 * (s**4 + Q) * MR."""
    gfortran = compiler("gfortran")
    value = long_sum() * (long_sum() + parse("Q")) * parse("MR")
    deck = fortran.subroutine([("V", value)], name="BIG", double=True, cse=False)
    lines = deck.splitlines()
    check_deck(lines)
    assert "      DOUBLE PRECISION S1" in lines and "      V = MR*S1*V" in lines
    assert any(line.startswith("      S1 = ") for line in lines)
    vals = {"B": [0.3, -0.2, 0.45], "R": [0.1, 0.25, -0.35], "CQ": 0.8, "SQ": 0.6, "MR": 1.5,
            "Q": -0.7}
    driver = [
        "      PROGRAM DRIVER", "      IMPLICIT NONE",
        "      DOUBLE PRECISION B(3),CQ,MR,Q,R(3),SQ,V",
        *(f"      {k}({i}) = {x!r}D0" for k in "BR" for i, x in enumerate(vals[k], 1)),
        *(f"      {k} = {vals[k]!r}D0" for k in ("CQ", "SQ", "MR", "Q")),
        "      CALL BIG(B,CQ,MR,Q,R,SQ,V)", "      WRITE(*,'(ES26.17E3)') V", "      END", ""]
    (tmp_path / "big.f").write_text(deck)
    (tmp_path / "driver.f").write_text("\n".join(driver))
    r = subprocess.run([gfortran, "-ffixed-form", "-std=f2008", "-Wall", "-o", "big", "big.f",
                        "driver.f"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0 and "Warning" not in r.stderr, r.stderr
    got = float(subprocess.run([str(tmp_path / "big")], capture_output=True, text=True,
                               check=True).stdout)
    s4 = (sum(vals["B"]) + sum(vals["R"]) + vals["CQ"] + vals["SQ"]) ** 4
    # each expanded sum has 330 terms of size up to 24 * 0.8**4: rounding ~1e-14
    assert got == pytest.approx(s4 * (s4 + vals["Q"]) * vals["MR"], rel=1e-12)


def test_self_reference_is_not_split():
    with pytest.raises(NoRuleError, match="reads"):
        fortran.statement_cards("W", long_sum() + parse("W"))
    assert fortran.statement_cards("W", parse("W+1")) == ["      W = 1+W"]


def test_breaks_never_inside_tokens():
    cards = fortran.statement_cards("W", long_sum()) + fortran.statement_cards(
        "Z", _misc(), double=True)
    for a, b in itertools.pairwise(cards):
        if b[5] != " ":  # b continues a
            assert not (a[-1].isalnum() and b[6].isalnum()), (a, b)  # a name or number
            assert not (a.endswith("(") and b[6].isdigit()), (a, b)  # a subscript
            assert not b[6:].startswith("**"), (a, b)  # a power stays with its base


@pytest.mark.parametrize(
    ("text", "single", "double"),
    [
        ("1/3*A", "1./3.*A", "1.D0/3.D0*A"),
        ("A/3", "1./3.*A", "1.D0/3.D0*A"),
        ("2*A/(3*B)", "2./3.*A/B", "2.D0/3.D0*A/B"),
        ("-2/7", "-2./7.", "-2.D0/7.D0"),
        ("A**2*B**3", "A**2*B**3", "A**2*B**3"),
        ("1/A**2", "1./A**2", "1.D0/A**2"),
        ("A**(1/3)", "A**(1./3.)", "A**(1.D0/3.D0)"),
        ("A**(1/2)", "SQRT(A)", "DSQRT(A)"),
        ("SIN(2)", "SIN(2.)", "DSIN(2.D0)"),
        ("LOG(A)", "ALOG(A)", "DLOG(A)"),
        ("ABS(A)", "ABS(A)", "DABS(A)"),
        ("0.1*A", "0.1*A", "0.1D0*A"),
        ("1.5E-7*A", "1.5E-7*A", "1.5D-7*A"),
        ("3000000000*A", "3000000000.*A", "3000000000.D0*A"),
        ("2*A", "2*A", "2*A"),
        ("A**N", "A**N", "A**N"),
        ("(A+B)**(-1/3)", "1./(A+B)**(1./3.)", "1.D0/(A+B)**(1.D0/3.D0)"),
        ("-(A*B)", "-A*B", "-A*B"),
    ],
)
def test_numbers_and_functions(text, single, double):
    t = parse(text)
    assert fortran.expression(t) == single
    assert fortran.expression(t, double=True) == double


def test_no_integer_division_ever():
    for lhs, t in rotor_assignments():
        for c in fortran.statement_cards(lhs, t * Fraction(1, 3) + Fraction(5, 7)):
            assert not re.search(r"(?<![\w.])\d+/\d", c), c


@pytest.mark.parametrize(
    ("leaf", "name"),
    [
        ("MR", "MR"),
        ("B(1)", "B(1)"),
        ("X(3,4)", "X(3,4)"),
        ("Q.(T)", "QT"),
        ("Q(1).(T)", "QD1T"),
        ("Q(2).(T)", "QD2T"),
        ("U(3)(1).(T)", "UD1T(3)"),
        ("F(1,0).(X,Y)", "FD1XY"),
        ("F(0,2).(X,Y)", "FXD2Y"),
        ("mr", "MR"),
    ],
)
def test_names(leaf, name):
    assert fortran.expression(parse(leaf)) == name


def test_name_errors(unknown_function):
    with pytest.raises(NoRuleError, match="FOO"):  # a function the printer has no rule for
        fortran.statement_cards("Z", unknown_function)
    with pytest.raises(NoRuleError, match="atoms"):
        fortran.expression(parse("Q.(T**2)"))
    with pytest.raises(NoRuleError, match="legal"):
        fortran.expression(sym("A#B"))
    with pytest.raises(NoRuleError, match="both map"):
        fortran.subroutine([("Z", parse("mr+MR"))])
    with pytest.raises(NoRuleError, match="subscripts"):
        fortran.subroutine([("Z", parse("B+B(1)"))])
    with pytest.raises(NoRuleError, match="6 characters"):
        fortran.subroutine([("Z", parse("OMEGA12"))], target="fortran66")
    with pytest.raises(NoRuleError, match="reserved"):
        fortran.subroutine([("Z", parse("SIN+1"))])
    # a non-finite float cannot even become a term, so no deck can hold one
    with pytest.raises(FormacEvalError, match="not a finite number"):
        fortran.expression(num(float("inf")) * sym("A"))


def test_overrides_and_strict_names():
    deck = fortran.subroutine([("QDD", parse("Q(1).(T)*2"))],
                              overrides={parse("Q(1).(T)"): "QDOT"}, target="fortran66")
    assert "      QDD = 2*QDOT" in deck.splitlines()
    # a printer reads names, never expressions: other leaves are given as Terms
    with pytest.raises(NoRuleError, match=re.escape("'Q(1).(T)' is no name")):
        fortran.subroutine([("QDD", parse("Q(1).(T)*2"))], overrides={"Q(1).(T)": "QDOT"})


def test_statement_cards_signature():
    cards = fortran.statement_cards("X(1,5)", formac.ZERO)
    assert cards == ["      X(1,5) = 0"]
    assert fortran.statement_cards(lhs_text="Y(2)", rhs=parse("-A"), double=True) == [
        "      Y(2) = -A"
    ]


def test_sequence_numbers():
    deck = fortran.subroutine([("Z", parse("A+B"))], sequence="ROT")
    for i, line in enumerate(deck.splitlines(), 1):
        assert len(line) == 80 and line[72:] == f"ROT{i:05d}"
