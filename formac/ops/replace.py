"""REPLACE: sequential substitution, as the paper defines it.

``REPLACE(E1, A1, B1, A2, B2, ...)``: every occurrence of ``A1`` in ``E1`` is
replaced by ``B1`` giving ``E2``; then ``A2`` by ``B2`` in ``E2``; and so on.
Each pair sees the result of the one before (so ``REPLACE(X, A, B, B, C)``
turns ``A`` into ``C``).  What "occurrence" means depends on the target:

* a **kernel** (atom, subscripted name, function reference, implicit function
  or derivative kernel): every node equal to it, anywhere, including inside
  function arguments.  ``REPLACE(E, SIN(Q.(T)), SQ)``.
* a **power or product of kernels** (``CQ**2``, ``A*B``, ``A**2*B``; numeric
  coefficient 1): the *divisibility rule*.  In every product whose factors
  contain the target ``t`` times (the least quotient of exponents, floored),
  the target is divided out ``t`` times and ``B**t`` multiplied in:
  ``REPLACE(CQ**3, CQ**2, 1-SQ**2)`` is ``CQ*(1-SQ**2)``, and ``CQ**5`` gives
  ``CQ*(1-SQ**2)**2``.  The rule is applied again while the result still
  contains the target (a fixpoint), at most ``max_count`` passes.  SymPy's
  ``subs`` leaves ``CQ**3`` alone; REDUCE's ``LET`` and Maxima's ``letsimp``
  behave like this rule.

  Rational exponents follow the same rule, with exponents of the same sign
  only: with the target ``X**(1/2)`` and the value ``L``, ``X**(1/2)`` is
  ``L``, ``X**(3/2)`` is ``L**3``, ``X**(7/4)`` is ``L**3*X**(1/4)``, a bare
  ``X`` (``X**1``, in a sum or a function's argument) is ``L**2``, while
  ``X**(1/3)``, ``X**(-1/2)`` and ``X**A`` hold no whole ``X**(1/2)`` and
  stay.  A power is matched as a whole, before anything inside it: the ``X``
  of ``X**(3/2)`` is not rewritten on its own first (that gave
  ``(L**2)**(3/2)``, which is not ``L**3`` when ``L`` is negative, and the
  value may be any expression: ``SIN(Q)``).
* a **sum** (``A+B``): literal sub-sums.  In every sum whose terms include all
  of the target's terms with one common ratio ``r`` (``2*A+2*B+C`` contains
  ``A+B`` with ``r = 2``), those terms are replaced by ``r*B1``.  A sum that
  holds only some of them is left alone; nothing is re-arranged to make a
  match.
* a number cannot be a target.

``literal=True`` replaces only nodes identical to the target (no
divisibility, no sub-sums): ``REPLACE(CQ**3, CQ**2, X, literal)`` leaves
``CQ**3``.
"""

from __future__ import annotations

from functools import partial

from formac.core import canon
from formac.core.graph import children, postorder, rebuild_mapped
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, term_cache
from formac.errors import FormacEvalError, ReplaceLimitError

__all__ = ["replace", "replace_all", "replace_args"]

MAX_COUNT = 100


def _substitute(root: Term, f, bits: int, old: Term | None = None,
                new: Term | None = None, memo: dict | None = None,
                targets: dict | None = None) -> Term:
    """Rebuild ``root`` bottom-up, where ``f(node, rebuilt)`` may return a
    replacement for a node (``rebuilt`` is the node with new children); with
    ``f`` None, the node ``old`` is replaced by ``new`` (a kernel target), or
    every node that is a key of ``targets`` by its value, all at once (what
    is inside a target is not entered).  Subterms whose mask lacks any of
    ``bits`` (the kernels of one target) or, with ``targets``, has none of
    them (the bits of many targets) cannot hold a target: they are neither
    entered nor offered to ``f``.  (Not ``graph.postorder``: the walk is
    fused with the rebuild and prunes on the masks, which REPLACE's many
    passes feel: about 2 % of Appendix A.)  ``memo`` may hold the results of
    earlier calls with the same ``f``, ``old`` and ``new``."""
    every = targets is None  # all of the bits, or any of them
    if (root.mask & bits != bits) if every else not root.mask & bits:
        return root
    if memo is None:
        memo = {}
    get = memo.get
    stack: list = [root]  # a node to enter, or (node,) once its children are pushed
    push = stack.append
    pop = stack.pop
    while stack:
        t = pop()
        if type(t) is tuple:
            t = t[0]
            rebuilt = rebuild_mapped(t, get)
        else:
            if t in memo:
                continue
            if t is old:  # a kernel target: what is inside it does not matter
                memo[t] = new
                continue
            if not every and t in targets:
                memo[t] = targets[t]
                continue
            h = t.head
            if h is not SYM and h is not NUM:
                push((t,))
                if h is ADD or h is MUL:
                    for c, _ in t.args[1]:
                        if ((c.mask & bits == bits) if every else c.mask & bits) and c not in memo:
                            push(c)
                else:
                    for c in children(t):
                        if ((c.mask & bits == bits) if every else c.mask & bits) and c not in memo:
                            push(c)
                continue
            rebuilt = t
        if f is None:
            memo[t] = rebuilt
        else:
            r = f(t, rebuilt)
            memo[t] = rebuilt if r is None else r
    return memo[root]


def _as_power(base: Term, get, c: Term, default):
    """A memo's ``get`` for rebuilding a power of ``base``, where ``base``
    stands for itself (a partial, not a closure: no cell variables)."""
    return c if c is base else get(c, default)


# (old, new) -> {node: node with old replaced by new}, across calls: a script
# replaces the same kernel in many values that share subterms (SQUISH's U(J).(T)
# in every velocity, Y(J)'s UD(K) in every E(J)); emptied by sweep().
_kernel_memos = term_cache()


def _replace_kernel(t: Term, old: Term, new: Term) -> Term:
    memo = _kernel_memos.get((old, new))
    if memo is None:
        memo = _kernel_memos[(old, new)] = {}
    return _substitute(t, None, old.mask, old, new, memo)


def _times(have, want) -> int:
    """How many whole times exponent ``want`` fits in ``have`` (same sign only)."""
    if want > 0:
        return int(have // want) if have > 0 else 0
    return int(have // want) if have < 0 else 0


def _replace_monomial(t: Term, old: Term, new: Term) -> Term:
    target = old.args[1]
    # a bare occurrence of a base can hold a whole target only when that is a
    # lone base to a power in (0, 1): X holds X**(1/2) twice, never CQ**2 or A*B
    memo = None
    base = None
    if len(target) == 1 and 0 < target[0][1] < 1:
        base = target[0][0]
        memo = {}
        as_power = partial(_as_power, base, memo.get)

    def f(node, rebuilt):
        # a power is matched as a whole: where the target's base is a factor of a
        # product or the base of a power, that power of it is what counts, not
        # the base rewritten on its own (memo has a bare X as L**2 for X**(1/2));
        # None: rebuilt as it is
        kept = None
        if base is not None:
            h = node.head
            if h is MUL and any(b is base for b, _ in node.args[1]):
                rebuilt = kept = rebuild_mapped(node, as_power)
            elif h is POW and node.args[0] is base:
                return rebuild_mapped(node, as_power)  # (a symbolic power holds none)
        if rebuilt.head is MUL:
            fac = dict(rebuilt.args[1])
        elif rebuilt.head in (SYM, FN, IMPL, POW) or rebuilt is base:
            fac = {rebuilt: 1}
        else:
            return kept
        k = None
        for b, e in target:
            have = fac.get(b)
            if have is None:
                return kept
            n = _times(have, e)
            k = n if k is None else min(k, n)
            if k <= 0:
                return kept
        divided = canon.mul_seq([rebuilt] + [canon.power(b, canon.num(-e * k)) for b, e in target])
        return canon.mul(divided, canon.power(new, canon.num(k)))

    if t.head is ADD and len(target) == 1:
        r = _replace_power_in_sum(t, target[0], f)
        if r is not None:
            return r
    return _substitute(t, f, old.mask, memo=memo)


def _replace_power_in_sum(t: Term, target: tuple, f) -> Term | None:
    """The divisibility rule for ``k**n`` (k a name, n an integer >= 2) in a
    sum of names and products of names (what EXPAND gives: ``CQ**2`` in
    X(J,K)), read off the summands directly.  The result is the general
    walk's, which would offer each summand to ``f`` and rebuild the sum from
    the changed ones.  None when the sum is not of that shape."""
    k, n = target
    if type(n) is not int or n < 2 or k.head is not SYM:
        return None  # (a bare k matches k**(1/2): that takes the walk)
    bits = k.mask
    changed: dict = {}
    for x, _ in t.args[1]:
        if x.mask & bits != bits:
            continue
        if x.head is MUL:
            hit = False
            for b, e in x.args[1]:
                if b is k:
                    hit = e >= n
                elif b.head is not SYM and b.mask & bits == bits:
                    return None  # k may be inside a function or a sum
            if hit:
                y = f(x, x)
                if y is not None:
                    changed[x] = y
        elif x.head is not SYM:
            return None
    return rebuild_mapped(t, changed.get) if changed else t


def _replace_sum(t: Term, old: Term, new: Term) -> Term:
    tconst, tpairs = old.args

    def f(node, rebuilt):
        if rebuilt.head is not ADD:
            return None
        const, pairs = rebuilt.args
        have = dict(pairs)
        t0, c0 = tpairs[0]
        if t0 not in have:
            return None
        r = have[t0] / c0 if type(have[t0]) is float or type(c0) is float else canon.numbers.div(
            have[t0], c0)
        for tt, cc in tpairs:
            if tt not in have or have[tt] != r * cc:
                return None
        if tconst != 0 and const != r * tconst:
            return None
        rest = [canon.num(const - r * tconst)]
        rest += [canon.mul(canon.num(c), x) for x, c in pairs if x not in dict(tpairs)]
        rest.append(canon.mul(canon.num(r), new))
        return canon.add_seq(rest)

    return _substitute(t, f, old.mask)


def _contains_any(t: Term, bases) -> bool:
    bases = [b for b in bases if b.mask & t.mask == b.mask]  # (the others cannot be in t)
    if not bases:
        return False
    nodes = set(postorder(t))
    return any(b in nodes for b in bases)


def _replace_one(t: Term, old: Term, new: Term, literal: bool, max_count: int) -> Term:
    h = old.head
    if h is NUM:
        raise FormacEvalError(f"REPLACE: a number ({old}) cannot be a target")
    if h is MUL and not literal and old.args[0] != 1:
        raise FormacEvalError(
            f"REPLACE: the target {old} has a numeric coefficient; "
            "replace the product without it")
    if t.mask & old.mask != old.mask:
        return t  # the Bloom masks prove that the target is not in t
    if literal or h in (SYM, FN, IMPL, POW):
        return _replace_kernel(t, old, new)
    if h is MUL:
        bases = [b for b, _ in old.args[1]]
        again = _contains_any(new, bases)
        for _ in range(max_count):
            r = _replace_monomial(t, old, new)
            if r is t or not again:
                return r
            t = r
        raise ReplaceLimitError(
            f"REPLACE of {old} by {new} still applies after {max_count} passes")
    if h is ADD:
        return _replace_sum(t, old, new)
    raise AssertionError(h)  # pragma: no cover


def replace(t: Term, *pairs, literal: bool = False, max_count: int = MAX_COUNT) -> Term:
    """REPLACE(t, old1, new1, old2, new2, ...), applied one pair after another.

    >>> from formac import parse
    >>> str(replace(parse("CQ**3"), parse("CQ**2"), parse("1-SQ**2")))
    'CQ*(1-SQ**2)'
    """
    return _replace_pairs(t, pairs, 0, literal, max_count)


def replace_args(args, literal: bool = False, max_count: int = MAX_COUNT) -> Term:
    """REPLACE with its arguments in one sequence, as a script gives them:
    ``[E, old1, new1, ...]`` (no copy of the pairs is made)."""
    return _replace_pairs(args[0], args, 1, literal, max_count)


def replace_all(t: Term, *pairs) -> Term:
    """REPLACE_ALL(t, old1, new1, old2, new2, ...): every target replaced at
    once, in one walk; a value is not looked at again, so
    ``replace_all(A+2*B, A, B, B, A)`` swaps A and B (``2*A+B``) where
    :func:`replace`, pair after pair, gives ``3*A``.  A target is matched as
    a node, as :func:`replace` matches a kernel (and as its literal mode
    matches a product or a sum); a target inside another target (``A`` in
    ``SIN(A)``) is not replaced there: the outer one is.

    >>> from formac import parse
    >>> str(replace_all(parse("A+2*B"), parse("A"), parse("B"), parse("B"), parse("A")))
    '2*A+B'
    """
    targets = _pairs_of("REPLACE_ALL", pairs, 0)
    bits = 0
    for old, new in list(targets.items()):
        if old.head is NUM:
            raise FormacEvalError(f"REPLACE_ALL: a number ({old}) cannot be a target")
        if old is new:
            del targets[old]
        else:
            bits |= old.mask
    if not targets:
        return t
    if len(targets) == 1:
        ((old, new),) = targets.items()
        return _replace_kernel(t, old, new)
    return _substitute(t, None, bits, targets=targets)


def replace_all_args(args) -> Term:
    """REPLACE_ALL with its arguments in one sequence, as a script gives them."""
    return replace_all(args[0], *args[1:])


def _check_pairs(what: str, seq, first: int) -> None:
    if (len(seq) - first) % 2:
        raise FormacEvalError(
            f"{what} needs pairs of (old, new) after the expression; got {len(seq) - first} "
            "argument(s) there, an odd number")


def _pairs_of(what: str, seq, first: int) -> dict:
    """{old: new} of the pairs ``seq[first], seq[first + 1], ...``; a target
    given twice with two values is an error."""
    _check_pairs(what, seq, first)
    out: dict = {}
    for k in range(first, len(seq), 2):
        old, new = canon.as_term(seq[k]), canon.as_term(seq[k + 1])
        if out.get(old, new) is not new:
            raise FormacEvalError(
                f"{what}: the target {old} is given two values, {out[old]} and {new}")
        out[old] = new
    return out


def _replace_pairs(t: Term, seq, first: int, literal: bool, max_count: int) -> Term:
    """``t`` with the pairs ``seq[first], seq[first + 1], ...`` applied in turn."""
    _check_pairs("REPLACE", seq, first)
    for k in range(first, len(seq), 2):
        old = seq[k]
        new = seq[k + 1]
        if type(old) is not Term:
            old = canon.as_term(old)
        if type(new) is not Term:
            new = canon.as_term(new)
        t = _replace_one(t, old, new, literal, max_count)
    return t
