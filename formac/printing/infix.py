"""The infix expression renderer shared by the code generators.

One walk, parameterised by a :class:`Dialect`, turns a term into a list of
*tokens* (strings that are never split when a line is wrapped: a name such as
``B(3)``, a number such as ``1.D0``, an operator such as ``**``) and counts the
operations it writes (:class:`formac.printing.cse.OpCount`).  The printers
differ only in their dialects: how numbers, leaves, functions and powers are
spelled.  Because the counts come from the same walk that writes the code,
they are the same for every target language.

Layout (the same as :mod:`formac.printing.linear`, FORMAC's order): a sum
prints its constant first and then its terms in canonical order, with the sign
of each coefficient as ``+``/``-``; a product prints its numeric coefficient
first (a rational coefficient as one real constant, ``2./3.*A`` in FORTRAN),
then the factors with positive exponents, then ``/`` and the factors with
negative exponents (``A*B/(C*D**2)``).  ``X**(1/2)`` prints as a square root.

The walk uses an explicit stack, so deep terms do not hit the recursion limit.
``atomic`` maps nodes to names that are printed instead of the node (the
temporaries of :mod:`formac.printing.cse`, or the left-hand side when a long
statement is split).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

from formac.core.canon import num
from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term
from formac.errors import NoRuleError
from formac.printing.cse import OpCount, power_mults

__all__ = ["ARG", "BASE", "COEF", "EXP", "FACTOR", "TOP", "Dialect", "Renderer", "break_point",
           "wrap"]

# contexts: what surrounds the term being printed
TOP, ARG, FACTOR, BASE, EXP, COEF = range(6)

HALF = Fraction(1, 2)


@dataclass
class Dialect:
    """How one target language spells things.

    ``number(value, ctx)`` spells an int, Fraction or float (possibly negative)
    in a context; ``leaf(term)`` a SYM or IMPL; ``func(name)`` maps a formac
    function (``SIN``) to the target's (``DSIN``) or raises NoRuleError.
    ``one`` is the numerator of a product that has only a denominator.
    ``int_pow`` is ``"**"`` (infix) or a function name (``pow``: ``x*x`` and
    ``x*x*x`` for a name, else ``pow(x,n)``); ``real_pow`` likewise for
    non-integer and symbolic exponents.
    """

    leaf: Callable[[Term], str]
    number: Callable[[object, int], str]
    func: Callable[[str], str]
    one: str
    int_pow: str = "**"
    real_pow: str = "**"
    comma: str = ","


def _is_name(t: Term, atomic) -> bool:
    return t in atomic or t.head is SYM or t.head is IMPL


class Renderer:
    """Renders terms in one dialect; ``ops`` accumulates the operation counts."""

    def __init__(self, dialect: Dialect, atomic=None, rewrite=None) -> None:
        self.d = dialect
        self.atomic = atomic if atomic is not None else {}
        self.rewrite = rewrite if rewrite is not None else {}
        self.ops = OpCount()

    def args(self, t: Term) -> tuple:
        """``(coeff, pairs)`` of a product or ``(const, pairs)`` of a sum as
        printed: with the covers of :mod:`formac.printing.cse` if any."""
        return self.rewrite.get(t, t.args)

    # --- public ---------------------------------------------------------------------

    def tokens(self, t: Term, expand: bool = False) -> list[str]:
        """Tokens of ``t``; ``expand`` prints ``t`` itself even if it is atomic
        (the right-hand side of a temporary's own assignment)."""
        if expand and t in self.atomic:
            return self._run(self._items(t, TOP))
        return self._run([(t, TOP)])

    def sum_parts(self, t: Term, expand: bool = False) -> list:
        """The parts of a sum as ``(negative, tokens, ops)``: its constant (if
        any) and each term, magnitudes only.  A non-sum is one part."""
        if t.head is not ADD or (t in self.atomic and not expand):
            saved, self.ops = self.ops, OpCount()
            toks = self.tokens(t, expand)
            ops, self.ops = self.ops, saved
            return [(False, toks, ops)]
        out = []
        saved = self.ops
        for negative, items, ops in self._add_parts(t):
            self.ops = ops
            toks = self._run(items)
            out.append((negative, toks, self.ops))
        self.ops = saved
        return out

    # --- the walk -----------------------------------------------------------------

    def _run(self, items: list) -> list[str]:
        out: list[str] = []
        stack = list(reversed(items))
        pop = stack.pop
        push = stack.append
        while stack:
            item = pop()
            if type(item) is str:
                out.append(item)
                continue
            t, ctx = item
            name = self.atomic.get(t)
            if name is not None:
                out.append(name)
                continue
            parens = self._needs_parens(t, ctx)
            if parens:
                push(")")
            for piece in reversed(self._items(t, ctx)):
                push(piece)
            if parens:
                push("(")
        return out

    def _needs_parens(self, t: Term, ctx: int) -> bool:
        if ctx == TOP or ctx == ARG:
            return False
        h = t.head
        if h is SYM or h is FN or h is IMPL:
            return False
        if h is NUM:
            v = t.args[0]
            return v < 0 or type(v) is Fraction
        if h is POW:
            if _is_half(t.args[1]) or self.d.real_pow != "**":
                return False  # printed as a call
            return ctx != FACTOR
        return True  # ADD, MUL

    def _items(self, t: Term, ctx: int) -> list:
        h = t.head
        a = t.args
        d = self.d
        if h is NUM:
            return [d.number(a[0], ctx)]
        if h is SYM or h is IMPL:
            return [d.leaf(t)]
        if h is FN:
            self.ops.calls += 1
            items: list = [d.func(a[0]) + "("]
            for i, x in enumerate(a[1:]):
                if i:
                    items.append(d.comma)
                items.append((x, ARG))
            items.append(")")
            return items
        if h is POW:
            self.ops.calls += 1
            b, e = a
            if _is_half(e):
                return [d.func("SQRT") + "(", (b, ARG), ")"]
            if d.real_pow == "**":
                return [(b, BASE), "**", (e, EXP)]
            return [d.real_pow + "(", (b, ARG), d.comma, (e, ARG), ")"]
        if h is MUL:
            coeff, pairs = self.args(t)
            negative = coeff < 0
            mag = -coeff if negative else coeff
            items, has_coeff = self._product(mag, pairs)
            if negative:
                if not has_coeff:
                    self.ops.adds += 1  # a unary minus
                return ["-", *items]
            return items
        if h is ADD:
            parts = self._add_parts(t)
            self.ops.adds += len(parts) - 1
            if all(neg for neg, _, _ in parts):
                self.ops.adds += 1  # -A-B: a unary minus as well
            items = []
            for i, (neg, sub, ops) in enumerate(parts):
                self.ops = self.ops + ops
                if neg:
                    items.append("-")
                elif i:
                    items.append("+")
                items.extend(sub)
            return items
        raise NoRuleError(f"no code-generation rule for a {h} term")

    def _add_parts(self, t: Term) -> list:
        """The parts of a sum as ``(negative, items, ops)``: ``ops`` counts
        what the part's own product (its coefficient and factors) costs."""
        const, pairs = self.args(t)
        parts = []
        if const != 0:
            parts.append((const < 0, [self.d.number(-const if const < 0 else const, TOP)],
                          OpCount()))
        saved = self.ops
        for x, c in pairs:
            negative = c < 0
            mag = -c if negative else c
            self.ops = OpCount()
            if x.head is MUL and x not in self.atomic:
                items, _ = self._product(mag, self.args(x)[1])
            else:
                items, _ = self._product(mag, ((x, 1),))
            parts.append((negative, items, self.ops))
        self.ops = saved
        return parts

    def _product(self, mag, pairs) -> tuple[list, bool]:
        """Items of ``mag * prod(b**e)`` (mag > 0); also whether a numeric
        coefficient was printed."""
        items: list = []
        nfac = 0
        has_coeff = type(mag) is float or mag != 1
        if has_coeff:
            items.append(self.d.number(mag, COEF))
            nfac = 1
        numer = [(b, e) for b, e in pairs if e > 0]
        denom = [(b, -e) for b, e in pairs if e < 0]
        for b, e in numer:
            if items:
                items.append("*")
            items.extend(self._power(b, e, False))
            nfac += 1
        if not items:
            items.append(self.d.one)
        self.ops.mults += max(nfac - 1, 0)
        if denom:
            self.ops.divs += 1
            self.ops.mults += len(denom) - 1
            items.append("/")
            single = len(denom) == 1
            if not single:
                items.append("(")
            for i, (b, e) in enumerate(denom):
                if i:
                    items.append("*")
                items.extend(self._power(b, e, single))
            if not single:
                items.append(")")
        return items, has_coeff

    def _power(self, b: Term, e, lone_denominator: bool) -> list:
        """Items of ``b**e`` for a number ``e > 0`` as a factor."""
        d = self.d
        if e == 1 and type(e) is int:
            return [(b, FACTOR)]
        if type(e) is int:
            self.ops.mults += power_mults(e)
            if d.int_pow == "**":
                return [(b, BASE), "**", str(e)]
            if e <= 3 and _is_name(b, self.atomic):
                items: list = [(b, FACTOR)]
                for _ in range(e - 1):
                    items += ["*", (b, FACTOR)]
                return ["(", *items, ")"] if lone_denominator else items
            return [d.int_pow + "(", (b, ARG), d.comma, str(e), ")"]
        self.ops.calls += 1
        if e == HALF and type(e) is Fraction:
            return [d.func("SQRT") + "(", (b, ARG), ")"]
        if d.real_pow == "**":
            return [(b, BASE), "**", (num(e), EXP)]
        return [d.real_pow + "(", (b, ARG), d.comma, d.number(e, ARG), ")"]


def _is_half(e: Term) -> bool:
    return e.head is NUM and e.args[0] == HALF and type(e.args[0]) is Fraction


def break_point(line: list[str], keep: int) -> int:
    """Where to break a full line of tokens: the index of the token that starts
    the next line.  The tokens before it must be at least ``keep`` characters.
    Preferred: before the last ``+``/``-``; else after the last ``*``, ``/``
    or ``,``; else at the end (so ``B(3)`` never loses its ``**2``)."""
    widths = [0]
    for tok in line:
        widths.append(widths[-1] + len(tok))
    for i in range(len(line) - 1, 0, -1):
        if widths[i] < keep:
            break
        if line[i] in ("+", "-"):
            return i
    for i in range(len(line) - 1, 0, -1):
        if widths[i] < keep:
            break
        if line[i - 1] in ("*", "/", ",", ", ") or line[i - 1].endswith(","):
            return i
    return len(line)


def wrap(first: str, tokens: list[str], width: int, indent: str, last: str = "") -> list[str]:
    """Free-form lines: ``first`` then ``tokens`` then ``last``, broken only
    between tokens (:func:`break_point`) so that no line is longer than
    ``width`` unless a single token is; continuation lines start with
    ``indent``."""
    lines: list[list[str]] = [[first]]
    used = len(first)
    for tok in [*tokens, last] if last else tokens:
        if used + len(tok) > width and len(lines[-1]) > 1:
            cur = lines[-1]
            cut = max(break_point(cur, width // 2), 1)
            moved = cur[cut:]
            del cur[cut:]
            lines.append([indent, *moved])
            used = sum(map(len, lines[-1]))
        lines[-1].append(tok)
        used += len(tok)
    return ["".join(line).rstrip() for line in lines]
