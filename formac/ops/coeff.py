"""COEFF, HIGHPOW and LOWPOW: questions about powers of one kernel.

All three look at the *expanded* form of their argument: they expand it
first (as EXPAND would), so ``COEFF((A+B)**2, A)`` is ``2*B`` whether or not
the caller expanded.  They never return 0 just because the input was not
expanded (SymPy's ``coeff`` does).

The second argument must be a kernel or an integer power of one: an atom
(``MR``), a subscripted name (``UD(3)``), a function reference (``SIN(Q)``),
an implicit function or derivative kernel (``U(3)(1).(T)``), or such a kernel
raised to an integer (``A**2``; the part free of ``A`` is ``COEFF(E, A, 0)``,
since ``A**0`` is simplified to 1 before COEFF sees it).
Anything else (a number, a sum, a product of two kernels) raises
:class:`~formac.errors.NotAKernelError`.
"""

from __future__ import annotations

from formac.core.canon import ONE, build_add, coeff_rest, num, product_of
from formac.core.term import (
    ADD,
    FN,
    IMPL,
    MASK_BITS,
    MUL,
    NUM,
    POW,
    SYM,
    Term,
    mark_expanded,
    term_cache,
)
from formac.errors import FormacEvalError, NotAKernelError
from formac.ops.poly import PolyContext

__all__ = ["coeff", "coeff_list", "coeff_list_entry", "highpow", "kernel_and_power", "lowpow"]

KERNEL_HEADS = (SYM, FN, IMPL, POW)


def kernel_and_power(k: Term, n=None, what: str = "COEFF") -> tuple[Term, object]:
    """Split a COEFF-style second argument into ``(kernel, exponent)``."""
    if k.head in KERNEL_HEADS:
        return k, (1 if n is None else n)
    if k.head is MUL and k.args[0] == 1 and len(k.args[1]) == 1:
        base, e = k.args[1][0]
        if base.head in KERNEL_HEADS:
            if n is None:
                return base, e
            raise NotAKernelError(
                f"{what}: the second argument {k} is a power of the kernel {base}, and an "
                f"exponent {n} is given as well: give the kernel and one exponent, "
                f"{what}(E, {base}, {num(e * n)})")
    if k.head is NUM and k.args[0] == 1 and n is None:
        raise NotAKernelError(
            f"{what}: the second argument is the number 1, not a kernel (K**0 is 1 before "
            "COEFF sees it: write COEFF(E, K, 0) for the part free of K)")
    if k.head is MUL:
        kind = "a product" if len(k.args[1]) > 1 else "a multiple of a kernel power"
    else:
        kind = {NUM: "a number", ADD: "a sum"}.get(k.head, k.head)
    raise NotAKernelError(
        f"{what} needs a kernel or a kernel power as its second argument, got {kind}: {k} "
        "(a kernel is an atom, a subscripted name, a function reference or an implicit "
        "function)"
    )


def coeff(t: Term, k: Term, n=None) -> Term:
    """COEFF(t, k) or COEFF(t, k**n): the coefficient of ``k**n`` in EXPAND(t).

    ``n`` may also be given separately (``coeff(t, k, 2)``).  ``n = 0`` gives the
    terms free of ``k``.
    """
    kern, e = kernel_and_power(k, n)
    if t._xp:
        return _coeff_expanded(t, kern, e)
    ctx = PolyContext()
    p = ctx.expand_poly(t)
    i = ctx.index.get(kern)
    out: dict = {}
    for m, c in p.items():
        found = 0
        rest = m
        if i is not None:
            for j, (kid, ke) in enumerate(m):
                if kid == i:
                    found = ke
                    rest = m[:j] + m[j + 1 :]
                    break
        if found == e:
            out[rest] = out.get(rest, 0) + c
    r = ctx.to_term({m: c for m, c in out.items() if c != 0})
    mark_expanded(r)  # a coefficient of an expanded form is expanded
    return r


def _expanded_members(t: Term):
    """(constant, ((monomial, coefficient), ...)) of a term in expanded form."""
    if t.head is ADD:
        return t.args[0], t.args[1]
    if t.head is NUM:
        return t.args[0], ()
    c, rest = coeff_rest(t)
    return 0, ((rest, c),)


def _split(x: Term, kern: Term):
    """(exponent of kern in monomial x, x without kern)."""
    if x is kern:
        return 1, ONE
    if x.head is MUL:
        pairs = x.args[1]
        for j, (b, be) in enumerate(pairs):
            if b is kern:
                return be, product_of(pairs[:j] + pairs[j + 1 :])
    return 0, x


def _coeff_expanded(t: Term, kern: Term, e) -> Term:
    # t is already a sum of distinct monomials: read the coefficient off directly
    const, members = _expanded_members(t)
    bits = kern.mask
    found: dict = {}  # monomial without kern -> its coefficient
    rest_const = const if e == 0 else 0
    for x, c in members:
        if x.mask & bits != bits:  # the Bloom mask proves kern is not in x
            if e == 0:
                found[x] = c
            continue
        xe, rest = _split(x, kern)
        if xe == e:
            if rest is ONE:
                rest_const += c
            else:
                found[rest] = c  # distinct monomials less the same power of kern stay distinct
    r = build_add(rest_const, found)
    mark_expanded(r)
    return r


def coeff_list(t: Term, kernels) -> tuple[list, Term]:
    """COEFF of many kernels in one pass: ``([COEFF(t, k) for k in kernels],
    the part of EXPAND(t) free of every kernel)``.

    Each ``k`` is a kernel or a kernel power, as COEFF's second argument.
    The expanded sum is read once, whatever the number of kernels: each
    factor of a monomial is looked up in a table of the kernels (the Bloom
    masks, which fill up beyond a hundred kernels or so, are used only while
    they can still prove a monomial free of all of them).  A monomial that
    holds two of the kernels (``A*B``) goes to both coefficients, as COEFF
    gives it; so for an ``E`` linear in the kernels, ``E`` is the remainder
    plus the sum of each coefficient times its kernel.

    >>> from formac import parse
    >>> cs, rest = coeff_list(parse("(A+B+C)*(1+D)"), [parse("A"), parse("B")])
    >>> [str(c) for c in cs], str(rest)
    (['1+D', '1+D'], 'C+C*D')
    """
    wanted: dict = {}  # kernel -> [(position, exponent), ...] (never 0: K**0 is 1)
    bits = 0
    for pos, k in enumerate(kernels):
        kern, e = kernel_and_power(k, None, "COEFF_LIST")
        wanted.setdefault(kern, []).append((pos, e))
        bits |= kern.mask
    if not t._xp:
        return _coeff_list_poly(t, wanted, len(kernels))
    const, members = _expanded_members(t)
    found: list[dict] = [{} for _ in kernels]  # monomial without the kernel -> coefficient
    consts = [0] * len(kernels)
    rest: dict = {}
    proves = bits.bit_count() < MASK_BITS // 2  # can the masks still prove anything?
    get = wanted.get
    for x, c in members:
        if proves and not x.mask & bits:
            rest[x] = c
            continue
        if x.head is MUL:
            pairs = x.args[1]
            free = True
            for j, (b, be) in enumerate(pairs):
                ps = get(b)
                if ps is None:
                    continue
                free = False
                for pos, e in ps:
                    if e == be:
                        other = product_of(pairs[:j] + pairs[j + 1:])
                        if other is ONE:
                            consts[pos] += c
                        else:
                            found[pos][other] = c  # (distinct monomials stay distinct)
            if free:
                rest[x] = c
            continue
        ps = get(x)
        if ps is None:
            rest[x] = c
            continue
        for pos, e in ps:
            if e == 1:
                consts[pos] += c
    return _expanded_parts([build_add(k, d) for k, d in zip(consts, found, strict=True)],
                           build_add(const, rest))


def _coeff_list_poly(t: Term, wanted: dict, n: int) -> tuple[list, Term]:
    """:func:`coeff_list` of a term not in expanded form: the split is read
    off its expanded polynomial, so the expanded sum itself is never built
    (only the parts are): the same parts as splitting ``expand(t)``, since
    a monomial less a kernel is the product of the factors left."""
    ctx = PolyContext()
    p = ctx.expand_poly(t)
    index = ctx.index
    ids = {index[k]: ps for k, ps in wanted.items() if k in index}
    found: list[dict] = [{} for _ in range(n)]  # monomial without the kernel -> coefficient
    rest: dict = {}
    get = ids.get
    for m, c in p.items():
        free = True
        for j, (kid, ke) in enumerate(m):
            ps = get(kid)
            if ps is None:
                continue
            free = False
            for pos, e in ps:
                if e == ke:
                    found[pos][m[:j] + m[j + 1:]] = c  # (distinct monomials stay distinct)
        if free:
            rest[m] = c
    return _expanded_parts([ctx.to_term(d) for d in found], ctx.to_term(rest))


def _expanded_parts(coefficients: list, rest: Term) -> tuple[list, Term]:
    """The result of :func:`coeff_list`, each part marked expanded (the parts
    of an expanded form are expanded)."""
    for r in (*coefficients, rest):
        mark_expanded(r)
    return coefficients, rest


# (t, kernels) -> coeff_list(t, kernels), for COEFF_LIST(E, I, K1, ..., KN): a
# script asks for the N + 1 parts of one split one at a time
_splits = term_cache(limit=1_000_000)


def coeff_list_entry(t: Term, i: int, kernels) -> Term:
    """COEFF_LIST(t, i, k1, ..., kn): the coefficient of ``k_i``
    (``coeff_list(t, kernels)[0][i - 1]``), or for ``i = 0`` the part free of
    every kernel.  The split is kept (in a cache the sweep empties, of at
    most a million monomials), so asking for every part reads ``t`` once."""
    kernels = tuple(kernels)
    if not 0 <= i <= len(kernels):
        raise FormacEvalError(
            f"COEFF_LIST: the position {i} is not 0 (the part free of the kernels) or the "
            f"number of one of the {len(kernels)} kernel(s)")
    key = (t, kernels)
    parts = _splits.get(key)
    if parts is None:
        cs, rest = coeff_list(t, kernels)
        parts = (rest, *cs)
        _splits.put(key, parts, 1 + len(t.args[1]) if t.head is ADD else 1)
    return parts[i]


def _exponents(t: Term, k: Term, what: str) -> list:
    kern, _ = kernel_and_power(k, None, what)
    if t._xp:
        const, members = _expanded_members(t)
        exps = [_split(x, kern)[0] for x, _ in members] + ([0] if const != 0 else [])
        return exps or [0]
    ctx = PolyContext()
    p = ctx.expand_poly(t)
    i = ctx.index.get(kern)
    exps = []
    for m in p:
        e = 0
        for kid, ke in m:
            if kid == i:
                e = ke
                break
        exps.append(e)
    return exps or [0]


def highpow(t: Term, k: Term):
    """HIGHPOW(t, k): the highest exponent of kernel ``k`` in EXPAND(t) (0 if absent)."""
    return max(_exponents(t, k, "HIGHPOW"))


def lowpow(t: Term, k: Term):
    """LOWPOW(t, k): the lowest exponent of kernel ``k`` in EXPAND(t) (0 if some
    term is free of it)."""
    return min(_exponents(t, k, "LOWPOW"))
