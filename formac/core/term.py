"""The one term type: immutable, interned (hash-consed) expression nodes.

Every expression is a :class:`Term` with a ``head`` and a tuple ``args``.
Terms are interned: building the same head and args twice returns the same
object, so ``a is b`` is structural equality, and the hash is the identity hash
(computed in C; terms are only ever used as keys, never iterated over in hash
order).

Heads and their ``args`` (this is the whole data model)::

    NUM   (value,)                    int, Fraction (never with denominator 1) or float
    SYM   (name, idx)                 atom ``A`` is ("A", ()); ``X(3,4)`` is ("X", (3, 4))
    FN    (name, a1, ..., an)         SIN(X), COS(Q.(T)), ...
    IMPL  (base, orders, a1, ..., an) implicit function: base is a SYM, orders a tuple of
                                      ints, one per argument: ``Q.(T)`` has orders (0,),
                                      ``Q(1).(T)`` (dQ/dT) has (1,), ``U(3)(1).(T)`` base U(3)
    POW   (base, exp)                 a power that is not a numeric power of a kernel:
                                      symbolic exponent without a numeric part
                                      (``A**N``; ``A**(N+1)`` is ``A*A**N``) or a
                                      non-integer power of a product
    MUL   (coeff, ((b1, e1), ...))    coeff * b1**e1 * ...; coeff a number, e numbers,
                                      bases sorted by ``fid``; no base is a MUL; a NUM
                                      base is -1 or a prime with e in (0, 1) (a radical:
                                      ``2*2**(1/2)``); a POW base has e = 1, beside no
                                      other POW of its base
    ADD   (const, ((t1, c1), ...))    const + c1*t1 + ...; no ti is a NUM or ADD, and a
                                      MUL ti has coeff 1; terms sorted by ``okey``

Each term also carries ``mask``, a Bloom filter of the kernels it contains
(see ``MASK_BITS``).

Memory: the intern table holds its terms strongly; :func:`sweep` frees the
terms that nothing else holds, judged by their reference counts (CPython),
and runs by itself whenever the table has doubled.  So a dropped term lives
on until the next sweep, and a term built again before then is found, not
rebuilt.  The operations' caches of results (:func:`term_cache`: REPLACE's
kernel substitutions, EXPAND's polynomials of large subterms, the printer's
texts of names and of sums) are emptied by every sweep, before it frees anything.
Terms never form reference cycles, so no garbage collection is needed to
free them.

Nothing here simplifies: these are the raw constructors, and they trust their
input.  ``formac.core.canon`` holds the canonicalising ``add``, ``mul``, ``power``
and friends, which every other module uses.

The canonical order never depends on ``hash()``, ``id()`` or creation order.
Each term has a deterministic 61-bit structural ``digest`` and a flat
identifier ``fid = (rank, name, idx, digest)``; products sort their bases by
``fid`` and sums sort their terms by ``okey`` (the term seen as a monomial, a
tuple of ``(base.fid, exponent)``).  Keys are flat (depth bounded), so deep
terms never make tuple comparison recurse.  Two different terms could share a
digest only by a 2**-61 accident.
"""

from __future__ import annotations

import functools
import gc
import math
import os
import struct
import sys
from fractions import Fraction

from formac.errors import FormacEvalError

__all__ = ["ADD", "FN", "IMPL", "MUL", "NUM", "POW", "SYM", "Term", "number_digest"]

NUM = "NUM"
SYM = "SYM"
FN = "FN"
IMPL = "IMPL"
POW = "POW"
MUL = "MUL"
ADD = "ADD"

RANK = {NUM: 0, SYM: 1, FN: 2, IMPL: 3, POW: 4, MUL: 5, ADD: 6}

# Each kernel (name, function reference, implicit function) sets one bit of a
# 127-bit mask picked by its digest; a compound term's mask is the OR of its
# children's.  ``(t.mask & k.mask) == 0`` proves that kernel k does not occur
# in t (a Bloom filter), which lets DERIV and REPLACE skip whole subterms.
MASK_BITS = 127

_P = (1 << 61) - 1  # a Mersenne prime: digests live in [0, _P)
_M = 1_000_003


def _mix(d: int, x: int) -> int:
    return (d * _M + x) % _P


def _str_digest(s: str) -> int:
    # FNV-1a over UTF-8: stable across runs, unlike hash(str).  A session uses
    # few names, so each is digested once.
    d = _name_digests.get(s)
    if d is None:
        d = 0xCBF29CE484222325
        for byte in s.encode():
            d = ((d ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
        d = d % _P
        if len(_name_digests) < 100_000:
            _name_digests[s] = d
    return d


_name_digests: dict[str, int] = {}


def number_digest(v: int | Fraction | float) -> int:
    """Deterministic digest of a number; ints, Fractions and floats never collide
    by type (``1`` and ``1.0`` differ)."""
    if type(v) is int:
        return _mix(1, v % _P)
    if type(v) is Fraction:
        return _mix(_mix(2, v.numerator % _P), v.denominator % _P)
    return _mix(3, int.from_bytes(struct.pack("<d", v), "little"))


# The intern table: key -> term.  It holds its terms strongly, and sweep() frees
# the ones nothing else holds (their reference count says so), whenever the
# table has doubled since the last sweep: long derivations do not keep every
# intermediate alive, and making a term costs no weak reference.  A sweep walks
# the table newest first, so freeing a term can free its children in the same
# sweep (a child is always older than its parents).
_table: dict = {}
SWEEP_MIN = 2048  # the table is never swept below this size
_sweep_at = SWEEP_MIN
_set = object.__setattr__
_new = object.__new__
# Floats can only reach a coefficient through a float NUM: until one exists,
# make() need not look for float coefficients.
_floats_seen = False


class _Slots:
    """The storage of a term.  A new node is filled in as a ``_Slots`` (plain,
    fast attribute stores) and then becomes a :class:`Term`, whose guards make
    it immutable; no ``_Slots`` instance ever escapes :func:`make`."""

    __slots__ = ("__weakref__", "_cr", "_ct", "_okey", "_xp", "args", "digest", "fid", "head",
                 "mask")


class Term(_Slots):
    """An immutable, interned expression node.  Build terms with the functions
    of :mod:`formac.core.canon` (or :func:`formac.parse`), not with ``Term()``.
    """

    __slots__ = ()

    head: str
    args: tuple
    digest: int
    fid: tuple

    def __new__(cls, *a, **k):  # pragma: no cover - guard
        raise TypeError("build terms with formac.core.canon (num, sym, add, mul, ...)")

    def __setattr__(self, name, value):
        raise AttributeError("Term is immutable")

    def __delattr__(self, name):
        raise AttributeError("Term is immutable")

    def __reduce__(self):
        # Pickle through the one-line form so unpickling re-interns.
        from formac.core import _hooks

        return (_hooks.unpickle, (_hooks.to_text(self),))

    def __repr__(self) -> str:
        return f"Term({str(self)!r})"

    def __str__(self) -> str:
        from formac.core import _hooks

        return _hooks.to_text(self)

    # --- cheap structural queries -------------------------------------------------

    @property
    def is_number(self) -> bool:
        return self.head is NUM

    @property
    def value(self):
        """The number of a NUM term."""
        if self.head is not NUM:
            raise TypeError(f"{self} is not a number")
        return self.args[0]

    @property
    def okey(self) -> tuple:
        """Sort key of this term as a member of a sum."""
        k = self._okey
        if k is None:
            a = self.args
            if self.head is MUL and a[0] == 1 and type(a[0]) is int:
                k = tuple([(b.fid, e) for b, e in a[1]])
            else:
                k = ((self.fid, 1),)
            _set(self, "_okey", k)
        return k


# hash(-1) == hash(-2) in CPython (-1 is its error value): in a digest, the
# number -1 stands in as this tuple, so that A-B and A-2*B differ
_MINUS_ONE = (-1, -1)


def _finite(v) -> bool:
    return type(v) is not float or math.isfinite(v)


def make(head: str, args: tuple) -> Term:
    """Intern ``Term(head, args)`` without any simplification (raw constructor).

    Two different structures must never share an intern key, yet
    ``Fraction(1, 1) == 1``, ``-0.0 == 0.0`` and ``1.0 == 1`` hash alike.  So
    a number term's key holds the value's type and -0.0 is stored as 0.0; a
    float coefficient gets a key of its own as soon as a float number term
    exists (``_floats_seen``: floats enter the kernel only through number
    terms, so one always does first); and numbers must come stored one way
    (:func:`numbers.normalize`: no Fraction with denominator 1, no bool):
    every builder normalises them, and the canonical check
    (:mod:`formac.core.check`, on in CI) refuses a term that holds one.
    (Normalising them here would cost a type test per pair on every new term:
    3 % of a large EXPAND.)"""
    # Terms hash and compare by identity (in C), so (head, args) is a cheap key.
    global _floats_seen
    key = (head, args)
    floats = 0  # not None: hash(None) depends on its address in Python 3.11
    if head is MUL or head is ADD:
        pairs = args[1]
        if _floats_seen and (type(args[0]) is float or any(type(c) is float for _, c in pairs)):
            # 1.0 == 1 and 0.5 == Fraction(1, 2) in Python: keep float terms apart.
            floats = (type(args[0]) is float, *(type(c) is float for _, c in pairs))
            key = (head, args, floats)
            if not all(map(_finite, (args[0], *(c for _, c in pairs)))):
                raise FormacEvalError("a float coefficient is not finite (overflow?)")
    elif head is NUM:
        v = args[0]
        tv = type(v)
        key = (head, tv, v)
        if tv is float:
            _floats_seen = True
            if not math.isfinite(v):
                raise FormacEvalError(f"{v} is not a finite number (a float overflowed?)")
            if v == 0:  # -0.0 == 0.0 and they hash alike: one zero, 0.0
                args = (0.0,)
    t = _table.get(key)
    if t is not None:
        return t
    t = _new(_Slots)
    t.head = head
    t._okey = None
    t._cr = None
    t._ct = None
    t._xp = False
    # Digests combine ints only (hash() of ints and tuples of ints does not depend
    # on PYTHONHASHSEED); names go through the FNV digest of their UTF-8 bytes.
    if head is MUL or head is ADD:
        ds = []  # one loop, not two list comprehensions (a call each in 3.11)
        cs = []
        mask = 0
        for x, c in pairs:
            ds.append(x.digest)
            cs.append(c if c != -1 else _MINUS_ONE)
            mask |= x.mask
        rank = 5 if head is MUL else 6
        c = args[0]
        d = hash((rank, tuple(ds), c if c != -1 else _MINUS_ONE, tuple(cs), floats))
        fid = (rank, "", (), d)
    elif head is NUM:
        d = number_digest(args[0])
        fid = (0, "", (), d)
        mask = 0
    elif head is SYM:
        d = hash((1, _str_digest(args[0]), args[1]))
        fid = (1, args[0], args[1], d)
        mask = 1 << (d % MASK_BITS)
    elif head is FN:
        d = hash((2, _str_digest(args[0]), tuple([a.digest for a in args[1:]])))
        fid = (2, args[0], (), d)
        mask = 1 << (d % MASK_BITS)
        for a in args[1:]:
            mask |= a.mask
    elif head is IMPL:
        base = args[0]
        d = hash((3, base.digest, args[1], tuple([a.digest for a in args[2:]])))
        fid = (3, base.args[0], base.args[1], d)
        mask = 1 << (d % MASK_BITS)
        for a in args[2:]:
            mask |= a.mask
    else:  # POW
        d = hash((4, args[0].digest, args[1].digest))
        fid = (4, "", (), d)
        mask = args[0].mask | args[1].mask
    t.args = args
    t.mask = mask
    t.digest = d
    t.fid = fid
    t.__class__ = Term  # from here on immutable
    _table[key] = t
    if len(_table) > _sweep_at:
        sweep()
    return t


def acyclic(f):
    """Run ``f`` with Python's cyclic garbage collector paused (its previous
    state restored after).  Terms never form reference cycles, so the
    collector has nothing to find among them; an operation that builds
    thousands of terms would otherwise pay for it walking its young objects
    every 700 allocations (a fifth of a large EXPAND)."""

    @functools.wraps(f)
    def run(*args, **kwargs):
        if not gc.isenabled():
            return f(*args, **kwargs)
        gc.disable()
        try:
            return f(*args, **kwargs)
        finally:
            gc.enable()

    return run


def promote_survivors() -> None:
    """Hand the objects made since the last collection to the oldest
    generation (``gc.freeze()`` then ``gc.unfreeze()``: two list splices),
    for the end of a long run with the collector paused: otherwise the first
    allocation after it walks them all at once (about 0.7 ms after Appendix
    A).  A cycle among them is still found, by the next full collection.
    Nothing is done when objects are frozen already (``gc.freeze()`` by the
    caller: they stay frozen); finding that out walks them, so this is for
    the end of a script run, not for every operation."""
    if not gc.get_freeze_count():
        gc.freeze()
        gc.unfreeze()


# Caches of pure results keyed by terms (made by term_cache()): sweep() empties
# them first, so what they hold is freed with everything else nothing holds.
_caches: list[dict] = []
_sweeps = 0  # how many sweeps have run


class SizedCache(dict):
    """A :func:`term_cache` that holds at most ``limit`` units of what it
    remembers (monomials, characters: the caller says what one entry
    weighs); past that it empties itself and starts again."""

    __slots__ = ("held", "limit")

    def __init__(self, limit: int) -> None:
        super().__init__()
        self.limit = limit
        self.held = 0

    def clear(self) -> None:
        super().clear()
        self.held = 0

    def put(self, key, value, size: int) -> None:
        """``self[key] = value``, an entry that weighs ``size`` units."""
        self.held += size
        if self.held > self.limit:
            self.clear()
            self.held = size
        self[key] = value


def term_cache(limit: int | None = None) -> dict:
    """A new dict for memoising pure results keyed by terms, emptied by every
    :func:`sweep` (a result found in it is always right: terms are immutable).
    With ``limit``, a :class:`SizedCache` of that bound (fill it with ``put``)."""
    cache: dict = {} if limit is None else SizedCache(limit)
    _caches.append(cache)
    return cache


def sweep() -> int:
    """Free every interned term that nothing outside the table holds; return
    how many were freed.  Runs by itself as the table grows; call it to free
    dropped terms at once (terms never form reference cycles, so no garbage
    collection is needed).  Empties the :func:`term_cache` dicts first."""
    global _sweep_at, _sweeps
    _sweeps += 1
    for cache in _caches:
        cache.clear()
    table = _table
    getrc = sys.getrefcount
    # a probe, newest of all, is looked at exactly as a term is: its count is
    # what "held by nobody else" reads as on this Python
    table[("probe",)] = object()
    keys = list(table)
    k = keys.pop()
    t = table[k]
    unheld = getrc(t)
    del table[k]
    freed = 0
    while keys:
        k = keys.pop()  # the previous key and term are released here ...
        t = table[k]  # ... and here, so a freed parent no longer holds its children
        if getrc(t) <= unheld:
            del table[k]
            freed += 1
    k = t = None
    _sweep_at = max(SWEEP_MIN, 2 * len(table))
    return freed


def set_content(t: Term, value) -> None:
    """Cache ``(content, primitive sum)`` of a sum, or 1 if it is primitive
    (used by :mod:`formac.core.canon`)."""
    _set(t, "_ct", value)


def mark_expanded(t: Term) -> None:
    """Record that ``t`` is in EXPAND's fully expanded form (an intrinsic
    property of the term, so a later EXPAND or COEFF can read it directly)."""
    _set(t, "_xp", True)


def set_coeff_rest(t: Term, value: tuple) -> None:
    """Cache ``(coeff, rest)`` of a term (used by :mod:`formac.core.canon`)."""
    _set(t, "_cr", value)


def intern_table_size() -> int:
    """Number of live interned terms (for benchmarks and tests): the table is
    swept until nothing more can be freed."""
    while sweep():
        pass
    return len(_table)


def _checking(raw_make, raw_mark_expanded):
    """The raw constructor and :func:`mark_expanded` with the canonical-form
    check (:mod:`formac.core.check`) on every new term and every expanded
    mark: what ``FORMAC_CHECK_CANONICAL=1`` installs."""

    def make(head: str, args: tuple) -> Term:
        n = len(_table)
        sweeps = _sweeps
        t = raw_make(head, args)
        if len(_table) != n or _sweeps != sweeps:  # a new term (or perhaps one)
            from formac.core.check import check_canonical

            try:
                check_canonical(t)
            except AssertionError:
                for k, v in list(_table.items()):  # not handed out again
                    if v is t:
                        del _table[k]
                raise
        return t

    def mark_expanded(t: Term) -> None:
        from formac.core.check import check_expanded

        raw_mark_expanded(check_expanded(t))

    make.__doc__ = raw_make.__doc__
    mark_expanded.__doc__ = raw_mark_expanded.__doc__
    return make, mark_expanded


# The debug switch, read once, here: before any other module imports make.
CHECK_ENV = "FORMAC_CHECK_CANONICAL"
CHECKING = os.environ.get(CHECK_ENV, "") not in ("", "0")
if CHECKING:
    make, mark_expanded = _checking(make, mark_expanded)
