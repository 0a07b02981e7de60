"""Effects a scene can switch on, as fragments of the ``.formac`` program.

The paper's program (``rotor.formac``, Appendix A) is the starting point.  A
scene's program is built from it by :func:`program`:

* the **base** program (no effect switched on) is the paper's program with the
  load terms ``F(K)`` and ``T(K)`` taken out of ``E(J)``, so a scene that asks
  for no load derives, generates and evaluates none;
* each switched-on effect then adds its fragment: a term put back
  (``external_force``, ``external_torque``), a generalized active force added to
  ``E(J)`` inside the loop over the generalized speeds (``hinge_motor``,
  ``hinge_friction``, ``hinge_spring``, ``gravity_gradient``), or a change of the
  generalized speeds themselves (``rotor_locked``).

The paper's own program is therefore the scene ``{external_force,
external_torque}``: :func:`program` returns ``rotor.formac`` unchanged, letter
for letter, for that set, and the derived X and Y are Appendix B's.

Every edit is anchored on a piece of ``rotor.formac`` that must occur exactly
once (:func:`_replace_once`), so an edit of the paper's program that breaks a
fragment fails loudly at derivation time instead of deriving something else.

Each effect added to ``E(J)`` also accumulates its power ``POW<x> = sum_J
F_J u_J`` (its generalized active forces times the generalized speeds, i.e.
the power of its forces and torques, since every velocity here is linear and
homogeneous in the u's).  The power expressions are derived and generated with
the effect and evaluated only when a scene asks for the ``work`` output.  The
loads F and T are terms of the paper's own statement, which stays untouched;
their power, ``F . v_B* + T . w_B = F(K) U(K+4) + T(K) U(K)`` (Eqs. 3, 11), is
evaluated numerically by the model.

Generalized active forces (torques and forces as b-frame measure numbers;
``dOR(1)/dU(J) - dOB(1)/dU(J)`` is 1 for J = 4 and 0 otherwise, so the hinge
effects enter the u4 equation only):

=================  ==========================================================
hinge_motor        ``TM (dOR(1)/dU(J) - dOB(1)/dU(J))``: torque TM b1 on R,
                   -TM b1 on B.  ``TM`` is an atom; its value (constant, or
                   a PD law) comes from :mod:`rotor_example.drivers`.
hinge_friction     ``-CH U(4) (...)``: viscous torque -CH u4 b1 on R and its
                   reaction on B.
hinge_spring       ``-KS (QA - Q0) (...)``: torsion spring; ``QA`` is an atom
                   for the hinge angle q, supplied from the state.
gravity_gradient   couples ``3 N2 o x (I o)`` on B and on R and the tidal
                   forces ``-/+ N2 MB MR/(MB+MR) (p - 3 (o.p) o)`` on B* and R*
                   (``p`` from B* to R*, ``o`` the b-frame components ``O(K)``
                   of the orbit's radial unit vector, ``N2 = mu / R**3``).
=================  ==========================================================

``gravity_gradient`` is the second-order (gravity-gradient) expansion of the
central field about the system's mass centre on a circular orbit: the frame N
is the non-rotating frame that translates with the orbiting mass centre, and
the radial direction turns in N at the mean motion ``n``.  The tidal forces on
the two mass centres cancel in sum; with them the torque about the system's
mass centre is exactly the composite body's ``3 n^2 o x (I o)`` (without them
the rotor's 3.5 m offset would be ignored).  The conserved quantity is the
Jacobi integral ``K - n_o . H + V`` (see :mod:`tests.rotor_example.test_scenes`).

``rotor_locked`` removes u4: ``Q`` gets a zero time derivative, ``OR(1)`` loses
``U(4)``, and the equations are formed for the six speeds ``U(1), U(2), U(3),
U(5), U(6), U(7)`` (``IU(JJ)`` maps the row JJ = 1..6 to the speed index), so
X is derived 6x6 and Y has six entries.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["EFFECTS", "LOADS", "PAPER_EFFECTS", "SPEEDS", "Effect", "canonical", "program",
           "speeds"]

SCRIPT = Path(__file__).with_name("rotor.formac")


@dataclass(frozen=True)
class Effect:
    """One effect: its name, what it adds to the program, and its atoms.

    Attributes
    ----------
    name : str
        The scene's name for it (``[effects.<name>]``).
    summary : str
        One line for help texts and error messages.
    symbols : tuple of str
        The atoms it brings into the derived terms (``"TM"``), each of which
        must appear in no derived term of a scene without the effect.
    power : str or None
        The name of its power output (``"POWM"``), or None for a constraint;
        derived by the program, except ``POWF`` and ``POWT`` (see above).
    conservative : bool
        Whether it derives from a potential (the energy-like integral holds).
    """

    name: str
    summary: str
    symbols: tuple
    power: str | None
    conservative: bool


EFFECTS = {e.name: e for e in (
    Effect("external_force", "force F on B through B* (b-frame components, N)", ("F",), "POWF",
           False),
    Effect("external_torque", "torque T on B (b-frame components, N m)", ("T",), "POWT", False),
    Effect("hinge_motor", "torque TM on R about b1, -TM on B (constant or PD law)", ("TM",),
           "POWM", False),
    Effect("hinge_friction", "viscous hinge torque -c u4 on R, reaction on B", ("CH",), "POWC",
           False),
    Effect("hinge_spring", "hinge spring torque -k (q - q0) on R, reaction on B",
           ("KS", "QA", "Q0"), "POWS", True),
    Effect("gravity_gradient", "gravity-gradient torques and tidal forces, circular orbit",
           ("N2", "O"), "POWG", True),
    Effect("rotor_locked", "u4 = 0: the rotor is locked to B (a 6x6 system)", (), None, True),
)}

#: The effects whose fragments are terms of the paper's own program.
LOADS = ("external_force", "external_torque")
#: The effect set whose program is exactly ``rotor.formac``.
PAPER_EFFECTS = frozenset(LOADS)
#: The hinge effects (they act on u4, so they are meaningless with rotor_locked).
HINGE = ("hinge_motor", "hinge_friction", "hinge_spring")
#: The generalized speeds of the free and the locked rotor (paper numbering).
SPEEDS = (1, 2, 3, 4, 5, 6, 7)
LOCKED_SPEEDS = (1, 2, 3, 5, 6, 7)


def canonical(effects) -> tuple:
    """The effect set as a sorted tuple, checked: unknown names and the hinge
    effects together with ``rotor_locked`` raise ValueError."""
    names = tuple(sorted(set(effects)))
    unknown = [n for n in names if n not in EFFECTS]
    if unknown:
        raise ValueError(f"unknown effect(s) {', '.join(unknown)}; allowed: "
                         f"{', '.join(EFFECTS)}")
    if "rotor_locked" in names:
        clash = [n for n in names if n in HINGE]
        if clash:
            raise ValueError(f"{', '.join(clash)} cannot act with rotor_locked (u4 = 0: the "
                             "hinge does no work and has no equation)")
    return names


def speeds(effects) -> tuple:
    """The generalized speeds (paper numbering) the program derives equations for."""
    return LOCKED_SPEEDS if "rotor_locked" in set(effects) else SPEEDS


def _replace_once(text: str, old: str, new: str, why: str) -> str:
    n = text.count(old)
    if n != 1:
        raise ValueError(f"rotor.formac: the anchor for {why} occurs {n} times (expected once): "
                         f"{old.strip()[:60]!r}")
    return text.replace(old, new)


# -- anchors in rotor.formac -----------------------------------------------------------
A_QDOT = "     LET(DIFF(Q)=CHAIN(U(4).(T)));\n"
A_OR1 = "     LET(OR(1)=OR(1)+U(4).(T));\n"
A_END_ADDED = "/* ===== end of ADDED ====================================================== */\n"
A_E_HEAD = ('/*  E(J) = F(J) + F*(J): generalized active plus inertia force for U(J)       */\n'
            '     DO J=1 TO 7; LET(J="J");\n'
            '     LET(E(J)=0);\n')
A_FORCE = "(F(K)-MB*AB(K))*DERIV(VB(K),U(J))"
A_TORQUE = "+(T(K)+TB(K))*DERIV(OB(K),U(J))"
A_E_TAIL = ("                     +TR(K)*DERIV(OR(K),U(J)));\n"
            "        END;\n")
A_E_END = "     END; PUT SKIP(4);\n"
A_XY_HEAD = '     DO J=1 TO 7; LET(J="J");\n     LET(XE(J)=EXPAND(E(J)));\n'
A_XK_HEAD = '         DO K=1 TO 7; LET(K="K");\n         LET(X(J,K)=COEFF(XE(J),UD(K)));\n'

# -- fragments ----------------------------------------------------------------------------
HINGE_RATE = "(DERIV(OR(1),U(J))-DERIV(OB(1),U(J)))"

#: Statements inside the loop over the speeds, after the paper's loop over K.
IN_E = {
    "hinge_motor": (
        f"     LET(GM=TM*{HINGE_RATE});\n"
        "     LET(E(J)=E(J)+GM; POWM=POWM+GM*U(J));\n"),
    "hinge_friction": (
        f"     LET(GC=-CH*U(4)*{HINGE_RATE});\n"
        "     LET(E(J)=E(J)+GC; POWC=POWC+GC*U(J));\n"),
    "hinge_spring": (
        f"     LET(GS=-KS*(QA-Q0)*{HINGE_RATE});\n"
        "     LET(E(J)=E(J)+GS; POWS=POWS+GS*U(J));\n"),
    "gravity_gradient": (
        "     LET(GG=0);\n"
        "        DO K=1 TO 3; LET(K=\"K\");\n"
        "        LET(GG=GG+GB(K)*DERIV(OB(K),U(J))+GR(K)*DERIV(OR(K),U(J))\n"
        "                 +GF(K)*(DERIV(VR(K),U(J))-DERIV(VB(K),U(J))));\n"
        "        END;\n"
        "     LET(E(J)=E(J)+GG; POWG=POWG+GG*U(J));\n"),
}

#: The gravity-gradient couples and tidal force, from IR, P and BETA (before the
#: paper ATOMIZEs IR).
GRAVITY_SETUP = """\
/* ===== EFFECT gravity_gradient: o = O(K) (b frame), N2 = mu/R**3 ===========
   couples GB = 3 N2 o x (IB.o) on B, GR = 3 N2 o x (IR.o) on R; tidal force
   GF on R* (and -GF on B*), GF = -N2 MB MR/(MB+MR) (P - 3 (o.P) o).          */
     LET(PO=0);
     DO K=1 TO 3; LET(K="K");
     LET(PO=PO+P(K)*O(K));
     END;
     DO J=1 TO 3; LET(J="J");
     LET(IO(J)=0);
        DO K=1 TO 3; LET(K="K");
        LET(IO(J)=IO(J)+IR(J,K)*O(K));
        END;
     END;
     DO J=1 TO 3; LET(J="J");
     LET(GB(J)=3*N2*O(P1(J))*O(P2(J))*(BETA(P2(J))-BETA(P1(J))));
     LET(GR(J)=3*N2*(O(P1(J))*IO(P2(J))-O(P2(J))*IO(P1(J))));
     LET(GF(J)=-N2*MB*MR/(MB+MR)*(P(J)-3*PO*O(J)));
     END;
"""


def _locked(text: str) -> str:
    """The program for u4 = 0: six generalized speeds, X 6x6, Y(1..6)."""
    text = _replace_once(text, A_QDOT,
                         "     LET(DIFF(Q)=CHAIN(0));  /* rotor_locked: Q constant */\n",
                         "rotor_locked (Q)")
    text = _replace_once(text, A_OR1, "/*   rotor_locked: no U(4) in OR(1) */\n",
                         "rotor_locked (OR(1))")
    text = _replace_once(
        text, A_E_HEAD,
        A_E_HEAD.splitlines(keepends=True)[0]
        + "/*  rotor_locked: row JJ = 1..6 is the equation of U(IU(JJ))                 */\n"
        "     LET(IU(1)=1; IU(2)=2; IU(3)=3; IU(4)=5; IU(5)=6; IU(6)=7);\n"
        '     DO JJ=1 TO 6; LET(JJ="JJ"); LET(J=IU(JJ));\n'
        "     LET(E(J)=0);\n",
        "rotor_locked (E loop)")
    head, sep, block = text.partition(A_XY_HEAD)
    if not sep or A_XY_HEAD in block:
        raise ValueError("rotor.formac: the X/Y loop anchor must occur once (rotor_locked)")
    block = _replace_once(block, A_XK_HEAD,
                          '         DO KK=1 TO 6; LET(KK="KK"); LET(K=IU(KK));\n'
                          "         LET(X(J,K)=COEFF(XE(J),UD(K)));\n", "rotor_locked (X loop)")
    block = block.replace("X(J,K)", "X(JJ,KK)").replace("Y(J)", "Y(JJ)")
    new_head = '     DO JJ=1 TO 6; LET(JJ="JJ"); LET(J=IU(JJ));\n     LET(XE(J)=EXPAND(E(J)));\n'
    return head + new_head + block


def program(effects, script: str | None = None) -> str:
    """The ``.formac`` program of a scene that switches on ``effects``.

    Parameters
    ----------
    effects : iterable of str
        Names of :data:`EFFECTS` (checked by :func:`canonical`).
    script : str, optional
        The paper's program text (default: ``rotor.formac``).

    Returns
    -------
    str
        For ``{"external_force", "external_torque"}`` the paper's program
        itself; for the empty set the base program (no F, no T).
    """
    names = set(canonical(effects))
    text = SCRIPT.read_text() if script is None else script
    if "external_force" not in names:
        text = _replace_once(text, A_FORCE, "-MB*AB(K)*DERIV(VB(K),U(J))", "the force F")
    if "external_torque" not in names:
        text = _replace_once(text, A_TORQUE, "+TB(K)*DERIV(OB(K),U(J))", "the torque T")
    if "rotor_locked" in names:
        text = _locked(text)
    order = [n for n in EFFECTS if n in names and n in IN_E]
    extra = names - PAPER_EFFECTS
    if not extra:  # the paper's program or the base: no power bookkeeping, no comments
        return text
    if "gravity_gradient" in names:
        text = _replace_once(text, A_END_ADDED, A_END_ADDED + GRAVITY_SETUP, "gravity_gradient")
    powers = [EFFECTS[n].power for n in order]
    banner = (f"/* ===== EFFECTS: {', '.join(sorted(names))} ".ljust(76, "=") + " */\n")
    init = "".join(f"     LET({p}=0);\n" for p in powers)
    e_head = A_E_HEAD if "rotor_locked" not in names else A_E_HEAD.splitlines(keepends=True)[0]
    text = _replace_once(text, e_head, banner + init + e_head, "the power accumulators")
    body = "".join(f"/*   EFFECT {n} */\n" + IN_E[n] for n in order)
    text = _replace_once(text, A_E_TAIL, A_E_TAIL + body, "the generalized active forces")
    punch = "".join(f"     PUNCH_F({p});\n" for p in powers)
    return _replace_once(text, A_E_END, A_E_END + punch, "the power outputs")
