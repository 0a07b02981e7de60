"""The generator's programs: what they declare, the two forms, the library's
configurations, and the errors for systems it cannot write."""

from __future__ import annotations

import io
from fractions import Fraction

import pytest

from formac import parse
from formac.core.graph import leaves
from formac.lang.interp import run_script
from rotor_example import kane
from rotor_example.kane import Chain, Gyrostat, KaneError, Link, Rotor


def _spec(system, form="abbreviated", cosines="atoms"):
    text = kane.program(system, form=form, cosines=cosines)
    return run_script(text, "kane_model.formac", out=io.StringIO()).model_spec()


def test_the_program_is_the_same_text_every_time():
    for system in (kane.PAPER, kane.universal_chain(2, base="body")):
        for form in kane.FORMS:
            assert kane.program(system, form=form) == kane.program(system, form=form)


@pytest.mark.parametrize("name", sorted(kane.LIBRARY))
def test_every_library_configuration_is_a_model(name):
    system = kane.LIBRARY[name]
    spec = _spec(system)
    assert len(spec.speeds) == system.speeds
    assert [str(o) for o, _ in spec.outputs] == ["KE", "H(1)", "H(2)", "H(3)", "HABS"]
    assert [str(c) for c in spec.conserved] == ["KE", "HABS"]  # every one is free in space
    assert spec.spd and len(spec.quaternions) == 1 and spec.t_end > 0
    assert len(spec.x) == system.speeds ** 2 and len(spec.y) == system.speeds


def test_a_chain_on_a_fixed_point_keeps_k_and_h_about_its_first_axis():
    spec = _spec(Chain(links=(Link("universal", (3, 1)), Link("revolute", (2,)))))
    assert [str(c) for c in spec.conserved] == ["KE", "H(3)"]
    assert spec.quaternions == () and len(spec.speeds) == 3


def test_x_and_y_of_the_explicit_form_use_no_intermediates_the_abbreviated_ones_do():
    used = {}
    for form in kane.FORMS:
        spec = _spec(kane.universal_chain(3), form=form)
        named = {str(m) for m, _ in spec.intermediates}
        allowed = ({str(q) for q, _ in spec.coordinates} | {str(u) for u in spec.speeds}
                   | {str(p) for p, _ in spec.parameters} | {str(d) for d, _ in spec.defines}
                   | named)
        leaves_xy = {str(a) for v in (*spec.x.values(), *spec.y.values()) for a in leaves(v)}
        assert leaves_xy <= allowed, leaves_xy - allowed
        values = {str(m): v for m, v in spec.intermediates}
        used[form], todo = set(), leaves_xy & named
        while todo:  # what X and Y use, and what that uses
            name = todo.pop()
            used[form].add(name)
            todo |= {str(a) for a in leaves(values[name])} & named - used[form]
    # (the explicit form names intermediates of the outputs KE and H only)
    assert used["explicit"] == set()
    # X and Y use the partial velocities, the accelerations and inertia torques
    # without their UD terms, and through them the direction cosines and the
    # angular velocities
    for prefix in ("CJ(2,", "W(2,", "WP(3,", "VCP(3,", "ACT(3,", "TST(3,"):
        assert any(n.startswith(prefix) for n in used["abbreviated"]), prefix


def test_the_explicit_chain_is_a_polynomial_in_the_direction_cosines_of_its_links():
    spec = _spec(kane.universal_chain(3), form="explicit")
    leaves_xy = {str(a) for v in (*spec.x.values(), *spec.y.values()) for a in leaves(v)}
    # the mutual direction cosines C0(J) (with the base) and R(K,J) (between links),
    # the speeds, the moments and the masses grouped with the lengths
    assert {name.split("(")[0] for name in leaves_xy} == {"C0", "R", "G", "U", "IL"}
    defined = {str(d): v for d, v in spec.defines}
    # link 1 turns about n1 by Q(1), then about its own axis 2 by Q(2): C0(1) is
    # Rx(Q(1)) Ry(Q(2)) = [[c2, 0, s2], [s1 s2, c1, -s1 c2], [-c1 s2, s1, c1 c2]]
    # (worked by hand); its 0 is a number, not an atom
    assert "C0(1,1,2)" not in defined and "C0(1,1,2)" not in leaves_xy
    for name, value in (("C0(1,1,1)", "CQ(2)"), ("C0(1,2,1)", "SQ(1)*SQ(2)"),
                        ("C0(1,2,3)", "-SQ(1)*CQ(2)"), ("C0(1,3,1)", "-CQ(1)*SQ(2)"),
                        ("C0(1,3,3)", "CQ(1)*CQ(2)")):
        assert defined[name] == parse(value), name
    # link 2 turns about axis 1 of link 1 by Q(3), then about its own axis 2 by Q(4):
    # R(1,2) is Rx(Q(3)) Ry(Q(4)), the same matrix in the angles 3 and 4
    assert "R(1,2,1,2)" not in defined and "R(1,2,1,2)" not in leaves_xy
    for name, value in (("R(1,2,1,1)", "CQ(4)"), ("R(1,2,2,1)", "SQ(3)*SQ(4)"),
                        ("R(1,2,3,3)", "CQ(3)*CQ(4)")):
        assert defined[name] == parse(value), name
    # link 2's cosines with the base are link 1's times its joint's: in C0(1) and the
    # angles 3 and 4 only; R(1,3) is R(1,2) times joint 3's
    assert {str(a) for a in leaves(defined["C0(2,2,1)"])} == {
        "C0(1,2,1)", "C0(1,2,2)", "C0(1,2,3)", "CQ(4)", "SQ(3)", "SQ(4)", "CQ(3)"}
    assert {str(a) for a in leaves(defined["R(1,3,2,1)"])} == {
        "R(1,2,2,1)", "R(1,2,2,2)", "R(1,2,2,3)", "CQ(6)", "SQ(5)", "SQ(6)", "CQ(5)"}
    # the masses grouped (worked by hand from the positions of the mass centres,
    # LC(1) c3(1), L(1) c3(1) + LC(2) c3(2), L(1) c3(1) + L(2) c3(2) + LC(3) c3(3)):
    # G(K,J) is the sum over the links Q of M(Q) times the coefficients of c3(K) and c3(J)
    for name, value in (("G(1,1)", "M(1)*LC(1)**2+M(2)*L(1)**2+M(3)*L(1)**2"),
                        ("G(1,2)", "M(2)*L(1)*LC(2)+M(3)*L(1)*L(2)"),
                        ("G(2,3)", "M(3)*L(2)*LC(3)"), ("G(3,3)", "M(3)*LC(3)**2")):
        assert defined[name] == parse(value), name
    # the sines written out give the very same X and Y
    sincos = _spec(kane.universal_chain(3), form="explicit", cosines="sincos")
    assert sincos.x == spec.x and sincos.y == spec.y


def test_the_sines_written_out_have_no_sine_atoms():
    text = kane.program(kane.universal_chain(2), cosines="sincos")
    assert "SIN(Q(1))" in text and "SQ(" not in text
    assert "DEFINE(SQ(K) = SIN(Q(K)); CQ(K) = COS(Q(K)))" in kane.program(kane.universal_chain(2))


BAD = [
    (lambda: Gyrostat(rotors=()), "at least one rotor"),
    (lambda: Gyrostat(rotors=(Rotor(axis=(1, 1, 0)),)), "must be a unit vector"),
    (lambda: Gyrostat(rotors=(Rotor(axis=(1, 0)),)), "three components"),
    (lambda: Gyrostat(rotors=(Rotor(inertia=(1, 2, 3)),)), "needs a reference"),
    (lambda: Gyrostat(rotors=(Rotor(inertia=(1, 2, 3), reference=(1, 0, 0)),)),
     "must be perpendicular"),
    (lambda: Gyrostat(rotors=(Rotor(mass="ten"),)), "mass must be a number"),
    (lambda: Gyrostat(rotors=(Rotor(mass=float("nan")),)), "must be finite"),
    (lambda: Gyrostat(rotors=(Rotor(inertia=(1,)),)), "inertia must be"),
    (lambda: Chain(links=()), "at least one link"),
    (lambda: Chain(links=(Link("ball"),)), "'revolute' or 'universal'"),
    (lambda: Chain(links=(Link("universal", (1, 1)),)), "must differ"),
    (lambda: Chain(links=(Link("revolute", (1, 2)),)), "needs 1 axes"),
    (lambda: Chain(links=(Link(),), base="floating"), "must be 'fixed' or 'body'"),
    (lambda: Chain(links=(Link(),), attach=(0, 0, 1)), "hangs from the fixed point O"),
    (lambda: Chain(links=(Link(length=Fraction(1, 2), inertia=(1, 2)),)), "three components"),
]


@pytest.mark.parametrize(("make", "message"), BAD)
def test_a_system_it_cannot_write_is_a_clear_error(make, message):
    with pytest.raises(KaneError, match=message):
        kane.program(make())


def test_a_bad_form_or_system_is_a_clear_error():
    with pytest.raises(KaneError, match="form must be one of explicit, abbreviated"):
        kane.program(kane.PAPER, form="short")
    with pytest.raises(KaneError, match="cosines must be one of atoms, sincos"):
        kane.program(kane.PAPER, cosines="tables")
    with pytest.raises(KaneError, match="writes a Gyrostat or a Chain, got int"):
        kane.program(3)
    with pytest.raises(KaneError, match="at most"):
        kane.gyrostat_family(10 ** 4)


def test_numpy_numbers_write_the_program_plain_numbers_do():
    # a mass, an axis and moments given as numpy numbers are the same numbers:
    # the program's text must not depend on their type (no "np.float64(...)")
    import numpy as np

    plain = Gyrostat(rotors=(Rotor(axis=(0, 1, 0), mass=2.5, inertia=(3, 0.25)),))
    numpy = Gyrostat(rotors=(Rotor(axis=tuple(np.array([0, 1, 0])), mass=np.float64(2.5),
                                   inertia=(np.int64(3), np.float64(0.25))),))
    text = kane.program(numpy)
    assert text == kane.program(plain)
    assert "np." not in text and "2.5" in text
    with pytest.raises(KaneError, match=r"must be finite, got inf$"):
        kane.program(Gyrostat(rotors=(Rotor(mass=np.float64("inf")),)))
