"""Sums that grow in place: ``LET(V = V + e)`` adds ``e`` to V's sum without
rebuilding it (docs/language.md, "Sums that grow in place").

Every value a script can see must be the very term that rebuilding the sum
each time gives.  The references: sums worked out by hand, and the same
script with the target written ``V*1`` (which the interpreter does not treat
as the target itself, so it rebuilds the sum each time: ``V*1`` is ``V``).
"""

from __future__ import annotations

import io

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import formac
from formac.lang.interp import Interpreter, run_script
from formac.lang.parser import parse_program

P = formac.parse
V = formac.sym("V")


def run(src: str, **options) -> tuple[Interpreter, str]:
    out = io.StringIO()
    it = run_script(src, "acc.formac", printer="linear", out=out, **options)
    return it, out.getvalue()


# ---- which assignments add to their target ------------------------------------------------

def _item(text: str):
    prog = parse_program(f"LET({text});")
    return prog.body[0].items[0]


def test_the_assignments_that_add_to_their_target():
    # the text -> (where the target stands among the terms, how many others)
    adds = {"V = V+A": (0, 1), "V = A+V": (1, 1), "V = V-A*B+C": (0, 2),
            "V = (V+A)+B": (0, 2), "V = A-B+V": (2, 2), "X(J,2) = X(J,2)+Y(J)": (0, 1),
            "X(J+1) = X(J+1)-Y": (0, 1), "X(2*J-1) = A+X(2*J-1)": (1, 1),
            "V = V+(A+B)": (0, 1)}
    for text, (index, others) in adds.items():
        acc = _item(text).sums
        assert acc is not None and (acc.index, len(acc.terms)) == (index, others), text
    signs = [s for _, s in _item("V = V-A*B+C").sums.terms]
    assert signs == [-1, 1]
    # not a sum of the target itself: rebuilt as written
    for text in ("V = -V+A", "V = A-V", "V = V*1+A", "V = A+(V+B)", "V = V*A", "V = V",
                 "X(J) = X(J+0)+A", "X(J) = X(K)+A", "X(P(J)) = X(P(J))+A", "V = W+A",
                 "X(J) = X+A", "V = V(1)+A"):
        assert _item(text).sums is None, text


def test_the_terms_remember_which_names_they_apply_to_arguments():
    # (an F_PROCEDURE among them could assign the target: the interpreter
    # then rebuilds the sum as written)
    acc = _item("V = V+F(A)*X(J)+SIN(B)+Q.(T)").sums
    assert acc.calls == {"F", "X", "SIN", "Q"}


# ---- worked by hand ------------------------------------------------------------------------

def test_a_loop_adds_its_terms_to_the_sum():
    it, out = run('LET(V = 0); DO I = 1 TO 5; LET(I = "I"); LET(V = V + X(I)*I - 1); END;'
                  "PRINT_OUT(V);")
    want = P("X(1) + 2*X(2) + 3*X(3) + 4*X(4) + 5*X(5) - 5")
    assert it.bindings[V] is want
    assert out == f"V = {formac.linear(want)}\n"


def test_the_target_anywhere_in_the_sum_and_subscripted():
    src = ('LET(W = A); DO J = 1 TO 3; LET(J = "J"); LET(W = B(J) + W; X(J) = 0);'
           "DO K = 1 TO 2; LET(K = \"K\"); LET(X(J) = X(J) - K*C(J)); END; END;")
    it, _ = run(src)
    assert it.bindings[formac.sym("W")] is P("A + B(1) + B(2) + B(3)")
    for j in (1, 2, 3):
        assert it.bindings[formac.sym("X", (j,))] is P(f"-3*C({j})")


def test_a_read_in_the_middle_sees_the_sum_so_far():
    src = ('LET(W = A); DO J = 1 TO 3; LET(J = "J"); LET(W = W + B(J)); END;'
           'LET(Z = W*2); DO J = 1 TO 3; LET(J = "J"); LET(W = W - B(J)); END;'
           "PRINT_OUT(W; Z);")
    it, out = run(src)
    assert it.bindings[formac.sym("Z")] is P("2*A + 2*B(1) + 2*B(2) + 2*B(3)")
    assert it.bindings[formac.sym("W")] is P("A")
    assert out == "W = A\nZ = 2*A+2*B(1)+2*B(2)+2*B(3)\n"


def test_terms_that_cancel_leave_the_number_and_the_term_left():
    it, _ = run("LET(V = A + 2); LET(V = V - A); LET(R = V); LET(V = V - 2); LET(S = V);")
    assert it.bindings[formac.sym("R")] is formac.num(2)
    assert it.bindings[formac.sym("S")] is formac.num(0) is it.bindings[V]


def test_atomize_and_save_take_the_sum_so_far():
    src = ("LET(V = A); LET(V = V + B); SAVE(V); LET(V = V + C); LET(R = V);"
           "LET(V = V + D); ATOMIZE(V); LET(V = V + 1); PRINT_OUT(V; R);")
    it, out = run(src)
    assert it.bindings[formac.sym("R")] is P("A + B + C")
    assert it.bindings[V] is P("V + 1")  # the atom V, after ATOMIZE
    assert out == "V = 1+V\nR = A+B+C\n"


def test_a_model_keeps_the_value_an_atomized_sum_had():
    # (a script with model statements keeps every ATOMIZEd value)
    it, _ = run("DEFINE(Z = 1); LET(V = A); LET(V = V + B); ATOMIZE(V);")
    assert it.atomized_values[V] is P("A + B")


def test_a_procedure_that_assigns_the_target_while_its_terms_are_made():
    # V + F(1): V is read first (A), then F sets V to 100 and returns 1: A + 1,
    # as the expression says; F's own V = V + 1 adds to the V it sees
    src = ("F: F_PROCEDURE(X); LET(V = 100); LET(V = V + X); F_RETURN(X); F_END;"
           "LET(V = A); LET(V = V + F(1)); LET(R = V); LET(V = V + B);")
    it, _ = run(src)
    assert it.bindings[formac.sym("R")] is P("A + 1")
    assert it.bindings[V] is P("A + 1 + B")


def test_a_procedure_that_assigns_the_target_while_a_sum_grows():
    # V + F(k) reads V first: A + 1, then (A + 1) + 2, whatever F does to V on the way
    src = ("F: F_PROCEDURE(X); LET(V = 100); LET(V = V + X); F_RETURN(X); F_END;"
           "LET(V = A); LET(V = V + F(1)); LET(V = V + F(2)); LET(R = V);")
    it, _ = run(src)
    assert it.bindings[formac.sym("R")] is P("A + 3") is it.bindings[V]


def test_a_subscripted_target_is_not_its_plain_name():
    # X and X(2) are two variables: X(2) = X(2) + 1 adds to X(2) only
    it, _ = run("LET(X = 1); LET(X(2) = 5); LET(X(2) = X(2) + 1); LET(X(3) = X(3) + X);")
    assert it.bindings[formac.sym("X")] is formac.num(1)
    assert it.bindings[formac.sym("X", (2,))] is formac.num(6)
    assert it.bindings[formac.sym("X", (3,))] is P("X(3) + 1")  # (X(3) unbound: an atom)


def test_a_parameter_of_the_same_name_is_not_the_global_sum():
    src = ("F: F_PROCEDURE(V); LET(V = V + 1); F_RETURN(V); F_END;"
           "LET(V = A); LET(V = V + B); LET(R = F(C)); LET(V = V + D);")
    it, _ = run(src)
    assert it.bindings[formac.sym("R")] is P("C + 1")
    assert it.bindings[V] is P("A + B + D")


def rebuilt(src: str) -> str:
    """``src`` with each ``V = V`` written ``V = V*1``: every sum rebuilt."""
    return src.replace("V = V", "V = V*1").replace("W = W", "W = W*1")


def test_floats_are_summed_as_the_expression_sums_them():
    # 0.1 + 0.2 + 0.3 in that order (floats do not associate), and a float
    # coefficient that cancels to 0.0 is dropped before the next term comes in
    src = ("LET(V = 0.1*A); LET(V = V + 0.2*A); LET(V = V + 0.3*A); LET(R = V);"
           "LET(W = 1.0*B); LET(W = W - 1.0*B); LET(W = W + 3*B);")
    it, _ = run(src)
    assert it.bindings[formac.sym("R")] is formac.mul(formac.num(0.1 + 0.2 + 0.3), P("A"))
    assert it.bindings[formac.sym("W")] is P("3*B")  # an exact 3, not 3.0
    assert run(rebuilt(src))[0].bindings == it.bindings


def test_an_exact_sum_meets_a_float_on_the_way():
    src = ('LET(V = A); DO J = 1 TO 3; LET(J = "J"); LET(V = V + J*B); END;'
           "LET(V = V + 0.5*B); LET(V = V + C);")
    it, _ = run(src)
    assert it.bindings[V] is formac.add(P("A + C"), formac.mul(formac.num(6.5), P("B")))


def test_an_error_in_making_a_term_is_located_at_the_operator_that_adds_it():
    # 1.0E300*1.0E300 overflows as the product of its term is made; a term is located at
    # the + or - that adds it (the first term at the start of the expression), as when the
    # sum is rebuilt.  Columns counted by hand: "LET(V = A); LET(V = " is 20 characters
    cases = {"V + 1.0E300*1.0E300*B": 23, "V - C + 1.0E300*1.0E300*B": 27,
             "1.0E300*1.0E300*B + V": 21, "V*1 + 1.0E300*1.0E300*B": 25}
    for text, col in cases.items():
        with pytest.raises(formac.FormacError) as e:
            run(f"LET(V = A); LET(V = {text});")
        assert str(e.value) == f"acc.formac:1:{col}: a float coefficient is not finite " \
                               "(overflow?)", text


def test_the_trace_shows_every_sum_as_it_grows():
    src = 'LET(V = 0); DO I = 1 TO 2; LET(I = "I"); LET(V = V + X(I)); END;'
    _, out = run(src, trace=True)
    assert [line for line in out.splitlines() if line.startswith("V =")] == [
        "V = 0", "V = X(1)", "V = X(1)+X(2)"]


def test_a_sum_is_kept_growing_across_statements_and_bound_when_read():
    it = Interpreter(printer="linear", out=io.StringIO())
    body = parse_program("LET(V = A); LET(V = V + B); LET(V = V + C);").body
    it.exec_block(body)  # (inside a run: the sum is still growing)
    assert V in it._sums
    assert it.lookup(V) is P("A + B + C")
    assert it.bindings[V] is P("A + B + C")
    builder = it._sums[V][0]
    it.exec_block(parse_program("LET(V = V + D); LET(V = V - A);").body)
    assert it._sums[V][0] is builder  # the same sum grew: it was not made again from V's value
    assert it.lookup(V) is P("B + C + D")
    it.exec(parse_program("LET(V = V + A);").body[0])  # a statement run from outside ...
    assert not it._sums and it.bindings[V] is P("A + B + C + D")  # ... leaves it bound
    it.close()


def test_the_sum_is_built_once_when_read_not_at_each_addition(monkeypatch):
    # five additions, then two reads with nothing added between them: one sum built
    import formac.lang.interp as interp

    built = []

    class Counted(interp.SumBuilder):
        def term(self):
            built.append(1)
            return super().term()

    monkeypatch.setattr(interp, "SumBuilder", Counted)
    it, _ = run('LET(V = 0); DO I = 1 TO 5; LET(I = "I"); LET(V = V + X(I)); END;'
                "LET(R = V*2); LET(S = V*3);")
    assert len(built) == 1
    assert it.bindings[formac.sym("S")] is P("3*X(1) + 3*X(2) + 3*X(3) + 3*X(4) + 3*X(5)")


# ---- a property: any sequence of additions and reads ------------------------------------------

TERMS = ("A", "2*B", "-A", "X(J)", "3/4*A*B", "(A+B)**2", "C*(A-B)", "1", "-2", "J*X(J)",
         "SIN(A)", "0.5*B", "B-A", "0")
STEPS = st.one_of(
    st.tuples(st.just("add"), st.sampled_from(("V", "W")), st.sampled_from(TERMS),
              st.sampled_from(("+", "-", "first"))),
    st.tuples(st.just("read"), st.sampled_from(("V", "W")), st.sampled_from(TERMS),
              st.just("")),
    st.tuples(st.just("set"), st.sampled_from(("V", "W")), st.sampled_from(TERMS),
              st.just("")),
    st.tuples(st.sampled_from(("ATOMIZE", "SAVE", "PRINT_OUT")), st.sampled_from(("V", "W")),
              st.just(""), st.just("")),
)


def _script(steps, reference: bool = False) -> str:
    """The script of ``steps``; the ``reference`` script writes the target
    ``V*1`` in its sums (the same value, but not the target itself: every sum
    is rebuilt)."""
    lines = ["LET(V = 0; W = A; J = 1);"]
    for k, (what, name, term, how) in enumerate(steps):
        if what == "add":
            v = f"{name}*1" if reference else name
            e = {"+": f"{v} + {term}", "-": f"{v} - ({term})", "first": f"({term}) + {v}"}[how]
            lines.append(f'DO J = 1 TO 2; LET(J = "J"); LET({name} = {e}); END;')
        elif what == "read":
            lines.append(f"LET(Z{k} = {name}*({term}));")
        elif what == "set":
            lines.append(f"LET({name} = {term});")
        else:
            lines.append(f"{what}({name});")
    return "\n".join(lines)


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(STEPS, max_size=12))
def test_any_additions_and_reads_give_the_terms_rebuilding_gives(steps):
    src = _script(steps)
    it, out = run(src)
    ref, ref_out = run(_script(steps, reference=True))
    assert out == ref_out
    # the same names, in the same order, bound to the same terms (interned: ``is``)
    assert list(it.bindings) == list(ref.bindings)
    assert all(it.bindings[k] is ref.bindings[k] for k in ref.bindings)
    traced, _ = run(src, trace=True)  # (the trace shows each value: no sum grows in place)
    assert all(traced.bindings[k] is ref.bindings[k] for k in ref.bindings)


def test_the_property_scripts_read_as_intended():
    steps = [("add", "V", "X(J)", "+"), ("read", "V", "1", ""), ("ATOMIZE", "W", "", ""),
             ("add", "W", "B", "first")]
    src, ref = _script(steps), _script(steps, reference=True)
    assert "LET(W = (B) + W)" in src and "LET(W = (B) + W*1)" in ref
    it, _ = run(src)
    assert it.bindings[formac.sym("Z1")] is P("X(1) + X(2)")
    assert it.bindings[formac.sym("W")] is P("2*B + W")
    assert _item("V = V*1+A").sums is None and _item("V = A+V*1").sums is None
