"""Graph walks over the term DAG, with an explicit stack (no recursion limit).

Because terms are interned, a term is a DAG: a subterm used many times is one
node.  :func:`postorder` visits each node once, children before parents, so a
pass that memoises on nodes (derivative, substitution, evaluation, printing
with common subexpressions) does its work once per distinct subterm.
"""

from __future__ import annotations

from operator import itemgetter

from formac.core import canon
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, make

__all__ = ["children", "node_count", "postorder", "rebuild", "rebuild_mapped"]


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


def postorder(root: Term, keep=None, *, mask: int | None = None) -> list:
    """Every distinct node of ``root``, each after all of its children.

    With ``keep`` (a predicate), the walk does not enter nodes for which
    ``keep(node)`` is false: they are listed, but not their children.  With
    ``mask``, the same, without a call per node, for nodes whose Bloom mask
    shares no bit with ``mask`` (they hold none of its kernels).
    """
    if keep is not None or mask is not None:
        return _postorder_pruned(root, keep, mask)
    seen: set = set()
    out: list = []
    stack = [root]  # a term to visit, or the 1-tuple (term,) once its children are pushed
    push = stack.append
    pop = stack.pop
    add = seen.add
    while stack:
        t = pop()
        if type(t) is tuple:
            out.append(t[0])
            continue
        if t in seen:
            continue
        add(t)
        h = t.head
        if h is NUM or h is SYM:
            out.append(t)
            continue
        push((t,))
        if h is ADD or h is MUL:
            kids = [x for x, _ in t.args[1]]
        else:
            kids = children(t)
        for c in reversed(kids):  # so children come out in their own order
            if c not in seen:
                push(c)
    return out


def _postorder_pruned(root: Term, keep, mask) -> list:
    seen: set = set()
    out: list = []
    stack = [root]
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
                or (keep is not None and not keep(t))):
            out.append(t)
            continue
        push((t,))
        for c in reversed(children(t)):
            if c not in seen:
                push(c)
    return out


def node_count(root: Term) -> int:
    """Number of distinct nodes (the size of the DAG)."""
    return len(postorder(root))


def _swapped(pairs, new_children, allowed) -> list | None:
    """The ``(child, number)`` pairs with the new children, when every changed
    child has a head in ``allowed`` and all children stay distinct (then the
    node needs no re-collection, only re-sorting); else None.  A child that
    became 0 is left out (the caller decides what 0 means).  Unchanged
    children keep their pair."""
    out = []
    changed = False
    for x, p in zip(new_children, pairs, strict=True):
        if x is p[0]:
            out.append(p)
            continue
        changed = True
        if x is canon.ZERO:
            continue
        h = x.head
        if h not in allowed or (h is MUL and (x.args[0] != 1 or type(x.args[0]) is float)):
            return None
        if h is ADD and canon.content(x)[0] != 1:  # a product's sums are primitive
            return None
        out.append((x, p[1]))
    if changed and len(set(map(_first, out))) != len(out):
        return None
    return out


_first = itemgetter(0)


_FACTORS = frozenset((SYM, FN, IMPL, ADD))  # a primitive ADD only
_SUMMANDS = frozenset((SYM, FN, IMPL, POW, MUL))  # a coefficient-free MUL only


def _fid(p):
    return p[0].fid


def _okey(p):
    return p[0].okey


def rebuild_mapped(t: Term, get) -> Term:
    """``t`` with each child ``c`` replaced by ``get(c, c)`` (a memo's ``get``),
    re-canonicalised; ``t`` itself when no child changed.  The same as
    ``rebuild(t, [get(c, c) for c in children(t)])``, without building the
    list of children for a sum or product."""
    h = t.head
    if h is not ADD and h is not MUL:
        kids = children(t)
        for c in kids:
            if get(c, c) is not c:
                return rebuild(t, [get(c, c) for c in kids])
        return t
    pairs = t.args[1]
    out = None
    allowed = _SUMMANDS if h is ADD else _FACTORS
    for i, p in enumerate(pairs):
        x = p[0]
        y = get(x, x)
        if y is x:
            if out is not None:
                out.append(p)
            continue
        if out is None:
            out = list(pairs[:i])
        if y is canon.ZERO:
            if h is MUL:  # a product with a zero factor: let the canonicaliser decide
                return rebuild(t, [get(c, c) for c, _ in pairs])
            continue
        yh = y.head
        if (yh not in allowed or (yh is MUL and (y.args[0] != 1 or type(y.args[0]) is float))
                or (yh is ADD and canon.content(y)[0] != 1)):
            return rebuild(t, [get(c, c) for c, _ in pairs])
        out.append((y, p[1]))
    if out is None:
        return t
    if len(set(map(_first, out))) != len(out):  # two children became one
        return rebuild(t, [get(c, c) for c, _ in pairs])
    if h is MUL:
        out.sort(key=_fid)
        return make(MUL, (t.args[0], tuple(out)))
    const = t.args[0]
    if len(out) > 1 or (out and const != 0):
        out.sort(key=_okey)
        return make(ADD, (const, tuple(out)))
    return canon.linear_combination(out, const)


def rebuild(t: Term, new_children: list) -> Term:
    """``t`` with its children replaced by ``new_children`` (same order as
    :func:`children`), re-canonicalised."""
    h = t.head
    if h is ADD:
        pairs = _swapped(t.args[1], new_children, _SUMMANDS)
        if pairs is not None:  # kernels renamed or terms gone: the same sum, re-sorted
            const = t.args[0]
            if len(pairs) > 1 or (pairs and const != 0):
                pairs.sort(key=_okey)
                return make(ADD, (const, tuple(pairs)))
            return canon.linear_combination(pairs, const)
        pairs = zip(new_children, t.args[1], strict=True)
        return canon.linear_combination([(x, c) for x, (_, c) in pairs], t.args[0])
    if h is MUL:
        coeff = t.args[0]
        pairs = _swapped(t.args[1], new_children, _FACTORS)
        if pairs is not None and len(pairs) == len(t.args[1]):
            # kernels renamed: the same product, re-sorted
            pairs.sort(key=_fid)
            return make(MUL, (coeff, tuple(pairs)))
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
