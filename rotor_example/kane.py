"""Kane's-method programs for many bodies, written as readable ``.formac``
scripts: a gyrostat (a main body B with N rotors) and a chain of rigid bodies
(a boom or a manipulator arm) hanging from B or from a fixed point.

:func:`program` writes the script of a :class:`Gyrostat` or a :class:`Chain`;
the script is Kane's method the way Appendix A of Levinson (1977) does it:

* measure numbers in a body's basis: angular velocities, velocities of the
  mass centres, their time derivatives by ``DERIV`` with ``DIFF(..) =
  CHAIN(..)`` rules, and ``w x v`` for the turning basis (Eqs. 3-14);
* the inertia torques ``(I.w) x w - I.alpha`` (Eqs. 19-20);
* ``E(J) = F(J) + F*(J)`` (Eq. 25) summed over the bodies that move with
  ``U(J)``, with the partial velocities ``DERIV(V, U(J))``;
* ``X(J,K) = COEFF(EXPAND(E(J)), UD(K))`` and ``Y(J) = -E(J)`` with every
  ``UD(K)`` replaced by 0 (Eq. 26), both read off one split of the expanded
  ``E(J)``: ``COEFF_LIST(XE(J), K, UD(1), ...)`` and ``COEFF_LIST(XE(J), 0,
  UD(1), ...)``, as are the partial velocities and the parts free of the
  UD's of the named accelerations (a chain's program splits ``E(J)`` itself:
  ``COEFF_LIST(E(J), K, ...)`` is the same split of its expanded form, which
  is then never built as a term);
* the model statements of ``docs/model.md``: the coordinates and their
  kinematical equations, the speeds, ``DYNAMICS(X, Y, SPD)``, the parameters
  with their standard values, ``INITIAL``, a ``QUATERNION`` for a free base
  body, the outputs ``KE``, ``H(1..3)`` and ``HABS``, ``CONSERVED(KE; HABS)``
  (``CONSERVED(KE; H(A))`` for a chain on a fixed base, ``A`` the fixed axis
  of its first joint) and ``TIME``.  So the script runs with ``formac run`` and, as a model, with
  :func:`formac.derivation.derive_model`.

Two forms of every script (``form=``):

* ``"explicit"``: ``X`` and ``Y`` written out in the state and the parameters,
  as the paper prints them, both expanded (``Y`` is the part of the expanded
  ``-E`` free of the ``UD``'s: what the paper's ``REPLACE(Y, UD(K), 0)``
  gives, expanded), the sines and cosines of the angles named as atoms
  (``SQ(1)``, ``CQ(1)``, defined from the coordinates) as the paper's ``SQ``
  and ``CQ`` are.  A chain's explicit program measures each link's
  quantities in the link's own basis and names the mutual direction cosines
  of every pair of links as atoms: ``C0(J,A,B)`` = (axis A of the base).(axis
  B of link J) and ``R(K,J,A,B)`` = (axis A of link K).(axis B of link J) for
  K < J, ``DEFINE``d from the coordinates (``R(K,J)`` is ``R(K,J-1)`` times
  the joint's direction cosines, in ``SQ`` and ``CQ``), with ``DIFF`` rules
  for their rates: ``d/dt R(K,J,A,B)`` = (axis A of K).(``WKJ`` x axis B of
  J), ``WKJ`` the angular velocity of J relative to K, the joints' rates
  times their axes, which are rows of these same cosines.  The dot product of
  vectors of two links is then one cosine per pair of components, and the
  accelerations of the mass centres are sums of lengths times the
  accelerations ``EA(K)`` of the links' axes 3, so the masses enter grouped
  with the lengths that carry them, ``G(K,J)`` (``DEFINE``d from ``M``,
  ``L`` and ``LC``).  Its ``X`` and ``Y`` are polynomials in the cosines, the
  speeds, the groups and the moments ``IL``, of a degree that stays the same
  from link to link (measure numbers in each link's own basis with only the
  joints' cosines as atoms would nest their products over all the links
  inboard).  On a body B, ``S(K)`` and the links' mass ``MT`` group the
  masses with the acceleration ``AP`` of B's point where link 1 hangs.  The
  program uses of the orthonormality of a basis only what it
  writes out: ``R(J,J)`` is the identity, and the entries a joint makes 0 or
  1 are numbers;
* ``"abbreviated"``: named intermediate quantities, each ``ATOMIZE``d once its
  value is computed (so the model computes it once, before ``X`` and ``Y``):
  direction cosines, positions, angular velocities and velocities with
  ``DIFF`` rules that give their time derivatives, the partial velocities a
  body carries over from the bodies it hangs from, accelerations and inertia
  torques without their ``UD`` terms.  As Appendix A names ``CR``, ``OB`` and
  ``AB`` (and as Autolev's ``Z`` variables and SD/FAST's temporaries are), the
  generated code computes these first and then ``X`` and ``Y``.

For a chain, ``cosines=`` chooses how the program writes the direction
cosines of the joints: ``"atoms"`` (the default) names the sine and cosine of
every joint angle, ``SQ(J)`` and ``CQ(J)``, with ``LET(DIFF(SQ(J)) =
CHAIN(CQ(J)*U(J)))``; ``"sincos"`` writes ``SIN(Q(J))`` and ``COS(Q(J))``
out, ``Q(J)`` an atom with ``DIFF(Q(J)) = CHAIN(U(J))``.  In the explicit
form the sines and cosines appear only in the definitions of the ``C0``'s
and ``R``'s (``DEFINE(C0(1,2,1) = SQ(1)*SQ(2))`` or ``=
SIN(Q(1))*SIN(Q(2))``), so both give the same ``X`` and ``Y``, in the
``C0``'s and ``R``'s.

Why a Python module and not ``.formac`` procedures: what the generator
decides is structure, known before anything is derived -- which bodies move
with which speed (so ``E(J)`` sums only those, and the entries of ``X`` that
no body couples are 0), which quantities are worth a name, which parameters
are numbers.  The language has loops but no conditionals or lists, and an
``F_PROCEDURE`` returns one expression; a program written out by Python is
plain statements that read like Appendix A, with loops over the three
components where Appendix A has them.

:data:`LIBRARY` holds the configurations of the library of decks: the
paper's rotor, a dual-spin spacecraft, three orthogonal reaction wheels, a
2-link and a 5-link boom.
"""

from __future__ import annotations

import math
import textwrap
from contextlib import contextmanager
from dataclasses import dataclass, field
from fractions import Fraction
from numbers import Integral

__all__ = ["FORMS", "LIBRARY", "Chain", "Gyrostat", "KaneError", "Link", "Rotor",
           "boom", "dual_spin", "gyrostat_family", "program", "reaction_wheels",
           "universal_chain"]

FORMS = ("explicit", "abbreviated")
COSINES = ("atoms", "sincos")


class KaneError(ValueError):
    """A system the generator cannot write: the message says what is wrong."""


# -- numbers ------------------------------------------------------------------------------
def _exact(x, what: str):
    """An int, a Fraction or a float, checked finite (numpy's numbers as plain
    Python ones, so that the program's text is the same)."""
    if isinstance(x, bool) or not isinstance(x, Integral | float | Fraction):
        raise KaneError(f"{what} must be a number, got {x!r}")
    x = int(x) if isinstance(x, Integral) else float(x) if isinstance(x, float) else x
    if isinstance(x, float) and not math.isfinite(x):
        raise KaneError(f"{what} must be finite, got {x!r}")
    if isinstance(x, Fraction) and x.denominator == 1:
        return x.numerator
    return x


def _text(x) -> str:
    """A number as a ``.formac`` literal: ``3``, ``-3/5``, ``0.25``."""
    if isinstance(x, Fraction):
        return f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator)
    if isinstance(x, float):
        return repr(float(x))  # (numpy's floats too: 0.25, not np.float64(0.25))
    return str(int(x)) if isinstance(x, Integral) else str(x)


def _vector(v, what: str, unit: bool = False) -> tuple:
    if len(v) != 3:
        raise KaneError(f"{what} must have three components, got {v!r}")
    v = tuple(_exact(x, f"{what}[{k}]") for k, x in enumerate(v))
    if unit:
        norm2 = sum(Fraction(x) ** 2 for x in v)
        exact = all(not isinstance(x, float) for x in v)
        if (norm2 != 1) if exact else abs(norm2 - 1) > 1e-12:
            raise KaneError(f"{what} must be a unit vector, got {v!r} (norm {math.sqrt(norm2)})")
    return v


def _dot(a, b):
    return sum(Fraction(x) * Fraction(y) for x, y in zip(a, b, strict=True))


# -- the systems -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Rotor:
    """A rotor of a gyrostat: a rigid body turning relative to B about an axis
    fixed in B.

    ``axis``: the unit vector of the axis in B's basis.  ``point``: the hinge
    point P on the axis, from B*, in B's basis.  ``inertia``: the axial and
    the transverse moment about R* (an axisymmetric rotor), or the three
    principal moments about R* along the rotor's axes ``r1 = axis``, ``r2``,
    ``r3``.  ``offset``: P from R*, in the rotor's basis (the paper's R(1..3));
    None puts R* at P.  ``reference``: ``r2`` at zero angle (``r3 = r1 x r2``),
    needed when the rotor's angle matters (three moments or an offset).
    ``parameters``: the axis and the reference are PARAMETERs with these
    standard values, instead of numbers written into the program.
    """

    axis: tuple = (1, 0, 0)
    point: tuple = (0, 0, 0)
    mass: float = 10
    inertia: tuple = (1, Fraction(1, 2))
    offset: tuple | None = None
    reference: tuple | None = None
    parameters: bool = False

    def check(self, i: int) -> None:
        what = f"rotor {i}"
        _vector(self.axis, f"{what}: axis", unit=True)
        _vector(self.point, f"{what}: point")
        _exact(self.mass, f"{what}: mass")
        if len(self.inertia) not in (2, 3):
            raise KaneError(f"{what}: inertia must be (axial, transverse) or three principal "
                            f"moments, got {self.inertia!r}")
        for k, x in enumerate(self.inertia):
            _exact(x, f"{what}: inertia[{k}]")
        if self.offset is not None:
            _vector(self.offset, f"{what}: offset")
        if self.turns:
            if self.reference is None:
                raise KaneError(f"{what}: a rotor with three moments or an offset needs a "
                                "reference (its second axis at zero angle)")
            ref = _vector(self.reference, f"{what}: reference", unit=True)
            if abs(_dot(ref, self.axis)) > 1e-12:
                raise KaneError(f"{what}: the reference {ref!r} must be perpendicular to the "
                                f"axis {self.axis!r}")

    @property
    def turns(self) -> bool:
        """Whether the rotor's angle enters the equations (it is no balanced
        axisymmetric rotor)."""
        return len(self.inertia) == 3 or self.offset is not None


@dataclass(frozen=True)
class Gyrostat:
    """A main body B (mass ``mass``, principal moments ``inertia`` about B*
    along b1, b2, b3) free in space, with ``rotors``.

    The speeds are U(1..3) = the angular velocity of B in b, U(3+i) = the
    rate of rotor i relative to B, U(N+4..N+6) = the velocity of B* in b (the
    paper's order for N = 1).  A force F(1..3) at B* and a torque T(1..3) on B
    (parameters, 0 by default) act.  ``initial``: the standard initial speeds,
    ``{speed number: value}``.
    """

    rotors: tuple
    mass: float = 500
    inertia: tuple = (110, 100, 90)
    name: str = "GYROSTAT"
    initial: dict = field(default_factory=lambda: {1: Fraction(1, 10), 4: 1})
    t_end: float = 100

    @property
    def speeds(self) -> int:
        return len(self.rotors) + 6


@dataclass(frozen=True)
class Link:
    """A body of a chain and the joint that carries it.

    ``joint``: ``"revolute"`` (one angle) or ``"universal"`` (two).  ``axes``:
    the axes (1, 2 or 3) of the rotations: a revolute joint turns about axis
    ``axes[0]`` of the body it hangs from; a universal joint about axis
    ``axes[0]`` of that body, then about axis ``axes[1]`` of the body itself.
    The body is a rod along its own axis 3, from the joint to the next joint
    at ``length``, its mass centre at ``center`` (``length/2`` when None), with
    mass ``mass`` and principal moments ``inertia`` about its mass centre along
    its axes.
    """

    joint: str = "universal"
    axes: tuple = (1, 2)
    length: float = 1
    mass: float = 1
    inertia: tuple = (Fraction(1, 12), Fraction(1, 12), Fraction(1, 100))
    center: float | None = None

    @property
    def dof(self) -> int:
        return 1 if self.joint == "revolute" else 2

    def check(self, j: int) -> None:
        what = f"link {j}"
        if self.joint not in ("revolute", "universal"):
            raise KaneError(f"{what}: the joint must be 'revolute' or 'universal', got "
                            f"{self.joint!r}")
        if len(self.axes) != self.dof or any(a not in (1, 2, 3) for a in self.axes):
            raise KaneError(f"{what}: a {self.joint} joint needs {self.dof} axes from 1, 2, "
                            f"3, got {self.axes!r}")
        if self.dof == 2 and self.axes[0] == self.axes[1]:
            raise KaneError(f"{what}: the two axes of a universal joint must differ")
        for name in ("length", "mass"):
            _exact(getattr(self, name), f"{what}: {name}")
        _vector(self.inertia, f"{what}: inertia")
        if self.center is not None:
            _exact(self.center, f"{what}: center")


@dataclass(frozen=True)
class Chain:
    """A chain of ``links``: link 1 hangs from the base, link j from the end
    of link j-1.  On a fixed base link 1 hangs from the fixed point O; on a
    body from the point ``attach`` of B (from B*, in b).

    ``base``: ``"fixed"`` (a point fixed in the Newtonian frame N, the base's
    basis N's) or ``"body"`` (a main body B free in space, mass ``base_mass``,
    principal moments ``base_inertia``).  Speeds: the joint rates U(1..m) for a
    fixed base; for a body, U(1..3) the angular velocity of B in b, the joint
    rates U(4..m+3), and U(m+4..m+6) the velocity of B*.
    """

    links: tuple
    base: str = "fixed"
    attach: tuple = (0, 0, 0)
    base_mass: float = 100
    base_inertia: tuple = (20, 20, 10)
    name: str = "CHAIN"
    initial: dict | None = None
    t_end: float = 10

    @property
    def joints(self) -> int:
        return sum(link.dof for link in self.links)

    @property
    def speeds(self) -> int:
        return self.joints + (6 if self.base == "body" else 0)


# -- the program text ----------------------------------------------------------------------------
WIDTH = 78


class _Writer:
    """The lines of a program, with the indentation of its blocks."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.depth = 1

    def __call__(self, *statements: str) -> None:
        pad = "    " * self.depth
        for st in statements:
            first, *rest = st.split("\n")
            self.lines.append(pad + first)
            self.lines += [pad + r for r in rest]

    def comment(self, text: str) -> None:
        pad = "    " * self.depth
        body = textwrap.wrap(text, WIDTH - len(pad) - 6)
        for k, line in enumerate(body):
            end = " */" if k == len(body) - 1 else ""
            self.lines.append(pad + ("/* " if k == 0 else "   ") + line + end)

    @contextmanager
    def do(self, var: str, lo, hi):
        self(f'DO {var} = {lo} TO {hi}; LET({var} = "{var}");')
        self.depth += 1
        yield
        self.depth -= 1
        self("END;")

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def _items(pairs, per_line: int = 3) -> str:
    """``A = 1; B = 2; ...`` broken into lines of ``per_line`` items."""
    chunks = [pairs[k:k + per_line] for k in range(0, len(pairs), per_line)]
    return ";\n    ".join("; ".join(chunk) for chunk in chunks)


def _ranges(speeds) -> list[tuple[int, int]]:
    """Sorted speed numbers as runs ``(first, last)``."""
    out: list[list[int]] = []
    for s in sorted(set(speeds)):
        if out and s == out[-1][1] + 1:
            out[-1][1] = s
        else:
            out.append([s, s])
    return [(a, b) for a, b in out]


def _cross(a, b, j: str = "J") -> str:
    """Component ``j`` of ``a x b``: ``a`` and ``b`` map a subscript to text."""
    return f"{a(f'P1({j})')}*{b(f'P2({j})')}-{a(f'P2({j})')}*{b(f'P1({j})')}"


def _ref(name: str, *pre):
    """An array element with leading subscripts: ``_ref("OR", 2)("J")`` is
    ``OR(2,J)``."""
    def ref(*k):
        return f"{name}({','.join(map(str, (*pre, *k)))})"
    return ref


def _uds(runs) -> tuple[str, list]:
    """The UD's of the speeds ``runs`` (``(first, last)`` runs; a run of one
    may be a text such as ``"I+3"``) as COEFF_LIST's kernels, and each run's
    position in that list."""
    names: list[str] = []
    starts = []
    for a, b in runs:
        starts.append(len(names) + 1)
        names += [f"UD({a})"] if a == b else [f"UD({k})" for k in range(a, b + 1)]
    return ", ".join(names), starts


def _position(k, a, start) -> str:
    """The position of UD(k) in COEFF_LIST's kernels, ``k`` of the run from
    ``a`` that starts at ``start`` (``k`` a number or a loop variable)."""
    if k == a:
        return str(start)
    if isinstance(k, int):
        return str(k - a + start)
    off = start - a
    return f"{k}{off:+d}" if off else k


def _coefficients(w: _Writer, e: str, runs, let) -> None:
    """``let(k, c)`` for each speed ``k`` of ``runs``, ``c`` the text of the
    coefficient of UD(k) in the expanded ``e``: ``COEFF_LIST(e, position,
    UD's)``, one split of ``e`` for all of them."""
    uds, starts = _uds(runs)
    for (a, b), start in zip(runs, starts, strict=True):
        with _maybe_do(w, "S", a, b) as k:
            let(k, f"COEFF_LIST({e}, {_position(k, a, start)}, {uds})")


def _entry(w: _Writer, j, k, coefficient: str, squares=(), square_loops=(),
           masses=()) -> None:
    """X(j,k) = ``coefficient`` (of UD(k) in XE(j)), with the paper's CQ**2 ->
    1-SQ**2 for each ``(cosine, sine)`` of ``squares`` (and of the rotors
    ``I`` of each ``(first, last)`` of ``square_loops``) and the ``masses``
    gathered (the paper's ``REPLACE(X, MR, 0) + MR*COEFF(X, MR)``); then
    PUNCH_F."""
    x = f"X({j},{k})"
    w(f"LET({x} = {coefficient});")
    if squares:
        pairs = ", ".join(f"{c}*{c}, 1-{s}*{s}" for c, s in squares)
        w(f"LET({x} = EXPAND(REPLACE({x}, {pairs})));")
    if square_loops:
        for a, b in square_loops:
            with w.do("I", a, b):
                w(f"LET({x} = REPLACE({x}, CQ(I)*CQ(I), 1-SQ(I)*SQ(I)));")
        w(f"LET({x} = EXPAND({x}));")
    for m in masses:
        w(f"LET({x} = REPLACE({x}, {m}, 0)+{m}*COEFF({x}, {m}));")
    w(f"PUNCH_F({x});")


def _y(w: _Writer, j, speeds, how: str, split: str | None = None) -> None:
    """Y(j) = -E(j) with UD(K) = 0 for the speeds ``speeds`` (``(first,
    last)`` runs, a run of one may be a text): ``how`` is ``"coeff"`` (the
    part of -``split`` (default XE(j), the expanded E(j)) free of each UD(K)
    in turn, COEFF(Y, UD(K), 0): what the paper's REPLACE(Y, UD(K), 0)
    gives, expanded) or ``"built"`` (Y(j) was
    summed with the accelerations and inertia torques without their UD
    terms).  Then PUNCH_F, and the work arrays are dropped."""
    if how == "coeff":
        # (negated last: COEFF_LIST reads an expanded sum directly, -XE(j) it
        # would expand again)
        split = f"XE({j})" if split is None else split
        w(f"LET(Y({j}) = -COEFF_LIST({split}, 0, {_uds(speeds)[0]}));")
    w(f"PUNCH_F(Y({j}));", f"ATOMIZE(XE({j}); E({j}));")


def _add(e: str, y: str | None, term) -> str:
    """The LET that adds a body's term to ``e`` and, in the abbreviated form
    (``y`` given), minus the term without its UD terms to ``y``: ``term(free)``
    is the text of the term (``free``: with the named accelerations and inertia
    torques without UD terms)."""
    text = f"LET({e} = {e}{term(False)}"
    if y is not None:
        text += f";\n    {y} = {y}-({term(True).lstrip('+')})"
    return text + ");"


def _zeros(w: _Writer, nu: int) -> None:
    w.comment("the entries of X that no body couples are 0")
    with w.do("J", 1, nu), w.do("K", 1, nu):
        w("LET(X(J,K) = 0);")


def _equations_comment(w: _Writer) -> None:
    w.comment("******** EQUATIONS OF MOTION ********  E(J) = F(J) + F*(J): the generalized "
              "active plus inertia force for U(J), summed over the bodies that move with "
              "U(J) (Eqs. 17-25); X(J,K) = coefficient of UD(K) in E(J), Y(J) = -E(J) with "
              "every UD(K) = 0: X*UDOT = Y (Eq. 26)")


def _cross_subscripts(w: _Writer) -> None:
    w.comment("***** SUBSCRIPTS FOR CROSS PRODUCTS *****  (A X B)(J) = A(P1(J))*B(P2(J)) - "
              "A(P2(J))*B(P1(J))")
    w("LET(P1(1) = 2; P1(2) = 3; P1(3) = 1;\n    P2(1) = 3; P2(2) = 1; P2(3) = 2);")


def _speed_rules(w: _Writer, nu: int) -> None:
    w.comment("*** TIME DERIVATIVES OF THE U'S ***")
    with w.do("J", 1, nu):
        w("SPEED(U(J));", "LET(DIFF(U(J)) = CHAIN(UD(J)));")


def _free_base(w: _Writer, omega: int, velocity: int) -> None:
    """A base body free in space: Euler parameters EPS(1..4) of B in N (scalar
    part last) with their kinematical equations (the paper's Eqs. 27-30), the
    direction cosines CN(J,K) = nJ.bK (Eqs. 34-42) and the N-coordinates
    XB(1..3) of B* (Eqs. 31-33); ``omega``, ``velocity``: the numbers of the
    first speed of B's angular velocity and of B*'s velocity."""
    u = [f"U({omega + k})" for k in range(3)]
    w.comment("the Euler parameters EPS(1..4) of B in N (EPS(4) the scalar part, Eqs. 27-30), "
              "the direction cosines CN(J,K) = nJ.bK (Eqs. 34-42) and the N-coordinates "
              "XB(1..3) of B* (Eqs. 31-33)")
    w(f"COORDINATE(EPS(1) = ( {u[0]}*EPS(4)-{u[1]}*EPS(3)+{u[2]}*EPS(2))/2;\n"
      f"           EPS(2) = ( {u[0]}*EPS(3)+{u[1]}*EPS(4)-{u[2]}*EPS(1))/2;\n"
      f"           EPS(3) = (-{u[0]}*EPS(2)+{u[1]}*EPS(1)+{u[2]}*EPS(4))/2;\n"
      f"           EPS(4) = (-{u[0]}*EPS(1)-{u[1]}*EPS(2)-{u[2]}*EPS(3))/2);")
    w("QUATERNION(EPS(1), EPS(2), EPS(3), EPS(4));")
    w("DEFINE(CN(1,1) = 1-2*EPS(2)**2-2*EPS(3)**2;\n"
      "       CN(1,2) = 2*(EPS(1)*EPS(2)-EPS(3)*EPS(4));\n"
      "       CN(1,3) = 2*(EPS(3)*EPS(1)+EPS(2)*EPS(4));\n"
      "       CN(2,1) = 2*(EPS(1)*EPS(2)+EPS(3)*EPS(4));\n"
      "       CN(2,2) = 1-2*EPS(3)**2-2*EPS(1)**2;\n"
      "       CN(2,3) = 2*(EPS(2)*EPS(3)-EPS(1)*EPS(4));\n"
      "       CN(3,1) = 2*(EPS(3)*EPS(1)-EPS(2)*EPS(4));\n"
      "       CN(3,2) = 2*(EPS(2)*EPS(3)+EPS(1)*EPS(4));\n"
      "       CN(3,3) = 1-2*EPS(1)**2-2*EPS(2)**2);")
    with w.do("J", 1, 3):
        w(f"COORDINATE(XB(J) = CN(J,1)*U({velocity})+CN(J,2)*U({velocity + 1})"
          f"+CN(J,3)*U({velocity + 2}));")


def _parameters(w: _Writer, pairs: list[tuple[str, object]], per_line: int = 3) -> None:
    if pairs:
        w("PARAMETER(" + _items([f"{n} = {_text(v)}" for n, v in pairs], per_line) + ");")


def _outputs(w: _Writer, axis: int | None = None) -> None:
    """The outputs KE, H(1..3) and HABS = |H|, and what is conserved when no
    load acts: KE and HABS for a system free in space; KE and H(axis) for a
    chain on a fixed base, whose first joint turns about the fixed axis
    ``axis`` (a revolute or universal joint at O exerts a torque normal to
    that axis, so |H| is not conserved, its component along the axis is)."""
    w("OUTPUT(KE; H(1); H(2); H(3); HABS = SQRT(H(1)**2+H(2)**2+H(3)**2));",
      f"CONSERVED(KE; {'HABS' if axis is None else f'H({axis})'});")


def _initial(w: _Writer, values: dict) -> None:
    items = [f"{k} = {_text(_exact(v, f'INITIAL({k})'))}" for k, v in values.items() if v != 0]
    if items:
        w("INITIAL(" + _items(items, 4) + ");")


def _name(w: _Writer, names: list[str]) -> None:
    """ATOMIZE the names: from here on they are atoms, and the model computes
    each from the value it had (an intermediate)."""
    w("ATOMIZE(" + "; ".join(names) + ");")


def _split_ud(w: _Writer, value: str, free: str, runs, coefficient=None) -> None:
    """``VT = value`` (linear in the UD's), and ``free``, the part of its
    expanded form free of the UD's of the speeds ``runs`` (``(first, last)``
    runs; a run of one may be a text such as ``"I+3"``), named;
    ``coefficient(k)``, if given, gets the coefficient of UD(k) for each of
    those speeds (one COEFF_LIST split of VT gives them all, read off VT as
    it is expanded: the expanded VT is not wanted itself)."""
    w(f"LET(VT = {value});")
    if coefficient is not None:
        _coefficients(w, "VT", runs, lambda k, c: w(f"LET({coefficient(k)} = {c});"))
    w(f"LET({free} = COEFF_LIST(VT, 0, {_uds(runs)[0]}));")
    _name(w, [free])


def _name_ud_free(w: _Writer, value: str, free: str, runs) -> None:
    """Name the part of ``value`` (a LET name, linear in the UD's) free of
    the UD's as ``free``, and write ``value`` as ``free`` plus its UD terms."""
    _split_ud(w, value, free, runs)
    w(f"LET({value} = {free});")
    _coefficients(w, "VT", runs, lambda k, c: w(f"LET({value} = {value}+{c}*UD({k}));"))


# -- the gyrostat --------------------------------------------------------------------------------
def _groups(rotors) -> list[tuple[int, int, Rotor]]:
    """Runs ``(first, last, rotor)`` of consecutive rotors whose statements are
    the same: the same number of moments, with or without an offset."""
    out: list[list] = []
    for i, r in enumerate(rotors, 1):
        kind = (len(r.inertia), r.offset is not None)
        if out and out[-1][3] == kind:
            out[-1][1] = i
        else:
            out.append([i, i, r, kind])
    return [(a, b, r) for a, b, r, _ in out]


def _gyrostat(g: Gyrostat, form: str) -> str:
    n = len(g.rotors)
    if n == 0:
        raise KaneError("a gyrostat needs at least one rotor")
    for i, r in enumerate(g.rotors, 1):
        r.check(i)
    _vector(g.inertia, "the inertia of B")
    nu, vb = n + 6, n + 4  # the speeds, the first speed of B*'s velocity
    body = [(1, 3), (vb, vb + 2)]
    groups = _groups(g.rotors)
    turning = [(a, b) for a, b, r in groups if r.turns]
    abbreviated = form == "abbreviated"
    w = _Writer()
    w.lines += _header(g.name, [
        f"A gyrostat: the main body B (mass MB, principal moments BETA(1..3) about B* along "
        f"b1, b2, b3) with {n} rotor{'s' * (n > 1)}.  Rotor I turns relative to B about its "
        "axis AX(I,1..3) (a unit vector in b) through the hinge point P(I) on the axis, "
        "B(I,1..3) from B* in b; its mass is MR(I); its moments about R(I)* are RHO(I,1..3) "
        "along its axes r1 = AX(I), r2, r3 (RHO(I,1) axial and RHO(I,2) transverse for an "
        "axisymmetric rotor), and P(I) is R(I,1..3) from R(I)* in r (R(I)* at P(I) when R is "
        "not given).",
        f"Speeds: U(1..3) the angular velocity of B in b, U(I+3) the rate of rotor I "
        f"relative to B (Q(I)' = U(I+3)), U({vb}..{vb + 2}) the velocity of B* in b.  Loads: "
        "a force F(1..3) at B* and a torque T(1..3) on B.",
    ], form)
    w.comment("what the program is a model of: the state, the kinematical differential "
              "equations, X*UDOT = Y, the parameters and the standard case")
    w(f"TIME(T, {_text(_exact(g.t_end, 't_end'))});")
    with w.do("I", 1, n):
        w("COORDINATE(Q(I) = U(I+3));")
    _free_base(w, 1, vb)
    for a, b in turning:
        with w.do("I", a, b):
            w("DEFINE(SQ(I) = SIN(Q(I)); CQ(I) = COS(Q(I)));")
    w("DYNAMICS(X, Y, SPD);")
    _parameters(w, [("MB", g.mass)] + [(f"BETA({k})", g.inertia[k - 1]) for k in (1, 2, 3)], 4)
    for i, r in enumerate(g.rotors, 1):
        pairs = [(f"MR({i})", r.mass)]
        pairs += [(f"RHO({i},{k})", x) for k, x in enumerate(r.inertia, 1)]
        pairs += [(f"B({i},{k})", x) for k, x in enumerate(r.point, 1)]
        if r.offset is not None:
            pairs += [(f"R({i},{k})", x) for k, x in enumerate(r.offset, 1)]
        if r.parameters:
            pairs += [(f"AX({i},{k})", x) for k, x in enumerate(r.axis, 1)]
            if r.turns:
                pairs += [(f"RF({i},{k})", x) for k, x in enumerate(r.reference, 1)]
        _parameters(w, pairs, 4)
    _parameters(w, [(f"F({k})", 0) for k in (1, 2, 3)] + [(f"T({k})", 0) for k in (1, 2, 3)], 6)
    _initial(w, {f"U({k})": v for k, v in sorted(g.initial.items())} | {"EPS(4)": 1})
    _outputs(w)
    _cross_subscripts(w)
    _speed_rules(w, nu)
    for a, b in turning:
        with w.do("I", a, b):
            w("LET(DIFF(SQ(I)) = CHAIN(CQ(I)*U(I+3)); DIFF(CQ(I)) = CHAIN(-SQ(I)*U(I+3)));")
    numbers = [(i, r) for i, r in enumerate(g.rotors, 1) if not r.parameters]
    if numbers:
        w.comment("the axes AX(I,1..3) of the rotors (and RF(I,1..3), their axes r2 at zero "
                  "angle) given as numbers")
        for i, r in numbers:
            pairs = [f"AX({i},{k}) = {_text(x)}" for k, x in enumerate(r.axis, 1)]
            if r.turns:
                pairs += [f"RF({i},{k}) = {_text(x)}" for k, x in enumerate(r.reference, 1)]
            w("LET(" + _items(pairs, 3) + ");")
    w.comment("****** ANGULAR VELOCITY MEASURE NUMBERS ******  (Eqs. 3, 4), and the velocity "
              "of B* (Eq. 11)")
    with w.do("J", 1, 3):
        w(f"LET(OB(J) = U(J); VB(J) = U(J+{vb - 1}));")
    for a, b, r in groups:
        with w.do("I", a, b):
            _rotor_kinematics(w, r, abbreviated)
    w.comment("****** MEASURE NUMBERS OF ACCELERATION VECTORS ******  (Eqs. 13, 14)")
    with w.do("J", 1, 3):
        w(f"LET(AB(J) = DERIV(VB(J),T)+{_cross(_ref('OB'), _ref('VB'))});")
        if abbreviated:
            _name_ud_free(w, "AB(J)", "ABT(J)", body)
    rotor_speeds = [(1, 3), ("I+3", "I+3"), (vb, vb + 2)]
    for a, b, _ in groups:
        with w.do("I", a, b), w.do("J", 1, 3):
            w(f"LET(AR(I,J) = DERIV(VR(I,J),T)+{_cross(_ref('OB'), _ref('VR', 'I'))});")
            if abbreviated:
                _name_ud_free(w, "AR(I,J)", "ART(I,J)", rotor_speeds)
    w.comment("****** MOMENTS OF INERTIA ******  (Eq. 16: IR(I) = CR*RHO*CR' in b)")
    for a, b, r in groups:
        with w.do("I", a, b):
            _rotor_inertia(w, r, abbreviated)
    w.comment("****** INERTIA TORQUE MEASURE NUMBERS ******  (Eqs. 19, 20)")
    with w.do("J", 1, 3):
        w("LET(TB(J) = U(P1(J))*U(P2(J))*(BETA(P1(J))-BETA(P2(J)))-UD(J)*BETA(J));")
        if abbreviated:
            _name_ud_free(w, "TB(J)", "TBT(J)", [(1, 3)])
    for a, b, _ in groups:
        with w.do("I", a, b), w.do("J", 1, 3):
            w("LET(TR(I,J) = 0);")
            with w.do("K", 1, 3):
                w("LET(TR(I,J) = TR(I,J)+(IR(I,P1(J),K)*OR(I,K))*OR(I,P2(J))\n"
                  "    -(IR(I,P2(J),K)*OR(I,K))*OR(I,P1(J))-IR(I,J,K)*ALR(I,K));")
            if abbreviated:
                _name_ud_free(w, "TR(I,J)", "TRT(I,J)", rotor_speeds[:2])
    _gyrostat_invariants(w, groups, n)
    _equations_comment(w)
    if n > 1:
        _zeros(w, nu)
    how = "built" if abbreviated else "coeff"

    def y(name):
        return name if abbreviated else None

    def b_term(j):
        return lambda free: (f"+(F(K)-MB*{'ABT' if free else 'AB'}(K))*DERIV(VB(K),U({j}))"
                             f"+(T(K)+{'TBT' if free else 'TB'}(K))*DERIV(OB(K),U({j}))")

    def r_term(j):
        return lambda free: (f"-MR(I)*{'ART' if free else 'AR'}(I,K)*DERIV(VR(I,K),U({j}))"
                             f"+{'TRT' if free else 'TR'}(I,K)*DERIV(OR(I,K),U({j}))")

    rotors = range(1, n + 1)
    for lo, hi in body:
        w.comment(f"U({lo})..U({hi}) move B and every rotor")
        with w.do("J", lo, hi):
            w("LET(E(J) = 0" + "; Y(J) = 0" * abbreviated + ");")
            with w.do("K", 1, 3):
                w(_add("E(J)", y("Y(J)"), b_term("J")))
            for a, b, _ in groups:
                with w.do("I", a, b):
                    w("LET(ER(I) = 0" + "; YR(I) = 0" * abbreviated + ");")
                    with w.do("K", 1, 3):
                        w(_add("ER(I)", y("YR(I)"), r_term("J")))
            w("LET(E(J) = " + _sum(["E(J)"] + [f"ER({i})" for i in rotors], 8)
              + (";\n    Y(J) = " + _sum(["Y(J)"] + [f"YR({i})" for i in rotors], 8))
              * abbreviated + ");")
            w("LET(XE(J) = EXPAND(E(J)));")
            every = _uds([(1, nu)])[0]  # (UD(K) is at position K)
            for a, b in body:
                with w.do("K", a, b):
                    _entry(w, "J", "K", f"COEFF_LIST(XE(J), K, {every})", square_loops=turning,
                           masses=("MR(1)",) * (n == 1))
            for a, b, r in groups:
                with w.do("I", a, b):
                    _entry(w, "J", "I+3", f"COEFF_LIST(XE(J), I+3, {every})",
                           squares=[("CQ(I)", "SQ(I)")] * r.turns, masses=("MR(I)",))
            _y(w, "J", [(1, nu)], how)
    w.comment("U(I+3) moves rotor I")
    for a, b, r in groups:
        with w.do("I", a, b):
            w("LET(E(I+3) = 0" + "; Y(I+3) = 0" * abbreviated + ");")
            with w.do("K", 1, 3):
                w(_add("E(I+3)", y("Y(I+3)"), r_term("I+3")))
            w("LET(XE(I+3) = EXPAND(E(I+3)));")
            _coefficients(w, "XE(I+3)", rotor_speeds, lambda k, c, r=r: _entry(
                w, "I+3", k, c, squares=[("CQ(I)", "SQ(I)")] * r.turns, masses=("MR(I)",)))
            _y(w, "I+3", rotor_speeds, how)
    w.depth = 0
    w(f"END {g.name};")
    return w.text()


@contextmanager
def _maybe_do(w: _Writer, var: str, lo, hi):
    """A DO loop over ``lo..hi``, or no loop when ``lo == hi`` (its value)."""
    if lo == hi:
        yield lo
    else:
        with w.do(var, lo, hi):
            yield var


def _rotor_kinematics(w: _Writer, r: Rotor, abbreviated: bool) -> None:
    """Rotor I (the loop's): its angular velocity and acceleration (Eqs. 4,
    7), direction cosines (Eqs. 1, 2), the position of R(I)* from B* (Eqs.
    8-10) and its velocity (Eq. 12)."""
    with w.do("J", 1, 3):
        w("LET(OR(I,J) = OB(J)+U(I+3)*AX(I,J));")
    with w.do("J", 1, 3):
        w(f"LET(ALR(I,J) = DERIV(OR(I,J),T)+{_cross(_ref('OB'), _ref('OR', 'I'))});")
    if r.turns:
        w.comment("direction cosines CR(I,J,K) = bJ.rK: r1 = AX(I), r2 = CQ*RF+SQ*RG, r3 = "
                  "CQ*RG-SQ*RF, with RG = AX x RF")
        with w.do("J", 1, 3):
            w(f"LET(RG(I,J) = {_cross(_ref('AX', 'I'), _ref('RF', 'I'))});")
        with w.do("J", 1, 3):
            w("LET(CR(I,J,1) = AX(I,J);\n"
              "    CR(I,J,2) = CQ(I)*RF(I,J)+SQ(I)*RG(I,J);\n"
              "    CR(I,J,3) = CQ(I)*RG(I,J)-SQ(I)*RF(I,J));")
            if abbreviated:
                w("LET(DIFF(CR(I,J,2)) = CHAIN(DERIV(CR(I,J,2),T));\n"
                  "    DIFF(CR(I,J,3)) = CHAIN(DERIV(CR(I,J,3),T)));")
                _name(w, ["CR(I,J,2)", "CR(I,J,3)"])
    w.comment("the position P(I,J) of R(I)* from B*, and the velocity of R(I)*")
    with w.do("J", 1, 3):
        if r.offset is None:
            w("LET(P(I,J) = B(I,J));")
        else:
            w("LET(P(I,J) = B(I,J)-(R(I,1)*CR(I,J,1)+R(I,2)*CR(I,J,2)+R(I,3)*CR(I,J,3)));")
            if abbreviated:
                w("LET(DIFF(P(I,J)) = CHAIN(DERIV(P(I,J),T)));")
                _name(w, ["P(I,J)"])
    with w.do("J", 1, 3):
        w(f"LET(VR(I,J) = VB(J)+DERIV(P(I,J),T)+{_cross(_ref('OB'), _ref('P', 'I'))});")


def _rotor_inertia(w: _Writer, r: Rotor, abbreviated: bool) -> None:
    with w.do("J", 1, 3), w.do("K", 1, 3):
        if len(r.inertia) == 3:
            w("LET(IR(I,J,K) = 0);")
            with w.do("L", 1, 3):
                w("LET(IR(I,J,K) = IR(I,J,K)+RHO(I,L)*CR(I,J,L)*CR(I,K,L));")
            if abbreviated:
                _name(w, ["IR(I,J,K)"])
        else:
            w("LET(IR(I,J,K) = (RHO(I,1)-RHO(I,2))*AX(I,J)*AX(I,K));")
    if len(r.inertia) == 2:
        with w.do("J", 1, 3):
            w("LET(IR(I,J,J) = IR(I,J,J)+RHO(I,2));")


def _sum(terms: list[str], per_line: int = 6) -> str:
    """``A+B+C...`` broken into lines of ``per_line`` terms (one sum built once:
    adding to a large sum one term at a time rebuilds it each time)."""
    chunks = [terms[k:k + per_line] for k in range(0, len(terms), per_line)]
    return "\n    +".join("+".join(chunk) for chunk in chunks).replace("+-", "-")


def _gyrostat_invariants(w: _Writer, groups, n: int) -> None:
    """KE and the angular momentum H about the system's mass centre C*, in b:
    H = IB.OB + sum IR.OR + sum MR P x VR - MT PC x VC (MT the total mass, PC
    and VC the position of C* from B* and its velocity: sum m (p-pc) x (v-vc)
    = sum m p x v - MT pc x vc)."""
    w.comment("****** KINETIC ENERGY AND CENTRAL ANGULAR MOMENTUM ******  K = (MB VB.VB + "
              "sum BETA OB**2 + sum MR VR.VR + sum OR.IR.OR)/2; H = IB.OB + sum IR.OR + sum "
              "MR P x VR - MT PC x VC about the mass centre C*, with MT the total mass, PC and "
              "VC the position of C* from B* and its velocity; KR(I) and HR(I,J) are rotor I's "
              "twice kinetic energy and angular momentum about B*")
    for a, b, _ in groups:
        with w.do("I", a, b):
            w("LET(KR(I) = 0);")
            with w.do("J", 1, 3):
                w("LET(KR(I) = KR(I)+MR(I)*VR(I,J)**2;\n"
                  f"    HR(I,J) = MR(I)*({_cross(_ref('P', 'I'), _ref('VR', 'I'))}));")
                with w.do("K", 1, 3):
                    w("LET(KR(I) = KR(I)+OR(I,J)*IR(I,J,K)*OR(I,K);\n"
                      "    HR(I,J) = HR(I,J)+IR(I,J,K)*OR(I,K));")
    rotors = range(1, n + 1)
    w("LET(MT = " + _sum(["MB"] + [f"MR({i})" for i in rotors], 8) + ");")
    w("LET(KE = 0);")
    with w.do("J", 1, 3):
        w("LET(KE = KE+MB*VB(J)**2+BETA(J)*OB(J)**2;\n"
          "    MP(J) = " + _sum([f"MR({i})*P({i},J)" for i in rotors], 4) + ";\n"
          "    MV(J) = " + _sum(["MB*VB(J)"] + [f"MR({i})*VR({i},J)" for i in rotors], 4)
          + ");")
        _name(w, ["MP(J)", "MV(J)"])
    w("LET(KE = (" + _sum(["KE"] + [f"KR({i})" for i in rotors], 8) + ")/2);")
    with w.do("J", 1, 3):
        w("LET(H(J) = " + _sum(["BETA(J)*OB(J)"] + [f"HR({i},J)" for i in rotors], 6)
          + f"\n    -({_cross(_ref('MP'), _ref('MV'))})/MT);")
    w("PUNCH_F(KE);")
    with w.do("J", 1, 3):
        w("PUNCH_F(H(J));")


def _header(name: str, paragraphs: list[str], form: str) -> list[str]:
    what = {"explicit": "explicit form: X and Y written out in the state and the parameters, "
                        "as the paper prints them",
            "abbreviated": "abbreviated form: named intermediate quantities (ATOMIZEd once "
                           "computed) from which X and Y are built"}[form]
    text = [f"{name} -- generated by rotor_example.kane: Kane's method as in Appendix A of "
            "Levinson (1977), " + what + ".", *paragraphs]
    lines: list[str] = []
    for k, para in enumerate(text):
        wrapped = textwrap.wrap(para, WIDTH - 3)
        lines += [("/* " if k == 0 and j == 0 else "   ") + line for j, line in enumerate(wrapped)]
        if k < len(text) - 1:
            lines.append("")
    lines[-1] += " */"
    return [*lines, "", f"{name}: PROCEDURE OPTIONS(MAIN);"]


# -- the entry point ---------------------------------------------------------------------------
def program(system, form: str = "explicit", cosines: str = "atoms") -> str:
    """The ``.formac`` program of ``system`` (a :class:`Gyrostat` or a
    :class:`Chain`) in ``form`` (``"explicit"`` or ``"abbreviated"``);
    ``cosines`` (``"atoms"`` or ``"sincos"``) is how a chain's program writes
    the sines and cosines of its joint angles."""
    if form not in FORMS:
        raise KaneError(f"form must be one of {', '.join(FORMS)}, got {form!r}")
    if cosines not in COSINES:
        raise KaneError(f"cosines must be one of {', '.join(COSINES)}, got {cosines!r}")
    if isinstance(system, Gyrostat):
        return _gyrostat(system, form)
    if isinstance(system, Chain):
        return _chain(system, form, cosines)
    raise KaneError(f"program() writes a Gyrostat or a Chain, got {type(system).__name__}")


# -- the chain -----------------------------------------------------------------------------------
def _rotation(axis: int, c: str, s: str) -> list[list[tuple]]:
    """The direction cosines ``parent_a . child_b`` of a rotation about the
    common axis ``axis`` by an angle with cosine ``c`` and sine ``s``: each
    entry a monomial ``(sign, factors)``."""
    m = [[(int(a == b), ()) for b in range(3)] for a in range(3)]
    i, j = [k for k in range(3) if k != axis - 1]
    # the child's axes i, j are c p_i + s p_j and -s p_i + c p_j (i, j in cyclic order)
    if (j - i) % 3 != 1:
        i, j = j, i
    m[i][i], m[j][i], m[i][j], m[j][j] = (1, (c,)), (1, (s,)), (-1, (s,)), (1, (c,))
    return m


def _product(a, b) -> list[list[tuple]]:
    """``a*b`` of monomial matrices of two rotations about different axes
    (each entry of the product is one monomial)."""
    out = []
    for r in range(3):
        row = []
        for col in range(3):
            terms = [(x[0] * y[0], x[1] + y[1]) for x, y in
                     ((a[r][k], b[k][col]) for k in range(3)) if x[0] and y[0]]
            assert len(terms) <= 1
            row.append(terms[0] if terms else (0, ()))
        out.append(row)
    return out


def _monomial(m: tuple) -> str:
    sign, factors = m
    if sign == 0:
        return "0"
    text = "*".join(factors) if factors else "1"
    return text if sign > 0 else "-" + text


@dataclass
class _Link:
    """What the program of a chain knows of link j: its speeds, the speeds
    its angular velocity, its joint point and its mass centre move with."""

    j: int
    link: Link
    own: list
    w: list
    vo: list
    vc: list


def _chain_structure(c: Chain) -> tuple[list[_Link], list, list, int]:
    off = 3 if c.base == "body" else 0
    m = c.joints
    base_w = [1, 2, 3] if c.base == "body" else []
    base_v = [m + 4, m + 5, m + 6] if c.base == "body" else []
    links, joints, s = [], [], off
    for j, link in enumerate(c.links, 1):
        own = list(range(s + 1, s + 1 + link.dof))
        s += link.dof
        links.append(_Link(j, link, own, base_w + joints + own, base_w + joints + base_v,
                           base_w + joints + own + base_v))
        joints = joints + own
    return links, base_w, base_v, off


def _chain(c: Chain, form: str, cosines: str) -> str:
    n = len(c.links)
    if n == 0:
        raise KaneError("a chain needs at least one link")
    if c.base not in ("fixed", "body"):
        raise KaneError(f"the base of a chain must be 'fixed' or 'body', got {c.base!r}")
    for j, link in enumerate(c.links, 1):
        link.check(j)
    body = c.base == "body"
    attach = _vector(c.attach, "the attachment point")
    if body:
        _vector(c.base_inertia, "the inertia of B")
    elif any(attach):
        raise KaneError(f"a chain on a fixed base hangs from the fixed point O itself: the "
                        f"attachment point must be (0, 0, 0), got {c.attach!r}")
    links, base_w, base_v, off = _chain_structure(c)
    m, nu = c.joints, c.speeds
    abbreviated = form == "abbreviated"
    rate = f"U(K+{off})" if off else "U(K)"  # Q(K)' (in a loop over K)

    def cos(q):
        return f"CQ({q})" if cosines == "atoms" else f"COS(Q({q}))"

    def sin(q):
        return f"SQ({q})" if cosines == "atoms" else f"SIN(Q({q}))"

    w = _Writer()
    base_text = ("a main body B (mass MB, principal moments BETA(1..3) about B* along b1, b2, "
                 "b3) free in space; link 1 hangs from B at the point PA(1..3) from B* in b"
                 if body else "a point O fixed in the Newtonian frame N; link 1 hangs from O")
    joints = ", ".join(f"{lk.j}: {lk.link.joint} about {'/'.join(map(str, lk.link.axes))}"
                       for lk in links)
    w.lines += _header(c.name, [
        f"A chain of {n} rigid bod{'ies' if n > 1 else 'y'} hanging from {base_text}.  Link J "
        "is a rod along its own axis 3: its joint is at the end of link J-1 (at L(J-1) along "
        "its axis 3), its mass centre at LC(J) along its axis 3, its mass M(J) and its "
        "principal moments IL(J,1..3) about the mass centre along its axes.  A revolute joint "
        "turns about an axis of the body the link hangs from; a universal joint turns about "
        "that axis, then about an axis of the link.  Joints (J: kind about axes): "
        + joints + ".",
        "Speeds: " + ("U(1..3) the angular velocity of B in b, " if body else "")
        + f"U({off + 1}..{off + m}) the joint rates (Q(K)' = {rate})"
        + (f", U({m + 4}..{m + 6}) the velocity of B* in b.  Loads: a force F(1..3) at B* "
           "and a torque T(1..3) on B." if body else ", and no others; no loads.")
        + ("  Measure numbers of link J are in its own basis" + (", of B in b." if body else ".")
           if abbreviated else
           "  Measure numbers of link J are in its own basis, those of the outputs in the "
           "base's, " + ("b" if body else "N's") + "."),
    ], form)
    w.comment("what the program is a model of: the state, the kinematical differential "
              "equations, X*UDOT = Y, the parameters and the standard case")
    w(f"TIME(T, {_text(_exact(c.t_end, 't_end'))});")
    with w.do("K", 1, m):
        w(f"COORDINATE(Q(K) = {rate});")
    if body:
        _free_base(w, 1, m + 4)
    if cosines == "atoms":
        with w.do("K", 1, m):
            w("DEFINE(SQ(K) = SIN(Q(K)); CQ(K) = COS(Q(K)));")
    w("DYNAMICS(X, Y, SPD);")
    if body:
        _parameters(w, [("MB", c.base_mass)] + [(f"BETA({k})", c.base_inertia[k - 1])
                                                for k in (1, 2, 3)], 4)
        _parameters(w, [(f"PA({k})", x) for k, x in enumerate(c.attach, 1)], 3)
    for lk in links:
        link = lk.link
        center = link.center if link.center is not None else Fraction(link.length) / 2 \
            if not isinstance(link.length, float) else link.length / 2
        _parameters(w, [(f"M({lk.j})", link.mass), (f"L({lk.j})", link.length),
                        (f"LC({lk.j})", center)]
                    + [(f"IL({lk.j},{k})", x) for k, x in enumerate(link.inertia, 1)], 6)
    if body:
        _parameters(w, [(f"F({k})", 0) for k in (1, 2, 3)] + [(f"T({k})", 0) for k in (1, 2, 3)],
                    6)
    _initial(w, _chain_initial(c, off))
    _outputs(w, None if body else c.links[0].axes[0])
    _cross_subscripts(w)
    _speed_rules(w, nu)
    if abbreviated:  # (the explicit form differentiates the C0's, not the joint angles)
        with w.do("K", 1, m):
            if cosines == "atoms":
                w(f"LET(DIFF(SQ(K)) = CHAIN(CQ(K)*{rate}); DIFF(CQ(K)) = CHAIN(-SQ(K)*{rate}));")
            else:
                w(f"LET(DIFF(Q(K)) = CHAIN({rate}));")
    if abbreviated or body:
        w.comment("****** THE BASE ******  its angular velocity " + "W(0,J) " * abbreviated
                  + "and the velocity " + "VO(0,J) " * abbreviated + "of its reference point "
                  + ("B*" if body else "O") + " (Eqs. 3, 11)"
                  + ", and LV(0,J), where link 1 hangs from it" * abbreviated)
        with w.do("J", 1, 3):
            if body:
                w(f"LET(OB(J) = U(J); VB(J) = U(J+{m + 3})"
                  + (";\n    W(0,J) = OB(J); VO(0,J) = VB(J); LV(0,J) = PA(J)" * abbreviated)
                  + ");")
            else:
                w("LET(W(0,J) = 0; VO(0,J) = 0; LV(0,J) = 0);")
    if body:
        with w.do("J", 1, 3):
            w(f"LET(AB(J) = DERIV(VB(J),T)+{_cross(_ref('OB'), _ref('VB'))});")
            w("LET(TB(J) = U(P1(J))*U(P2(J))*(BETA(P1(J))-BETA(P2(J)))-UD(J)*BETA(J));")
            if abbreviated:
                _name_ud_free(w, "AB(J)", "ABT(J)", _ranges(base_w + base_v))
                _name_ud_free(w, "TB(J)", "TBT(J)", _ranges(base_w))
    if abbreviated:
        for lk in links:
            _link_kinematics(w, lk, cos, sin, off, abbreviated)
        _chain_invariants(w, links, body)
        _chain_equations(w, links, base_w, base_v, nu)
    else:
        turning = _explicit_links(w, links, base_w, cos, sin, off, body)
        _chain_invariants(w, links, body, base_measure=True)
        _explicit_equations(w, links, turning, base_w, base_v, nu)
    w.depth = 0
    w(f"END {c.name};")
    return w.text()


def _chain_initial(c: Chain, off: int) -> dict:
    """The standard initial state: the configuration's, or every joint angle
    and rate a different small number (a 3-D motion), and B turning."""
    if c.initial is not None:
        return dict(c.initial)
    out = {f"Q({k})": Fraction((-1) ** k * (k % 4 + 1), 10) for k in range(1, c.joints + 1)}
    out |= {f"U({k + off})": Fraction((-1) ** (k // 2) * (k % 3 + 1), 4)
            for k in range(1, c.joints + 1)}
    if c.base == "body":
        out |= {"U(1)": Fraction(1, 10), "U(3)": Fraction(-1, 20), "EPS(4)": 1}
    return out


def _joint(lk: _Link, cos, sin, off: int) -> tuple[list[list[tuple]], str]:
    """The direction cosines (axis A of the body link j hangs from).(axis B
    of link j) of its joint, as monomials (see :func:`_rotation`), and the
    words for how the joint turns."""
    link = lk.link
    qs = [s - off for s in lk.own]
    mat = _rotation(link.axes[0], cos(qs[0]), sin(qs[0]))
    if link.dof == 2:
        mat = _product(mat, _rotation(link.axes[1], cos(qs[1]), sin(qs[1])))
    parent = f"link {lk.j - 1}" if lk.j > 1 else "the base"
    how = (f"about axis {link.axes[0]} of {parent} by Q({qs[0]})" if link.dof == 1 else
           f"about axis {link.axes[0]} of {parent} by Q({qs[0]}), then about its own axis "
           f"{link.axes[1]} by Q({qs[1]})")
    return mat, how


def _link_kinematics(w: _Writer, lk: _Link, cos, sin, off: int, abbreviated: bool) -> None:
    """Link j: the direction cosines of its joint (Eqs. 1, 2), its angular
    velocity (Eq. 4), the velocity of its joint point and of its mass centre
    (Eqs. 11, 12), their time derivatives (Eqs. 7, 13, 14) and its inertia
    torque (Eq. 20); in the abbreviated form each quantity is named as it is
    computed, with a DIFF rule that gives its time derivative."""
    j, p, link = lk.j, lk.j - 1, lk.link
    mat, how = _joint(lk, cos, sin, off)
    parent = f"link {p}" if p else "the base"
    w.comment(f"****** LINK {j} ******  its joint turns {how}; direction cosines CJ({j},A,B) "
              f"= (axis A of {parent}).(axis B of link {j})")
    w("LET(" + _items([f"CJ({j},{a + 1},{b + 1}) = {_monomial(mat[a][b])}"
                       for a in range(3) for b in range(3)], 3) + ");")
    if abbreviated:
        named = [f"CJ({j},{a + 1},{b + 1})" for a in range(3) for b in range(3)
                 if len(mat[a][b][1]) == 2]
        if named:
            w("LET(" + _items([f"DIFF({x}) = CHAIN(DERIV({x},T))" for x in named], 2) + ");")
            _name(w, named)
    # the angular velocity of link j relative to its parent, in link j's basis
    rel = [f"U({lk.own[0]})*CJ({j},{link.axes[0]},{b})" for b in (1, 2, 3)]
    if link.dof == 2:
        rel[link.axes[1] - 1] += f"+U({lk.own[1]})"
    w("LET(" + _items([f"WR({b}) = {r}" for b, r in enumerate(rel, 1)], 3) + ");")
    w.comment(f"the angular velocity W({j},J) of link {j} and the velocity VO({j},J) of its "
              f"joint point (the point of {parent} at LV({p})), in link {j}'s basis")
    with w.do("J", 1, 3):
        w(f"LET(VJ(J) = VO({p},J)+{_cross(_ref('W', p), _ref('LV', p))});")
    with w.do("J", 1, 3):
        w(f"LET(W({j},J) = CJ({j},1,J)*W({p},1)+CJ({j},2,J)*W({p},2)+CJ({j},3,J)*W({p},3)"
          "+WR(J);\n"
          f"    VO({j},J) = CJ({j},1,J)*VJ(1)+CJ({j},2,J)*VJ(2)+CJ({j},3,J)*VJ(3));")
        if abbreviated:
            _name_rate(w, f"W({j},J)", f"WT({j},J)", f"WP({j},J,S)", lk.w, lk.own)
            if lk.vo:
                _name_rate(w, f"VO({j},J)", f"VOT({j},J)", f"VOP({j},J,S)", lk.vo, [])
    w(f"LET(LV({j},1) = 0; LV({j},2) = 0; LV({j},3) = L({j});\n"
      f"    PC({j},1) = 0; PC({j},2) = 0; PC({j},3) = LC({j}));")
    w.comment(f"the velocity of the mass centre, and the accelerations (measure numbers in "
              f"link {j}'s basis, which turns with W({j}))")
    with w.do("J", 1, 3):
        w(f"LET(VC({j},J) = VO({j},J)+{_cross(_ref('W', j), _ref('PC', j))});")
    with w.do("J", 1, 3):
        w(f"LET(AC({j},J) = DERIV(VC({j},J),T)+{_cross(_ref('W', j), _ref('VC', j))};\n"
          f"    AL({j},J) = DERIV(W({j},J),T));")
        if abbreviated:
            w.comment("the partial velocities of the mass centre (the coefficients of the UD's "
                      "in its acceleration), those carried over from inboard named; the "
                      "acceleration without its UD terms")
            inboard = [s for s in lk.vc if s not in lk.own and s in lk.w]
            _split_ud(w, f"AC({j},J)", f"ACT({j},J)", _ranges(lk.vc),
                      lambda k: f"VCP({j},J,{k})")
            for a, b in _ranges(inboard):
                with _maybe_do(w, "S", a, b) as k:
                    _name(w, [f"VCP({j},J,{k})"])
            w(f"LET(AC({j},J) = ACT({j},J));")
            for a, b in _ranges(lk.vc):
                with _maybe_do(w, "S", a, b) as k:
                    w(f"LET(AC({j},J) = AC({j},J)+VCP({j},J,{k})*UD({k}));")
    w.comment(f"the inertia torque of link {j} (principal axes: Appendix A's TB)")
    with w.do("J", 1, 3):
        w(f"LET(TS({j},J) = W({j},P1(J))*W({j},P2(J))*(IL({j},P1(J))-IL({j},P2(J)))"
          f"-AL({j},J)*IL({j},J));")
        if abbreviated:
            _name_ud_free(w, f"TS({j},J)", f"TST({j},J)", _ranges(lk.w))


def _mutual(k: int, j, a, b) -> str:
    """The name of (axis a of link k).(axis b of link j), link 0 the base:
    ``C0(j,a,b)`` for k = 0, else ``R(k,j,a,b)``."""
    return f"C0({j},{a},{b})" if k == 0 else f"R({k},{j},{a},{b})"


def _axes_of_speeds(links: list[_Link], base_w: list) -> dict:
    """Each speed that turns a body: ``{speed: (joint, link, axis)}``, the
    speed turning every link from ``joint`` on (0: B's own) about ``axis`` of
    ``link`` (0: the base)."""
    out = {s: (0, 0, s) for s in base_w}
    for lk in links:
        out[lk.own[0]] = (lk.j, lk.j - 1, lk.link.axes[0])
        if lk.link.dof == 2:
            out[lk.own[1]] = (lk.j, lk.j, lk.link.axes[1])
    return out


def _explicit_links(w: _Writer, links: list[_Link], base_w: list, cos, sin, off: int,
                    body: bool) -> dict:
    """The explicit form's kinematics (see :func:`_chain`): the mutual
    direction cosines of every pair of links, DEFINEd from the coordinates
    with DIFF rules for their rates; each link's angular velocity W, angular
    acceleration AL, inertia torque TS and the acceleration EA of its axis 3
    in its own basis; the parameter groups G(K,J) (and on a body S(K), MT);
    the positions PO, PB and velocities VC of the outputs in the base's
    basis.  Returns :func:`_axes_of_speeds`."""
    n = len(links)
    turning = _axes_of_speeds(links, base_w)
    w.comment("****** DIRECTION COSINES ******  R(K,J,A,B) = (axis A of link K).(axis B of "
              "link J) for K < J, link 0 the base, R(0,J,A,B) written C0(J,A,B); R(J,J) the "
              "identity.  R(K,J) = R(K,J-1) times the direction cosines of joint J: DEFINEd "
              "from the coordinates, but the entries the joints make 0, 1 or an entry of "
              "R(K,J-1).  Their rates: d/dt R(K,J,A,B) = (axis A of K).(WKJ x axis B of J), "
              "WKJ = W(J) - W(K) the angular velocity of J relative to K, the sum of the rates "
              "of the joints K+1 .. J times their axes, all in J's basis")
    with w.do("A", 1, 3):
        with w.do("B", 1, 3):
            w("LET(C0(0,A,B) = 0);")
            with w.do("J", 1, n):
                w("LET(R(J,J,A,B) = 0);")
        w("LET(C0(0,A,A) = 1);")
        with w.do("J", 1, n):
            w("LET(R(J,J,A,A) = 1);")
    atoms: dict = {}
    known: dict = {}  # (k, j) -> [[(sign, None) a number, or (sign, name) an atom times sign]]
    for lk in links:
        j = lk.j
        mat, how = _joint(lk, cos, sin, off)
        w.comment(f"****** LINK {j} ******  its joint turns {how}; the direction cosines "
                  f"of link {j} with the base and the links above it")
        for k in range(j - 1, -1, -1):
            prev = known.get((k, j - 1)) or [[(int(a == b), None) for b in range(3)]
                                             for a in range(3)]
            known[k, j], atoms[k, j] = _mutual_entries(w, k, j, prev, mat)
    w.comment("the rates of the direction cosines: WR(C) is WKJ in J's basis, the rate U(S) "
              "of each joint from K+1 to J times its axis (a row of R(.,J))")
    for (k, j), entries in atoms.items():
        if not entries:
            continue
        speeds = [s for s, (joint, _, _) in turning.items() if k < joint <= j]
        with w.do("C", 1, 3):
            w("LET(WR(C) = "
              + "+".join(f"U({s})*{_axis_in(turning[s], j, 'C')}" for s in speeds) + ");")
        w("LET(" + _items([f"DIFF({_mutual(k, j, a, b)}) = CHAIN(EXPAND("
                           f"{_mutual(k, j, a, b % 3 + 1)}*WR({(b + 1) % 3 + 1})"
                           f"-{_mutual(k, j, a, (b + 1) % 3 + 1)}*WR({b % 3 + 1})))"
                           for a, b in entries], 1) + ");")
    w.comment("R(J,K,A,B) = R(K,J,B,A) for K < J, so that R(K,J) turns measure numbers of J "
              "into those of K whichever comes first")
    for j in range(2, n + 1):
        with w.do("K", 1, j - 1), w.do("A", 1, 3), w.do("B", 1, 3):
            w(f"LET(R({j},K,A,B) = R(K,{j},B,A));")
    for lk in links:
        j = lk.j
        w.comment(f"link {j}'s angular velocity W({j},C), angular acceleration AL({j},C) and "
                  f"inertia torque TS({j},C) (Appendix A's TB) in its own basis, and the "
                  f"acceleration EA({j},C) of its axis 3 in N: AL x c3 + W x (W x c3)")
        speeds = [s for s, (joint, _, _) in turning.items() if joint <= j]
        with w.do("C", 1, 3):
            w(f"LET(W({j},C) = EXPAND("
              + "+".join(f"U({s})*{_axis_in(turning[s], j, 'C')}" for s in speeds) + "));")
        with w.do("C", 1, 3):
            w(f"LET(AL({j},C) = EXPAND(DERIV(W({j},C),T));\n"
              f"    TS({j},C) = W({j},P1(C))*W({j},P2(C))*(IL({j},P1(C))-IL({j},P2(C)))"
              f"-AL({j},C)*IL({j},C));")
        w(f"LET(EA({j},1) = AL({j},2)+W({j},1)*W({j},3); EA({j},2) = -AL({j},1)"
          f"+W({j},2)*W({j},3);\n    EA({j},3) = -W({j},1)**2-W({j},2)**2);")
    if body:
        w.comment("the velocity VA(A) and the acceleration AP(A) of B's point PA, where link 1 "
                  "hangs, in b")
        with w.do("A", 1, 3):
            w(f"LET(VA(A) = VB(A)+{_cross(_ref('OB'), _ref('PA'), 'A')});")
        with w.do("A", 1, 3):
            w(f"LET(AP(A) = EXPAND(DERIV(VA(A),T)+{_cross(_ref('OB'), _ref('VA'), 'A')}));")
    _groups_of_masses(w, links, body)
    w.comment("for the outputs: the positions PO(J,A) of the joints and PB(J,A) of the mass "
              "centres from " + ("B*" if body else "O") + ", and the velocities VC(J,A) of "
              "the mass centres, in the base's basis")
    with w.do("A", 1, 3):
        w("LET(PO(1,A) = " + ("PA(A)" if body else "0") + ");")
    for lk in links:
        j = lk.j
        with w.do("A", 1, 3):
            if j > 1:
                w(f"LET(PO({j},A) = PO({j - 1},A)+L({j - 1})*C0({j - 1},A,3));")
            w(f"LET(PB({j},A) = PO({j},A)+LC({j})*C0({j},A,3));")
        with w.do("A", 1, 3):
            w(f"LET(VC({j},A) = EXPAND({'VB(A)+' * body}DERIV(PB({j},A),T)"
              + (f"+{_cross(_ref('OB'), _ref('PB', j), 'A')}" if body else "") + "));")
    return turning


def _mutual_entries(w: _Writer, k: int, j: int, prev, mat) -> tuple[list, list]:
    """The LETs and DEFINEs of R(k,j) = R(k,j-1) times the joint's direction
    cosines ``mat`` (``prev``: what the program knows of R(k,j-1)); returns
    what it knows of R(k,j) and the entries that are atoms."""
    out, lets, defines, atoms = [], [], [], []
    for a in range(3):
        row = []
        for b in range(3):
            x = _mutual(k, j, a + 1, b + 1)
            terms = []  # R(k,j,a,b) = sum of R(k,j-1,a,c)*CJ(c,b): (sign, factors)
            kept = None  # the entry of R(k,j-1) it is, when it is one
            for c in range(3):
                (value, name), (sign, factors) = prev[a][c], mat[c][b]
                if value and sign:
                    terms.append((value * sign, (() if name is None else (name,)) + factors))
                    kept = name if name is not None and not factors else None
            if not terms or (len(terms) == 1 and not terms[0][1]):
                row.append((terms[0][0] if terms else 0, None))
                lets.append(f"{x} = {row[-1][0]}")
            elif len(terms) == 1 and kept is not None:
                row.append((terms[0][0], kept))
                lets.append(f"{x} = {'-' * (terms[0][0] < 0)}{kept}")
            else:
                row.append((1, x))
                atoms.append((a + 1, b + 1))
                defines.append(f"{x} = " + "".join(f"{'+-'[sign < 0]}{'*'.join(f)}"
                                                   for sign, f in terms).lstrip("+"))
        out.append(row)
    if lets:
        w("LET(" + _items(lets, 3) + ");")
    if defines:
        w("DEFINE(" + _items(defines, 1) + ");")
    return out, atoms


def _axis_in(turning: tuple, j: int, c) -> str:
    """Component ``c`` in link j's basis of the axis of a speed ``turning``
    (``(joint, link, axis)``, the link j or one above it)."""
    _, k, a = turning
    return _mutual(k, j, a, c)


def _groups_of_masses(w: _Writer, links: list[_Link], body: bool) -> None:
    """G(K,J) = sum over the links Q >= max(K, J) of M(Q)*D(Q,K)*D(Q,J),
    D(Q,K) the distance along link K's axis 3 that link Q's mass centre is
    carried: L(K) for K < Q, LC(Q) for K = Q (so the mass centre of Q is at
    sum D(Q,K) c3(K) from the base's point); on a body also S(K) = sum over Q
    >= K of M(Q)*D(Q,K) and MT = sum M(Q).  DEFINEd from the parameters."""
    n = len(links)

    def d(q, k):
        return f"L({k})" if k < q else f"LC({q})"

    w.comment("the links' masses grouped: G(K,J) = sum over the links Q >= K, J of "
              "M(Q)*D(Q,K)*D(Q,J), D(Q,K) how far link Q's mass centre is carried along axis "
              "3 of link K (L(K) for K < Q, LC(Q) for K = Q)"
              + ("; S(K) = sum over Q >= K of M(Q)*D(Q,K), MT the links' mass" if body else "")
              + ": the acceleration of Q's mass centre is the sum of D(Q,K) EA(K)"
              + (" and that of B's point PA" if body else ""))
    w("DEFINE(" + _items([f"G({k},{j}) = " + "+".join(f"M({q})*{d(q, k)}*{d(q, j)}"
                                                      for q in range(j, n + 1))
                          for k in range(1, n + 1) for j in range(k, n + 1)], 1) + ");")
    if body:
        w("DEFINE(" + _items([f"S({k}) = " + "+".join(f"M({q})*{d(q, k)}"
                                                      for q in range(k, n + 1))
                              for k in range(1, n + 1)], 1)
          + ";\n    MT = " + "+".join(f"M({q})" for q in range(1, n + 1)) + ");")
    for j in range(2, n + 1):
        with w.do("K", 1, j - 1):
            w(f"LET(G({j},K) = G(K,{j}));")


def _name_rate(w: _Writer, x: str, free: str, partial: str, speeds, own) -> None:
    """Name ``x`` (an element whose last subscript is the loop's J) and give
    it the DIFF rule of its time derivative, written as ``free`` (the part
    without UD's, named) plus ``partial`` (S the speed: the partial velocities,
    the coefficients of the UD's; named but for the ``own`` speeds) times
    UD(S)."""
    def element(k):
        return partial.replace("S)", f"{k})")

    _split_ud(w, f"DERIV({x},T)", free, _ranges(speeds), element)
    for a, b in _ranges([s for s in speeds if s not in own]):
        with _maybe_do(w, "S", a, b) as k:
            _name(w, [element(k)])
    w(f"LET(VT = {free});")
    for a, b in _ranges(speeds):
        with _maybe_do(w, "S", a, b) as k:
            w(f"LET(VT = VT+{element(k)}*UD({k}));")
    w(f"LET(DIFF({x}) = CHAIN(VT));")
    _name(w, [x])


def _chain_invariants(w: _Writer, links: list[_Link], body: bool,
                      base_measure: bool = False) -> None:
    """KE, and H about the system's mass centre (a free base) or about O (a
    fixed one), in the base's basis, from named quantities (in both forms:
    they serve the outputs only): the direction cosines C0(J,A,B) = (axis A
    of the base).(axis B of link J), the positions PO(J,A) of the joint
    points and PB(J,A) of the mass centres from B* (or O), the velocities
    VB0(J,A) of the mass centres and the angular momenta HL(J,A) of the links
    about them, all in the base's basis.  ``base_measure``: the program has
    C0, PO and PB already, and VC(J,A) is in the base's basis (the explicit
    form)."""
    n = len(links)
    w.comment("****** KINETIC ENERGY AND ANGULAR MOMENTUM ******  K = sum (M VC.VC + W.IL.W)/2 "
              + ("+ (MB VB.VB + BETA OB**2)/2; H about the mass centre C* (MT the total mass): "
                 "IB.OB + sum (C0 IL W + M PB x VB0) - (MP x MV)/MT, MP and MV the sums of the "
                 "masses times positions and velocities" if body else
                 "; H about O: sum (C0 IL W + M PB x VB0)")
              + ", in the base's basis; C0(J,A,B) = (axis A of the base).(axis B of link J)")
    w("LET(KE = 0);")
    if not base_measure:
        with w.do("A", 1, 3):
            w("LET(PO(1,A) = LV(0,A));")
            with w.do("B", 1, 3):
                w("LET(C0(0,A,B) = 0);")
            w("LET(C0(0,A,A) = 1);")
    if body:
        with w.do("J", 1, 3):
            w("LET(KE = KE+MB*VB(J)**2+BETA(J)*OB(J)**2);")
    for lk in links:
        j = lk.j
        if base_measure:
            with w.do("A", 1, 3):
                w(f"LET(VB0({j},A) = VC({j},A);\n    {_momentum(j)});")
                _name(w, [f"PB({j},A)", f"VB0({j},A)", f"HL({j},A)"])
        else:
            _link_frame(w, j)
        w(f"LET(KL({j}) = 0);")
        with w.do("J", 1, 3):
            w(f"LET(KL({j}) = KL({j})+M({j})*VC({j},J)**2+IL({j},J)*W({j},J)**2);")
    w("LET(KE = (" + _sum(["KE"] + [f"KL({lk.j})" for lk in links], 8) + ")/2);")
    js = range(1, n + 1)
    if body:
        with w.do("J", 1, 3):
            w("LET(MP(J) = " + _sum([f"M({j})*PB({j},J)" for j in js], 4) + ";\n"
              "    MV(J) = " + _sum(["MB*VB(J)"] + [f"M({j})*VB0({j},J)" for j in js], 4)
              + ");")
    with w.do("J", 1, 3):
        terms = [f"HL({j},J)+M({j})*({_cross(_ref('PB', j), _ref('VB0', j))})" for j in js]
        w("LET(H(J) = " + _sum((["BETA(J)*OB(J)"] if body else []) + terms, 1)
          + (f"\n    -({_cross(_ref('MP'), _ref('MV'))})/(MB"
             + "".join(f"+M({j})" for j in js) + ")" if body else "") + ");")
    w("PUNCH_F(KE);")
    with w.do("J", 1, 3):
        w("PUNCH_F(H(J));")



def _momentum(j: int) -> str:
    """The angular momentum of link j about its mass centre, in the base's
    basis: ``HL(j,A) = ...`` (in a loop over A)."""
    return (f"HL({j},A) = C0({j},A,1)*IL({j},1)*W({j},1)+C0({j},A,2)*IL({j},2)*W({j},2)"
            f"+C0({j},A,3)*IL({j},3)*W({j},3)")


def _link_frame(w: _Writer, j: int) -> None:
    """The abbreviated form's C0(j,A,B) from link j's joint cosines CJ, the
    positions PO(j,A) of its joint and PB(j,A) of its mass centre, VB0(j,A)
    from VC(j) in link j's basis, and HL(j,A), named."""
    with w.do("A", 1, 3):
        if j > 1:
            w(f"LET(PO({j},A) = PO({j - 1},A)+C0({j - 1},A,3)*L({j - 1}));")
        with w.do("B", 1, 3):
            w(f"LET(C0({j},A,B) = C0({j - 1},A,1)*CJ({j},1,B)+C0({j - 1},A,2)*CJ({j},2,B)"
              f"+C0({j - 1},A,3)*CJ({j},3,B));")
            _name(w, [f"C0({j},A,B)"])
        if j > 1:
            _name(w, [f"PO({j},A)"])
    with w.do("A", 1, 3):
        w(f"LET(PB({j},A) = PO({j},A)+C0({j},A,3)*LC({j});\n"
          f"    VB0({j},A) = C0({j},A,1)*VC({j},1)+C0({j},A,2)*VC({j},2)"
          f"+C0({j},A,3)*VC({j},3);\n"
          f"    {_momentum(j)});")
        _name(w, [f"PB({j},A)", f"VB0({j},A)", f"HL({j},A)"])


def _chain_equations(w: _Writer, links, base_w, base_v, nu: int) -> None:
    """E(r) of the abbreviated form, with Y(r) summed from the accelerations
    and inertia torques without their UD terms."""
    _equations_comment(w)
    base = base_w + base_v
    for r in range(1, nu + 1):
        movers = _movers(w, links, r, base)
        w(f"LET(E({r}) = 0; Y({r}) = 0);")
        if r in base:
            with w.do("K", 1, 3):
                w(_add(f"E({r})", f"Y({r})", lambda free, r=r: (
                    f"+(F(K)-MB*{'ABT' if free else 'AB'}(K))*DERIV(VB(K),U({r}))"
                    f"+(T(K)+{'TBT' if free else 'TB'}(K))*DERIV(OB(K),U({r}))")))
        angular = r not in base_v

        def term(free, r=r, angular=angular):
            return (f"-M(JL)*{'ACT' if free else 'AC'}(JL,K)*VCP(JL,K,{r})"
                    + f"+{'TST' if free else 'TS'}(JL,K)*WP(JL,K,{r})" * angular)
        with w.do("JL", movers[0].j, len(links)):
            w("LET(EL(JL) = 0; YL(JL) = 0);")
            with w.do("K", 1, 3):
                w(_add("EL(JL)", "YL(JL)", term))
        w(f"LET(E({r}) = " + _sum([f"E({r})"] + [f"EL({lk.j})" for lk in movers], 8)
          + f";\n    Y({r}) = " + _sum([f"Y({r})"] + [f"YL({lk.j})" for lk in movers], 8)
          + ");")
        _split_e(w, r, movers, "built")


def _movers(w: _Writer, links, r: int, base) -> list:
    """The links that U(r) moves (``base``: the base's speeds), said in a
    comment above E(r)."""
    movers = [lk for lk in links if r in lk.vc]
    first, n = movers[0].j, len(links)
    w.comment(f"U({r}) moves " + ("B, " if r in base else "")
              + (f"links {first} to {n}" if first < n else f"link {n}"))
    return movers


def _split_e(w: _Writer, r: int, movers, how: str) -> None:
    """X(r,S) and Y(r) read off one split of E(r) (see :func:`_y` for ``how``):
    COEFF_LIST splits E(r) as it expands it, so XE(r) is never built."""
    columns = _ranges(sorted({s for lk in movers for s in lk.vc}))
    _coefficients(w, f"E({r})", columns, lambda s, c: _entry(w, r, s, c))
    _y(w, r, columns, how, f"E({r})")


def _explicit_equations(w: _Writer, links, turning: dict, base_w, base_v, nu: int) -> None:
    """E(r) of the explicit form (see :func:`_chain`), split into X and Y."""
    _equations_comment(w)
    w.comment("the generalized inertia force of link J for a speed U(S) that turns it: "
              "TS(J).WP(J), WP(J,C) = DERIV(W(J,C),U(S)) its partial angular velocity, and "
              "minus M(J) times its mass centre's acceleration dotted with its partial "
              "velocity; the latter summed over the links with the masses grouped: sum over K "
              "and J of G(K,J) EA(K).PV(J), PV(J) = WP(J) x c3 the partial velocity of axis 3 "
              "of link J (the coefficient of U(S) in its velocity W(J) x c3), in J's basis"
              + (", and with S(K), MT the terms of the acceleration AP and partial velocity "
                 "of B's point PA" if base_w else ""))
    base = base_w + base_v
    n = len(links)
    for r in range(1, nu + 1):
        movers = _movers(w, links, r, base)
        w(f"LET(E({r}) = 0);")
        if r in base:
            with w.do("K", 1, 3):
                w(f"LET(E({r}) = E({r})+(F(K)-MB*AB(K))*DERIV(VB(K),U({r}))"
                  f"+(T(K)+TB(K))*DERIV(OB(K),U({r})));")
            with w.do("A", 1, 3):
                w(f"LET(VP(A) = DERIV(VA(A),U({r})));")
            w(f"LET(E({r}) = E({r})-MT*(AP(1)*VP(1)+AP(2)*VP(2)+AP(3)*VP(3)));")
            with w.do("K", 1, n), w.do("A", 1, 3), w.do("B", 1, 3):
                w(f"LET(E({r}) = E({r})-S(K)*EA(K,A)*C0(K,B,A)*VP(B));")
        if r in turning:
            lo = max(turning[r][0], 1)
            with w.do("J", lo, n):
                with w.do("C", 1, 3):
                    w(f"LET(WP(J,C) = DERIV(W(J,C),U({r})));")
                w(f"LET(E({r}) = E({r})+TS(J,1)*WP(J,1)+TS(J,2)*WP(J,2)+TS(J,3)*WP(J,3);\n"
                  "    PV(J,1) = WP(J,2); PV(J,2) = -WP(J,1));")
            with w.do("K", 1, n), w.do("J", lo, n), w.do("A", 1, 3), w.do("B", 1, 2):
                w(f"LET(E({r}) = E({r})-G(K,J)*EA(K,A)*R(K,J,A,B)*PV(J,B));")
            if base_w:
                with w.do("J", lo, n), w.do("A", 1, 3), w.do("B", 1, 2):
                    w(f"LET(E({r}) = E({r})-S(J)*AP(A)*C0(J,A,B)*PV(J,B));")
        _split_e(w, r, movers, "coeff")


# -- configurations ------------------------------------------------------------------------------
#: The paper's spacecraft (Appendix A): one rotor about b1, its mass centre off
#: the axis, three principal moments; the rotor spins at 1 rad/s relative to B.
PAPER_ROTOR = Rotor(axis=(1, 0, 0), reference=(0, 1, 0), point=(3, 4, 5), mass=10,
                    inertia=(50, 45, 10), offset=(-0.1, -0.2, -3.5))
PAPER = Gyrostat(rotors=(PAPER_ROTOR,), name="ROTOR1", initial={4: 1})


def _unit_vectors(limit: int = 12) -> list[tuple]:
    """Rational unit vectors (a, b, c)/d (a**2 + b**2 + c**2 = d**2, d below
    ``limit``) in every order and sign of the components, one of each pair
    v, -v: the axes of the gyrostat family, b3, b2, b1 first."""
    seen: list = []
    for d in range(1, limit):
        for a in range(d + 1):
            for b in range(a, d + 1):
                c2 = d * d - a * a - b * b
                c = math.isqrt(max(c2, 0))
                if c2 < 0 or c * c != c2 or c < b or math.gcd(a, b, c, d) != 1:
                    continue
                for perm in sorted({(a, b, c), (b, c, a), (c, a, b), (a, c, b), (b, a, c),
                                    (c, b, a)}):
                    for signs in ((1, 1, 1), (1, -1, 1), (1, 1, -1), (-1, 1, 1)):
                        v = tuple(Fraction(s * x, d) for s, x in zip(signs, perm, strict=True))
                        if v not in seen and tuple(-x for x in v) not in seen:
                            seen.append(v)
    return seen


def gyrostat_family(n: int, parameters: bool = False) -> Gyrostat:
    """The gyrostat of the scale benchmark: B with ``n`` balanced axisymmetric
    rotors, their axes rational unit vectors (b3, b2, b1 first), their hinge
    points, masses and moments all different (parameters with standard
    values); ``parameters``: the axes as PARAMETERs too."""
    axes = _unit_vectors()
    if n > len(axes):
        raise KaneError(f"the gyrostat family has at most {len(axes)} rotors")
    rotors = tuple(Rotor(axis=axes[i], parameters=parameters,
                         point=(Fraction(i % 5, 4) - 1, Fraction(i % 3, 2) - 1,
                                Fraction(i % 7, 6) - Fraction(1, 2)),
                         mass=2 + Fraction(i % 4, 2),
                         inertia=(Fraction(1, 5) + Fraction(i % 3, 10), Fraction(1, 10)))
                   for i in range(n))
    initial = {1: Fraction(1, 10), 2: Fraction(1, 20)} | {3 + i: 1 + i % 3
                                                        for i in range(1, n + 1)}
    return Gyrostat(rotors=rotors, name="GYROSTAT", initial=initial)


def universal_chain(n: int, base: str = "fixed") -> Chain:
    """The chain of the scale benchmark: ``n`` rods on universal joints
    (about axis 1 of the body above, then axis 2 of the rod), hanging from a
    fixed point (or from B), each rod a little different."""
    links = tuple(Link(joint="universal", axes=(1, 2), length=1 + Fraction(j % 3, 4),
                       mass=1 + Fraction(j % 2, 2),
                       inertia=(Fraction(1, 10) + Fraction(j % 3, 20), Fraction(1, 12),
                                Fraction(1, 50)))
                  for j in range(n))
    return Chain(links=links, base=base, name="CHAIN")


def boom(n: int) -> Chain:
    """A boom of ``n`` links on a spacecraft B: revolute joints, their axes
    turning between b2 and b1 from link to link (a folding boom)."""
    links = tuple(Link(joint="revolute", axes=(2 if j % 2 == 0 else 1,), length=2, mass=5,
                       inertia=(Fraction(5, 3), Fraction(5, 3), Fraction(1, 10)))
                  for j in range(n))
    return Chain(links=links, base="body", attach=(0, 0, 1), base_mass=500,
                 base_inertia=(110, 100, 90), name=f"BOOM{n}")


def dual_spin() -> Gyrostat:
    """A dual-spin spacecraft: a slowly turning platform B and a large
    balanced rotor spinning fast about b3 through B*."""
    rotor = Rotor(axis=(0, 0, 1), point=(0, 0, 0), mass=100, inertia=(40, 25))
    return Gyrostat(rotors=(rotor,), mass=400, inertia=(150, 140, 60), name="DUALSPIN",
                    initial={1: Fraction(1, 100), 2: Fraction(-1, 50), 3: Fraction(1, 20),
                             4: 10}, t_end=100)


def reaction_wheels() -> Gyrostat:
    """Three orthogonal reaction wheels, along b1, b2 and b3, each at its
    own point of B, spinning at different rates."""
    wheels = tuple(Rotor(axis=axis, point=point, mass=5, inertia=(Fraction(1, 20), Fraction(1, 40)))
                   for axis, point in (((1, 0, 0), (Fraction(1, 2), 0, 0)),
                                       ((0, 1, 0), (0, Fraction(1, 2), 0)),
                                       ((0, 0, 1), (0, 0, Fraction(1, 2)))))
    return Gyrostat(rotors=wheels, mass=300, inertia=(60, 50, 40), name="WHEELS3",
                    initial={1: Fraction(1, 20), 3: Fraction(-1, 10), 4: 30, 5: -20, 6: 10},
                    t_end=100)


#: The configurations of the library of decks, by name: each a system for
#: :func:`program`.
LIBRARY: dict = {
    "paper_rotor": PAPER,
    "dual_spin": dual_spin(),
    "reaction_wheels": reaction_wheels(),
    "boom2": boom(2),
    "boom5": boom(5),
}
