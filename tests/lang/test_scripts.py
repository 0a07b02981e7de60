"""Valid scripts: tests/data/scripts/valid/*.formac with golden output.

``NAME.out`` is the 2-D PRINT_OUT output and ``NAME.linear`` the
``--print linear`` output.  The values were worked out by hand (see the
identities below, which compare with hand-written expressions, not with the
interpreter's own printing).
"""

from __future__ import annotations

import io
from pathlib import Path

import pytest

import formac
from formac.lang.interp import Interpreter, run_script
from formac.lang.parser import parse_program

DATA = Path(__file__).resolve().parents[1] / "data" / "scripts" / "valid"
SCRIPTS = sorted(DATA.glob("*.formac"))


def _run(path: Path, printer: str) -> tuple[Interpreter, str]:
    out = io.StringIO()
    it = run_script(path.read_text(), path.name, printer=printer, out=out)
    return it, out.getvalue()


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_golden_2d_output(path):
    assert _run(path, "2d")[1] == path.with_suffix(".out").read_text()


@pytest.mark.parametrize("path", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_golden_linear_output(path):
    assert _run(path, "linear")[1] == path.with_suffix(".linear").read_text()


def test_paper_examples_worked_by_hand():
    it, _ = _run(DATA / "paper_examples.formac", "linear")
    got = it.printed
    expected = [
        ("X1", "C*(A+B)**3"),
        ("X2", "C*A**3 + 3*C*A**2*B + 3*C*A*B**2 + C*B**3"),  # binomial theorem
        ("X3", "A**3 + 3*A**2*B + 3*A*B**2 + B**3"),
        ("X4", "D*T*SIN(T) + Q.(T)"),
        ("X5", "D*T*COS(T) + D*SIN(T) + Q(1).(T)"),  # Q(1).(T): dQ/dT
        ("X6", "QDOT + D*T*COS(T) + D*SIN(T)"),  # DIFF(Q) = CHAIN(QDOT)
        ("X7", "QDOT + ST*D + CT*D*T"),  # the paper's printed X7
    ]
    assert [lhs for lhs, _ in got] == [lhs for lhs, _ in expected] + ["X7"]
    for (lhs, value), (_, text) in zip(got, expected, strict=False):
        assert value is formac.parse(text), lhs
    # ATOMIZE(X7); PRINT_OUT(X7) prints "X7 =" (the paper: "yields X7 = .")
    assert got[-1] == ("X7", formac.sym("X7"))
    assert _run(DATA / "paper_examples.formac", "linear")[1].splitlines()[-1] == "X7 ="


def test_loops_and_procedures_worked_by_hand():
    it, _ = _run(DATA / "loops_and_procedures.formac", "linear")
    v = dict(it.printed)
    a = "(A(1)+A(4)+A(7))"
    assert v["SUM"] is formac.parse(a)  # J = 1, 4, 7
    assert v["TRI"] is formac.num(3 * (1 + 2 + 3) + 2 * (1 + 2) + 1)
    assert v["W"] is formac.parse(f"2*{a} + Z")  # TWICE's S is local: S stays Z
    assert v["V"] is formac.expand(formac.parse(f"(2*{a}+Z)*2*{a}"))
    assert v["S"] is formac.sym("Z")
    assert v[None] is formac.parse("A(1) + 1")  # the last LET(J="J") imported J = 1
    assert it.pli == {"J": 0, "K": 2}  # PL/I leaves the counter one step past the end


def test_put_skip_only_in_2d():
    src = "LET(A=1); PRINT_OUT(A); PUT SKIP(3); PRINT_OUT(A); PUT SKIP; PRINT_OUT(A);"
    assert _run_text(src, "2d") == "A = 1\n\n\nA = 1\nA = 1\n"
    assert _run_text(src, "linear") == "A = 1\nA = 1\nA = 1\n"


def _run_text(src: str, printer: str = "linear", **kw) -> str:
    out = io.StringIO()
    run_script(src, "s", printer=printer, out=out, **kw)
    return out.getvalue()


def test_a_let_after_atomize_gives_the_name_a_value_again():
    # ATOMIZE(V): V prints as "V =" (no value); LET(V = V) gives it the value V
    assert _run_text("LET(V = A); ATOMIZE(V); PRINT_OUT(V); LET(V = V); PRINT_OUT(V);") == \
        "V =\nV = V\n"


def test_let_items_run_in_order():
    assert _run_text("LET(A = 1; B = A + 1; A = B*X); PRINT_OUT(A; B);") == "A = 2*X\nB = 2\n"


def test_unbound_names_are_atoms_and_atomize_unbinds():
    out = _run_text("LET(A = B + 1); LET(B = 5); PRINT_OUT(A); LET(C = A*B); ATOMIZE(B);"
                    "LET(D = A*B); PRINT_OUT(C; D);")
    # LET evaluates its right side when it runs (an assignment, not a rule)
    assert out == "A = 1+B\nC = 5+5*B\nD = B*(1+B)\n"


def test_string_imports_the_loop_value_as_an_exact_constant():
    it = run_script('DO J = 2 TO 2; LET(N = "J"; M = "J"/4); END;', "s", out=io.StringIO())
    assert it.bindings[formac.sym("N")] is formac.num(2)
    assert it.bindings[formac.sym("M")] is formac.parse("1/2")


def test_do_bounds_use_outer_loop_variables_and_are_evaluated_once():
    src = 'LET(N=0); DO J = 1 TO 4; DO K = J TO 2*J - 1 BY 2; LET(N = N + 1); END; END;'
    it = run_script(src, "s", out=io.StringIO())
    # K runs J..2J-1 by 2: 1 | 2 | 3,5 | 4,6
    assert it.bindings[formac.sym("N")] is formac.num(6)


def test_chain_rule_with_explicit_variable():
    out = _run_text("LET(DIFF(S, X) = CHAIN(V); A = DERIV(S**2, X); B = DERIV(S, T));"
                    "PRINT_OUT(A; B);")
    assert out == "A = 2*S*V\nB = 0\n"


def test_implicit_function_of_subscripted_name_in_script():
    # U is used with a variable subscript, so U(4).(T) is the function U(4)
    it = run_script('DO J=1 TO 1; LET(J="J"; A = U(J)); END;'
                    "LET(E = DERIV(U(4).(T)**2, T));", "s", out=io.StringIO())
    u4, t = formac.sym("U", (4,)), formac.sym("T")
    want = 2 * formac.impl(u4, [t]) * formac.impl(u4, [t], (1,))
    assert it.bindings[formac.sym("E")] is want


def test_save_writes_a_file_and_reads_it_back(tmp_path):
    it = Interpreter(printer="linear", out=io.StringIO())
    it.run(parse_program("LET(E(1) = (A+B)**2*SIN(Q.(T))); SAVE(E(1));", "s"))
    e1 = formac.sym("E", (1,))
    assert e1 not in it.bindings
    path = Path(it.workfile.path)
    value = formac.parse("(A+B)**2*SIN(Q.(T))")
    it.workfile.flush()
    assert path.read_text() == formac.linear(value) + "\n"  # on disk, not only in memory
    assert it.saved_text(e1) == formac.linear(value) + "\n"
    it.run(parse_program("LET(F = E(1) + 1);", "s"))
    assert it.bindings[formac.sym("F")] is value + 1
    assert it.bindings[e1] is value
    assert not it.saved
    it.close()
    assert not path.exists()


def test_a_saved_value_dropped_from_memory_is_read_back_from_its_file():
    from formac.core.term import sweep

    it = Interpreter(printer="linear", out=io.StringIO())
    it.run(parse_program("LET(E(1) = (A+B)**2*SIN(Q.(T)); E(2) = C); SAVE(E(1); E(2));", "s"))
    e1 = formac.sym("E", (1,))
    sweep()  # nothing holds the value now: it is gone from memory
    assert it._saved_refs[e1]() is None
    assert it.saved_text(formac.sym("E", (2,))) == "C\n"
    # what the file says is what comes back: overwrite E(1)'s place in it
    offset, size = it.saved[e1]
    it.workfile.flush()
    with open(it.workfile.path, "r+b") as f:
        f.seek(offset)
        f.write(b"C+D".ljust(size - 1) + b"\n")
    it.run(parse_program("LET(F = E(1) + 1; G = E(2));", "s"))
    assert it.bindings[formac.sym("F")] is formac.parse("C+D+1")
    assert it.bindings[formac.sym("G")] is formac.sym("C")
    assert not it.saved
    it.close()


def test_without_keep_outputs_a_printed_then_atomized_value_is_freed():
    import weakref

    from formac.core.term import sweep

    for keep, freed in ((True, False), (False, True)):
        it = Interpreter(printer="linear", out=io.StringIO(), keep_outputs=keep)
        it.run_text("LET(E = (A+B)**7*SIN(Q.(T)));", "s")
        alive = weakref.ref(it.bindings[formac.sym("E")])
        it.run_text("PRINT_OUT(E); ATOMIZE(E);", "s")
        sweep()
        assert (alive() is None) is freed, keep
        assert it.out.getvalue().startswith("E = ")
        assert bool(it.outputs) is keep
        it.close()


def test_save_then_rebind_forgets_the_file():
    it = Interpreter(printer="linear", out=io.StringIO())
    it.run_text("LET(A = X); SAVE(A); LET(A = Y); PRINT_OUT(A);", "s")
    assert it.out.getvalue() == "A = Y\n"
    assert not it.saved
    it.close()


def test_trace_shows_each_let_with_line():
    out = _run_text('LET(A = 2;\n    B = A*X);\nDO J=1 TO 2; LET(J="J"); END;', trace=True)
    assert out == "s:1: A = 2\nA = 2\ns:2: B = A*X\nB = 2*X\ns:3: DO J = 1\ns:3: DO J = 2\n"


def test_trace_shows_other_statements_and_keeps_the_printer():
    src = ("LET(X(1) = (A+B)**2; DIFF(Q) = CHAIN(QD));\nSAVE(X(1));\nATOMIZE(X(1));\n"
           "PUNCH_F(X(1));\n")
    out = _run_text(src, trace=True)
    assert out == ("s:1: X(1) = (A+B)**2\nX(1) = (A+B)**2\ns:1: DIFF(Q) = CHAIN(QD)\n"
                   "s:2: SAVE X(1)\ns:3: ATOMIZE X(1)\ns:4: PUNCH_F X(1)\nX(1) =\n")
    out = _run_text('LET(E = (A+B)**2);', trace=True, printer="2d")
    assert out == "s:1: E = (A+B)**2\n           2\nE = (A + B)\n"
    out = _run_text('LET(E = (A+B)**2);', trace=True, printer="latex")
    assert out == ("% s:1: E = (A+B)**2\n"
                   "\\begin{align*}\nE &= \\left(A + B\\right)^{2}\n\\end{align*}\n")


def test_punch_collects_pairs():
    it = run_script("LET(X(1,1) = A + B); PUNCH_F(X(1,1));", "s", out=io.StringIO())
    assert it.punched == [("X(1,1)", formac.parse("A+B"))]
    assert it.outputs == it.punched


def test_punch_uses_the_fortran_printer_when_present(monkeypatch):
    import sys
    import types

    fake = types.ModuleType("formac.printing.fortran")
    fake.statement_cards = lambda lhs, rhs, double=False: [f"      {lhs} = {rhs}"]
    monkeypatch.setitem(sys.modules, "formac.printing.fortran", fake)
    it = run_script("LET(Y(2) = A*B); PUNCH_F(Y(2));", "s", out=io.StringIO())
    assert it.cards == ["      Y(2) = A*B"]


def test_print_out_of_an_expression_has_no_label():
    assert _run_text("PRINT_OUT(A + B; SIN(0); C);") == "A+B\n0\nC = C\n"


def test_program_without_main_procedure_and_with_one_are_the_same():
    body = "LET(A = X**2); PRINT_OUT(A);"
    assert _run_text(body) == _run_text(f"P: PROCEDURE OPTIONS(MAIN); {body} END P;")


def test_a_run_pauses_the_cycle_collector_and_restores_it():
    import gc

    from formac.errors import FormacError

    seen = []

    class Spy(Interpreter):
        def exec_let_item(self, item):
            seen.append(gc.isenabled())
            super().exec_let_item(item)

    assert gc.isenabled()
    it = Spy(out=io.StringIO())
    it.run(parse_program("LET(A=1); LET(B=A+1);"))
    assert seen == [False, False] and gc.isenabled()
    with pytest.raises(FormacError):  # restored after an error too
        Spy(out=io.StringIO()).run(parse_program("LET(A=1/0);"))
    assert gc.isenabled()
    gc.disable()  # and a collector the caller turned off stays off
    try:
        Spy(out=io.StringIO()).run(parse_program("LET(A=1);"))
        assert not gc.isenabled()
    finally:
        gc.enable()
