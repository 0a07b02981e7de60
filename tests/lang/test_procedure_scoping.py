"""Names in F_PROCEDUREs: a parameter is local to its call (a LET to it
lasts until the call returns, a call inside it does not see it, and the
caller's value is back after an inner call returns); every other name a
procedure assigns is the script's own.  Each value is worked by hand in the
comments and compared with the hand-written expression."""

from __future__ import annotations

import io

import pytest

from formac import parse
from formac.lang.interp import run_script

SCRIPT = """
F_FUNCTION(SQ); F_FUNCTION(OUTER); F_FUNCTION(ADDS); F_FUNCTION(CALLS); F_FUNCTION(SETK);
SQ: F_PROCEDURE(S);
   F_RETURN(S**2);
F_END SQ;
OUTER: F_PROCEDURE(S);
   LET(R = SQ(S + 1)*S);
   F_RETURN(R);
F_END OUTER;
ADDS: F_PROCEDURE(T);
   F_RETURN(S + T);
F_END ADDS;
CALLS: F_PROCEDURE(S);
   F_RETURN(ADDS(1) + SQ(S));
F_END CALLS;
SETK: F_PROCEDURE(S);
   LET(K = 2*S; S = S + 1);
   F_RETURN(K*S);
F_END SETK;
LET(S = Z);
LET(W1 = OUTER(A));
LET(W2 = CALLS(A));
LET(W3 = SETK(B));
LET(W4 = SQ(A) + SQ(B));
LET(W5 = SETK(S));
PRINT_OUT(W1; W2; W3; K; S; R; W4; W5);
"""

EXPECTED = {
    # SQ(S+1) inside OUTER(A): S is A there, and still A after SQ returns
    "W1": "(A+1)**2*A",
    # ADDS does not see CALLS's parameter S: its S is the script's, Z
    "W2": "Z + 1 + A**2",
    # SETK(B): K = 2*B, then the local S becomes B + 1
    "W3": "2*B*(B+1)",
    "K": "2*Z",       # K is the script's: the last call, SETK(S) with S = Z, set it
    "S": "Z",         # the script's S is untouched by every call
    "R": "(A+1)**2*A",
    # two calls in a row: the second sees its own argument, not the first's
    "W4": "A**2 + B**2",
    # an argument is evaluated in the caller's scope: SETK(S) is SETK(Z)
    "W5": "2*Z*(Z+1)",
}


@pytest.fixture(scope="module")
def printed():
    it = run_script(SCRIPT, "scoping.formac", printer="linear", out=io.StringIO())
    return dict(it.printed)


@pytest.mark.parametrize("name", list(EXPECTED))
def test_procedure_names_are_scoped_as_worked_by_hand(printed, name):
    assert printed[name] is parse(EXPECTED[name])


def test_a_parameter_assigned_before_an_inner_call_keeps_its_new_value():
    # F(1): X = 1, then X = X + 1 = 2; G(0) returns 0 and leaves F's X alone: F returns 2
    src = ("F: F_PROCEDURE(X); LET(X = X + 1); LET(Y = G(0)); F_RETURN(X); F_END;"
           "G: F_PROCEDURE(Z); F_RETURN(Z); F_END; LET(R = F(1)); PRINT_OUT(R);")
    out = io.StringIO()
    run_script(src, "p.formac", printer="linear", out=out)
    assert out.getvalue() == "R = 2\n"
