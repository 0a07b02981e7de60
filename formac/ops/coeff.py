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
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, mark_expanded
from formac.errors import NotAKernelError
from formac.ops.poly import PolyContext

__all__ = ["coeff", "highpow", "kernel_and_power", "lowpow"]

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
