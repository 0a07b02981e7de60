"""The canonical-form check: the invariants of the data model, node by node.

:func:`check_canonical` checks one term against the rules of
:mod:`formac.core.term` (the data model) and :mod:`formac.core.canon` (what
the canonicalising constructors make of it), taking its children as checked
already; :func:`check_tree` checks every node of a term, and
:func:`check_expanded` what EXPAND's form promises on top.  A term that
breaks a rule raises :class:`NotCanonicalError`: that is a kernel bug, never a
user's error.

Set the environment variable ``FORMAC_CHECK_CANONICAL=1`` before formac is
imported to check every new term as it is made (and every term EXPAND or
COEFF marks as expanded); the test suite runs once that way in CI.  Without
it, nothing is checked and nothing is paid: the raw constructor is the same
function it always is.

The rules, for a node whose children are canonical:

* numbers are ``int``, ``Fraction`` (never with denominator 1) or finite
  ``float`` (never -0.0), never ``bool``; a float anywhere means a float
  number term has been made (so float terms have keys of their own);
* a function reference is not something the registry folds: no number
  argument with an exact value or a float, no odd/even function of a
  negative-looking argument, no ``SQRT`` (it is a power);
* a power ``POW`` has a symbolic exponent without a numeric part (and a base
  other than 1), or a product for its base and an exponent in (0, 1) (or a
  non-integral float);
* a product has a nonzero coefficient and at least one factor, is not a bare
  factor (coefficient 1, one factor to the power 1) nor a number times a single
  sum; its bases are strictly sorted by ``fid`` (so distinct), none is a
  product, a number is -1 or a prime (or a composite :func:`numbers.factorise`
  cannot split) to an exponent in (0, 1); a sum to an integer power is
  primitive (:func:`canon.content`), one to a rational power has no positive
  content other than 1; beside a sum with a float in it to the power 1 the
  coefficient is 1 or -1 (the rest of it is in that sum); a symbolic power
  stands to the power 1
  only, and never beside another symbolic power of its base;
* a sum has at least one term (two, or a nonzero constant), an exact 0 for no
  constant, strictly sorted terms by ``okey``, none a number or a sum, a
  product among them with the coefficient 1, and nonzero coefficients.
"""

from __future__ import annotations

import math
from fractions import Fraction

from formac.core import numbers, term
from formac.core.functions import FUNCTIONS
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term

__all__ = ["ENV", "NotCanonicalError", "check_canonical", "check_expanded", "check_tree"]

#: The environment variable that switches the check on for every new term.
ENV = term.CHECK_ENV


class NotCanonicalError(AssertionError):
    """A term breaks an invariant of the canonical form (a kernel bug)."""


def _fail(t: Term, why: str):
    raise NotCanonicalError(f"not canonical ({why}): {t.head} {t.args!r}")


def _number(t: Term, v, what: str) -> None:
    tv = type(v)
    if tv is int:
        return
    if tv is Fraction:
        if v.denominator == 1:
            _fail(t, f"{what} {v!r} is a Fraction with denominator 1")
        return
    if tv is float:
        if not math.isfinite(v):
            _fail(t, f"{what} {v!r} is not finite")
        if v == 0 and math.copysign(1.0, v) < 0:
            _fail(t, f"{what} is -0.0")
        if not term._floats_seen:
            _fail(t, f"{what} {v!r} is a float, but no float number term was made")
        return
    _fail(t, f"{what} {v!r} is a {tv.__name__}, not an int, Fraction or float")


def _integral(v) -> bool:
    return type(v) is int or (type(v) is float and v.is_integer())


def check_canonical(t: Term) -> Term:
    """Check the invariants of one node ``t`` (its children are taken as
    canonical); return ``t``, or raise :class:`NotCanonicalError`."""
    if type(t) is not Term:
        raise NotCanonicalError(f"not a term: {t!r}")
    h = t.head
    a = t.args
    if type(a) is not tuple:
        _fail(t, "args is not a tuple")
    if h is NUM:
        if len(a) != 1:
            _fail(t, "a number has one argument")
        _number(t, a[0], "the value")
    elif h is SYM:
        name, idx = a
        if type(name) is not str or not name:
            _fail(t, "a name is a non-empty string")
        if type(idx) is not tuple or any(type(i) is not int for i in idx):
            _fail(t, "subscripts are a tuple of ints")
    elif h is FN:
        _check_fn(t, a)
    elif h is IMPL:
        base, orders, *xs = a
        if type(base) is not Term or base.head is not SYM:
            _fail(t, "the base of an implicit function is a name")
        if not xs or type(orders) is not tuple or len(orders) != len(xs) or any(
                type(o) is not int or o < 0 for o in orders):
            _fail(t, "one non-negative int order per argument, at least one argument")
        _terms(t, xs)
    elif h is POW:
        _check_pow(t, a)
    elif h is MUL:
        _check_mul(t, a)
    elif h is ADD:
        _check_add(t, a)
    else:
        _fail(t, f"unknown head {h!r}")
    return t


def _terms(t: Term, xs) -> None:
    for x in xs:
        if type(x) is not Term:
            _fail(t, f"{x!r} is not a term")


def _check_fn(t: Term, a: tuple) -> None:
    from formac.core.canon import is_negative

    name, *xs = a
    sp = FUNCTIONS.get(name)
    if sp is None:
        _fail(t, f"unknown function {name!r}")
    if len(xs) != sp.nargs:
        _fail(t, f"{name} takes {sp.nargs} argument(s)")
    _terms(t, xs)
    if sp.power is not None:
        _fail(t, f"{name}(X) is the power X**({sp.power}), not a function reference")
    if all(x.head is NUM for x in xs):
        values = tuple(x.args[0] for x in xs)
        if any(type(v) is float for v in values):
            _fail(t, "a function of a float is folded to a float")
        if sp.exact(values[0] if len(values) == 1 else values) is not None:
            _fail(t, "a function at an exact point with an exact value is that value")
    x = xs[0]
    if sp.parity is not None and is_negative(x):
        _fail(t, f"{name} is {sp.parity}: its argument does not look negative")


def _check_pow(t: Term, a: tuple) -> None:
    if len(a) != 2:
        _fail(t, "a power has a base and an exponent")
    _terms(t, a)
    b, e = a
    if e.head is NUM:
        v = e.args[0]
        if b.head is not MUL or _integral(v):
            _fail(t, "a numeric power is a product's pair, except a non-integer power "
                     "of a product")
        if type(v) is Fraction and not 0 < v < 1:
            _fail(t, "a product's power has its whole part split off: (A*B)**(3/2) is "
                     "A*B*(A*B)**(1/2)")
    else:
        if b.head is NUM and b.args[0] == 1 and type(b.args[0]) is int:
            _fail(t, "1 to any power is 1")
        if e.head is ADD and e.args[0] != 0:
            _fail(t, "a symbolic exponent's numeric part is split off: X**(N+1) is X*X**N")


def _pairs(t: Term, a: tuple, kind: str, number: str, zero: str, key) -> tuple:
    """Check the common shape of a product's or a sum's ``args``: a number and
    a non-empty tuple of (term, nonzero number) pairs, strictly sorted by
    ``key`` of the term (so no two are alike); return ``(number, pairs)``."""
    if len(a) != 2 or type(a[1]) is not tuple or not a[1]:
        _fail(t, f"a {kind} is (a number, a non-empty tuple of pairs)")
    c, pairs = a
    _number(t, c, "the constant" if kind == "sum" else "the coefficient")
    prev = None
    for p in pairs:
        if type(p) is not tuple or len(p) != 2:
            _fail(t, f"a {kind}'s member is a (term, number) pair")
        x, n = p
        _terms(t, (x,))
        _number(t, n, number)
        if n == 0:
            _fail(t, zero)
        k = key(x)
        if prev is not None and not prev < k:
            _fail(t, f"the members are not strictly sorted by {key.__name__.strip('_')} "
                     "(or not collected)")
        prev = k
    return c, pairs


def _fid(x: Term):
    return x.fid


def _okey(x: Term):
    return x.okey


def _check_mul(t: Term, a: tuple) -> None:
    from formac.core.canon import _has_float, content

    c, pairs = _pairs(t, a, "product", "an exponent", "X**0 is 1", _fid)
    if c == 0:
        _fail(t, "a product with the coefficient 0 is 0")
    if len(pairs) == 1:
        b, e = pairs[0]
        if e == 1 and type(e) is int:
            if c == 1 and type(c) is int:
                _fail(t, "1*X is X")
            if b.head is ADD:
                _fail(t, "a number times one sum is distributed")
    floats = [b for b, e in pairs
              if b.head is ADD and e == 1 and type(e) is int and _has_float(b)]
    k = -c if c < 0 else c
    # (unless a term of the first such sum would underflow to 0 there: then it is left)
    if ((c != 1 and c != -1) or type(c) is float) and floats and all(
            k * ci != 0 for _, ci in floats[0].args[1]):
        _fail(t, "a product's coefficient, but for its sign, is multiplied into its first "
                 "sum with a float in it: 2*A*(1.0+A) is A*(2.0+2*A)")
    pows = []
    for b, e in pairs:
        hb = b.head
        if hb is MUL:
            _fail(t, "a product is not a factor of a product (flattened)")
        elif hb is NUM:
            _check_number_base(t, b.args[0], e)
        elif hb is ADD:
            k = content(b)[0]
            if type(e) is int and k != 1:
                _fail(t, "a sum to an integer power in a product is primitive")
            if type(e) is Fraction and k != 1 and k > 0:
                _fail(t, "a sum under a rational power has no positive content: "
                         "(2*A+2*B)**(1/2) is 2**(1/2)*(A+B)**(1/2)")
        elif hb is POW and type(e) is int:
            if e != 1:
                _fail(t, "a symbolic power to an integer power is one power: (A**N)**2 "
                         "is A**(2*N)")
            pows.append((b.args[0], b.args[1].head is NUM))
    for i, key in enumerate(pows):
        if key in pows[i + 1:]:
            _fail(t, "two symbolic powers of one base: X**A*X**B is X**(A+B)")


def _check_number_base(t: Term, v, e) -> None:
    if type(v) is float:
        if numbers.power(v, e) is not None:
            _fail(t, "a float to a power is folded")
        return
    if type(e) is not Fraction or not 0 < e < 1:
        _fail(t, "a radical's exponent is a Fraction strictly between 0 and 1")
    if v != -1 and (type(v) is not int or v < 2 or numbers.factorise(v) != ((v, 1),)):
        _fail(t, f"a radical's base is -1 or a prime, not {v!r}")


def _check_add(t: Term, a: tuple) -> None:
    const, pairs = _pairs(t, a, "sum", "a coefficient", "0*X is dropped from a sum", _okey)
    if const == 0 and type(const) is not int:
        _fail(t, "no constant is the exact 0")
    if len(pairs) == 1 and const == 0:
        _fail(t, "a sum of one term is that term")
    for x, _ in pairs:
        if x.head is NUM or x.head is ADD:
            _fail(t, "a number or a sum is not a member of a sum (collected, flattened)")
        if x.head is MUL and (x.args[0] != 1 or type(x.args[0]) is not int):
            _fail(t, "a product in a sum has the coefficient 1 (its number is the "
                     "member's coefficient)")


def check_tree(t: Term) -> Term:
    """Check every node of ``t`` (:func:`check_canonical`); return ``t``."""
    from formac.core.graph import postorder

    for node in postorder(t):
        check_canonical(node)
    return t


def check_expanded(t: Term) -> Term:
    """Check what EXPAND's form promises: no sum anywhere in ``t`` is a
    factor to a power of 1 or more (``X*(X+Y)`` and ``(X+Y)**(3/2)`` are not
    expanded, even inside a function's argument); return ``t``."""
    from formac.core.graph import postorder

    for node in postorder(t):
        if node.head is MUL:
            for b, e in node.args[1]:
                if b.head is ADD and e >= 1:
                    raise NotCanonicalError(
                        f"marked as expanded, but a sum is a factor to the power {e}: "
                        f"{node.head} {node.args!r}")
    return t
