"""Property tests of symbolic results without a computer algebra system.

Two tools for people who test what formac (or their own code on top of it)
computes:

* `hypothesis <https://hypothesis.readthedocs.io>`_ strategies that generate
  canonical terms: exact numbers, names and subscripted names, implicit
  functions and their derivative kernels, references to every elementary
  function of :data:`formac.core.functions.FUNCTIONS` (with as many arguments
  as each takes), polynomials, rational
  functions, symbolic and fractional powers, and :func:`terms`, which mixes
  them all;
* :func:`assert_equal_terms`, which checks that two terms are the same
  function of their names by evaluating both at random rational points:
  exactly when both values are exact, and in floats, with a stated
  tolerance, where functions or irrational powers force floats.

This module is for tests only: it imports hypothesis, which ``import formac``
never does.

>>> from formac import deriv, parse, sym
>>> assert_equal_terms(deriv(parse("SIN(X)**2"), sym("X")), "2*SIN(X)*COS(X)")
>>> assert_equal_terms(parse("(A+B)**2"), "A**2+B**2")  # doctest: +ELLIPSIS
Traceback (most recent call last):
    ...
formac.testing.TermsDiffer: the terms differ at A = ..., B = ...:
  a = (A+B)**2
    = ...
  b = A**2+B**2
    = ...
  (exact values)

Every strategy builds its terms with formac's own canonicalising
constructors (``add``, ``mul``, ``power``, ``fn``, ``impl``), so what they
generate is what the kernel itself would build; a construction that the
kernel refuses (``0**-1``, a float overflow) falls back to a simpler operand
instead of failing the draw.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from fractions import Fraction

from hypothesis import strategies as st

from formac.core import canon
from formac.core.canon import add_seq, fn, impl, mul, neg, num, power, sym
from formac.core.functions import FUNCTIONS
from formac.core.graph import postorder
from formac.core.term import FN, IMPL, NUM, SYM, Term
from formac.errors import FormacError, FormacEvalError
from formac.ops.evaluate import evaluate

__all__ = [
    "FUNCTION_NAMES",
    "OPERATIONS",
    "NoPointInDomain",
    "TermsDiffer",
    "assert_equal_terms",
    "elementary_functions",
    "implicit_functions",
    "kernels",
    "kernels_in",
    "names",
    "numbers",
    "polynomials",
    "powers",
    "rational_functions",
    "terms",
]

#: Every elementary function the kernel knows, in alphabetical order.
FUNCTION_NAMES = tuple(sorted(FUNCTIONS))


# ---- the leaves ------------------------------------------------------------------------


def numbers(*, bound: int = 4, max_denominator: int = 6, fractions: bool = True,
            floats: bool = False):
    """Numbers as terms (NUM): integers in ``[-bound, bound]``, fractions with
    denominators up to ``max_denominator`` (``fractions=True``), and, with
    ``floats=True``, finite floats in ``[-bound, bound]`` (a float NUM, such
    as ``0.5``, stays a float: it never equals the exact ``1/2``)."""
    parts = [st.integers(-bound, bound)]
    if fractions:
        parts.append(st.fractions(-bound, bound, max_denominator=max_denominator))
    if floats:
        parts.append(st.floats(-bound, bound, allow_nan=False, allow_infinity=False))
    return st.one_of(parts).map(num)


def names(atoms=("A", "B", "C"), arrays=("X",), *, max_subscript: int = 3, max_rank: int = 2):
    """Names (SYM): the ``atoms`` and subscripted names of ``arrays`` such as
    ``X(2)`` or ``X(1,3)`` (one to ``max_rank`` subscripts from 1 to
    ``max_subscript``)."""
    parts = []
    if atoms:
        parts.append(st.sampled_from([sym(a) for a in atoms]))
    if arrays:
        subscripts = st.lists(st.integers(1, max_subscript), min_size=1, max_size=max_rank)
        parts.append(st.builds(lambda n, idx: sym(n, tuple(idx)), st.sampled_from(arrays),
                               subscripts))
    return st.one_of(parts)


def implicit_functions(bases=("Q", "F"), arrays=("U",), arguments=None, *, max_args: int = 2,
                       max_order: int = 2, max_subscript: int = 3):
    """Implicit functions (IMPL) and their derivative kernels: ``Q.(T)``,
    ``Q(1).(T)`` (dQ/dT), ``U(2).(T)`` and ``U(2)(1).(T)`` (a subscripted
    function), ``F(1,0).(A,T)`` (a partial derivative of a function of two
    arguments).

    ``bases`` are plain names and ``arrays`` names used with one subscript;
    each argument is drawn from ``arguments`` (by default the names ``T`` and
    ``A``); each derivative order is from 0 to ``max_order``."""
    if arguments is None:
        arguments = st.sampled_from([sym("T"), sym("T"), sym("A")])
    base_parts = []
    if bases:
        base_parts.append(st.sampled_from([sym(b) for b in bases]))
    if arrays:
        base_parts.append(st.builds(lambda n, i: sym(n, (i,)), st.sampled_from(arrays),
                                    st.integers(1, max_subscript)))

    @st.composite
    def build(draw):
        base = draw(st.one_of(base_parts))
        args = draw(st.lists(arguments, min_size=1, max_size=max_args))
        orders = draw(st.lists(st.integers(0, max_order), min_size=len(args),
                               max_size=len(args)))
        return impl(base, args, orders)

    return build()


def elementary_functions(arguments=None, functions=FUNCTION_NAMES):
    """References to elementary functions (FN), ``SIN(A)``, ``LOG(1+X(2))``,
    ``ATAN2(A, B-1)``: one of ``functions`` (every function of the kernel by
    default) applied to as many arguments as it takes, each drawn from
    ``arguments`` (small polynomials by default).

    The kernel simplifies as it builds: ``SIN(0)`` is 0, ``COS(-A)`` is
    ``COS(A)``, a float argument gives a float and ``SQRT(A)`` is the power
    ``A**(1/2)``, so not every draw is an FN term."""
    if arguments is None:
        arguments = polynomials(depth=1)

    @st.composite
    def build(draw):
        name = draw(st.sampled_from(functions))
        args = [draw(arguments) for _ in range(FUNCTIONS[name].nargs)]
        return _built(lambda: fn(name, *args), args[0])

    return build()


def kernels(atoms=("A", "B", "C"), arrays=("X",)):
    """Kernels, what COEFF, HIGHPOW and DERIV accept as their second argument:
    names, subscripted names, implicit functions and derivative kernels, and
    function references of names."""
    plain = names(atoms, arrays)
    return st.one_of(plain, implicit_functions(),
                     elementary_functions(plain, ("SIN", "COS", "EXP", "LOG")))


# ---- compound terms --------------------------------------------------------------------


def _built(make, fallback: Term) -> Term:
    """``make()``, or ``fallback`` when the kernel refuses to build it
    (a division by zero, an overflow, an exact value too large)."""
    try:
        return make()
    except FormacError:
        return fallback


def _exact_coefficients():
    return st.fractions(-3, 3, max_denominator=4).map(num)


@dataclass(frozen=True)
class _Grammar:
    """What the random trees of :func:`_tree` are made of: the operations
    (drawn with the weight of their repetitions), the range of integer
    exponents, the numbers a term is scaled by, the functions, and the bound
    on the degree of products and integer powers."""

    ops: tuple
    exponents: tuple[int, int]
    scale: object  # a strategy of NUM terms
    max_degree: int
    functions: tuple = ()


_ROOTS = (Fraction(1, 2), Fraction(-1, 2), Fraction(1, 3), Fraction(3, 2), Fraction(-2, 3))
_IMPLICIT_BASES = (sym("F"), sym("Q"), sym("U", (2,)))


@st.composite
def _tree(draw, depth: int, leaves, g: _Grammar) -> tuple:
    """(term, a bound on its degree) of a random tree of ``g.ops`` over ``leaves``."""
    if depth <= 0 or draw(st.integers(0, 6)) == 0:
        t = draw(leaves)
        return t, 0 if t.head is NUM else 1
    op = draw(st.sampled_from(g.ops))
    child = _tree(depth - 1, leaves, g)
    if op == "add":
        parts = [draw(child) for _ in range(draw(st.integers(2, 3)))]
        return add_seq([t for t, _ in parts]), max(d for _, d in parts)
    if op == "mul" or op == "div":
        (a, da), (b, db) = draw(child), draw(child)
        if da + db > g.max_degree:
            return a, da
        return _built(lambda: canon.div(a, b) if op == "div" else mul(a, b), a), da + db
    if op == "pow":
        b, d = draw(child)
        n = draw(st.integers(*g.exponents))
        while n and abs(n) * d > g.max_degree:
            n = int(n / 2)
        return _built(lambda: power(b, num(n)), b), abs(n) * d
    if op == "root":
        b, d = draw(child)
        e = draw(st.sampled_from(_ROOTS))
        return _built(lambda: power(b, num(e)), b), d
    if op == "sympow":
        (b, d), (e, _) = draw(child), draw(child)
        return _built(lambda: power(b, e), b), d
    if op == "fn":
        name = draw(st.sampled_from(g.functions))
        args = [draw(child)[0] for _ in range(FUNCTIONS[name].nargs)]
        return _built(lambda: fn(name, *args), args[0]), 1
    if op == "impl":
        args = [draw(child)[0] for _ in range(draw(st.integers(1, 2)))]
        orders = [draw(st.integers(0, 2)) for _ in args]
        return impl(draw(st.sampled_from(_IMPLICIT_BASES)), args, orders), 1
    t, d = draw(child)
    if op == "neg":
        return neg(t), d
    c = draw(g.scale.filter(lambda c: c.value != 0))  # "scale"
    return _built(lambda: mul(c, t), t), d


def _polynomial_leaves(leaves):
    """The leaves of polynomials: ``leaves`` (by default names), and now and
    then an exact number."""
    leaves = names() if leaves is None else leaves
    return st.one_of(leaves, leaves, leaves, leaves, _exact_coefficients())


_POLYNOMIAL_OPS = ("add", "add", "mul", "pow", "neg", "scale")


def polynomials(leaves=None, *, depth: int = 3, max_degree: int = 6):
    """Polynomials: sums, products, non-negative integer powers, negation and
    exact scaling of ``leaves`` (by default :func:`names`), with exact
    coefficients and a total degree of at most ``max_degree`` (so that
    EXPAND stays small).  The terms are not expanded: ``C*(A+B)**3`` is a
    typical draw."""
    g = _Grammar(_POLYNOMIAL_OPS, (0, 4), _exact_coefficients(), max_degree)
    return _tree(depth, _polynomial_leaves(leaves), g).map(lambda td: td[0])


def rational_functions(leaves=None, *, depth: int = 3, max_degree: int = 6):
    """Rational functions: :func:`polynomials` with quotients and negative
    integer powers as well (``A/(B+1)``, ``(A-B)**-2``)."""
    g = _Grammar((*_POLYNOMIAL_OPS, "div"), (-3, 4), _exact_coefficients(), max_degree)
    return _tree(depth, _polynomial_leaves(leaves), g).map(lambda td: td[0])


def powers(bases=None, exponents=None):
    """Powers that are not integer powers of a kernel: a symbolic exponent
    (``A**N``, ``(A+B)**(N+1)``) or a fractional one (``A**(1/2)``,
    ``(A+B)**(-2/3)``, ``2**(1/2)``, ``(A*B)**(1/3)``).

    ``bases`` (by default names, sums and products of names, and small
    integers) and ``exponents`` (by default names, small sums and fractions
    ``p/q`` with ``q`` up to 4) are strategies of terms."""
    if bases is None:
        plain = names()
        bases = st.one_of(
            plain,
            st.builds(lambda a, b: a + b, plain, plain),
            st.builds(lambda a, b: a * b, plain, plain),
            st.integers(2, 5).map(num),
        )
    if exponents is None:
        symbolic = names(("N", "M"), ())
        exponents = st.one_of(
            symbolic,
            st.builds(lambda n, k: n + k, symbolic, st.integers(-2, 2)),
            st.fractions(-3, 3, max_denominator=4).filter(
                lambda f: f.denominator != 1).map(num),
        )

    @st.composite
    def build(draw):
        b = draw(bases)
        return _built(lambda: power(b, draw(exponents)), b)

    return build()


#: The operations :func:`terms` builds with: sums, products, quotients,
#: integer powers, fractional powers (roots), symbolic powers, negation,
#: scaling by a number, function references and implicit functions of
#: compound arguments.
OPERATIONS = ("add", "mul", "div", "pow", "root", "sympow", "neg", "scale", "fn", "impl")

# (sums and products drawn twice as often as the rest)
_TERM_OPS = ("add", "add", "mul", "mul", "pow", "neg", "scale", "fn", "impl", "root", "sympow",
             "div")


def terms(*, depth: int = 3, functions=FUNCTION_NAMES, floats: bool = False,
          max_degree: int = 6, leaves=None, operations=OPERATIONS,
          exponents: tuple[int, int] = (-2, 3)):
    """Any term the kernel builds, every head and shape mixed: exact numbers
    (and floats with ``floats=True``), names and subscripted names, implicit
    functions and derivative kernels (also of compound arguments, and of two
    arguments), references to each of ``functions``, sums, products,
    quotients, integer, fractional and symbolic powers.

    ``leaves`` (by default numbers, names and implicit functions) are the
    terms at the bottom; ``depth`` bounds the nesting and ``max_degree``
    the degree of the products and integer powers, whose exponents are
    drawn from the range ``exponents``.  ``operations`` (a
    subset of :data:`OPERATIONS`) are those the trees are built with: a
    property that evaluates at points of its own, where every name and
    implicit function must have a value, leaves out ``"impl"`` (which makes
    new implicit functions); one that differentiates numerically leaves out
    the powers that are singular at 0 (``"root"``, ``"sympow"``, ``"div"``)."""
    unknown = set(operations) - set(OPERATIONS)
    if unknown:
        raise ValueError(f"unknown operations {sorted(unknown)}: choose from {OPERATIONS}")
    ops = tuple(op for op in _TERM_OPS if op in operations and (op != "fn" or functions))
    if not ops:
        raise ValueError("terms() needs at least one operation")
    if leaves is None:
        leaves = st.one_of(numbers(floats=floats), names(), names(), implicit_functions())
    g = _Grammar(ops, exponents, numbers(floats=floats), max_degree, tuple(functions))
    return _tree(depth, leaves, g).map(lambda td: td[0])


# ---- comparing two terms -----------------------------------------------------------------


class TermsDiffer(AssertionError):
    """:func:`assert_equal_terms` found a point where the two terms differ.

    ``point`` maps each name and implicit function to its value there;
    ``values`` are the two values."""

    def __init__(self, msg: str, point: dict, values: tuple) -> None:
        super().__init__(msg)
        self.point = point
        self.values = values


class NoPointInDomain(AssertionError):
    """:func:`assert_equal_terms` found too few points where both terms have a
    value (``LOG`` of a negative number, ``ASIN`` outside [-1, 1], a division
    by zero, an overflow).  In a hypothesis test, ``assume(False)`` on it
    drops the example."""


#: What evaluating a term at a point outside its domain raises.
_OUTSIDE = (FormacEvalError, OverflowError, ValueError, ZeroDivisionError)


def kernels_in(*ts: Term) -> list[Term]:
    """The names, function references and implicit functions in ``ts``, each
    once, in postorder (what COEFF, DERIV and REPLACE can take as a kernel)."""
    seen: set = set()
    out = []
    for t in ts:
        for x in postorder(t):
            if x.head in (SYM, FN, IMPL) and x not in seen:
                seen.add(x)
                out.append(x)
    return out


def _as_term(x) -> Term:
    if isinstance(x, str):
        from formac.lang.parse import parse

        return parse(x)
    return canon.as_term(x)


def _random_value(rng: random.Random) -> Fraction:
    """A nonzero rational in [-2, 2] with a denominator up to 7."""
    q = rng.randint(1, 7)
    p = rng.choice([k for k in range(-2 * q, 2 * q + 1) if k])
    return Fraction(p, q)


def _text(t: Term, limit: int = 300) -> str:
    from formac.printing.linear import linear

    s = linear(t)
    return s if len(s) <= limit else s[: limit - 5] + " ..."


def _value_text(v) -> str:
    if type(v) is Fraction:
        return str(v)  # (1 for 1/1)
    return repr(v)


class _Points:
    """Random points for two terms: a rational value for each name, and for
    each implicit function (each base and derivative orders) a random
    polynomial of its arguments, so ``Q.(A)`` and ``Q.(B)`` agree where
    ``A`` and ``B`` do.  Each implicit function and derivative kernel is an
    independent function: that is sound for identities (the values of a
    function and of its derivatives at a point can be anything)."""

    def __init__(self, a: Term, b: Term, rng: random.Random) -> None:
        nodes = postorder(a) + postorder(b)
        self.names = sorted({x for x in nodes if x.head is SYM}, key=_text)
        self.impls = list(dict.fromkeys(x for x in nodes if x.head is IMPL))  # inner first
        self.families = sorted({(x.args[0], x.args[1]) for x in self.impls},
                               key=lambda f: (_text(f[0]), f[1]))
        self.rng = rng

    def draw(self) -> dict:
        """One point; raises one of ``_OUTSIDE`` when an implicit function's
        argument has no value there."""
        rng = self.rng
        point: dict = {x: _random_value(rng) for x in self.names}
        coeffs = {f: [_random_value(rng) for _ in range(len(f[1]) + 2)] for f in self.families}
        for x in self.impls:
            args = [evaluate(arg, point) for arg in x.args[2:]]
            if any(type(v) is complex for v in args):
                raise ValueError("an argument has no real value")
            c = coeffs[(x.args[0], x.args[1])]
            # c0 + c1*a1 + ... + cn*an + d*(a1 + ... + an)**2
            point[x] = c[0] + sum(ci * ai for ci, ai in zip(c[1:-1], args, strict=True)) + \
                c[-1] * sum(args) ** 2
        return point


def _close(x, y, rel_tol: float, abs_tol: float) -> bool:
    return abs(x - y) <= rel_tol * max(abs(x), abs(y)) + abs_tol


def assert_equal_terms(a, b, *, points: int = 8, rel_tol: float = 1e-9, abs_tol: float = 1e-9,
                       seed: int | None = None, max_tries: int | None = None) -> None:
    """Check that ``a`` and ``b`` are the same function of their names.

    Parameters
    ----------
    a, b : Term, str or number
        The two terms (a string is read with :func:`formac.parse`).
    points : int
        How many points where both terms have a value must agree.
    rel_tol, abs_tol : float
        The tolerance for values that are floats: ``|x - y| <= rel_tol *
        max(|x|, |y|) + abs_tol``.  Two exact values (``int`` or
        ``Fraction``) must be equal.
    seed : int, optional
        Seed of the random points.  By default it is made from the two terms
        (their structural digests), so a check is the same in every run and
        whatever ``PYTHONHASHSEED`` is.
    max_tries : int, optional
        How many points to try before giving up on the domain (default
        ``20 * points``).

    How it works: every name (atom or subscripted name) gets a random
    nonzero rational value in [-2, 2]; every implicit function and
    derivative kernel is a random polynomial of its arguments (each
    ``NAME`` and derivative orders its own); both terms are evaluated there
    with :func:`formac.evaluate`.  Without function references and with
    rational exponents that come out exact the values are exact and
    compared exactly; otherwise (``SIN``, ``A**(1/2)`` at a point where the
    root is irrational) they are floats, compared with the tolerance.  A
    point where either term has no value (``LOG`` of a negative number, a
    division by zero, an overflow) is skipped: the terms are compared on
    their common domain.

    Raises
    ------
    TermsDiffer
        At the first point where the values differ; the message shows the
        point, both terms and both values.
    NoPointInDomain
        When fewer than ``points`` of the points tried lie in the domain of
        both terms.
    """
    a, b = _as_term(a), _as_term(b)
    if a is b:
        return
    if seed is None:
        seed = (a.digest * 1_000_003 + b.digest) % (1 << 61)
    rng = random.Random(seed)
    pts = _Points(a, b, rng)
    tries = 20 * points if max_tries is None else max_tries
    good = 0
    for _ in range(tries):
        if good >= points:
            return
        try:
            point = pts.draw()
            va, vb = evaluate(a, point), evaluate(b, point)
        except _OUTSIDE:
            continue
        if type(va) is complex or type(vb) is complex:
            continue  # no real value there (a root of a negative float): outside the domain
        good += 1
        exact = type(va) is not float and type(vb) is not float
        if exact and va == vb:
            continue
        if not exact and _close(float(va), float(vb), rel_tol, abs_tol):
            continue
        raise _differ(a, b, point, va, vb, exact, rel_tol, abs_tol)
    if good < points:
        raise NoPointInDomain(
            f"only {good} of {tries} random points lie in the domain of both terms "
            f"({points} needed):\n  a = {_text(a)}\n  b = {_text(b)}")


def _differ(a, b, point, va, vb, exact, rel_tol, abs_tol) -> TermsDiffer:
    where = ", ".join(f"{_text(k, 60)} = {_value_text(v)}" for k, v in point.items())
    if exact:
        how = "(exact values)"
    else:
        diff = abs(float(va) - float(vb))
        how = (f"(floats: the difference {diff:.3g} exceeds rel_tol={rel_tol:g} * "
               f"{max(abs(float(va)), abs(float(vb))):.3g} + abs_tol={abs_tol:g})")
    msg = (f"the terms differ at {where}:\n"
           f"  a = {_text(a)}\n    = {_value_text(va)}\n"
           f"  b = {_text(b)}\n    = {_value_text(vb)}\n  {how}")
    return TermsDiffer(msg, point, (va, vb))

