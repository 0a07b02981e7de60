"""Kernel bugs first met through scripts (now fixed), kept as regression tests."""

from __future__ import annotations

import io
import math
import re
import subprocess
import sys

import pytest

import formac
from formac.errors import FormacError, FormacEvalError
from formac.lang.interp import run_script
from tests.conftest import assert_same_for_every_hash_seed


def test_float_overflow_is_a_formac_error():
    with pytest.raises(FormacError):
        run_script("LET(A = 2.0**10000);", "s", out=io.StringIO())
    with pytest.raises(FormacError):
        run_script("LET(A = EXP(1.0)**1000.0);", "s", out=io.StringIO())


def test_huge_exact_power_is_an_error_not_a_hang():
    with pytest.raises(FormacError, match="bits"):
        run_script("LET(A = 9**9**9);", "s", out=io.StringIO())


@pytest.mark.parametrize(("text", "message"), [
    ("1E308*10.0", "inf is not a finite number"),
    ("-1E308*10.0", "-inf is not a finite number"),
    ("1E309", "inf is not a finite number"),
    ("1E308+1E308", "inf is not a finite number"),
    ("A+1E308*10", "inf is not a finite number"),
    ("10.0**400", "overflows a float"),
    ("(1E-200)**(-2)", "overflows a float"),
    ("EXP(1000.0)", "range error"),
])
def test_float_infinity_does_not_escape(text, message):
    with pytest.raises(FormacEvalError, match=re.escape(message)):
        formac.parse(text)
    with pytest.raises(FormacEvalError, match=re.escape(message)):
        run_script(f"LET(A = {text});", "s", out=io.StringIO())


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_a_number_that_is_not_finite_is_refused(value):
    with pytest.raises(FormacEvalError, match="is not a finite number"):
        formac.num(value)


def test_the_largest_floats_print_and_read_back():
    for text in ("1.7976931348623157E308*A", "-1E308*A+5E-324*B", "2.0**1023"):
        t = formac.parse(text)
        assert all(math.isfinite(n.args[0]) for n in formac.postorder(t) if n.head == "NUM")
        assert formac.parse(formac.linear(t)) is t


def test_term_digests_are_the_same_in_every_process():
    # was a kernel bug (hash(None) in make()), kept as a guard
    assert_same_for_every_hash_seed("import formac; print(formac.parse('A+B').digest)", range(3))


def test_product_of_equal_powers_is_canonical():
    x = formac.parse("A**N")
    assert x * x is x**2
    z = formac.parse("(A*B)**(1/2)")
    assert formac.parse(formac.linear(z * z)) is z * z


SESSION = """\
LET(E = EXPAND(X*(X+Y)**(1/2)*(1+(X+Y)**(1/2))));
LET(C = COEFF(X*(X+Y), X, 2));
LET(H = HIGHPOW(X*(X+Y), X));
LET(F = EXPAND(X*(X+Y)));
LET(R = REPLACE(X**(3/2), X**(1/2), L));
LET(S = SQRT(64) + SQRT(2)*SQRT(2) + 8**(1/2));
LET(V = EVAL(COS(0) + SQRT(4)));
PRINT_OUT(E); PRINT_OUT(C); PRINT_OUT(H); PRINT_OUT(F); PRINT_OUT(R); PRINT_OUT(S);
PRINT_OUT(V);
"""


def _run_fresh(tmp_path, text: str) -> dict:
    """Run a script in a fresh process (its own intern table) and read back the
    ``NAME = value`` lines it prints."""
    script = tmp_path / "session.formac"
    script.write_text(text)
    out = subprocess.run([sys.executable, "-m", "formac", "run", str(script), "--print",
                          "linear"], capture_output=True, text=True, check=True).stdout
    return dict(line.split(" = ", 1) for line in out.splitlines())


def test_one_session_expand_then_coeff(tmp_path):
    # One process: EXPAND first builds X*(X+Y) (from (X+Y)**(1/2) squared), then
    # the same product is asked about.  It used to be the broken term EXPAND made
    # (X*(X+Y)**(1/1), marked as expanded): COEFF gave 0, HIGHPOW 1, EXPAND itself.
    got = _run_fresh(tmp_path, SESSION)
    by_hand = {
        # X*s*(1+s) = X*s + X*s**2 with s**2 = X+Y: three terms
        "E": "X**2+X*Y+X*(X+Y)**(1/2)",
        "C": "1",  # X*(X+Y) = X**2 + X*Y
        "H": "2",
        "F": "X**2+X*Y",
        "R": "L**3",  # X**(3/2) holds X**(1/2) three times
        "S": "10+2*2**(1/2)",  # 8 + 2 + 2*2**(1/2)
        "V": "3",  # COS(0) + SQRT(4) = 1 + 2, exactly
    }
    assert set(got) == set(by_hand)
    for name, text in by_hand.items():
        assert formac.parse(got[name]) is formac.parse(text), name
    # and COEFF alone in a fresh process says the same
    assert _run_fresh(tmp_path, "LET(C = COEFF(X*(X+Y), X, 2)); PRINT_OUT(C);") == {"C": "1"}
