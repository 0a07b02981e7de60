"""The model statements record what they should, the model is resolved at the
end of the run, and every error names its file, line and column.

Positions in the expected messages are counted by hand from the script texts
(the scripts are short, one statement per line where it matters).
"""

from __future__ import annotations

import io

import pytest

from formac import FormacError, FormacSyntaxError, parse, sym
from formac.lang.interp import Interpreter, run_script
from formac.lang.model import DEFAULT_T_END
from formac.lang.parser import parse_effects, parse_program
from tests.lang.spring import DAMPER, SPRING_HEAD

# a mass on a spring (a damper in an effect file), with outputs
SPRING = SPRING_HEAD + """\
OUTPUT(KE = M*U**2/2; PE = K*Q**2/2);
OUTPUT(H = KE + PE);
CONSERVED(H);
INITIAL(Q = 1);
TIME(T, 5);
"""


def spec_of(text, source="m.formac", **options):
    return run_script(text, source, out=io.StringIO(), **options).model_spec()


def error_of(text, source="m.formac", **options) -> FormacError:
    with pytest.raises(FormacError) as info:
        run_script(text, source, out=io.StringIO(), **options)
    return info.value


def P(text):  # a term
    return parse(text)


def test_a_script_without_dynamics_is_no_model():
    assert spec_of("LET(A = 1); OUTPUT(B = A); SPEED(U);") is None


def test_the_spring_records_every_statement():
    s = spec_of(SPRING)
    Q, U, M, K = sym("Q"), sym("U"), sym("M"), sym("K")
    assert s.name == "m" and s.source == "m.formac"
    assert s.coordinates == ((Q, U),)
    assert s.speeds == (U,) and s.state == (Q, U)
    assert s.parameters == ((M, 2), (K, 8))
    # X*UDOT = Y from E = -K*Q - M*UD = 0: X = -M, Y = K*Q
    assert s.x == {(1, 1): -M} and s.y == {1: K * Q} and s.spd is True
    assert [o for o, _ in s.outputs] == [sym("KE"), sym("PE"), sym("H")]
    # OUTPUT binds nothing: H refers to the outputs KE and PE, computed before it
    assert dict(s.outputs)[sym("H")] is P("KE + PE")
    assert [n for n, _ in s.computed] == [sym("KE"), sym("PE"), sym("H")]
    assert s.conserved == (sym("H"),)
    assert s.initial == {Q: 1} and s.time is sym("T") and s.t_end == 5.0
    assert s.locked == () and s.quaternions == () and s.integrals == ()
    assert s.defines == () and s.intermediates == () and s.constants == {}


def test_the_metadata_is_json_with_labels():
    import json

    meta = spec_of(SPRING).metadata()
    assert json.loads(json.dumps(meta)) == meta
    assert meta["coordinates"] == ["Q"] and meta["speeds"] == ["U"]
    assert meta["parameters"] == [["M", 2.0], ["K", 8.0]]
    assert meta["initial"] == {"Q": 1.0} and meta["outputs"] == ["KE", "PE", "H"]
    assert meta["time"] == "T" and meta["t_end"] == 5.0 and meta["spd"] is True
    meta = spec_of(SPRING.replace("TIME(T, 5);", "")).metadata()
    assert meta["time"] is None and meta["t_end"] == DEFAULT_T_END == 10.0


def test_an_effect_adds_its_force_where_the_script_applies_it():
    s = spec_of(SPRING, effects=[("damper.formac", DAMPER)])
    # E = -K*Q - M*UD - C*U: Y = K*Q + C*U; C is the effect's parameter
    assert s.y == {1: P("K*Q + C*U")}
    assert s.parameters[-1] == (sym("C"), parse("1/10").args[0])
    assert s.effects == ("damper.formac",)


def test_effects_run_in_the_order_given_and_parts_missing_from_a_file_do_nothing():
    twice = "FORCES: EFFECT; LET(E = 2*E); END FORCES; OTHER: EFFECT; END OTHER;"
    other = "LATER: EFFECT; LET(E = E + 1); END LATER;"
    text = SPRING.replace("APPLY(FORCES);", "APPLY(FORCES); APPLY(OTHER); APPLY(LATER);")
    s = spec_of(text, effects=[("a.formac", twice), ("b.formac", other)])
    # E = 2*(-K*Q - M*UD) + 1: X = -2M, Y = 2KQ - 1
    assert s.x[1, 1] is P("-2*M") and s.y[1] is P("2*K*Q - 1")
    s = spec_of(text, effects=[("b.formac", other), ("a.formac", twice)])
    assert s.y[1] is P("2*K*Q - 1")  # LATER runs after FORCES whatever the file order


def test_an_effect_part_never_applied_is_an_error_in_the_effect_file():
    bad = "\n\nFRICTION: EFFECT;\nEND FRICTION;\n"
    err = error_of(SPRING, effects=[("hinge_friction.formac", DAMPER + bad)])
    assert str(err) == ("hinge_friction.formac:7:1: effect hinge_friction.formac: the script "
                        "has no APPLY(FRICTION)")


def test_errors_in_an_effect_file_carry_its_position():
    with pytest.raises(FormacSyntaxError) as info:
        Interpreter(effects=[("e.formac", "FORCES: EFFECT;\n  LET(E = E +);\nEND FORCES;")])
    assert info.value.source == "e.formac" and info.value.line == 2
    err = error_of(SPRING, effects=[("e.formac", "FORCES: EFFECT;\n  LET(E = 1/0);\n"
                                                 "END FORCES;")])
    assert (err.source, err.line, err.column) == ("e.formac", 2, 12)  # at the "/"
    assert "division by zero" in str(err)


def test_subscripts_and_values_are_evaluated_when_the_statement_runs():
    text = """\
N = 3;
DO J = 1 TO N; LET(J="J");
   LET(A = J**2);
   COORDINATE(Q(J) = A*U(J));
   SPEED(U(J));
   PARAMETER(L(J) = J);
   DO K = 1 TO N; LET(K="K");
      LET(X(J,K) = 0);
   END;
   LET(X(J,J) = -L(J));
   LET(Y(J) = Q(J));
END;
DYNAMICS(X, Y);
"""
    err = error_of(text.replace("LET(X(J,K) = 0);", ";"))
    assert str(err) == ("m.formac:13:1: X(1,2) has no value at the end of the run "
                        "(DYNAMICS(X, Y) needs X(i,k) for i, k = 1..3)")
    # a name whose value is itself (LET(X(1,2) = X(1,2))) is an unknown atom
    err = error_of(text.replace("LET(X(J,K) = 0);", "LET(X(J,K) = X(J,K));"))
    assert str(err) == ("m.formac:13:1: X(1,2) uses X(1,2), which is no coordinate, speed, "
                        "parameter or definition")
    s = spec_of(text)
    assert [q for q, _ in s.coordinates] == [sym("Q", (j,)) for j in (1, 2, 3)]
    assert [r for _, r in s.coordinates] == [P("U(1)"), P("4*U(2)"), P("9*U(3)")]
    assert s.parameters == tuple((sym("L", (j,)), j) for j in (1, 2, 3))
    assert s.spd is False and s.x[2, 2] is P("-L(2)") and s.x[1, 3] is P("0")


def test_definitions_stay_atoms_and_are_computed_in_order():
    text = SPRING.replace("LET(E = ", "DEFINE(SQ = Q**2; S4 = SQ**2);\nLET(E = S4 ")
    s = spec_of(text)
    assert s.defines == ((sym("SQ"), P("Q**2")), (sym("S4"), P("SQ**2")))
    assert s.y[1] is P("K*Q - S4")  # the name SQ, S4 was not bound by DEFINE
    assert [n for n, _ in s.computed][:2] == [sym("SQ"), sym("S4")]


def test_a_name_alone_takes_its_value_at_the_end_or_when_atomized():
    text = """\
COORDINATE(Q = U); SPEED(U);
LET(X(1,1) = -1; G = Q);
LET(F = -3*Q); LET(Y(1) = F);
OUTPUT(G; F);
ATOMIZE(X(1,1));
LET(G = 2*Q);
ATOMIZE(F);
DYNAMICS(X, Y);
"""
    s = spec_of(text)
    assert s.x == {(1, 1): P("-1")}  # the value when ATOMIZEd
    assert dict(s.outputs) == {sym("G"): P("2*Q"), sym("F"): P("-3*Q")}


def test_atomized_names_in_values_become_intermediates_transitively():
    text = """\
COORDINATE(Q = U); SPEED(U);
LET(A = Q**2); ATOMIZE(A);
LET(B = A + 1); ATOMIZE(B);
LET(C = B*A); ATOMIZE(C);
LET(X(1,1) = -1; Y(1) = C + B);
DYNAMICS(X, Y);
"""
    s = spec_of(text)
    # Y(1) = C + B with C = B*A, B = A + 1, A = Q**2: each before what uses it
    assert s.y[1] is P("C + B")
    assert s.intermediates == ((sym("A"), P("Q**2")), (sym("B"), P("A+1")),
                               (sym("C"), P("A*B")))


def test_an_intermediate_that_is_an_exact_number_is_put_in_where_it_is_used():
    # W is 0 at the end (its two terms cancel), so it names nothing: A = W*Q + 2 is the
    # number 2 and goes too, and what used them simplifies; a float stays a name
    text = """\
COORDINATE(Q = U + W); SPEED(U);
LET(W = U - U); ATOMIZE(W);
LET(A = W*Q + 2); ATOMIZE(A);
LET(B = Q**2 + A*W); ATOMIZE(B);
LET(F = 0.5); ATOMIZE(F);
LET(X(1,1) = -A; Y(1) = B + W*U + F);
DYNAMICS(X, Y);
OUTPUT(KE = A*U**2/2);
"""
    s = spec_of(text)
    assert s.intermediates == ((sym("B"), P("Q**2")), (sym("F"), P("0.5")))
    assert s.x[(1, 1)] is P("-2") and s.y[1] is P("B + F")
    assert s.coordinates == ((sym("Q"), sym("U")),)
    assert s.outputs == ((sym("KE"), P("U**2")),)
    assert [str(name) for name, _ in s.computed] == ["B", "F", "KE"]


def test_a_number_put_in_reaches_the_definitions_and_the_integrands():
    # W = U - U is 0 by hand, so D = Q + W is Q and the integrand U*Q + W is U*Q; the
    # rate of Q, U + W, is U
    text = """\
COORDINATE(Q = U + W); SPEED(U);
LET(W = U - U); ATOMIZE(W);
DEFINE(D = Q + W);
LET(X(1,1) = -1; Y(1) = D);
DYNAMICS(X, Y);
INTEGRAL(P = U*Q + W);
"""
    s = spec_of(text)
    assert s.intermediates == ()
    assert s.defines == ((sym("D"), sym("Q")),)
    assert s.integrals == ((sym("P"), P("U*Q")),)
    assert s.coordinates == ((sym("Q"), sym("U")),)


def test_a_declared_name_is_never_resolved():
    # E(1) is a coordinate although E(1) also held (and had ATOMIZEd) a force
    text = """\
LET(E(1) = 5); ATOMIZE(E(1));
COORDINATE(E(1) = U); SPEED(U);
LET(X(1,1) = -1; Y(1) = -E(1));
DYNAMICS(X, Y);
"""
    assert spec_of(text).y == {1: P("-E(1)")}


def test_an_unknown_atom_is_named_with_where_it_is_used():
    text = "COORDINATE(Q = U);\nSPEED(U);\nLET(X(1,1) = -MX; Y(1) = 0);\nDYNAMICS(X, Y);\n"
    assert str(error_of(text)) == ("m.formac:4:1: X(1,1) uses MX, which is no coordinate, "
                                   "speed, parameter or definition")
    # through an intermediate: named by the intermediate, at the root's statement
    text = ("COORDINATE(Q = U); SPEED(U);\nLET(A = MX*Q); ATOMIZE(A);\n"
            "LET(X(1,1) = -1; Y(1) = A);\nOUTPUT(Z = A);\nDYNAMICS(X, Y);\n")
    assert str(error_of(text)) == ("m.formac:5:1: A uses MX, which is no coordinate, speed, "
                                   "parameter or definition")
    # an implicit function left in a rate
    text = "COORDINATE(Q = U(1).(T));\nSPEED(U(1));\nLET(X(1,1)=-1;Y(1)=0);DYNAMICS(X,Y);"
    assert str(error_of(text)) == ("m.formac:1:12: the rate of Q uses U(1)(0).(T), which is "
                                   "no coordinate, speed, parameter or definition")


def test_a_name_defined_in_terms_of_itself_is_an_error():
    text = "COORDINATE(Q = U); SPEED(U);\nLET(A = A + Q); ATOMIZE(A);\n" \
           "LET(X(1,1) = -1; Y(1) = A);\nDYNAMICS(X, Y);\n"
    assert str(error_of(text)) == ("m.formac:4:1: A is defined in terms of itself "
                                   "(through A)")
    text = "COORDINATE(Q = U); SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\n" \
           "OUTPUT(A = B + Q);\nOUTPUT(B = A);\n"
    assert str(error_of(text)) == ("m.formac:2:8: A is defined in terms of itself "
                                   "(through B)")


@pytest.mark.parametrize(("text", "message"), [
    ("SPEED(U);\nSPEED(U);",
     "m.formac:2:7: U is already a speed (declared at m.formac:1)"),
    ("COORDINATE(Q = U);\nPARAMETER(Q = 1);",
     "m.formac:2:11: Q is already a coordinate (declared at m.formac:1)"),
    ("PARAMETER(M = A);",
     "m.formac:1:11: PARAMETER(M = ...): the value must be a number, got A"),
    ("INITIAL(Q = 1);\nINITIAL(Q = 2);",
     "m.formac:2:9: INITIAL(Q = ...) is given twice (first at m.formac:1)"),
    ("TIME(T, -1);", "m.formac:1:1: the end time in TIME(T, end) must be positive, got -1"),
    ("TIME(T);\nTIME(S);", "m.formac:2:1: TIME is given twice (first at m.formac:1)"),
    ("DYNAMICS(X, Y);\nDYNAMICS(X, Y);",
     "m.formac:2:1: DYNAMICS is given twice (first at m.formac:1)"),
    ("QUATERNION(E(1), E(2), E(1), E(3));",
     "m.formac:1:1: QUATERNION needs four different coordinates"),
    ("N = 5/2;", "m.formac:1:5: the value of N in the assignment N = ... must be an integer, "
                 "got 5/2"),
    ("N = A;", "m.formac:1:5: A is not a PL/I variable (a PL/I integer expression may use "
               "integers and DO-loop variables)"),
])
def test_errors_while_the_statements_run(text, message):
    assert str(error_of(text)) == message


@pytest.mark.parametrize(("text", "message"), [
    ("DYNAMICS(X, Y);", "m.formac:1:1: DYNAMICS(X, Y) needs the generalized speeds: declare "
                        "them with SPEED(...)"),
    ("SPEED(U);\nLET(X(1,1) = 1);\nDYNAMICS(X, Y);",
     "m.formac:3:1: Y(1) has no value at the end of the run (DYNAMICS(X, Y) needs Y(i) for "
     "i = 1..1)"),
    ("SPEED(U);\nLET(Y(1) = 1);\nDYNAMICS(X, Y);",
     "m.formac:3:1: X(1,1) has no value at the end of the run (DYNAMICS(X, Y) needs X(i,k) for "
     "i, k = 1..1)"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nOUTPUT(KE);",
     "m.formac:2:8: KE has no value at the end of the run (OUTPUT(KE) names it)"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nINITIAL(V = 1);",
     "m.formac:2:9: INITIAL(V = ...): V is no coordinate or speed"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nLOCK(V);",
     "m.formac:2:6: LOCK(V): V is no speed"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nLOCK(U); INITIAL(U = 2);",
     "m.formac:2:6: LOCK(U): the locked speed must start at 0, but INITIAL gives 2"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nOUTPUT(KE = U);\n"
     "CONSERVED(KE);\nCONSERVED(PE);",
     "m.formac:4:11: CONSERVED(PE): PE is no OUTPUT (declare it with OUTPUT, or write "
     "CONSERVED(PE = expr))"),
    ("SPEED(U); LET(X(1,1) = -1; Y(1) = 0); DYNAMICS(X, Y);\nQUATERNION(A, B, C, D);",
     "m.formac:2:1: QUATERNION: A is no coordinate"),
])
def test_errors_at_the_end_of_the_run(text, message):
    assert str(error_of(text)) == message


def test_quaternion_rates_must_keep_the_norm():
    # Eqs. 27-30 of the paper: eps' = 1/2 eps (x) (w, 0), the scalar part E(4) last
    rates = {1: "(E(4)*W(1) - E(3)*W(2) + E(2)*W(3))/2",
             2: "(E(3)*W(1) + E(4)*W(2) - E(1)*W(3))/2",
             3: "(-E(2)*W(1) + E(1)*W(2) + E(4)*W(3))/2",
             4: "-(E(1)*W(1) + E(2)*W(2) + E(3)*W(3))/2"}
    lines = [f"COORDINATE(E({i}) = {r});" for i, r in rates.items()]
    head = "\n".join(lines) + "\nSPEED(W(1)); SPEED(W(2)); SPEED(W(3));\n"
    head += "DO J = 1 TO 3; LET(J=\"J\"); LET(Y(J) = 0); DO K = 1 TO 3; LET(K=\"K\");\n"
    head += "LET(X(J,K) = 0); END; LET(X(J,J) = -1); END; DYNAMICS(X, Y, SPD);\n"
    s = spec_of(head + "QUATERNION(E(1), E(2), E(3), E(4));\n")
    assert s.quaternions == (tuple(sym("E", (i,)) for i in (1, 2, 3, 4)),)
    bad = head.replace("- E(1)*W(3))/2", "+ E(1)*W(3))/2")
    assert bad != head
    err = error_of(bad + "QUATERNION(E(1), E(2), E(3), E(4));\n")
    assert (err.line, err.column) == (8, 1)
    assert "do not keep the norm" in err.msg


def test_conserved_replaces_the_list_and_defines_outputs():
    text = SPRING.replace("CONSERVED(H);", "CONSERVED(H);\nCONSERVED(KE; W = 2*H);")
    s = spec_of(text)
    assert s.conserved == (sym("KE"), sym("W"))
    assert dict(s.outputs)[sym("W")] is P("2*H")  # the output H, not its value


def _forces(*statements) -> str:
    return "FORCES: EFFECT;\n" + "".join(f"    {st}\n" for st in statements) + "END FORCES;\n"


# effect files like the rotor's: a damper keeps H only, a spring defines its own
# energy, a field conserves a quantity of its own, a lock conserves what the script does
FRICTION = ("friction.formac", _forces("LET(E = E - C*U);", "PARAMETER(C = 1);",
                                       "CONSERVED(H);"))
SPRING_EFFECT = ("spring.formac", _forces("CONSERVED(KE);",
                                          "CONSERVED(H; KV = KE + KS*Q**2/2);",
                                          "PARAMETER(KS = 1);", "LET(E = E - KS*Q);"))
FIELD = ("field.formac", _forces("CONSERVED(JAC = KE - H);"))
LOCKED = ("locked.formac", _forces("INITIAL(Q = 0);"))


@pytest.mark.parametrize(("effects", "conserved"), [
    ((), ("KE", "H")),
    ((FRICTION,), ("H",)),
    ((SPRING_EFFECT,), ("H", "KV")),  # (its first CONSERVED is replaced by its second)
    ((FRICTION, SPRING_EFFECT), ("H",)),
    ((SPRING_EFFECT, FRICTION), ("H",)),
    ((FIELD,), ("JAC",)),
    ((FIELD, FRICTION), ()),
    ((LOCKED,), ("KE", "H")),
    ((LOCKED, SPRING_EFFECT), ("H", "KV")),
])
def test_the_conserved_outputs_of_a_script_with_effects(effects, conserved):
    text = SPRING.replace("CONSERVED(H);", "CONSERVED(KE; H);")
    s = spec_of(text, effects=list(effects))
    assert s.conserved == tuple(sym(c) for c in conserved)


def test_an_effects_initial_value_replaces_the_scripts():
    s = spec_of(SPRING, effects=[LOCKED])
    assert s.initial == {sym("Q"): 0}
    twice = ("twice.formac", _forces("INITIAL(Q = 0);", "INITIAL(Q = 2);"))
    err = error_of(SPRING, effects=[twice])
    assert str(err).startswith("twice.formac:3:13: INITIAL(Q = ...) is given twice (first at "
                               "twice.formac:2)")


def test_integrals_and_locked_speeds():
    text = SPRING + "INTEGRAL(WD = K*Q*U);\nLOCK(U);\nINITIAL(U = 0);\n"
    s = spec_of(text)
    assert s.integrals == ((sym("WD"), P("K*Q*U")),) and s.locked == (sym("U"),)
    assert s.state == (sym("Q"), sym("U"), sym("WD"))
    assert s.metadata()["integrals"] == ["WD"] and s.metadata()["locked"] == ["U"]


def test_a_plain_assignment_sets_a_pli_variable():
    out = io.StringIO()
    it = run_script("N = 2; M = N*3 + 1; DO J = 1 TO M; END; LET(A = \"M\");", out=out)
    assert it.pli["N"] == 2 and it.pli["M"] == 7 and it.bindings[sym("A")] is P("7")


def test_outside_constants_win_over_plain_assignments_and_parameters():
    text = "N = 4;\nDO J = 1 TO N; LET(J=\"J\"); LET(A(J) = J); END;\n" + SPRING
    s = spec_of(text, constants={"N": 6, "K": 5})
    assert s.constants == {"K": 5, "N": 6}
    # K is no parameter but a constant of the derivation: Y = 5*Q
    assert s.parameters == ((sym("M"), 2),) and s.y[1] is P("5*Q")
    it = run_script(text, "m.formac", constants={"N": 6})
    assert it.bindings[sym("A", (6,))] is P("6")


def test_a_parameter_fixed_from_outside_resolves_where_it_was_already_used():
    text = "LET(F = -K*Q);\n" + SPRING.replace("Y(1) = -REPLACE(E, UD, 0)", "Y(1) = F")
    s = spec_of(text, constants={"K": 3})
    assert s.y[1] is P("-K*Q") and s.intermediates == ((sym("K"), P("3")),)


def test_bad_outside_constants():
    err = error_of(SPRING, constants={"NN": 6, "MM": 1})
    assert err.msg == ("the script never uses the outside values of MM, NN (a plain assignment "
                       "such as MM = 4, a DO bound or a PARAMETER uses one)")
    err = error_of("N = 4;", constants={"N": 6.5})
    assert str(err) == ("m.formac:1:1: N = ...: the value of N set from outside must be an "
                        "integer, got 6.5")
    with pytest.raises(ValueError, match="the value of N must be a finite number"):
        Interpreter(constants={"N": float("nan")})
    with pytest.raises(ValueError, match="the value of N must be a finite number"):
        Interpreter(constants={"N": "6"})


@pytest.mark.parametrize(("parse", "text", "message"), [
    *((parse_program, text, message) for text, message in [
    ("SPEED(U = 1);", "m.formac:1:9: SPEED takes names only (SPEED(NAME; ...)), found '='"),
    ("COORDINATE(Q);", "m.formac:1:13: expected '=' after Q in COORDINATE(NAME = expr; ...), "
                       "found ')'"),
    ("OUTPUT(KE, PE);", "m.formac:1:10: expected ';' or ')' in OUTPUT(...), found ','"),
    ("DYNAMICS(X);", "m.formac:1:11: unbalanced ')': expected ',' after X in DYNAMICS(X, Y)"),
    ("DYNAMICS(X, Y, CHOLESKY);",
     "m.formac:1:16: expected SPD as the third item of DYNAMICS(X, Y, SPD), found 'CHOLESKY'"),
    ("QUATERNION(E(1), E(2), E(3));",
     "m.formac:1:1: QUATERNION takes four coordinates (the scalar part last), got 3"),
    ("TIME(T, 10, 20);", "m.formac:1:11: expected ')' to close TIME(, found ','"),
    ("APPLY(A, B);", "m.formac:1:8: expected ')' to close APPLY(, found ','"),
    ("N = ;", "m.formac:1:5: expected an expression, found ';'"),
    ("FORCES: EFFECT; END FORCES;",
     "m.formac:1:1: the EFFECT part FORCES belongs at the top level of an effect file given to "
     "the run, not in a script"),
    ]),
    *((parse_effects, text, message) for text, message in [
    ("LET(A = 1);", "m.formac:1:1: expected an effect part NAME: EFFECT; ... END NAME; (an "
                    "effect file holds only those), found 'LET'"),
    ("A: EFFECT;\nEND B;", "m.formac:2:5: END B does not match A"),
    ("A: EFFECT;\nLET(X = 1);", "m.formac:1:1: EFFECT A has no matching END A;"),
    ("A: EFFECT; END A;\nA: EFFECT; END A;",
     "m.formac:2:1: the effect part A is already defined (line 1)"),
    ("A: EFFECT;\n P: F_PROCEDURE(X); F_RETURN(X); F_END P;\nEND A;",
     "m.formac:2:2: the F_PROCEDURE P must not be inside an EFFECT part (define it in the "
     "script)"),
    ]),
])
def test_syntax_errors(parse, text, message):
    """Scripts (parse_program) and effect files (parse_effects)."""
    with pytest.raises(FormacSyntaxError) as info:
        parse(text, "m.formac")
    assert str(info.value) == message


def test_model_statements_inside_procedures_and_effects_see_the_caller():
    # an effect may call the script's F_PROCEDURE and declare model names
    text = """\
F_FUNCTION(TWICE);
TWICE: F_PROCEDURE(Z); F_RETURN(2*Z); F_END TWICE;
COORDINATE(Q = U); SPEED(U);
LET(E = -UD);
APPLY(SPRING);
LET(X(1,1) = COEFF(E, UD); Y(1) = -REPLACE(E, UD, 0));
DYNAMICS(X, Y);
"""
    effect = "SPRING: EFFECT; PARAMETER(K = 3); LET(E = E - TWICE(K)*Q); END SPRING;"
    s = spec_of(text, effects=[("spring.formac", effect)])
    assert s.y[1] is P("2*K*Q") and s.parameters == ((sym("K"), 3),)
