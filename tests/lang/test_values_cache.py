"""The interpreter's cache of what names stand for (``Interpreter.values_of``).

Compiled expressions read a name as ``values_of[name]``; the interpreter
keeps that mapping in step with its bindings, the frames of F_PROCEDURE
calls and SAVE.  These tests run scripts with a check after every statement
that each kept entry is what the long way (``_lookup``) finds, and compare
values worked out by hand.
"""

from __future__ import annotations

import io

import pytest

import formac
from formac.errors import FormacError
from formac.lang.interp import Interpreter
from formac.lang.parser import parse_program
from tests.conftest import paper_file

SCRIPT = """
F_FUNCTION(TWICE, OUTER, ATOM);
TWICE: F_PROCEDURE(S);
   LET(S = 2*S);
   F_RETURN(S);
F_END TWICE;
OUTER: F_PROCEDURE(X);
   LET(Y = TWICE(X) + S);         /* S is the global S here, not TWICE's */
   F_RETURN(Y + X);
F_END OUTER;
ATOM: F_PROCEDURE(S);
   ATOMIZE(S);                     /* the parameter becomes the atom S */
   F_RETURN(S + 1);
F_END ATOM;
LET(S = Z);
LET(A = TWICE(3));
LET(B = S);
LET(C = OUTER(S));
LET(D = ATOM(5));
LET(E = S);
SAVE(S);
LET(F = TWICE(S));                 /* S is read back from the work file */
LET(S = W);
LET(G = S + TWICE(S));
ATOMIZE(S);
LET(H = S);
"""

# by hand: TWICE(3) = 6; OUTER(Z) = (2*Z + Z) + Z; ATOM(5) = S + 1 (S atomized
# inside); after SAVE, TWICE(S) = 2*Z; with S = W, W + 2*W; then S is an atom
EXPECTED = {"A": "6", "B": "Z", "C": "4*Z", "D": "1+S", "E": "Z", "F": "2*Z", "G": "3*W",
            "H": "S"}


class CheckedInterpreter(Interpreter):
    """Checks after every LET item and every other statement that each kept
    entry of ``values_of`` is what ``_lookup`` finds (a SAVEd name must have
    no entry: reading it back is the long way's job)."""

    checks = 0

    def exec_let_item(self, item):
        try:
            super().exec_let_item(item)
        finally:
            self.check()

    def _exec(self, st):
        try:
            super()._exec(st)
        finally:
            self.check()

    def check(self):
        for name, value in list(self.values_of.items()):
            assert name not in self.saved, name
            assert self._lookup(name) is value, (name, value)
            CheckedInterpreter.checks += 1


def run_checked(src: str, it: Interpreter | None = None) -> Interpreter:
    it = it or CheckedInterpreter(printer="linear", out=io.StringIO())
    it.run(parse_program(src, "s"))
    return it


def test_parameters_shadow_globals_only_during_their_call():
    it = run_checked(SCRIPT)
    try:
        got = {k: formac.linear(it.lookup(formac.sym(k))) for k in EXPECTED}
        assert got == EXPECTED
        assert it.lookup(formac.sym("S")) is formac.sym("S")
        assert not it.frames
    finally:
        it.close()


def test_an_error_inside_a_call_leaves_the_globals_in_place():
    it = run_checked("F_FUNCTION(BAD); BAD: F_PROCEDURE(S); LET(S = 1/0); F_RETURN(S);"
                     "F_END BAD; LET(S = Z);")
    try:
        with pytest.raises(FormacError, match="division by zero"):
            run_checked("LET(A = BAD(S));", it)
        assert not it.frames
        run_checked("LET(B = S + 1);", it)
        assert it.lookup(formac.sym("B")) is formac.parse("Z+1")
    finally:
        it.close()


def test_appendix_a_keeps_the_cache_in_step():
    CheckedInterpreter.checks = 0
    it = run_checked(paper_file("appendix_a.formac").read_text())
    try:
        assert sum(k[0] in "XY" for k in it.values()) == 49 + 7
        assert CheckedInterpreter.checks > 10_000  # (the check did look)
    finally:
        it.close()
