"""Graph walks over the term DAG, with an explicit stack (no recursion limit).

Because terms are interned, a term is a DAG: a subterm used many times is one
node.  :func:`postorder` visits each node once, children before parents, so a
pass that memoises on nodes (derivative, substitution, evaluation, printing
with common subexpressions) does its work once per distinct subterm.
"""

from __future__ import annotations

from bisect import bisect_left

from formac.core import canon, numbers
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, make

__all__ = ["children", "leaves", "needed", "node_count", "postorder", "rebuild",
           "rebuild_mapped"]


def children(t: Term):
    """The sub-terms of ``t`` (a ``MUL``'s bases, an ``ADD``'s terms, a
    function's arguments), as a sequence.  The name of an implicit function is
    not a child: replacing the atom ``U(3)`` does not rename ``U(3).(T)``."""
    h = t.head
    if h is ADD or h is MUL:
        return [x for x, _ in t.args[1]]
    if h is FN:
        return t.args[1:]
    if h is IMPL:
        return t.args[2:]
    if h is POW:
        return t.args
    return ()


def postorder(root: Term, keep=None, *, mask: int | None = None, skip=None) -> list:
    """Every distinct node of ``root``, each after all of its children.

    With ``keep`` (a predicate), the walk does not enter nodes for which
    ``keep(node)`` is false: they are listed, but not their children.  With
    ``mask``, the same, without a call per node, for nodes whose Bloom mask
    shares no bit with ``mask`` (they hold none of its kernels); with
    ``skip`` (a set or dict), for the nodes in it.
    """
    seen: set = set()
    out: list = []
    stack = [root]  # a term to visit, or the 1-tuple (term,) once its children are pushed
    push = stack.append
    pop = stack.pop
    while stack:
        t = pop()
        if type(t) is tuple:
            out.append(t[0])
            continue
        if t in seen:
            continue
        seen.add(t)
        if (t.head is NUM or t.head is SYM or (mask is not None and not t.mask & mask)
                or (skip is not None and t in skip) or (keep is not None and not keep(t))):
            out.append(t)
            continue
        push((t,))
        for c in reversed(children(t)):  # so children come out in their own order
            if c not in seen:
                push(c)
    return out


def leaves(root: Term, seen: set | None = None) -> list:
    """The distinct names (SYM) and implicit functions (IMPL) of ``root``, the
    first met first, not entering an implicit function; nodes already in
    ``seen`` (a set, updated) are skipped with what is below them."""
    seen = set() if seen is None else seen
    out = []
    stack = [root]
    while stack:
        x = stack.pop()
        if x in seen:
            continue
        seen.add(x)
        if x.head is SYM or x.head is IMPL:
            out.append(x)
        elif x.head is not NUM:
            stack.extend(reversed(children(x)))
    return out


def needed(roots, values) -> set:
    """The names of ``values`` (a mapping name -> its term: the quantities a
    routine computes) that ``roots`` read, directly or through each other."""
    out: set = set()
    seen: set = set()  # (one walk for all: what it met before, it has looked below)
    stack = [t for root in roots for t in leaves(root, seen) if t in values]
    while stack:
        t = stack.pop()
        if t not in out:
            out.add(t)
            stack += [x for x in leaves(values[t], seen) if x in values]
    return out


def node_count(root: Term) -> int:
    """Number of distinct nodes (the size of the DAG)."""
    return len(postorder(root))


_FACTORS = frozenset((SYM, FN, IMPL, ADD))  # a primitive ADD only
_SUMMANDS = frozenset((SYM, FN, IMPL, POW, MUL))  # a coefficient-free MUL only


def rebuild(t: Term, new_children: list) -> Term:
    """``t`` with its children replaced by ``new_children`` (same order as
    :func:`children`), re-canonicalised."""
    h = t.head
    if h is ADD or h is MUL:  # their children are distinct: a map says it all
        return rebuild_mapped(t, dict(zip(children(t), new_children, strict=True)).get)
    return _recollected(t, new_children)


def rebuild_mapped(t: Term, get) -> Term:
    """``t`` with each child ``c`` replaced by ``get(c, c)`` (a memo's ``get``),
    re-canonicalised; ``t`` itself when no child changed.

    A sum or product whose changed children are still kernels (or, in a sum,
    coefficient-free products; in a product, primitive sums) and still
    distinct is the same node re-sorted, and is built directly: what the
    canonicalising constructors would build.  In a sum, a
    summand that became a number joins the constant and one that became
    ``c*x`` adds ``c`` to its coefficient; a product with a factor that
    became 0 is 0.  Anything else (and anything with a float coefficient) is
    collected again by the canonicalising constructors."""
    h = t.head
    if h is not ADD and h is not MUL:
        kids = children(t)
        for c in kids:
            if get(c, c) is not c:
                return _recollected(t, [get(c, c) for c in kids])
        return t
    pairs = t.args[1]
    kept = None  # the unchanged pairs (in order), once a child has changed
    fresh = []  # the changed ones
    const = None  # a sum's new constant, once a summand has become a number
    allowed = _SUMMANDS if h is ADD else _FACTORS
    for i, p in enumerate(pairs):
        x = p[0]
        y = get(x, x)
        if y is x:
            if kept is not None:
                kept.append(p)
            continue
        if kept is None:
            kept = list(pairs[:i])
        yh = y.head
        if yh is NUM or (yh is MUL and y.args[0] != 1):
            c = y.args[0]
            if type(c) is float or type(p[1]) is float or type(t.args[0]) is float:
                return _recollected(t, [get(x, x) for x, _ in pairs])  # (floats: the long way)
            if h is MUL:
                if yh is NUM and c == 0 and _vanishes(pairs, get):
                    return canon.ZERO  # a factor became 0
                return _recollected(t, [get(x, x) for x, _ in pairs])
            if yh is NUM:  # a summand became a number: it joins the constant
                const = (t.args[0] if const is None else const) + p[1] * c
                continue
            c, y = canon.coeff_rest(y)  # a summand became c*y: c joins its coefficient
            fresh.append((y, numbers.normalize(c * p[1])))
            continue
        if yh not in allowed or (yh is MUL and type(y.args[0]) is float) or (
                yh is ADD and canon.content(y)[0] != 1):
            return _recollected(t, [get(c, c) for c, _ in pairs])
        fresh.append((y, p[1]))
    if kept is None:
        return t
    # the changed pairs go in their places (the others are in order already);
    # one that meets an equal key meets the same term: two children became one
    key = canon._fid if h is MUL else canon._okey
    for q in fresh:
        if h is MUL and len(kept) < 8:  # a few factors: compared in place, no key calls
            f = q[0].fid
            j = 0
            for p in kept:
                if p[0].fid >= f:
                    break
                j += 1
        else:
            j = bisect_left(kept, key(q), key=key)
        if j < len(kept) and kept[j][0] is q[0]:
            return _recollected(t, [get(c, c) for c, _ in pairs])
        kept.insert(j, q)
    if h is MUL:
        if len(kept) == 1 and kept[0][1] == 1 and kept[0][0].head is ADD:
            return canon.mul(canon.num(t.args[0]), kept[0][0])  # c*(A+B) is distributed
        return make(MUL, (t.args[0], tuple(kept)))
    if const is None:
        const = t.args[0]
    else:
        const = numbers.normalize(const)
    if len(kept) > 1 or (kept and const != 0):
        return make(ADD, (const, tuple(kept)))
    return canon.linear_combination(kept, const)


def _vanishes(pairs, get) -> bool:
    """Whether a product whose factors become ``get(b, b)`` is the exact 0
    without more ado: every factor that changes becomes the exact 0 and has a
    positive integer exponent (``0**-1`` must still raise, and a factor that
    became ``1.5*A`` would make the product the float 0.0)."""
    for b, e in pairs:
        y = get(b, b)
        if y is not b and not (y is canon.ZERO and type(e) is int and e > 0):
            return False
    return True


def _recollected(t: Term, new_children: list) -> Term:
    """``t`` with new children, built by the canonicalising constructors."""
    h = t.head
    if h is ADD:
        pairs = zip(new_children, t.args[1], strict=True)
        return canon.linear_combination([(x, c) for x, (_, c) in pairs], t.args[0])
    if h is MUL:
        coeff = t.args[0]
        d: dict = {}
        for x, (_, e) in zip(new_children, t.args[1], strict=True):
            coeff = canon.mul_into(coeff, d, x if e == 1 else canon.power(x, canon.num(e)))
        return canon.build_mul(coeff, d)
    if h is FN:
        return canon.fn(t.args[0], *new_children)
    if h is IMPL:
        return canon.impl(t.args[0], new_children, t.args[1])
    if h is POW:
        return canon.power(new_children[0], new_children[1])
    return t
