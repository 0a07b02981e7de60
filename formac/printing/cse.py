"""Common subexpressions from the term DAG, the statement schedule of a routine,
and operation counts.

Terms are hash-consed, so a subterm that occurs many times in a deck is one
node of one DAG.  :func:`schedule` turns a list of assignments into the steps
of a routine; with ``cse=True`` every node that the printed code would
otherwise spell out more than once becomes a temporary:

* a node is *shared* when it is referenced more than once: as a child of
  several nodes (each occurrence in :func:`formac.core.graph.children`
  counts), or as the whole right-hand side of several assignments (the
  symmetric ``X(1,2)`` and ``X(2,1)`` of Appendix B are one node);
* leaves (numbers, atoms, subscripted names, implicit functions and their
  derivative kernels such as ``Q(1).(T)``) are never temporaries; every other
  node costs at least one operation, so every shared non-leaf is worth one;
* a node that reads a variable the routine assigns is never a temporary (its
  value depends on where it is computed), unless the routine is in *single
  assignment* form (``single=True``: each variable is assigned once, before
  it is read, so its value is the same wherever it is read);
* a shared node that is first needed as the whole value of a variable
  assigned once lives in that variable: ``X(2,1) = X(1,2)``;
* the other temporaries are named ``T1, T2, ...`` in postorder of the
  assignments taken in order (children before parents), and each is assigned
  just before the first statement that uses it.  The prefix ``T`` grows
  (``TT1``...) if a name of the routine already looks like a temporary.
  Nothing depends on hashes or ids, so the output is byte-stable.

Products and sums also reuse whole nodes of the DAG (:func:`_covers`): a
product whose factors include all the factors of another product of the DAG
(``B(1)*CQ*R(2)`` and ``CQ*R(2)``), or a sum whose terms include all the terms
of another sum, is printed with that node as one factor or term, which then
becomes a temporary; a power ``b**n`` (``n >= 2``) found in several products
is such a node too.  Apart from those powers this only looks up nodes that
already exist (the products (sums) a candidate fits are the intersection of
the sets of those holding each of its factors (terms), so no product or sum is
tested against every candidate).

Before that, the common factors of sums are taken out (:func:`_factored`):
``A*X+A*Y+Z`` is printed ``A*(X+Y)+Z``, greedily, the factor most terms hold
first, then again inside and on the terms left.  A sum is read as the covers
print it, so a sub-product or sub-sum already shared stays whole, and a term
shared as a whole is one factor; the new sums and products are nodes like any
other, shared and covered in their turn.  The printed values are the same
(up to the order of the floating-point operations).  A long sum (more than
:data:`LONG_SUM` terms) inside another node is a temporary, a statement that
a printer can split.

:class:`OpCount` counts what a routine computes, as SD/FAST's comment does:
additions and subtractions (a unary minus that cannot fold into a constant or
a subtraction counts as one), multiplications (``X**n`` for an integer ``n``
counts as the multiplications of repeated squaring: ``X**2`` 1, ``X**3`` 2,
``X**4`` 2), divisions, function calls (``SQRT``, ``SIN``, a non-integer or
symbolic power) and assignments.  Numeric constants such as ``1./3.`` are
folded by every compiler and cost nothing.
"""

from __future__ import annotations

import re
from collections import defaultdict
from dataclasses import dataclass, fields
from heapq import heapify, heappop, heappush

from formac.core import canon, numbers
from formac.core.graph import children, leaves, rebuild_mapped
from formac.core.labels import name_of
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, acyclic
from formac.errors import NoRuleError

__all__ = ["OpCount", "Plan", "Schedule", "Step", "leaves_of", "lhs_term", "plan", "power_mults",
           "prefix", "schedule"]

LEAF_HEADS = (NUM, SYM, IMPL)
LONG_SUM = 100  # a sum of more terms, inside another node, is a temporary (with CSE)


def power_mults(n: int) -> int:
    """Multiplications for ``x**n`` (``n >= 1``) by repeated squaring."""
    return n.bit_length() - 1 + bin(n).count("1") - 1


@dataclass
class OpCount:
    """Operation counts of a piece of generated code."""

    adds: int = 0
    mults: int = 0
    divs: int = 0
    calls: int = 0
    assigns: int = 0

    def __add__(self, other: OpCount) -> OpCount:
        # (field by field: the printers add the counts of every term they print)
        return OpCount(self.adds + other.adds, self.mults + other.mults, self.divs + other.divs,
                       self.calls + other.calls, self.assigns + other.assigns)

    @property
    def operations(self) -> int:
        """Arithmetic operations and calls (everything but assignments)."""
        return self.adds + self.mults + self.divs + self.calls

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)} | {
            "operations": self.operations
        }

    def text(self) -> str:
        return (
            f"{self.adds} adds/subtracts, {self.mults} multiplies, {self.divs} divides, "
            f"{self.calls} function calls, {self.assigns} assignments"
        )


def comment_lines(chosen: OpCount, other: OpCount, cse: bool) -> list[tuple[str, str]]:
    """The closing operation-count comment as ``(title, counts)`` pairs, with
    CSE first; the printers wrap and mark them as comments."""
    with_, without = (chosen, other) if cse else (other, chosen)
    return [
        (f"Operation count with CSE{' (this code)' if cse else ''}:", with_.text()),
        (f"Operation count without CSE{'' if cse else ' (this code)'}:", without.text()),
    ]


@dataclass(frozen=True)
class Step:
    """One statement: ``target = rhs``.  ``target`` is an assigned leaf, or
    ``None`` for a temporary, whose name is ``temp``.  ``expand``: print
    ``rhs`` itself even though it is shared (the statement that computes it)."""

    target: Term | None
    temp: str | None
    rhs: Term
    expand: bool = False


@dataclass
class Schedule:
    """The statements of a routine.  ``temps`` maps each shared node to the
    temporary's name, or to the leaf (a Term) that holds it; ``outputs`` are
    the assigned leaves in order of first assignment, ``leaves`` the leaves
    read, in order of first use."""

    steps: list
    temps: dict
    outputs: list
    leaves: list
    rewrite: dict

    @property
    def temp_names(self) -> list[str]:
        """The temporaries, ``T1, T2, ...``."""
        return [v for v in self.temps.values() if isinstance(v, str)]

    def atomic(self, leaf_name) -> dict:
        """``temps`` with every holding leaf spelled by ``leaf_name(term)``."""
        return {t: v if isinstance(v, str) else leaf_name(v) for t, v in self.temps.items()}


def lhs_term(lhs) -> Term:
    """The leaf an assignment assigns: a Term, or its text (``"X(1,2)"``)."""
    if isinstance(lhs, str):
        try:
            lhs = name_of(lhs)
        except ValueError as e:
            raise NoRuleError(f"the left-hand side {e}") from None
    if not isinstance(lhs, Term) or lhs.head not in (SYM, IMPL):
        raise NoRuleError(f"the left-hand side {lhs} is not a name")
    return lhs


def _kids(t: Term) -> tuple:
    """Children as the printers see them: an implicit function is a leaf."""
    return () if t.head is IMPL else children(t)


def _walk(roots, seen: set, kids=_kids) -> list:
    """Postorder of every node of ``roots`` not yet in ``seen`` (updated)."""
    out: list = []
    for root in roots:
        if root in seen:
            continue
        stack = [(root, False)]
        while stack:
            t, done = stack.pop()
            if done:
                out.append(t)
                continue
            if t in seen:
                continue
            seen.add(t)
            stack.append((t, True))
            for c in reversed(kids(t)):
                if c not in seen:
                    stack.append((c, False))
    return out


def prefix(taken, base: str = "T") -> str:
    """``base``, or ``base`` repeated until no name of ``taken`` is it followed
    by digits: the prefix of generated names (``T1``, ``TT1``)."""
    taken = {t.upper() for t in taken}
    stem = base
    while any(re.fullmatch(re.escape(stem) + r"\d+", t) for t in taken):
        stem += base
    return stem


def _is_power(b: Term, e) -> bool:
    return type(e) is int and abs(e) >= 2


def _covers(nodes: list, dirty: set, targets=None) -> dict:
    """Rewrites of products and sums that contain a whole other node.

    Candidates are the DAG's pure products (coefficient 1) with two or more
    factors, the powers ``b**n`` (integer ``n >= 2``) that occur in two or more
    products, and the DAG's sums without a constant; none may read an
    assigned variable.  A product (sum) containing all the factors (terms) of a
    candidate, exactly or all inverted (negated), is rewritten to use it; the
    largest candidate is taken first (ties: first in postorder), then again on
    what remains.  Returns ``{node: (coeff, pairs)}`` in the printed form.
    With ``targets`` (some of the nodes) only those are rewritten.
    """
    index = {t: i for i, t in enumerate(nodes)}
    prods = [t for t in nodes if t.head is MUL]
    occurrences: dict = {}
    for t in prods:
        for b, e in t.args[1]:
            if _is_power(b, e) and b not in dirty:
                key = (b, abs(e))
                occurrences[key] = occurrences.get(key, 0) + 1
    cands: list = [t for t in prods if t.args[0] == 1 and t not in dirty
                   and (len(t.args[1]) >= 2 or _is_power(*t.args[1][0]))]
    have = set(cands)
    for (b, e), k in sorted(occurrences.items(), key=lambda kv: index[kv[0][0]]):
        p = canon.power(b, e)
        if k >= 2 and p not in have and p.head is MUL and p.args == (1, ((b, e),)):
            have.add(p)
            cands.append(p)
            index.setdefault(p, len(index))
    sums = [t for t in nodes if t.head is ADD and t.args[0] == 0 and t not in dirty]
    rewrite: dict = {}
    if targets is None:
        targets = nodes
    rewrite.update(_cover_all([t for t in targets if t.head is MUL], cands, index, full=True))
    rewrite.update(_cover_all([t for t in targets if t.head is ADD], sums, index, full=False))
    return rewrite


def _cover_all(targets: list, cands: list, index: dict, full: bool) -> dict:
    """The rewrites of ``targets`` by ``cands`` (see :func:`_covers`).

    A candidate fits a target when each of its (factor, exponent) pairs, or
    each with the exponent negated, is one of the target's: the targets it
    fits are the intersection of the sets of targets holding each pair,
    smallest set first, so no target is tried pair by pair.  The candidates
    that fit a whole target are then taken largest first (ties: first in
    postorder), each if its factors are still uncovered -- the same as
    searching again after every choice, since covering a factor never makes
    another candidate fit.
    """
    holding: dict = defaultdict(set)
    for k, m in enumerate(targets):
        for pair in m.args[1]:
            holding[pair].add(k)
    fits: dict = {}
    get = holding.get
    for n in cands:
        npairs = n.args[1]
        rank = (-len(npairs), index[n])  # (unique: the order of the fits does not matter)
        taken: set = set()
        for sign in (1, -1):
            sets = []
            for b, e in npairs:
                h = get((b, sign * e))
                if h is None:
                    break
                sets.append(h)
            if len(sets) < len(npairs):
                continue  # (no target holds one of its pairs)
            sets.sort(key=len)
            found = sets[0].intersection(*sets[1:])
            found -= taken  # (exactly first, then all inverted)
            taken |= found
            for k in found:
                m = targets[k]
                if n is m:
                    continue
                if sign == -1 and len(npairs) == len(m.args[1]) and rank[1] > index[m]:
                    continue  # equal sizes inverted (A**2, A**-2) or negated (A-B, B-A)
                    # cover only one way: no cycle
                fits.setdefault(k, []).append((rank, n, sign))
    out: dict = {}
    for k in sorted(fits):
        m = targets[k]
        coeff, pairs = m.args
        rest = dict(pairs)
        used: list = []
        for _, n, sign in sorted(fits[k], key=lambda f: f[0]):
            if all(b in rest for b, _ in n.args[1]):
                used.append((n, sign))
                for b, _ in n.args[1]:
                    del rest[b]
        if used:
            out[m] = (coeff, tuple(used) + tuple(rest.items()))
    return out


def _factored(roots: list, nodes: list, dirty: set) -> tuple:
    """The roots with the common factors of their sums taken out:
    ``A*X+A*Y+Z`` is ``A*(X+Y)+Z`` (see :func:`_factor`), the same values.

    A sum's terms are read as they are printed with the covers of
    :func:`_covers`: a product already printed with a whole node of the DAG
    (``T10*ART`` for ``B*MR*ART``) has that node as one factor, and a sum
    printed with another sum keeps it whole, so factoring never undoes what
    those share; a term that is shared (referenced twice or more, as printed)
    is one factor.  ``nodes`` is the postorder of the roots.  Returns the
    new roots and those covers."""
    cover = _covers(nodes, dirty)
    uses: dict = dict.fromkeys(roots, 1)
    for t in nodes:
        for c in [x for x, _ in cover[t][1]] if t in cover else _kids(t):
            uses[c] = uses.get(c, 0) + 1
    new: dict = {}
    get = new.get
    for t in nodes:
        h = t.head
        if h is ADD:
            y = _factor_sum(t, cover, uses, get)
        elif h is MUL or h is FN or h is POW:
            y = rebuild_mapped(t, get)
        else:
            continue
        if y is not t:
            new[t] = y
    return [new.get(r, r) for r in roots], cover


def _factor_sum(t: Term, cover: dict, uses: dict, get) -> Term:
    """The sum ``t`` with its common factors taken out; its children become
    ``get(c, c)``."""
    const, pairs = cover.get(t, t.args)
    terms = []
    for x, c in pairs:
        if x.head is MUL and uses.get(x, 0) <= 1:
            units = tuple((get(b, b), e) for b, e in cover.get(x, x.args)[1])
            same = all(get(b) is None for b, _ in x.args[1])
            terms.append((c, units, x if same else None))
        else:
            y = get(x, x)
            terms.append((c, ((y, 1),), y))
    y = _factor(const, terms)
    return rebuild_mapped(t, get) if y is None else y


def _costs(c) -> int:
    """1 when the coefficient ``c`` is a factor as printed (not 1 or -1)."""
    return type(c) is float or abs(c) != 1


def _weight(c, units) -> int:
    """The factors of a term as printed, its coefficient one of them."""
    return len(units) + _costs(c)


def _factor(const, terms: list):
    """``const + sum(c * prod(b**e))`` over ``terms`` (``(c, ((b, e), ...),
    whole)``, ``whole`` the product itself if it is a node already, else None)
    with common factors taken out, greedily: the factor ``b**e`` that most
    terms of two or more factors hold is taken out of all the terms that
    hold it, ``b**e*(...)``, the same again inside, and then on the terms
    left.  Each step saves a multiplication or more.  None when no factor is
    common."""
    count: dict = {}
    for c, units, _ in terms:
        if _weight(c, units) >= 2:
            for u in units:
                count[u] = count.get(u, 0) + 1
    heap = [(-n, i, u) for i, (u, n) in enumerate(count.items()) if n >= 2]
    if not heap:
        return None
    heapify(heap)
    holding: dict = {}
    for k, (_, units, _) in enumerate(terms):
        for u in units:
            holding.setdefault(u, []).append(k)
    done = [False] * len(terms)
    items = []
    while heap:
        n, i, u = heappop(heap)
        if -n != count[u]:  # (fewer terms hold it now)
            if count[u] >= 2:
                heappush(heap, (-count[u], i, u))
            continue
        group = [k for k in holding[u] if not done[k]]
        inner = [(c, tuple(v for v in units if v != u), None)
                 for c, units, _ in (terms[k] for k in group)]
        rest = _factor(0, inner)
        if rest is None:
            rest = canon.linear_combination([(_monomial(1, units), c) for c, units, _ in inner])
        if _content_costs(rest, inner) >= -n - 1:
            count[u] = 0  # (the sum's content would cost what the factor saves)
            continue
        for k in group:
            done[k] = True
            c, units, _ = terms[k]
            if _weight(c, units) >= 2:
                for v in units:
                    count[v] -= 1
        items.append((_monomial(1, (u, (rest, 1))), 1))
    for k, (c, units, whole) in enumerate(terms):
        if not done[k]:
            items.append((_monomial(1, units) if whole is None else whole, c))
    return canon.linear_combination(items, const)


def _content_costs(rest: Term, inner: list) -> int:
    """The multiplications by coefficients that ``u*rest`` needs more than the
    terms ``inner`` (``(c, units, _)``) did: its content comes out of the sum
    (``A/2+B`` is ``1/2*(A+2*B)``), one coefficient more and, for each term,
    one more or fewer."""
    if rest.head is not ADD:
        return 0
    k = canon.content(rest)[0]
    after = _costs(k) + sum(_costs(numbers.div(c, k)) for _, c in rest.args[1])
    return after - sum(_costs(c) for c, _, _ in inner)


def _monomial(c, units) -> Term:
    """``c * prod(b**e)`` for ``units`` ``((b, e), ...)``, canonical."""
    d: dict = {}
    for b, e in units:
        c = canon.mul_into(c, d, b if e == 1 and type(e) is int else canon.power(b, e))
    return canon.build_mul(c, d)


def _scan(pairs: list, assigned: set, single: bool) -> tuple:
    """The new nodes of each right-hand side in postorder, and the nodes that
    read an assigned variable (none when ``single``)."""
    seen: set = set()
    walks = []
    dirty: set = set()
    for _, rhs in pairs:
        nodes = _walk([rhs], seen)
        walks.append(nodes)
        if not single:
            for t in nodes:
                if t in assigned or any(c in dirty for c in _kids(t)):
                    dirty.add(t)
    return walks, dirty


@acyclic  # the planning makes many objects, terms and tables, that form no cycles
def schedule(assignments, cse: bool = False, taken=(), single: bool = False) -> Schedule:
    """The steps of a routine for ``assignments`` (``(lhs, rhs)`` pairs).

    Parameters
    ----------
    assignments : iterable of (lhs, Term)
        ``lhs`` a leaf Term or its text.  Statements run in order.
    cse : bool
        Make shared nodes temporaries (see the module docstring).
    taken : iterable of str
        Identifiers of the routine's variables, so temporaries avoid them.
    single : bool
        Every variable is assigned once (else :class:`NoRuleError`): nodes that
        read assigned variables may be temporaries too.
    """
    pairs = [(lhs_term(lhs), rhs) for lhs, rhs in assignments]
    outputs: list = []
    assigned: set = set()
    count: dict = {}
    for lhs, _ in pairs:
        count[lhs] = count.get(lhs, 0) + 1
        if single and count[lhs] > 1:
            raise NoRuleError(f"{lhs} is assigned twice in a single-assignment routine")
        if lhs not in assigned:
            assigned.add(lhs)
            outputs.append(lhs)
    # leaves read, the read-before-assignment check, nodes that read assigned names
    leaves: list = []
    done: set = set()
    walks, dirty = _scan(pairs, assigned, single)
    for (lhs, _), nodes in zip(pairs, walks, strict=True):
        # Only the leaves new to this right-hand side are checked: one read
        # before an earlier statement was read before its assignment there.
        for t in nodes:
            if t.head is SYM or t.head is IMPL:
                if t in assigned and t not in done:
                    raise NoRuleError(f"{t} is read before the routine assigns it")
                leaves.append(t)
        done.add(lhs)
    if not cse:
        steps = [Step(lhs, None, rhs) for lhs, rhs in pairs]
        return Schedule(steps, {}, outputs, leaves, {})
    before = [t for nodes in walks for t in nodes]
    roots, cover = _factored([rhs for _, rhs in pairs], before, dirty)
    pairs = [(lhs, rhs) for (lhs, _), rhs in zip(pairs, roots, strict=True)]
    walks, dirty = _scan(pairs, assigned, single)
    # the nodes the factoring left as they were keep their covers; the new
    # ones are covered by the nodes of the new DAG
    nodes_all = [t for nodes in walks for t in nodes]
    old = set(before)
    rewrite = {t: cover[t] for t in nodes_all if t in cover}
    rewrite.update(_covers(nodes_all, dirty, [t for t in nodes_all if t not in old]))

    def kids(t):
        r = rewrite.get(t)
        return _kids(t) if r is None else tuple(x for x, _ in r[1])

    seen_nodes = set()
    order = [_walk([rhs], seen_nodes, kids) for _, rhs in pairs]
    uses: dict = {}
    for nodes in order:
        for t in nodes:
            for c in kids(t):
                # a long sum inside another node counts as shared: a statement
                # of its own, which a printer can split
                long = c.head is ADD and len(rewrite.get(c, c.args)[1]) > LONG_SUM
                uses[c] = uses.get(c, 0) + (2 if long else 1)
    for _, rhs in pairs:
        uses[rhs] = uses.get(rhs, 0) + 1
    shared = [t for nodes in order for t in nodes
              if uses.get(t, 0) > 1 and t.head not in LEAF_HEADS and t not in dirty]
    shared_set = set(shared)
    # A shared node first needed as the whole value of a variable assigned
    # once lives in that variable (X(2,1) = X(1,2)) instead of a temporary.
    temps: dict = {}
    for (lhs, rhs), nodes in zip(pairs, order, strict=True):
        if rhs in shared_set and nodes and nodes[-1] is rhs and count[lhs] == 1:
            temps[rhs] = lhs
    stem = prefix(taken)
    n = 0
    for t in shared:
        if t not in temps:
            n += 1
            temps[t] = f"{stem}{n}"
    steps: list = []
    emitted: set = set()
    for (lhs, rhs), nodes in zip(pairs, order, strict=True):
        home = temps.get(rhs) is lhs
        for t in nodes:
            if t in temps and t not in emitted and not (home and t is rhs):
                emitted.add(t)
                steps.append(Step(None, temps[t], t, True))
        emitted.add(rhs)
        steps.append(Step(lhs, None, rhs, home))
    return Schedule(steps, temps, outputs, leaves, rewrite)


def leaves_of(t: Term) -> list:
    """The distinct leaves (SYM and IMPL) of ``t``."""
    return leaves(t)


@dataclass
class Plan:
    """Everything a printer needs for one routine: the schedule it prints, the
    schedule of the other choice (for the operation-count comment) and the
    routine's variables (:func:`formac.printing.names.variables`)."""

    chosen: Schedule
    other: Schedule
    variables: list
    cse: bool


def plan(assignments, namer, cse: bool = False, single: bool = False) -> Plan:
    """Schedules with and without temporaries for ``assignments``, with every
    leaf named by ``namer`` (a :class:`formac.printing.names.Namer`);
    ``single`` as :func:`schedule`."""
    from formac.printing.names import variables

    assignments = list(assignments)
    plain = schedule(assignments, cse=False, single=single)
    varis = variables(namer, plain.leaves, plain.outputs)
    shared = schedule(assignments, cse=True, taken=namer.idents(), single=single)
    chosen, other = (shared, plain) if cse else (plain, shared)
    return Plan(chosen, other, varis, cse)
