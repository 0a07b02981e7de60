"""Sparse polynomials over kernels: the expanded form behind EXPAND and COEFF.

A polynomial is a dict ``{monomial: coefficient}``.  Within one expansion each
kernel (atom, subscripted name, function reference, implicit function, a
symbolic power, or a sum raised to a negative or fractional power) gets a small
integer id; a monomial is a tuple of ``(id, exponent)`` pairs sorted by id,
and ``()`` is the constant monomial.  Coefficients are Python ``int``,
``Fraction`` or ``float``.  Only :func:`PolyContext.to_term` turns a polynomial
back into a canonical :class:`~formac.core.term.Term`, once, at the end.
"""

from __future__ import annotations

from bisect import bisect_left
from fractions import Fraction
from itertools import pairwise

from formac.core import canon, numbers
from formac.core.canon import content
from formac.core.graph import postorder
from formac.core.numbers import normalize as _norm
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, make, term_cache
from formac.errors import FormacZeroDivisionError

__all__ = ["PolyContext", "poly_add_into", "poly_mul", "poly_pow"]


def mono_mul(a: tuple, b: tuple) -> tuple:
    if not a:
        return b
    if not b:
        return a
    if len(a) == 1:
        a, b = b, a
    if len(b) == 1:  # the common case: one kernel more, put in its place
        k, e = b[0]
        i = bisect_left(a, b[0])
        if i < len(a) and a[i][0] == k:
            v = a[i][1] + e
            return (*a[:i], (k, v), *a[i + 1:]) if v != 0 else a[:i] + a[i + 1:]
        if i > 0 and a[i - 1][0] == k:
            v = a[i - 1][1] + e
            return (*a[:i - 1], (k, v), *a[i:]) if v != 0 else a[:i - 1] + a[i:]
        return a[:i] + b + a[i:]
    m = sorted(a + b)  # pairs (kernel id, exponent): equal ids end up side by side
    k = m[0][0]
    for i in range(1, len(m)):
        if m[i][0] == k:
            break
        k = m[i][0]
    else:
        return tuple(m)
    d = dict(a)  # a kernel in both: add the exponents
    get = d.get
    for k, e in b:
        v = get(k, 0) + e
        if v == 0:
            del d[k]
        else:
            d[k] = v
    return tuple(sorted(d.items()))


def mono_pow(a: tuple, n) -> tuple:
    return tuple((k, _norm(e * n)) for k, e in a)


def poly_add_into(acc: dict, p: dict, scale=1) -> None:
    """``acc += scale * p`` in place (zero coefficients removed)."""
    get = acc.get
    for m, c in p.items():
        v = get(m, 0) + c * scale
        if v == 0:
            acc.pop(m, None)
        else:
            acc[m] = v


def poly_mul(p: dict, q: dict) -> dict:
    if len(p) > len(q):
        p, q = q, p
    if len(p) == 1:  # a monomial times a polynomial: no two products coincide
        (m1, c1), = p.items()
        if c1 == 1 and type(c1) is int:
            return {mono_mul(m1, m2): c2 for m2, c2 in q.items()}
        if c1 != 0:
            return {mono_mul(m1, m2): c1 * c2 for m2, c2 in q.items() if c1 * c2 != 0}
    out: dict = {}
    get = out.get
    for m1, c1 in p.items():
        for m2, c2 in q.items():
            m = mono_mul(m1, m2)
            v = get(m, 0) + c1 * c2
            if v == 0:
                out.pop(m, None)
            else:
                out[m] = v
    return out


def _compositions(n: int, k: int):
    """All k-tuples of non-negative ints summing to n (no recursion)."""
    c = [0] * k
    c[0] = n
    while True:
        yield c
        j = k - 2
        while j >= 0 and c[j] == 0:
            j -= 1
        if j < 0:
            return
        c[j] -= 1
        tail = c[k - 1]
        c[k - 1] = 0
        c[j + 1] = tail + 1


class _Sorted(dict):
    """A polynomial whose monomials are in sorted order (``to_term`` need not
    sort them)."""

    __slots__ = ()


def _pow_distinct_kernels(items: list, n: int, fact: list) -> dict:
    """Multinomial expansion of (c1*k1 + ... + cm*km)**n for distinct single
    kernels k1 < ... < km (by id): one leaf of the walk per output monomial."""
    m = len(items)
    if m == 2:  # the binomial theorem, in the same (sorted) order as the walk below
        ((x, _),), a = items[0]
        ((y, _),), b = items[1]
        out = {}
        binom = 1
        for j in range(1, n):
            binom = binom * (n - j + 1) // j
            out[((x, j), (y, n - j))] = binom * a**j * b**(n - j)
        out[((x, n),)] = a**n
        out[((y, n),)] = b**n
        return _Sorted(out)
    ids = [mono[0][0] for mono, _ in items]
    cs = [c for _, c in items]
    out = {}
    fn = fact[n]
    # stack of (index, remaining degree, coefficient product, factorial product, monomial)
    stack = [(0, n, 1, 1, ())]
    pop = stack.pop
    push = stack.append
    last = m - 1
    while stack:
        i, rem, cp, fp, mono = pop()
        if i == last:
            if rem:
                cp = cp * cs[i] ** rem
                fp = fp * fact[rem]
                mono = (*mono, (ids[i], rem))
            out[mono] = cp * (fn // fp)
            continue
        ci = cs[i]
        kid = ids[i]
        # pushed so that they come off as j = 1, 2, ..., rem, then 0: the
        # monomials come out sorted (all have degree n, so none is a prefix
        # of another)
        push((i + 1, rem, cp, fp, mono))
        p = ci ** rem
        for j in range(rem, 0, -1):
            push((i + 1, rem - j, cp * p, fp * fact[j], (*mono, (kid, j))))
            if j > 1:
                p = p // ci if type(ci) is int and ci != 0 else ci ** (j - 1)
    return _Sorted(out)


_FACT = [1]


def _factorials(n: int) -> list:
    """``[0!, 1!, ..., n!]`` (at least), from a table that grows as needed."""
    f = _FACT
    while len(f) <= n:
        f.append(f[-1] * len(f))
    return f


def poly_pow(p: dict, n: int) -> dict:
    """``p**n`` for an int n >= 0, by the multinomial theorem."""
    if n == 0:
        return {(): 1}
    if n == 1:
        return dict(p)
    if not p:
        return {}  # 0**n
    items = sorted(p.items())
    if len(items) == 1:
        (m, c), = items
        return {mono_pow(m, n): c**n}
    k = len(items)
    fact = _factorials(n)
    distinct = True
    ints = True
    for m, c in items:
        if len(m) != 1 or m[0][1] != 1:
            distinct = False
            break
        if type(c) is not int:
            ints = False
    if distinct:
        out = _pow_distinct_kernels(items, n, fact)
        return out if ints else _Sorted({m: _norm(c) for m, c in out.items()})
    mpows = [[()] * (n + 1) for _ in range(k)]
    pows = [[1] * (n + 1) for _ in range(k)]  # pows[i][j] = c_i**j
    for i, (m, c) in enumerate(items):
        for j in range(1, n + 1):
            pows[i][j] = pows[i][j - 1] * c
            mpows[i][j] = mono_pow(m, j)
    out: dict = {}
    fn = fact[n]
    for comp in _compositions(n, k):
        coeff = fn  # the multinomial coefficient n! / prod(ci!), times prod(c_i**ci)
        for ci in comp:
            coeff //= fact[ci]
        mono = ()
        for i in range(k):
            ci = comp[i]
            if ci:
                coeff = coeff * pows[i][ci]
                mono = mono_mul(mono, mpows[i][ci])
        if coeff == 0:
            continue
        v = out.get(mono, 0) + coeff
        if v == 0:
            out.pop(mono, None)
        else:
            out[mono] = v
    return {m: _norm(c) for m, c in out.items()}


def _fid_of(t):
    return t.fid


def _plain_args(t: Term) -> bool:
    """Whether the arguments of a function or implicit function are names,
    numbers or implicit functions of those (EXPAND leaves such a kernel as is)."""
    for a in t.args[1:] if t.head is FN else t.args[2:]:
        h = a.head
        if h is IMPL:
            if not all(x.head is SYM or x.head is NUM for x in a.args[2:]):
                return False
        elif h is not SYM and h is not NUM:
            return False
    return True


# node -> [its expanded polynomial, the kernels of the expansion that made it
# (by id), then (the ids it uses, their kernels) once asked for, and whether
# kernel powers could interact where it was made], for sums and
# products of at least REMEMBER_MIN monomials; emptied by sweep(), and
# whenever it would hold more than REMEMBER_MAX monomials.
REMEMBER_MIN = 4
REMEMBER_MAX = 50_000
_expanded = term_cache(REMEMBER_MAX)


def _used_kernels(entry: list) -> tuple:
    """(sorted ids, their kernels) that a remembered polynomial uses (found
    when first asked for, and kept in the entry)."""
    used = entry[2]
    if used is None:
        ks = entry[1]
        ids = sorted({i for m in entry[0] for i, _ in m})
        used = entry[2] = (ids, [ks[i] for i in ids])
    return used


_NO_IDS: frozenset = frozenset()
_INTERACTING = frozenset((NUM, ADD, POW))  # kernels whose powers may interact in a product


class PolyContext:
    """Kernel ids for one expansion, and the conversions Term <-> polynomial."""

    def __init__(self) -> None:
        self.kernels: list[Term] = []
        self.index: dict[Term, int] = {}
        self.has_num_kernel = False
        self.in_order = True  # ids so far were given in fid order
        # the ids of the kernels whose powers interact (numbers, sums, symbolic
        # powers); ``may_interact``: such a kernel or a non-integer exponent has been
        # seen, so products are settled (see _settle)
        self.special: set[int] | frozenset = _NO_IDS  # (a set once one is met)
        self.may_interact = False

    def kid(self, k: Term) -> int:
        i = self.index.get(k)
        if i is None:
            i = len(self.kernels)
            if self.in_order and i and k.fid <= self.kernels[-1].fid:
                self.in_order = False
            self.kernels.append(k)
            self.index[k] = i
            if k.head in _INTERACTING:
                if self.special is _NO_IDS:
                    self.special = set()
                self.special.add(i)
                self.may_interact = True
                if k.head is NUM:
                    self.has_num_kernel = True
        return i

    def kernel_poly(self, k: Term) -> dict:
        return {((self.kid(k), 1),): 1}

    def term_poly(self, t: Term) -> dict:
        """The expanded polynomial of a term whose sums are expanded already
        (a canonical result of expanded parts: sums that are factors to
        positive integer powers are multiplied out here)."""
        h = t.head
        if h is NUM:
            return {(): t.args[0]} if t.args[0] != 0 else {}
        if h is MUL:
            mono = []
            sums = []
            for b, e in t.args[1]:
                if type(e) is not int:
                    self.may_interact = True
                if b.head is ADD and e >= 1:  # (A+B)**(5/2) = (A+B)**2 * (A+B)**(1/2)
                    whole = int(e)
                    sums.append(poly_pow(self.term_poly(b), whole))
                    if e == whole:
                        continue
                    e -= whole
                mono.append((self.kid(b), e))
            acc = {tuple(sorted(mono)): t.args[0]}
            if not sums:
                return acc
            for factor in sums:
                acc = poly_mul(acc, factor)
            return self._settle(acc) if self.may_interact else acc
        if h is ADD:
            p: dict = {}
            if t.args[0] != 0:
                p[()] = t.args[0]
            for x, c in t.args[1]:
                poly_add_into(p, self.term_poly(x), c)
            return p
        return self.kernel_poly(t)

    def _settle(self, p: dict) -> dict:
        """``p`` with every monomial in canonical form, as a product of its
        kernels would be: a sum (kept as a kernel under a fractional or
        negative power) whose exponents add up to 1 or more has the whole part
        multiplied out (``s**(1/2)*s**(1/2)`` is ``s``, ``s**(5/2)`` is
        ``s**2*s**(1/2)``), a number's exponent is brought into (0, 1), like
        symbolic powers are merged, an exponent ``Fraction(1, 1)`` is the int 1.
        Only products can need this (exponents add up there), and only when
        such kernels or non-integer exponents are about (the callers look)."""
        bad = [m for m in p if not self._settled(m)]
        if not bad:
            return p
        out = dict(p)
        for m in bad:
            del out[m]
        for m in bad:
            poly_add_into(out, self.term_poly(self._monomial_term(m, p[m])))
        return out

    def _settled(self, m: tuple) -> bool:
        """Whether the monomial ``m`` is in canonical form (see _settle)."""
        special = self.special
        for k, e in m:
            te = type(e)
            if te is not int and (e == int(e) if te is Fraction or te is float else True):
                return False  # Fraction(1, 1), 1.0
            if k in special:
                kern = self.kernels[k]
                h = kern.head
                if h is NUM:
                    if te is not Fraction or not 0 < e < 1:
                        return False
                elif h is ADD:  # (see _check_mul in formac.core.check)
                    if e >= 1:
                        return False
                    k = content(kern)[0]
                    if k != 1 and (te is int or (te is Fraction and k > 0)):
                        return False
                elif te is int:  # POW: to the power 1, and no other power of its base
                    if e != 1:
                        return False
                    base = kern.args[0]
                    numeric = kern.args[1].head is NUM
                    for j, _ in m:
                        other = self.kernels[j]
                        if j != k and other.head is POW and other.args[0] is base and (
                                (other.args[1].head is NUM) is numeric):
                            return False
        return True

    def _monomial_term(self, m: tuple, c) -> Term:
        """The canonical term ``c * prod(kernel**e)`` of a monomial."""
        ks = self.kernels
        return canon.mul_seq([canon.num(c)] + [canon.power(ks[i], canon.num(e)) for i, e in m])

    # ---- Term -> polynomial, expanding everything ------------------------------

    def expand_poly(self, root: Term) -> dict:
        """The fully expanded polynomial of ``root`` (sums distributed, integer
        powers of sums multiplied out, function arguments expanded).

        Large sums and products met on the way are remembered across
        expansions (``_expanded``, emptied by sweep): a later expansion
        that meets one again takes its polynomial, renumbered, instead of
        walking into it (Appendix A's E(1) .. E(7) share the accelerations)."""
        if root._xp:
            return self.term_poly(root)
        cache = _expanded
        nodes = postorder(root, skip=cache)
        # number the kernels in fid order up front where the input shows them
        # (names, functions of names, and those of remembered polynomials), so
        # to_term need not rank them
        plain = [t for t in nodes if t.head is SYM or (
            (t.head is FN or t.head is IMPL) and _plain_args(t))]
        # (held here: a sweep while this runs may empty the cache, and the walk
        # did not enter these nodes)
        hits = {t: cache[t] for t in nodes if t in cache} if cache else {}
        for entry in hits.values():
            plain += _used_kernels(entry)[1]
        plain.sort(key=_fid_of)
        for k in plain:
            self.kid(k)
        memo: dict[Term, dict] = {}
        for node in nodes:
            if hits and node in hits:
                memo[node] = self._adopt(hits[node])
                continue
            p = memo[node] = self._node_poly(node, memo)
            if (node.head is ADD or node.head is MUL) and len(p) >= REMEMBER_MIN:
                cache.put(node, [p, self.kernels, None, self.may_interact], len(p))
        return memo[root]

    def _adopt(self, entry: list) -> dict:
        """A remembered polynomial in this context's ids (the caller has
        numbered its kernels already)."""
        p = entry[0]
        ids, kernels = _used_kernels(entry)
        if entry[3]:  # made where kernel powers could interact: so they can here
            self.may_interact = True
        index = self.index
        new = [index[k] for k in kernels]
        if new == ids:
            return p  # the same ids (polynomials are never changed in place once made)
        tr = dict(zip(ids, new, strict=True))
        if all(a < b for a, b in pairwise(new)):  # same order: monomials stay sorted
            return {tuple([(tr[i], e) for i, e in m]): c for m, c in p.items()}
        return {tuple(sorted([(tr[i], e) for i, e in m])): c for m, c in p.items()}

    def _node_poly(self, node: Term, memo: dict) -> dict:
        h = node.head
        if h is NUM:
            return {(): node.args[0]} if node.args[0] != 0 else {}
        if h is SYM:
            return self.kernel_poly(node)
        if h is FN:
            args = [self.to_term(memo[a]) for a in node.args[1:]]
            return self.term_poly(canon.fn(node.args[0], *args))
        if h is IMPL:
            args = [self.to_term(memo[a]) for a in node.args[2:]]
            return self.kernel_poly(canon.impl(node.args[0], args, node.args[1]))
        if h is POW:
            b = self.to_term(memo[node.args[0]])
            e = self.to_term(memo[node.args[1]])
            return self.term_poly(canon.power(b, e))
        if h is ADD:
            p: dict = {}
            if node.args[0] != 0:
                p[()] = node.args[0]
            for x, c in node.args[1]:
                poly_add_into(p, memo[x], c)
            return p
        # MUL: single-monomial factors are combined into one monomial directly;
        # only factors that are (powers of) sums need polynomial products.
        coeff = node.args[0]
        mono: dict = {}
        sums = []
        for b, e in node.args[1]:
            pb = memo[b]
            if len(pb) == 1:
                (m, c), = pb.items()
                if type(e) is not int:
                    self.may_interact = True
                    if c != 1 or type(c) is not int or len(m) != 1 or m[0][1] != 1:
                        # a non-integer power of anything but a kernel stays whole,
                        # as power() keeps it: (X**2)**(1/2) is not X
                        sums.append(self.term_poly(canon.power(self.to_term(pb),
                                                               canon.num(e))))
                        continue
                elif c != 1:
                    coeff = coeff * numbers.power(c, e)
                for k, ke in m:
                    v = mono.get(k, 0) + ke * e
                    if v == 0:
                        del mono[k]
                    else:
                        mono[k] = v if type(v) is int else _norm(v)
            elif not pb:
                if e < 0:
                    raise FormacZeroDivisionError("division by zero (a factor expands to 0)")
                return {}
            elif type(e) is int and e >= 0:
                sums.append(poly_pow(pb, e))
            else:
                if type(e) is not int:
                    self.may_interact = True
                kern = self.to_term(pb)  # an expanded sum, kept as a kernel base
                k = self.kid(kern)
                mono[k] = _norm(mono.get(k, 0) + e)
        if not mono and coeff == 1 and type(coeff) is int and len(sums) == 1:
            acc = sums[0]  # a power of a sum alone (fresh: nobody else holds it)
        else:
            acc = {tuple(sorted(mono.items())): coeff if type(coeff) is int else _norm(coeff)}
            for factor in sums:
                acc = poly_mul(acc, factor)
                if not acc:
                    return acc
        if self.may_interact:
            return self._settle(acc)
        return acc

    # ---- polynomial -> Term -----------------------------------------------------

    def _to_term_slow(self, p: dict) -> Term:
        ks = self.kernels
        return canon.add_seq(
            [canon.mul_seq([canon.num(c)] + [canon.power(ks[i], canon.num(e)) for i, e in m])
             for m, c in p.items()]
        )

    def to_term(self, p: dict) -> Term:
        """The canonical term of polynomial ``p``.

        Kernels are ranked by ``fid``; a monomial rewritten as ``(rank, exp)``
        pairs sorted by rank then compares exactly as its term's ``okey``
        does, so the sum is sorted on plain int tuples and built directly.
        """
        if self.has_num_kernel:
            return self._to_term_slow(p)
        ks = self.kernels
        if self.in_order:  # the ids already rank the kernels
            ranked = ks
            items = p.items() if type(p) is _Sorted else sorted(p.items())
        else:
            # rank only the kernels p uses (not all of the expansion's: a deep nest
            # of function arguments would make that quadratic)
            used = sorted({i for m in p for i, _ in m})
            order = sorted(used, key=lambda i: ks[i].fid)
            ranked = [ks[i] for i in order]
            if order != used or (used and used[-1] != len(used) - 1):
                rank = {i: r for r, i in enumerate(order)}
                items = [(tuple(sorted([(rank[i], e) for i, e in m])), c) for m, c in p.items()]
            else:
                items = list(p.items())
            items.sort()
        const = 0
        pairs = []
        for m, c in items:
            if not m:
                const = c
                continue
            if c == 0:
                continue
            if len(m) == 1 and m[0][1] == 1:
                t = ranked[m[0][0]]
            else:  # (settled monomials: canonical products)
                t = make(MUL, (1, tuple([(ranked[r], e) for r, e in m])))
            pairs.append((t, c if type(c) is int else _norm(c)))
        if type(const) is not int:
            const = _norm(const)
        if not pairs:
            return canon.num(const)
        if len(pairs) == 1 and const == 0:
            return canon._scaled(pairs[0][1], pairs[0][0])
        return make(ADD, (const if const != 0 else 0, tuple(pairs)))
