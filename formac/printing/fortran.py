"""PUNCH_F: FORTRAN statements on fixed-form cards, and whole subroutines.

Card rules (fixed-form FORTRAN, as on the paper's Appendix B deck):

* columns 1-5 hold a statement label (never used here), column 1 ``C`` marks
  a comment;
* column 6 holds the continuation mark, ``C`` as on Appendix B's cards (any
  character but blank or ``0`` is legal); the first card of a statement has a
  blank column 6;
* code is in columns 7-72; nothing is written past column 72 (unless
  sequence numbers are asked for, in columns 73-80);
* a line is broken only between tokens (never inside a name or a number),
  preferably before a ``+`` or ``-``;
* at most 19 continuation cards: a longer statement ``X = A+B+...`` becomes
  ``X = A+...`` followed by ``X = X+...`` (split at the top-level ``+``/``-``);
  a product, function or power that is too long is computed in two steps,
  ``X = <its longest factor or argument>`` then ``X = MR*X``.  When that is
  still too long (two huge factors), the next longest factors are computed
  first into partial results ``S1, S2, ...`` (``X = MR*S1*X``), which a
  subroutine declares; the operations and their order are those of the one
  statement.  Loose statements (:func:`statement_cards`) declare nothing, so
  there such a statement raises :class:`~formac.errors.NoRuleError`.

Numbers: integers are exact (``2*CQ``, ``X**2``; a bare integer where FORTRAN
needs a real, as a function argument or the base of a power, is written
``2.``), rationals are real quotients (``1./3.*A``, never ``1/3``, which
FORTRAN truncates), floats keep every digit.  With ``double=True`` reals carry
``D`` exponents (``1.D0/3.D0``, ``0.1D0``), functions their ``D`` names
(:data:`FUNCTIONS`) and the subroutine declares ``DOUBLE PRECISION``.

Names follow :mod:`formac.printing.names` (target ``"fortran"``, or
``"fortran66"`` for strict six-character names): ``B(1)`` and ``X(3,4)`` stay
array elements, ``Q(1).(T)`` becomes ``QD1T``, ``U(3)(1).(T)`` ``UD1T(3)``.
"""

from __future__ import annotations

import math
from fractions import Fraction

from formac.core import canon
from formac.core.graph import children
from formac.core.term import ADD, Term
from formac.errors import NoRuleError
from formac.printing import cse as cse_mod
from formac.printing.infix import ARG, BASE, Dialect, Renderer, break_point
from formac.printing.names import Namer

__all__ = ["FUNCTIONS", "cards", "expression", "generate", "statement_cards", "statements",
           "subroutine"]

#: formac function -> (single precision name, double precision name)
FUNCTIONS = {
    "SIN": ("SIN", "DSIN"),
    "COS": ("COS", "DCOS"),
    "TAN": ("TAN", "DTAN"),
    "EXP": ("EXP", "DEXP"),
    "LOG": ("ALOG", "DLOG"),
    "SQRT": ("SQRT", "DSQRT"),
    "ATAN": ("ATAN", "DATAN"),
    "ASIN": ("ASIN", "DASIN"),
    "ACOS": ("ACOS", "DACOS"),
    "SINH": ("SINH", "DSINH"),
    "COSH": ("COSH", "DCOSH"),
    "TANH": ("TANH", "DTANH"),
    "ABS": ("ABS", "DABS"),
    "ATAN2": ("ATAN2", "DATAN2"),
}

CODE_WIDTH = 66  # columns 7-72
MAX_CONTINUATIONS = 19
MAX_CARDS = MAX_CONTINUATIONS + 1
INT_MAX = 2**31 - 1  # larger integers are written as reals


# --- numbers and the dialect ----------------------------------------------------------


def _real(v, double: bool) -> str:
    """A real constant: ``3.``/``3.D0``, ``0.1``/``0.1D0``, ``1E-05``/``1D-05``."""
    if type(v) is int:
        return f"{v}.D0" if double else f"{v}."
    if not math.isfinite(v):
        raise NoRuleError(f"FORTRAN has no constant for {v!r}")
    mant, _, exp = repr(float(v)).upper().partition("E")
    if double:
        return f"{mant}D{int(exp) if exp else 0}"
    return f"{mant}E{int(exp)}" if exp else mant


def _number(v, ctx: int, double: bool) -> str:
    if type(v) is int:
        if ctx == ARG or ctx == BASE or abs(v) > INT_MAX:
            return _real(v, double)
        return str(v)
    if type(v) is Fraction:
        return f"{_real(v.numerator, double)}/{_real(v.denominator, double)}"
    return _real(v, double)


def _function(name: str, double: bool) -> str:
    try:
        return FUNCTIONS[name][1 if double else 0]
    except KeyError:
        raise NoRuleError(f"no FORTRAN function for {name}") from None


def element(ident: str, idx: tuple) -> str:
    """``X`` or ``X(3,4)``."""
    return f"{ident}({','.join(map(str, idx))})" if idx else ident


def dialect(namer: Namer, double: bool = False) -> Dialect:
    """The FORTRAN dialect with leaves named by ``namer``."""
    return Dialect(
        leaf=lambda t: element(*namer.leaf(t)),
        number=lambda v, ctx: _number(v, ctx, double),
        func=lambda name: _function(name, double),
        one=_real(1, double),
    )


def expression(t: Term, double: bool = False, target: str = "fortran") -> str:
    """``t`` as one line of FORTRAN (no cards)."""
    return "".join(Renderer(dialect(Namer(target), double)).tokens(t))


# --- cards ------------------------------------------------------------------------


def cards(tokens: list[str], mark: str = "C") -> list[str]:
    """Fixed-form cards for the statement whose text is ``tokens``.

    Breaks only between tokens (:func:`formac.printing.infix.break_point`).
    """
    if len(mark) != 1 or mark in " 0":
        raise ValueError("the continuation mark must be one character, not blank or 0")
    lines: list[list[str]] = [[]]
    width = 0
    for tok in tokens:
        while len(tok) > CODE_WIDTH:  # only a pathological name; blanks are insignificant
            head, tok = tok[: CODE_WIDTH - width], tok[CODE_WIDTH - width :]
            lines[-1].append(head)
            lines.append([])
            width = 0
        if width + len(tok) > CODE_WIDTH:
            cur = lines[-1]
            cut = break_point(cur, CODE_WIDTH // 2)
            moved = cur[cut:]
            del cur[cut:]
            lines.append(moved)
            width = sum(map(len, moved))
        lines[-1].append(tok)
        width += len(tok)
    out = []
    for i, line in enumerate(lines):
        out.append(("      " if i == 0 else "     " + mark) + "".join(line))
    return out


def comment_cards(text: str, indent: int = 0) -> list[str]:
    """Comment cards (``C`` in column 1, text from column 7) holding ``text``,
    wrapped at column 72; wrapped lines are indented by 2 more."""
    out: list[str] = []
    lead = "C     " + " " * indent
    line = lead
    for word in text.split():
        if len(line) > len(lead) and len(line) + 1 + len(word) > 72:
            out.append(line)
            line = lead + "  "
        elif len(line) > len(lead):
            line += " "
        line += word
    out.append(line)
    return out


# --- statements ---------------------------------------------------------------------


class _Puncher:
    """Statements ``LHS = RHS`` as cards, split when too long; counts operations."""

    def __init__(self, d: Dialect, atomic: dict, mark: str, rewrite=None,
                 scratch: str | None = None) -> None:
        self.d = d
        self.atomic = atomic
        self.mark = mark
        self.rewrite = rewrite or {}
        self.ops = cse_mod.OpCount()
        self.scratch = scratch  # the prefix of partial results, None: no partial results
        self.partials: list[str] = []

    def _fits(self, tokens: list[str]) -> list[str] | None:
        c = cards(tokens, self.mark)
        return c if len(c) <= MAX_CARDS else None

    def assign(self, lhs: str, t: Term, expand: bool = False, atomic=None,
               guard: Term | None = None) -> list[str]:
        """Cards for ``lhs = t``; ``guard`` is the leaf ``lhs`` names (a
        statement that reads it cannot be split)."""
        atomic = self.atomic if atomic is None else atomic
        r = Renderer(self.d, atomic, self.rewrite)
        toks = r.tokens(t, expand)
        c = self._fits([lhs, " = ", *toks])
        if c is not None:
            self.ops = self.ops + r.ops
            self.ops.assigns += 1
            return c
        if guard is not None and guard in cse_mod.leaves_of(t):
            raise NoRuleError(
                f"the statement for {lhs} reads {lhs} and is too long for {MAX_CARDS} cards"
            )
        if t.head is ADD and (expand or t not in atomic):
            return self._split_sum(lhs, t, atomic, expand)
        return self._split_child(lhs, t, atomic, expand)

    def _split_child(self, lhs: str, t: Term, atomic, expand) -> list[str]:
        """``lhs = <the longest factor or argument>``, then ``lhs = MR*lhs``;
        when that is still too long (a product of two long sums) the next
        longest factors go first into partial results ``S1, S2, ...`` (with a
        ``scratch`` prefix), in place: the same operations in the same order."""
        kids = [x for x, _ in self.rewrite[t][1]] if t in self.rewrite else children(t)
        sizes = []
        for c in kids:
            if c in atomic or not children(c):
                continue
            sizes.append((-len("".join(Renderer(self.d, atomic, self.rewrite).tokens(c))),
                          len(sizes), c))
        if not sizes:
            raise NoRuleError(f"cannot split the statement for {lhs} into cards")
        order = [c for _, _, c in sorted(sizes, key=lambda s: s[:2])]
        out = self.assign(lhs, order[0], atomic=atomic)
        inner = dict(atomic)
        inner[order[0]] = lhs
        for c in [*order[1:], None]:
            r = Renderer(self.d, inner, self.rewrite)
            cards_ = self._fits([lhs, " = ", *r.tokens(t, expand)])
            if cards_ is not None:
                break
            if c is None or self.scratch is None:
                raise NoRuleError(
                    f"the statement for {lhs} needs more than {MAX_CONTINUATIONS} continuation "
                    "cards even split at + and -; it needs a temporary (use cse=True)"
                )
            name = f"{self.scratch}{len(self.partials) + 1}"
            self.partials.append(name)
            out += self.assign(name, c, atomic=inner)
            inner[c] = name
        self.ops = self.ops + r.ops
        self.ops.assigns += 1
        return out + cards_

    def _split_sum(self, lhs: str, t: Term, atomic, expand) -> list[str]:
        r = Renderer(self.d, atomic, self.rewrite)
        parts = r.sum_parts(t, expand)
        const, pairs = r.args(t)
        mags = ([canon.num(abs(const))] if const != 0 else []) + [
            canon.mul(canon.num(abs(c)), x) for x, c in pairs
        ]
        big = [i for i, (neg, toks, _) in enumerate(parts)
               if self._fits([lhs, " = ", lhs, "-", *toks]) is None]
        out: list[str] = []
        if len(big) > 1 and self.scratch is not None:
            # each long term but the first is a partial result of its own
            for i in big[1:]:
                name = f"{self.scratch}{len(self.partials) + 1}"
                self.partials.append(name)
                out += self.assign(name, mags[i], atomic=atomic)
                parts[i] = (parts[i][0], [name], cse_mod.OpCount())
            big = big[:1]
        if len(big) > 1:
            raise NoRuleError(
                f"the statement for {lhs} has {len(big)} terms that are each too long for "
                f"{MAX_CARDS} cards; it needs temporaries (use cse=True)"
            )
        chunk: list = []  # (negative, tokens, ops)
        if big:
            i = big[0]
            out += self.assign(lhs, mags[i], atomic=atomic)
            chunk = [(parts[i][0], [lhs], cse_mod.OpCount())]
            parts = parts[:i] + parts[i + 1 :]
        for part in parts:
            trial = [*chunk, part]
            if len(chunk) > 0 and self._fits(self._chunk_tokens(lhs, trial)) is None:
                out += self._emit(lhs, chunk)
                chunk = [(False, [lhs], cse_mod.OpCount()), part]
            else:
                chunk = trial
        out += self._emit(lhs, chunk)
        return out

    @staticmethod
    def _chunk_tokens(lhs: str, chunk: list) -> list[str]:
        toks = [lhs, " = "]
        for i, (neg, sub, _) in enumerate(chunk):
            if neg:
                toks.append("-")
            elif i:
                toks.append("+")
            toks.extend(sub)
        return toks

    def _emit(self, lhs: str, chunk: list) -> list[str]:
        c = self._fits(self._chunk_tokens(lhs, chunk))
        assert c is not None
        ops = cse_mod.OpCount(adds=len(chunk) - 1 + all(neg for neg, _, _ in chunk), assigns=1)
        for _, _, o in chunk:
            ops = ops + o
        self.ops = self.ops + ops
        return c


def statement_cards(lhs_text: str, rhs: Term, double: bool = False) -> list[str]:
    """The cards of the statement ``LHS = RHS`` (PUNCH_F).

    Parameters
    ----------
    lhs_text : str
        The formac name assigned, e.g. ``"X(1,1)"`` (mapped to a FORTRAN name).
    rhs : Term
        The value.
    double : bool
        Double-precision constants and function names.

    Returns
    -------
    list of str
        Card images (no trailing blanks, at most 72 columns).  More than one
        statement (``X = ...`` then ``X = X+...``) when the value needs more
        than 19 continuation cards.

    Notes
    -----
    Loose statements carry no declarations: under FORTRAN's implicit typing
    names starting with I-N (``MR``, ``MB``) are INTEGER, so the program that
    includes the cards must declare them REAL (or DOUBLE PRECISION), as
    :func:`subroutine` does.
    """
    namer = Namer("fortran")
    target = cse_mod.lhs_term(lhs_text)
    lhs = element(*namer.leaf(target))
    return _Puncher(dialect(namer, double), {}, "C").assign(lhs, rhs, guard=target)


def _body(sched, d: Dialect, namer: Namer, mark: str):
    """The statement cards, their operations and the partial results they
    assign (``S1, S2, ...``, to be declared)."""
    scratch = cse_mod.prefix([*namer.idents(), *sched.temp_names], "S")
    p = _Puncher(d, sched.atomic(d.leaf), mark, sched.rewrite, scratch)
    out: list[str] = []
    for step in sched.steps:
        if step.target is None:
            out += p.assign(step.temp, step.rhs, expand=True)
        else:
            out += p.assign(d.leaf(step.target), step.rhs, step.expand, guard=step.target)
    return out, p.ops, p.partials


def _declarations(type_name: str, entities: list[str], mark: str) -> list[str]:
    """``REAL A,B(3),...`` statements, at most 5 cards each."""
    def tokens(names):
        return [type_name + " "] + [x + "," for x in names[:-1]] + names[-1:]

    out: list[str] = []
    chunk: list[str] = []
    for e in entities:
        trial = [*chunk, e]
        if chunk and len(cards(tokens(trial), mark)) > 5:
            out += cards(tokens(chunk), mark)
            chunk = [e]
        else:
            chunk = trial
    if chunk:
        out += cards(tokens(chunk), mark)
    return out


def statements(assignments, double: bool = False, cse: bool = False, target: str = "fortran",
               overrides=None, mark: str = "C") -> list[str]:
    """The statement cards of ``assignments`` (temporaries included when
    ``cse``), without the subroutine around them (see :func:`subroutine`;
    temporaries and partial results ``S1, S2, ...`` then need declaring by the
    caller)."""
    namer = Namer(target, overrides)
    pl = cse_mod.plan(assignments, namer, cse)
    return _body(pl.chosen, dialect(namer, double), namer, mark)[0]


def subroutine(assignments, name: str = "ROTOR", double: bool = False, cse: bool = False,
               target: str = "fortran", overrides=None, mark: str = "C",
               sequence: str | None = None, single: bool = False) -> str:
    """The deck of :func:`generate`."""
    return generate(assignments, name, double, cse, target, overrides, mark, sequence,
                    single)[0]


def generate(assignments, name: str = "ROTOR", double: bool = False, cse: bool = False,
             target: str = "fortran", overrides=None, mark: str = "C",
             sequence: str | None = None, single: bool = False):
    """``(deck, (with CSE, without CSE))``: a complete ``SUBROUTINE`` computing
    ``assignments``, as deck text, and its operation counts.

    Parameters
    ----------
    assignments : iterable of (lhs, Term)
        ``lhs`` a formac name (``"X(1,1)"``) or its Term; run in order.
    name : str
        The subroutine name.
    double : bool
        ``DOUBLE PRECISION`` declarations, ``D`` constants and functions.
    cse : bool
        Shared subexpressions as temporaries ``T1, T2, ...``
        (:mod:`formac.printing.cse`).
    target : str
        ``"fortran"`` (names up to 31 characters) or ``"fortran66"`` (strict
        six-character names).
    overrides : mapping, optional
        Leaf -> FORTRAN name (see :mod:`formac.printing.names`).
    mark : str
        The continuation character of column 6.
    sequence : str, optional
        A prefix of up to 4 characters: number the cards in columns 73-80.
    single : bool
        Every variable is assigned once, before it is read: shared
        subexpressions may read assigned variables too
        (:func:`formac.printing.cse.schedule`).

    Returns
    -------
    (str, (OpCount, OpCount))
        The deck: ``SUBROUTINE NAME(inputs..., outputs...)``, ``IMPLICIT NONE``,
        declarations of every argument (arrays dimensioned by the largest
        subscript used) and temporary, the statements, a comment counting the
        operations with and without CSE, ``RETURN``, ``END``.  Arguments are
        the inputs in alphabetical order, then the outputs in order of first
        assignment.
    """
    namer = Namer(target, overrides)
    pl = cse_mod.plan(assignments, namer, cse, single)
    d = dialect(namer, double)
    body, ops, partials = _body(pl.chosen, d, namer, mark)
    _, other_ops, _ = _body(pl.other, d, namer, mark)
    type_name = "DOUBLE PRECISION" if double else "REAL"
    sub = namer.routine(name, "the subroutine name", pl.chosen.temp_names)
    header = [f"SUBROUTINE {sub}("]
    for i, v in enumerate(pl.variables):
        header += ([","] if i else []) + [v.ident]
    header.append(")")
    lines = comment_cards(
        f"{sub}: GENERATED BY FORMAC PUNCH_F ({'DOUBLE' if double else 'SINGLE'} PRECISION"
        f"{', CSE' if cse else ''})."
    )
    lines += cards(header, mark)
    lines.append("      IMPLICIT NONE")
    lines += _declarations(type_name, [element(v.ident, v.dims) for v in pl.variables], mark)
    temps = pl.chosen.temp_names + partials
    if temps:
        lines += _declarations(type_name, temps, mark)
    lines += body
    for title, text in cse_mod.comment_lines(ops, other_ops, cse):
        lines += comment_cards(title.upper()) + comment_cards(text.upper(), 2)
    lines += ["      RETURN", "      END"]
    if sequence is not None:
        if len(sequence) > 4:
            raise ValueError("the sequence prefix has at most 4 characters")
        width = 8 - len(sequence)
        lines = [f"{line:<72}{sequence}{i:0{width}d}" for i, line in enumerate(lines, 1)]
    return "\n".join(lines) + "\n", (ops, other_ops) if cse else (other_ops, ops)
