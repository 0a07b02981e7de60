"""Legal target-language names for formac leaves, and the variables of a routine.

A *leaf* is a term the code generators never look inside: an atom (``MR``), a
subscripted name (``B(1)``, ``X(3,4)``), or an implicit function or one of its
derivative kernels (``Q.(T)``, ``Q(1).(T)``, ``U(3)(1).(T)``).  Each leaf is
mapped to a pair ``(ident, idx)``: an identifier of the target language and a
tuple of 1-based subscripts (``()`` for a scalar).  The printers then spell the
pair their own way: FORTRAN and PL/I ``B(1)``, C ``B[0]``, numpy a local ``B_1``
unpacked from the argument ``B``.

The rules, one per head (:data:`RULES`)::

    SYM   atom          MR            -> ("MR", ())
          subscripted   X(3,4)        -> ("X", (3, 4))         stays an array element
    IMPL  Q.(T)                       -> ("QT", ())            base + argument names
          Q(1).(T)                    -> ("QD1T", ())          "D<order>" before each
          Q(2).(T)                    -> ("QD2T", ())          differentiated argument
          U(3)(1).(T)                 -> ("UD1T", (3,))        a subscripted base stays an
                                                               array: UD1T(3) = dU(3)/dT
          F(1,0).(X,Y)                -> ("FD1XY", ())
          F(0,2).(X,Y)                -> ("FXD2Y", ())

An implicit function whose arguments are not plain atoms (``Q.(T**2)``) has no
name and raises :class:`~formac.errors.NoRuleError`, as does any other head.
``overrides`` (a mapping from a leaf, as a Term or its one-line text, to an
identifier or an element text such as ``"QDOT"`` or ``"QD(2)"``) replaces the
rule for single leaves, e.g. ``{"Q(1).(T)": "QDOT"}``.

An identifier must be legal in the target (:data:`TARGETS`): FORTRAN and PL/I
fold names to upper case (the languages ignore case); C and Python keep case.
A name that is not legal, longer than the target allows, or one of the names
the generated code itself uses (intrinsic functions, keywords, ``np``) raises
:class:`NoRuleError` rather than being silently mangled; so do two leaves that
map to the same name (``mr`` and ``MR`` in FORTRAN), a name used both as a
scalar and as an array, and an array used with two different ranks.

Identifier length: ``"fortran"`` allows 31 characters (the Fortran 90/95 limit;
gfortran accepts 63 in every ``-std`` mode, including ``-std=legacy``), with
letters, digits and ``_``.  ``"fortran66"`` is strict FORTRAN 66/77: at most 6
upper-case letters and digits.  Appendix B's names (``BETA``, ``RHO``, ``MR``,
``CQ``) and the temporaries ``T1``... fit both.
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass, field

from formac.core.labels import name_of
from formac.core.term import IMPL, SYM, Term
from formac.errors import NoRuleError

__all__ = ["RULES", "TARGETS", "Namer", "Target", "Variable", "leaf_text", "variables"]


@dataclass(frozen=True)
class Target:
    """What one target language accepts as an identifier."""

    name: str
    pattern: re.Pattern
    max_len: int
    upper: bool  # case-insensitive language: fold to upper case
    reserved: frozenset = field(default_factory=frozenset)


_FORTRAN_INTRINSICS = frozenset(
    "SIN COS TAN EXP LOG ALOG SQRT ATAN ASIN ACOS SINH COSH TANH ABS DSIN DCOS DTAN DEXP "
    "DLOG DSQRT DATAN DASIN DACOS DSINH DCOSH DTANH DABS REAL DBLE INT ATAN2 DATAN2".split()
)
_PLI_BUILTINS = frozenset(
    "SIN COS TAN EXP LOG SQRT ATAN ASIN ACOS SINH COSH TANH ABS FLOAT BINARY DECIMAL".split()
)
_C_RESERVED = frozenset(
    "auto break case char const continue default do double else enum extern float for goto "
    "if inline int long register restrict return short signed sizeof static struct switch "
    "typedef union unsigned void volatile while sin cos tan exp log sqrt atan asin acos sinh "
    "cosh tanh fabs pow main atan2".split()
)
_PY_RESERVED = frozenset(keyword.kwlist) | {"np", "numpy"}

TARGETS: dict[str, Target] = {
    t.name: t
    for t in (
        Target("fortran", re.compile(r"[A-Z][A-Z0-9_]*\Z"), 31, True, _FORTRAN_INTRINSICS),
        Target("fortran66", re.compile(r"[A-Z][A-Z0-9]*\Z"), 6, True, _FORTRAN_INTRINSICS),
        Target("pli", re.compile(r"[A-Z#@$][A-Z0-9_#@$]*\Z"), 31, True, _PLI_BUILTINS),
        Target("c", re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z"), 63, False, _C_RESERVED),
        Target("python", re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z"), 200, False, _PY_RESERVED),
    )
}


def leaf_text(t: Term) -> str:
    """The one-line formac text of a leaf (for error messages)."""
    return str(t)


# --- the rules, keyed by head -------------------------------------------------------


def _sym_rule(t: Term) -> tuple[str, tuple]:
    name, idx = t.args
    return name, idx


def _impl_rule(t: Term) -> tuple[str, tuple]:
    base, orders = t.args[0], t.args[1]
    name, idx = base.args
    parts = [name]
    for order, arg in zip(orders, t.args[2:], strict=True):
        if arg.head is not SYM or arg.args[1]:
            raise NoRuleError(
                f"no target name for {t}: implicit-function arguments must be atoms "
                "(give one with overrides={...})"
            )
        if order:
            parts.append(f"D{order}")
        parts.append(arg.args[0])
    return "".join(parts), idx


RULES = {SYM: _sym_rule, IMPL: _impl_rule}

_ELEMENT = re.compile(r"\s*([^\s(]+)\s*(?:\(\s*(\d+(?:\s*,\s*\d+)*)\s*\))?\s*\Z")


def _parse_element(text: str) -> tuple[str, tuple]:
    m = _ELEMENT.match(text)
    if not m:
        raise NoRuleError(f"override {text!r} is not NAME or NAME(i,...)")
    idx = tuple(int(i) for i in m.group(2).split(",")) if m.group(2) else ()
    return m.group(1), idx


class Namer:
    """Maps leaves to ``(ident, idx)`` for one target, checking every name once.

    Parameters
    ----------
    target : str
        A key of :data:`TARGETS` (``"fortran"``, ``"fortran66"``, ``"pli"``,
        ``"c"``, ``"python"``).
    overrides : mapping, optional
        Leaf (Term or one-line text) -> identifier or element text.
    """

    def __init__(self, target: str, overrides=None) -> None:
        self.target = TARGETS[target]
        self._over: dict[Term, tuple[str, tuple]] = {}
        for k, v in (overrides or {}).items():
            if not isinstance(k, Term):
                try:
                    k = name_of(k)
                except ValueError as e:
                    raise NoRuleError(f"overrides: {e}") from None
            self._over[k] = _parse_element(v)
        self._memo: dict[Term, tuple[str, tuple]] = {}
        self._owner: dict[tuple[str, tuple], Term] = {}
        self._rank: dict[str, int] = {}

    def leaf(self, t: Term) -> tuple[str, tuple]:
        """``(ident, idx)`` of the leaf ``t``."""
        r = self._memo.get(t)
        if r is not None:
            return r
        if t in self._over:
            ident, idx = self._over[t]
        else:
            rule = RULES.get(t.head)
            if rule is None:
                raise NoRuleError(f"no {self.target.name} name rule for a {t.head} term ({t})")
            ident, idx = rule(t)
        ident = self.check(ident, t)
        owner = self._owner.setdefault((ident, idx), t)
        if owner is not t:
            raise NoRuleError(
                f"{owner} and {t} both map to the {self.target.name} name {ident}"
                f"{idx if idx else ''} (give one of them a name with overrides={{...}})"
            )
        rank = self._rank.setdefault(ident, len(idx))
        if rank != len(idx):
            raise NoRuleError(
                f"{ident} is used with {rank} and with {len(idx)} subscripts ({t}); "
                f"a {self.target.name} variable has one shape"
            )
        self._memo[t] = (ident, idx)
        return ident, idx

    def check(self, ident: str, what=None) -> str:
        """``ident`` folded for the target, or :class:`NoRuleError` if illegal."""
        tg = self.target
        if tg.upper:
            ident = ident.upper()
        where = f" (for {what})" if what is not None else ""
        if not tg.pattern.match(ident):
            raise NoRuleError(f"{ident!r} is not a legal {tg.name} name{where}")
        if len(ident) > tg.max_len:
            raise NoRuleError(
                f"{ident!r} is longer than {tg.max_len} characters, the {tg.name} limit{where}"
            )
        if ident in tg.reserved:
            raise NoRuleError(
                f"{ident!r} is reserved in generated {tg.name} code{where}; rename it with "
                "overrides={...}"
            )
        return ident

    def routine(self, ident: str, what: str, temps=()) -> str:
        """:meth:`check` of the routine's own name, which must not also name
        one of its variables or temporaries (``SUBROUTINE X(A,X)`` is illegal)."""
        ident = self.check(ident, what)
        if ident in self.idents() or ident in temps:
            raise NoRuleError(f"{ident!r} ({what}) is also the name of one of its variables; "
                              "give the routine another name")
        return ident

    def idents(self) -> set[str]:
        """Every identifier handed out so far."""
        return {ident for ident, _ in self._owner}


@dataclass
class Variable:
    """One argument of a generated routine: a scalar or an array.

    ``dims`` is ``()`` for a scalar, else the largest subscript seen on each
    axis; ``leaves`` maps each subscript tuple used to its leaf term.
    """

    ident: str
    dims: tuple
    output: bool
    leaves: dict = field(default_factory=dict)

    @property
    def is_array(self) -> bool:
        return bool(self.dims)


def variables(namer: Namer, leaves, outputs) -> list[Variable]:
    """The routine's arguments: inputs sorted by name, then outputs in the order
    given (``outputs``: leaf terms in order of first assignment)."""
    out_idents: list[str] = []
    table: dict[str, Variable] = {}
    for t in outputs:
        ident, _ = namer.leaf(t)
        if ident not in out_idents:
            out_idents.append(ident)
    for t in list(outputs) + list(leaves):
        ident, idx = namer.leaf(t)
        v = table.get(ident)
        if v is None:
            v = table[ident] = Variable(ident, idx, ident in out_idents)
        v.dims = tuple(max(a, b) for a, b in zip(v.dims, idx, strict=True))
        v.leaves[idx] = t
        if any(i < 1 for i in idx):
            raise NoRuleError(f"{t}: subscripts must be >= 1 (they are 1-based)")
    inputs = sorted((v for v in table.values() if not v.output), key=lambda v: v.ident)
    return inputs + [table[i] for i in out_idents]
