"""Automatic simplification: the canonicalising constructors (FORMAC's AUTSIM).

Every term formac builds goes through these functions, so every term is in
canonical form.  What they do, and what they deliberately do not do:

* flatten nested sums and products; fold numbers exactly (``int``/``Fraction``;
  ``float`` only if the input had one);
* collect like terms (``A+A`` -> ``2*A``) and like factors (``CQ*CQ`` ->
  ``CQ**2``, ``X*X**-1`` -> ``1``); ``X**0`` -> 1, ``0*X`` -> 0;
* a number times a single sum is distributed (``-(A+B)`` -> ``-A-B``), as
  FORMAC printed it (Appendix B's ``Y(2) = -T(2)+...``); a sum times anything
  else is *not* (``MR*(A+B)`` stays, ``(A+B)**3`` stays): there is no automatic
  expansion, that is :func:`formac.ops.expand.expand`'s job;
* exact values of functions at exact points (``SIN(0)`` -> 0, ``COS(0)`` -> 1,
  ``ABS(-3)`` -> 3), parity (``SIN(-X)`` -> ``-SIN(X)``, ``COS(-X)`` ->
  ``COS(X)``), and float arguments folded to floats; ``SQRT(X)`` is ``X**(1/2)``;
* a rational under a rational exponent is exact where it can be (``4**(1/2)``
  -> 2), else a radical over prime bases, each to an exponent in (0, 1)
  (``8**(1/2)`` -> ``2*2**(1/2)``, ``6**(1/2)`` -> ``2**(1/2)*3**(1/2)``,
  ``(-4)**(1/2)`` -> ``2*(-1)**(1/2)``: principal values);
* a symbolic exponent's numeric part is split off (``X**(N+1)`` -> ``X*X**N``,
  ``2**(X+1)`` -> ``2*2**X``), and symbolic powers of one base in a product add
  their exponents (``X**A*X**(4*A)`` -> ``X**(5*A)``).  What is deliberately
  not merged is listed in ``docs/canonical_forms.md``.

Valid and invalid forms (see :mod:`formac.core.term` for the data model)::

    ADD(0, ((A, 1),))            invalid -> A
    ADD(0, ((A, 2),))            invalid -> MUL(2, ((A, 1),))
    MUL(1, ((A, 1),))            invalid -> A
    MUL(3, ((ADD(..), 1),))      invalid -> the sum with every coefficient times 3
    MUL(2, ((A, 1), (B, 2)))     valid: 2*A*B**2
"""

from __future__ import annotations

from fractions import Fraction
from math import gcd

from formac.core import numbers, term
from formac.core.functions import FUNCTIONS, spec
from formac.core.numbers import normalize as _norm
from formac.core.term import (
    ADD,
    FN,
    IMPL,
    MUL,
    NUM,
    POW,
    SYM,
    Term,
    make,
    set_coeff_rest,
    set_content,
)
from formac.errors import FormacEvalError

__all__ = [
    "ONE",
    "ZERO",
    "SumBuilder",
    "add",
    "add_seq",
    "as_term",
    "coeff_rest",
    "div",
    "fn",
    "impl",
    "is_negative",
    "mul",
    "mul_seq",
    "neg",
    "num",
    "power",
    "product_of",
    "sub",
    "sym",
]


def num(v) -> Term:
    """The NUM term for a Python number (int, Fraction or float)."""
    if type(v) is int:
        t = _SMALL.get(v)
        if t is not None:
            return t
        return make(NUM, (v,))
    return make(NUM, (numbers.normalize(v),))


_SMALL: dict = {}
_SMALL.update((i, make(NUM, (i,))) for i in range(-16, 65))  # kept alive: interned for good


ZERO = num(0)
ONE = num(1)
MINUS_ONE = num(-1)


def sym(name: str, idx: tuple = ()) -> Term:
    """An atom (``sym("MR")``) or a subscripted name (``sym("B", (1,))``)."""
    if type(idx) is not tuple:
        idx = tuple(idx)
    if type(name) is not str or not name:
        raise TypeError(f"a name must be a non-empty string, not {name!r}")
    for i in idx:
        if type(i) is not int:
            raise TypeError(f"subscripts must be ints, not {i!r}")
    return make(SYM, (name, idx))


def as_term(x) -> Term:
    """Coerce a Python number to a NUM term; a Term is returned as is."""
    if type(x) is Term:
        return x
    if isinstance(x, int | float | Fraction):
        return num(x)
    raise TypeError(f"cannot use {x!r} as a term")


def coeff_rest(t: Term) -> tuple:
    """Split ``t`` into ``(number, coefficient-free term)``: ``3*A*B`` -> ``(3, A*B)``."""
    cr = t._cr
    if cr is not None:
        return (1, t) if cr == 1 else cr  # 1: coefficient-free (no self-reference cycle)
    if t.head is MUL and (t.args[0] != 1 or type(t.args[0]) is float):
        cr = (t.args[0], product_of(t.args[1]))
        set_coeff_rest(t, cr)
        return cr
    set_coeff_rest(t, 1)
    return (1, t)


def product_of(pairs: tuple) -> Term:
    """The product, coefficient 1, of some of a canonical product's factors
    (``(base, exponent)`` pairs, in their order): canonical as it stands, since
    leaving factors out breaks none of the rules.  No pair is 1, one base to
    the power 1 is that base."""
    if not pairs:
        return ONE
    if len(pairs) == 1 and pairs[0][1] == 1:
        return pairs[0][0]
    return make(MUL, (1, pairs))


def _scaled(c, t: Term) -> Term:
    """``c*t`` for a coefficient-free, non-sum term ``t``."""
    if c == 1 and type(c) is not float:
        return t
    if t.head is MUL:  # coefficient-free product
        if term._floats_seen and ((c != 1 and c != -1) or type(c) is float):
            pairs = list(t.args[1])
            c = _into_float_sum(c, pairs)
            return make(MUL, (c, tuple(pairs)))
        return make(MUL, (c, t.args[1]))
    return make(MUL, (c, ((t, 1),)))


def _build_add(const, d: dict) -> Term:
    pairs = []
    for t, c in d.items():
        if c != 0:
            pairs.append((t, c if type(c) is int else _norm(c)))  # (no call for an int)
    if type(const) is not int:
        const = _norm(const)
    if not pairs:
        return num(const)
    if len(pairs) == 1 and const == 0:
        return _scaled(pairs[0][1], pairs[0][0])
    if const == 0:
        const = 0
    pairs.sort(key=_okey)
    return make(ADD, (const, tuple(pairs)))


def _okey(p):
    return p[0]._okey or p[0].okey  # (the property only when not yet cached)


def _fid(p):
    return p[0].fid


def add_seq(xs) -> Term:
    """Canonical sum of an iterable of terms."""
    const = 0
    d: dict = {}
    get = d.get
    for x in xs:
        h = x.head
        if h is NUM:
            const += x.args[0]
        elif h is ADD:
            const += x.args[0]
            for t, c in x.args[1]:
                d[t] = get(t, 0) + c
        elif h is MUL and (x.args[0] != 1 or type(x.args[0]) is float):
            c, t = coeff_rest(x)
            d[t] = get(t, 0) + c
        else:
            d[x] = get(x, 0) + 1
    return _build_add(const, d)


def add(*xs) -> Term:
    """Canonical sum: ``add(a, b, c)``."""
    if len(xs) == 2:
        a, b = xs
        if a is ZERO:
            return as_term(b)
        if b is ZERO:
            return as_term(a)
    return add_seq([as_term(x) for x in xs])


def _distribute(c, s: Term) -> Term:
    """``c * s`` for a number ``c`` and a sum ``s``: every coefficient times c."""
    const = _norm(c * s.args[0])
    pairs = tuple((t, _norm(c * ci)) for t, ci in s.args[1])
    if any(ci == 0 for _, ci in pairs):  # float underflow: those terms are gone
        return add_seq([num(const)] + [_scaled(ci, t) for t, ci in pairs if ci != 0])
    return make(ADD, (const if const != 0 else 0, pairs))


def _int_exp(e):
    if type(e) is float and e.is_integer():
        return int(e)
    return _norm(e)


def content(s: Term) -> tuple:
    """``(k, p)`` with ``s = k*p`` for a sum ``s``: ``p`` has coprime integer-ratio
    coefficients and a positive leading coefficient (the constant if nonzero,
    else the first term's).  ``2*A+4*B`` -> ``(2, A+2*B)``; ``-A-B`` ->
    ``(-1, A+B)``.  A sum with float coefficients gives up only its sign:
    ``-0.5-0.5*A`` -> ``(-1, 0.5+0.5*A)``."""
    ct = s._ct
    if ct is not None:
        # 1 marks a sum that is its own primitive part (no (1, s) self-reference:
        # that would be a reference cycle and keep dropped terms alive until gc)
        return (1, s) if ct == 1 else ct
    const, pairs = s.args
    coeffs = [c for _, c in pairs]
    if const != 0:
        coeffs.append(const)
    lead = const if const != 0 else pairs[0][1]
    if all(type(c) is int for c in coeffs):  # the common case: plain integer arithmetic
        k = gcd(*coeffs)
        if lead < 0:
            k = -k
        if k == 1:
            ct = (1, s)
        else:
            p = make(ADD, (const // k, tuple([(t, c // k) for t, c in pairs])))
            set_content(p, 1)
            ct = (k, p)
    elif any(type(c) is float for c in coeffs):
        # floats are not divided (that would round): only the sign comes out,
        # exactly, so -(0.5+0.5*A)*(1-A) is one term however the minus is put
        if lead < 0:
            p = neg(s)
            set_content(p, 1)
            ct = (-1, p)
        else:
            ct = (1, s)
    else:
        num_g = 0
        den_l = 1
        for c in coeffs:
            if type(c) is Fraction:
                num_g = gcd(num_g, c.numerator)
                den_l = den_l * c.denominator // gcd(den_l, c.denominator)
            else:
                num_g = gcd(num_g, c)
        k = Fraction(num_g, den_l)
        if lead < 0:
            k = -k
        k = _norm(k)
        if k == 1:
            ct = (1, s)
        else:
            p = make(ADD, (_norm(Fraction(const) / k) if const != 0 else 0,
                           tuple((t, _norm(Fraction(c) / k)) for t, c in pairs)))
            set_content(p, 1)
            ct = (k, p)
    set_content(s, 1 if ct[1] is s else ct)
    return ct


def _normalize_factors(coeff, d: dict):
    """The passes a product with sums, symbolic powers or non-integer
    exponents among its factors needs (``d`` is changed in place, until no
    pass changes it, then its radicals are put in form); returns the new
    coefficient."""
    while True:
        sums = []
        pows = []
        radical = False
        for b, e in d.items():
            h = b.head
            if h is ADD:
                sums.append((b, e))
            elif h is POW:
                if type(e) is int and e != 0:
                    pows.append((b, e))
            elif h is NUM:
                radical = True
        # a sum that is a factor of a product is made primitive, its content going to
        # the coefficient: (2*A+2*B)*C is 2*C*(A+B) however it was built, and
        # (A+B)*(-A-B) is -(A+B)**2 (but a number times one sum is distributed
        # below); under a non-integer power only a positive content comes out,
        # (2*A+2*B)**(1/2) is 2**(1/2)*(A+B)**(1/2) (not so for -1: (-A-B)**(1/2)
        # stays)
        if sums and (len(d) > 1 or next(iter(d.values())) != 1):
            for b, e in sums:
                if type(e) is int:
                    k, prim = content(b)
                    if k != 1 and e != 0:
                        del d[b]
                        coeff = coeff * numbers.power(k, e)
                        d[prim] = d.get(prim, 0) + e
                elif type(e) is Fraction:
                    k, prim = content(b)
                    if k != 1 and k > 0:
                        del d[b]
                        d[prim] = d.get(prim, 0) + e
                        n = num(k)
                        d[n] = d.get(n, 0) + e  # (a radical, put in form below)
                        radical = True
        # symbolic powers of one base: their exponents (constant-free, see power())
        # are added, all at once.  (A**N)**2 is A**(2*N), so x*x and x**2 give
        # the same term, and X**A*X**(4*A) is X**(5*A); numeric powers of the base
        # are factors of their own (X*X**A stays, as X**(1+A) is X*X**A), and so
        # are the non-integer powers of a product, merged among themselves
        changed = False
        if pows:
            like: dict = {}
            for b, e in pows:
                like.setdefault((b.args[0], b.args[1].head is NUM), []).append((b, e))
            for (base, _), same in like.items():
                if len(same) == 1 and same[0][1] == 1:
                    continue
                for b, _ in same:
                    del d[b]
                total = add_seq([mul(b.args[1], num(e)) for b, e in same])
                coeff = mul_into(coeff, d, power(base, total))
                changed = True
        if not changed:  # (a merge may have made new sums or powers)
            return _radicals(coeff, d) if radical else coeff


def _radicals(coeff, d: dict):
    """Put the radicals among the factors ``d`` (an exact number to a
    non-integer Fraction) in canonical form (:func:`numbers.radical`): their
    prime (and -1) factors, each with an exponent strictly between 0 and 1,
    stay in ``d``, the rest goes to the coefficient, which is returned."""
    found = [(b, e) for b, e in d.items() if b.head is NUM and type(e) is Fraction
             and type(b.args[0]) is not float]
    acc: dict = {}
    for b, e in found:
        del d[b]
        c, parts = numbers.radical(b.args[0], e)
        coeff = coeff * c
        for p, f in parts:
            acc[p] = acc.get(p, 0) + f
    for p, e in acc.items():
        whole = e.numerator // e.denominator
        if whole:
            coeff = coeff * numbers.power(p, whole)
        if e != whole:
            d[num(p)] = e - whole
    return coeff


def _build_mul(coeff, d: dict) -> Term:
    if coeff == 0:
        return num(coeff) if type(coeff) is float else ZERO
    for b, e in d.items():  # kernels to integer powers (the common case) need no pass
        if b.head is ADD or b.head is POW or type(e) is not int:
            coeff = _normalize_factors(coeff, d)
            break
    pairs = []
    for b, e in d.items():
        if e == 0:
            continue
        te = type(e)
        if te is not int:
            e = _int_exp(e)
        if b.head is NUM:
            # a number to a power: exact, or a radical in canonical form already
            # (_normalize_factors: 2**(1/2), (-1)**(1/3))
            v = numbers.power(b.args[0], e)
            if v is not None:
                coeff = coeff * v
                continue
        pairs.append((b, e))
    if type(coeff) is not int:
        coeff = _norm(coeff)
    if not pairs:
        return num(coeff)
    if len(pairs) == 1 and pairs[0][1] == 1 and type(pairs[0][1]) is int:
        b = pairs[0][0]
        if coeff == 1 and type(coeff) is int:
            return b
        if b.head is ADD:
            return _distribute(coeff, b)
    pairs.sort(key=_fid)
    if (coeff != 1 and coeff != -1 and term._floats_seen) or type(coeff) is float:
        coeff = _into_float_sum(coeff, pairs)
    return make(MUL, (coeff, tuple(pairs)))


def _into_float_sum(coeff, pairs: list):
    """A product's coefficient, but for its sign, multiplied into its first
    sum with a float in it that stands to the power 1, as a number times one
    sum is distributed (a float sum cannot give its content up, so this is
    what makes ``(2*(1.0+A))*B`` and ``2*((1.0+A)*B)`` one term); ``pairs``
    (sorted) is changed in place.  Returns the coefficient left: 1 or -1, or
    ``coeff`` when there is no such sum."""
    for i, (b, e) in enumerate(pairs):
        if e == 1 and type(e) is int and b.head is ADD and _has_float(b):
            scaled = _distribute(-coeff if coeff < 0 else coeff, b)
            if scaled.head is not ADD or len(scaled.args[1]) != len(b.args[1]):
                return coeff  # (a float underflowed to 0: left as it is)
            pairs[i] = (scaled, 1)
            pairs.sort(key=_fid)
            return -1 if coeff < 0 else 1
    return coeff


def _has_float(s: Term) -> bool:
    return type(s.args[0]) is float or any(type(c) is float for _, c in s.args[1])


def mul_into(coeff, d: dict, x: Term):
    """Multiply the product being collected in ``(coeff, d)`` by ``x``; returns
    the new coefficient (``d`` is updated in place)."""
    h = x.head
    if h is NUM:
        return coeff * x.args[0]
    if h is MUL:
        get = d.get
        for b, e in x.args[1]:
            d[b] = get(b, 0) + e
        return coeff * x.args[0]
    d[x] = d.get(x, 0) + 1
    return coeff


def build_add(const, d: dict) -> Term:
    """The canonical sum ``const + sum(c*t for t, c in d.items())`` for distinct
    terms ``t`` that are kernels or coefficient-free products (not numbers or
    sums); the fast path for algorithms that collect terms themselves."""
    return _build_add(const, d)


def build_mul(coeff, d: dict) -> Term:
    """The canonical product ``coeff * prod(b**e for b, e in d.items())`` (d is
    consumed); the fast path for algorithms that collect factors themselves."""
    return _build_mul(coeff, d)


class SumBuilder:
    """A sum collected term by term, without rebuilding it: ``add(x, k)``
    adds ``k*x`` (any term, ``k`` a number) to the collected coefficients in
    place, and :meth:`term` is the canonical sum of what was added (built
    once per call, by the one constructor every sum goes through, so it is
    exactly the term ``add_seq`` would give).  Adding a term to a large sum
    one at a time with ``add`` copies the sum each time; this does not.

    >>> from formac import parse
    >>> b = SumBuilder()
    >>> for x in ("A", "2*B", "3-A", "B*C"):
    ...     b.add(parse(x))
    >>> str(b.term())
    '3+2*B+B*C'
    """

    __slots__ = ("const", "terms")

    def __init__(self, const=0) -> None:
        self.const = const
        self.terms: dict = {}  # coefficient-free, non-sum term -> its coefficient

    def add(self, x: Term, k=1) -> None:
        """Add ``k*x``."""
        self.add_all(((x, k),))

    def add_all(self, items) -> None:
        """Add ``k*x`` for each ``(x, k)`` of ``items``."""
        self.const = _collect(self.terms, self.const, items)

    def add_exact(self, items) -> bool:
        """:meth:`add_all`, while the sum stays exact: ``items`` is added and
        True returned when no float comes in with it (no item is or holds a
        float coefficient, nor a product with a float sum as a factor); else
        nothing is added and False returned.  While a builder only ever adds
        exactly, :meth:`term` is the very term that adding the items one
        statement at a time (``V = V + x``, rebuilt each time) ends with:
        exact sums do not depend on how they are grouped.  (Float sums do:
        the order of the roundings, the zeros dropped between the steps.)"""
        if term._floats_seen:  # (floats can only be in a term once one was made)
            for x, k in items:
                if type(k) is float or not _exact(x):
                    return False
        self.const = _collect(self.terms, self.const, items)
        return True

    def term(self) -> Term:
        """The canonical sum of everything added so far."""
        return _build_add(self.const, self.terms)


def _exact(x: Term) -> bool:
    """Whether a sum collects ``x`` (its coefficients, and the members it
    brings in) without floats: see :meth:`SumBuilder.add_exact`."""
    h = x.head
    if h is NUM:
        return type(x.args[0]) is not float
    if h is ADD:
        return type(x.args[0]) is not float and all(
            type(c) is not float and _no_float_factor(t) for t, c in x.args[1])
    if h is MUL:
        return type(x.args[0]) is not float and _no_float_factor(x)
    return True


def _no_float_factor(t: Term) -> bool:
    """Whether the product ``t`` (or a kernel) has no float sum as a factor
    to the power 1 (a number times such a product moves into that sum:
    :func:`_into_float_sum`)."""
    return t.head is not MUL or not any(
        e == 1 and b.head is ADD and _has_float(b) for b, e in t.args[1])


def _collect(d: dict, const, items):
    """Add ``k*x`` for each ``(x, k)`` of ``items`` to the coefficients ``d``
    (coefficient-free, non-sum term -> coefficient) and the constant
    ``const``; returns the new constant."""
    get = d.get
    for x, k in items:
        h = x.head
        if h is NUM:
            const += k * x.args[0]
        elif h is ADD:
            if x.args[0] != 0:  # (a sum without a constant has the exact 0: 1.0*0 is no float)
                const += k * x.args[0]
            for t, c in x.args[1]:
                d[t] = get(t, 0) + k * c
        elif h is MUL and (x.args[0] != 1 or type(x.args[0]) is float):
            c, t = coeff_rest(x)
            d[t] = get(t, 0) + k * c
        else:
            d[x] = get(x, 0) + k
    return const


def linear_combination(items, const=0) -> Term:
    """The canonical ``const + sum(c*t for t, c in items)`` (t any terms)."""
    d: dict = {}
    return _build_add(_collect(d, const, items), d)


def mul_seq(xs) -> Term:
    """Canonical product of an iterable of terms."""
    coeff = 1
    d: dict = {}
    get = d.get
    for x in xs:
        h = x.head
        if h is NUM:
            coeff = coeff * x.args[0]
        elif h is MUL:
            coeff = coeff * x.args[0]
            for b, e in x.args[1]:
                d[b] = get(b, 0) + e
        else:
            d[x] = get(x, 0) + 1
    return _build_mul(coeff, d)


def mul(*xs) -> Term:
    """Canonical product: ``mul(a, b, c)``."""
    if len(xs) == 2:
        a, b = xs
        if a is ONE:
            return as_term(b)
        if b is ONE:
            return as_term(a)
    return mul_seq([as_term(x) for x in xs])


def neg(x) -> Term:
    x = as_term(x)
    h = x.head
    if h is MUL:  # -(c*A*B) is (-c)*A*B: the same factors
        c = -x.args[0]
        pairs = x.args[1]
        if c == 1 and type(c) is int and len(pairs) == 1 and pairs[0][1] == 1:
            return pairs[0][0]
        return make(MUL, (c, pairs))
    if h is ADD:  # -(k + c1*t1 + ...): the same terms, in the same order
        const, pairs = x.args
        return make(ADD, (-const if const != 0 else const, tuple([(t, -c) for t, c in pairs])))
    return mul_seq([MINUS_ONE, x])


def sub(a, b) -> Term:
    return add_seq([as_term(a), neg(b)])


def div(a, b) -> Term:
    b = as_term(b)
    if b.head is NUM:
        return mul_seq([as_term(a), num(numbers.div(1, b.args[0]))])
    return mul_seq([as_term(a), power(b, MINUS_ONE)])


def power(b, e) -> Term:
    """Canonical ``b**e``.  A symbolic exponent's numeric part is split off:
    ``X**(N+1)`` is ``X*X**N`` (so powers of one base meet as powers with
    constant-free exponents, and add those whatever the order)."""
    b = as_term(b)
    e = as_term(e)
    if e.head is not NUM:
        if b is ONE:
            return ONE
        if e.head is ADD and e.args[0] != 0:
            c = e.args[0]
            return mul(power(b, num(c)), power(b, add_seq([e, num(-c)])))
        return make(POW, (b, e))
    v = _int_exp(e.args[0])
    if v == 0:
        return ONE if type(v) is int else num(1.0)
    if v == 1 and type(v) is int:
        return b
    h = b.head
    if h is NUM:
        r = numbers.power(b.args[0], v)
        if r is not None:
            return num(r)
        return _build_mul(1, {b: v})
    if h is MUL:
        c = b.args[0]
        if type(v) is int:
            cv = numbers.power(c, v)
            return _build_mul(cv, {bb: ee * v for bb, ee in b.args[1]})
        # (A*B)**(1/2) is not A**(1/2)*B**(1/2) for negative A: keep the power whole,
        # with an exponent in (0, 1) as radicals have: (A*B)**(3/2) is A*B*(A*B)**(1/2)
        if type(v) is Fraction and not 0 < v < 1:
            whole = v.numerator // v.denominator
            return mul(power(b, num(whole)), make(POW, (b, num(v - whole))))
        return make(POW, (b, num(v)))
    if h is POW and type(v) is int:
        return power(b.args[0], mul(b.args[1], num(v)))
    return _build_mul(1, {b: v})


def is_negative(t: Term) -> bool:
    """True when ``t`` "looks negative" in canonical form: a negative number, a
    product with a negative coefficient, or a sum whose leading coefficient
    (the constant if nonzero, else the first term's) is negative."""
    h = t.head
    if h is NUM:
        return t.args[0] < 0
    if h is MUL:
        return t.args[0] < 0
    if h is ADD:
        const = t.args[0]
        if const != 0:
            return const < 0
        return t.args[1][0][1] < 0
    return False


def fn(name: str, *args) -> Term:
    """A function reference ``NAME(args)`` with the registry's simplifications;
    a function that is a power of its argument is that power (``SQRT(X)`` is
    ``X**(1/2)``)."""
    sp = FUNCTIONS.get(name) or spec(name)  # (spec raises the named error)
    args = tuple(as_term(a) for a in args)
    if len(args) != sp.nargs:
        raise FormacEvalError(f"{name} takes {sp.nargs} argument(s), got {len(args)}")
    a = args[0]
    if sp.power is not None:
        return power(a, num(sp.power))
    if a.head is NUM:  # (only then may a function of several arguments fold)
        if len(args) > 1:
            return _fn_many(sp, args)
        v = a.args[0]
        if type(v) is float:
            return _fold(sp, (v,))
        r = sp.exact(v)
        if r is not None:
            return num(r)
    if sp.parity is not None and is_negative(a):
        inner = make(FN, (name, neg(a)))
        return neg(inner) if sp.parity == "odd" else inner
    return make(FN, (name, *args))


def _fn_many(sp, args: tuple) -> Term:
    """A function of several arguments, the first a number: folded when every
    argument is a number and one is a float, exact at the registry's exact
    points.  (It has no parity.)"""
    if all(a.head is NUM for a in args):
        values = tuple(a.args[0] for a in args)
        if any(type(v) is float for v in values):
            return _fold(sp, values)
        r = sp.exact(values)
        if r is not None:
            return num(r)
    return make(FN, (sp.name, *args))


def _fold(sp, values: tuple) -> Term:
    """The float value of a function at numbers (a float among them); an
    error says which function, at which point."""
    try:
        return num(sp.at_floats(values))
    except FormacEvalError as e:
        text = sp.call_text(values)
        raise FormacEvalError(str(e) if str(e).startswith(text) else f"{text}: {e}") from None


def impl(base: Term, args, orders=None) -> Term:
    """An implicit function ``BASE.(args)`` or one of its derivative kernels.

    ``impl(sym("Q"), [T])`` is ``Q.(T)``; ``impl(sym("Q"), [T], (1,))`` is
    ``Q(1).(T)``; ``impl(sym("U", (3,)), [T], (1,))`` is ``U(3)(1).(T)``.
    """
    if type(base) is not Term or base.head is not SYM:
        raise TypeError("the base of an implicit function must be a name")
    args = tuple(as_term(a) for a in args)
    if not args:
        raise FormacEvalError("an implicit function needs at least one argument")
    orders = (0,) * len(args) if orders is None else tuple(orders)
    if len(orders) != len(args) or any(type(o) is not int or o < 0 for o in orders):
        raise FormacEvalError("derivative orders must be one non-negative int per argument")
    return make(IMPL, (base, orders, *args))


# Python operators, so the API reads like algebra: (a + b)**3 * c.
def _radd(a, b):
    return add(b, a)


def _rsub(a, b):
    return sub(b, a)


def _rmul(a, b):
    return mul(b, a)


def _rtruediv(a, b):
    return div(b, a)


def _rpow(a, b):
    return power(b, a)


def _wrap(f):
    def op(a, b):
        try:
            b = as_term(b)
        except TypeError:
            return NotImplemented
        return f(a, b)

    return op


Term.__add__ = _wrap(add)
Term.__radd__ = _wrap(_radd)
Term.__sub__ = _wrap(sub)
Term.__rsub__ = _wrap(_rsub)
Term.__mul__ = _wrap(mul)
Term.__rmul__ = _wrap(_rmul)
Term.__truediv__ = _wrap(div)
Term.__rtruediv__ = _wrap(_rtruediv)
Term.__pow__ = _wrap(power)
Term.__rpow__ = _wrap(_rpow)
Term.__neg__ = neg
Term.__pos__ = lambda a: a
