r"""LaTeX: the math-mode form of a term, display blocks that break a long value
between the terms of its sums, and whole documents (``formac emit --lang latex``,
``formac run --print latex``).

>>> from formac import parse
>>> print(latex(parse("MR*(B(1)-R(1))**2/(3*BETA(2))+Q(1).(T)")))
\frac{\mathit{MR}\,\left(B_{1} - R_{1}\right)^{2}}{3\,\beta_{2}} + \frac{\mathrm{d} Q}{\mathrm{d} T}

Notation (each row is what a formac term becomes):

* names: a one-letter name as itself (``A``); a longer one in
  ``\mathit{MR}`` (``_``, ``#``, ``$`` escaped); the upper-case spelling of a
  Greek letter as the letter (``BETA`` is ``\beta``, ``RHO`` is ``\rho``);
  subscripts below the line: ``X(1,2)`` is ``X_{1,2}``;
* numbers: integers as written, a rational coefficient as a fraction
  (``\frac{2\,A}{3}``), a float as Python writes it, its exponent as
  ``\times 10^{n}``;
* products: factors apart by a thin space ``\,`` (``\cdot`` before a factor
  that starts with a digit); negative powers and the denominator of the
  coefficient below a ``\frac`` line;
* powers: ``A^{2}``, ``A^{1/3}``, ``A^{N}``; the power 1/2 (which ``SQRT`` is)
  as ``\sqrt{A}``; a function to a positive integer power as
  ``\sin^{2}\left(Q\right)``;
* functions: one table row per function (:data:`FUNCTIONS`): ``\sin``,
  ``\cos``, ..., ``\ln`` for LOG, ``\sqrt{...}``, ``\left|...\right|`` for ABS,
  ``\operatorname{atan2}\left(Y, X\right)`` for ATAN2 (arguments apart by
  ``, ``); a function with no row is a :class:`~formac.errors.NoRuleError`;
* implicit functions: ``Q.(T)`` is ``Q\left(T\right)``; a derivative kernel
  in Leibniz's notation, ``Q(1).(T)`` is ``\frac{\mathrm{d} Q}{\mathrm{d} T}``,
  ``F(1,2).(X,Y)`` is ``\frac{\partial^{3} F}{\partial X\,\partial Y^{2}}``;
  when the arguments are not distinct names, the orders go on a
  ``\partial``: ``\partial^{(1)} Q\left(T^{2}\right)``.

A sum inside a product is in plain parentheses ``( )``, every other group in
``\left( \right)``.  :func:`block` breaks a value wider than ``width``
(estimated in characters of the printed formula) before a ``+`` or ``-`` of
the top-level sum, or of a sum that is a factor of a top-level product, never
inside a fraction, a function argument or an exponent; continuation lines
start ``&\quad {}+``.  The output depends only on the canonical term, so it
is byte-identical across runs.  A term nested deeper than
:data:`MAX_NESTING` is a :class:`~formac.errors.NoRuleError` (TeX allows 255
nested groups).
"""

from __future__ import annotations

from fractions import Fraction

from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term
from formac.errors import NoRuleError
from formac.printing import cse as cse_mod
from formac.printing.linear import split_product

HALF = Fraction(1, 2)

__all__ = ["DOCUMENT_WIDTH", "FUNCTIONS", "GREEK", "MAX_NESTING", "block", "document", "latex"]

MAX_NESTING = 80  # term levels; each may open a few TeX groups
DOCUMENT_WIDTH = 60  # characters of formula per line of an article page

#: the upper-case names printed as Greek letters
GREEK = {name.upper(): "\\" + name for name in (
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega")}

#: functions written as an operator name: formac name -> LaTeX command
_OPERATOR_NAMES = {"SIN": "sin", "COS": "cos", "TAN": "tan", "EXP": "exp", "LOG": "ln",
                   "ATAN": "arctan", "ASIN": "arcsin", "ACOS": "arccos", "SINH": "sinh",
                   "COSH": "cosh", "TANH": "tanh"}

#: formac function -> (text before the argument, text after it, may take ``^{n}``
#: after its name: ``\sin^{2}``); one entry per function
FUNCTIONS = {
    **{name: (f"\\{tex}\\left(", "\\right)", True) for name, tex in _OPERATOR_NAMES.items()},
    "SQRT": ("\\sqrt{", "}", False),
    "ABS": ("\\left|", "\\right|", False),
    "ATAN2": ("\\operatorname{atan2}\\left(", "\\right)", True),
}

_ESCAPES = str.maketrans({"_": "\\_", "#": "\\#", "$": "\\$"})


class _Break:
    """A place a long value may break: before the sign ``op`` (``+`` or ``-``) of
    a term of a sum."""

    __slots__ = ("op",)

    def __init__(self, op: str) -> None:
        self.op = op


class _Text:
    """A piece of LaTeX and an estimate of its printed width in characters."""

    __slots__ = ("text", "width")

    def __init__(self, text: str, width: float) -> None:
        self.text = text
        self.width = width


def _cat(*parts: _Text) -> _Text:
    return _Text("".join(p.text for p in parts), sum(p.width for p in parts))


def name_text(name: str) -> str:
    """The LaTeX of a formac name without subscripts (``MR`` -> ``\\mathit{MR}``)."""
    greek = GREEK.get(name)
    if greek is not None:
        return greek
    if len(name) == 1 and name.isalpha():
        return name
    return f"\\mathit{{{name.translate(_ESCAPES)}}}"


def _name(name: str, idx: tuple) -> _Text:
    text = name_text(name)
    width = 1 if name in GREEK else len(name)
    if idx:
        sub = ",".join(map(str, idx))
        return _Text(f"{text}_{{{sub}}}", width + 0.7 * len(sub))
    return _Text(text, width)


def _float(v: float) -> _Text:
    r = repr(v)
    if "e" not in r:
        return _Text(r, len(r))
    mantissa, exponent = r.split("e")
    if "." not in mantissa:
        mantissa += ".0"
    e = str(int(exponent))
    return _Text(f"{mantissa}\\times 10^{{{e}}}", len(mantissa) + 3 + 0.7 * len(e))


def _magnitude(v) -> _Text:
    """A non-negative number (a fraction as ``\\frac``)."""
    if type(v) is int:
        return _Text(str(v), len(str(v)))
    if type(v) is Fraction:
        n, d = str(v.numerator), str(v.denominator)
        return _Text(f"\\frac{{{n}}}{{{d}}}", max(len(n), len(d)))
    return _float(v)


def _number(v) -> _Text:
    """A number with its sign."""
    text = _magnitude(abs(v))
    return _cat(_Text("-", 1), text) if v < 0 else text


def _exponent(e) -> _Text:
    """The text of a numeric exponent (``2``, ``1/2``, ``-3/2``, ``0.5``)."""
    if type(e) is Fraction:
        text = f"{e.numerator}/{e.denominator}"
        return _Text(text, len(text))
    if type(e) is int:
        return _Text(str(e), len(str(e)))
    t = _float(abs(e))
    return _cat(_Text("-", 1), t) if e < 0 else t


def _is_half(e) -> bool:
    return type(e) is Fraction and e == HALF


def _sup(base: _Text, exp: _Text) -> _Text:
    return _Text(f"{base.text}^{{{exp.text}}}", base.width + 0.7 * exp.width)


def _paren(t: _Text) -> _Text:
    return _Text(f"\\left({t.text}\\right)", t.width + 2)


def _leibniz(t: Term) -> bool:
    """True if the derivative kernel ``t`` is written as a quotient of
    differentials: its arguments are distinct names."""
    xs = t.args[2:]
    return all(x.head is SYM for x in xs) and len(set(xs)) == len(xs)


class _Renderer:
    """Renders terms; ``atomic`` maps nodes to the LaTeX printed instead of
    them (temporaries), ``rewrite`` maps products and sums to the arguments
    they are printed with (see :mod:`formac.printing.cse`)."""

    def __init__(self, atomic=None, rewrite=None, overrides=None) -> None:
        self.atomic = atomic or {}
        self.rewrite = rewrite or {}
        self.overrides = overrides or {}

    # -- unbreakable text ---------------------------------------------------------
    def tex(self, t: Term, depth: int = 0) -> _Text:
        """The text of ``t`` on one line."""
        return _flat(self.pieces(t, depth, breakable=False))

    def pieces(self, t: Term, depth: int, breakable: bool) -> list:
        """``t`` as :class:`_Text` pieces and :class:`_Break` points (the
        points only if ``breakable``)."""
        if depth > MAX_NESTING:
            raise NoRuleError(f"a term nested more than {MAX_NESTING} deep has no LaTeX form "
                              "(TeX allows 255 nested groups)")
        name = self.atomic.get(t)
        if name is not None:
            return [_Text(name, len(name))]
        h = t.head
        a = t.args
        if h is NUM:
            return [_number(a[0])]
        if h is SYM:
            return [self._sym(t)]
        if h is FN:
            return [self._function(t, depth)]
        if h is IMPL:
            return [self._implicit(t, depth)]
        if h is POW:
            if _is_half(a[1].args[0] if a[1].head is NUM else None):
                return [self._sqrt(a[0], depth)]
            base = self._base(a[0], depth)
            e = _exponent(a[1].args[0]) if a[1].head is NUM else self.tex(a[1], depth + 1)
            return [_sup(base, e)]
        args = self.rewrite.get(t, a)
        if h is MUL:
            negative, items = self._product(args[0], args[1], depth, breakable)
            return [_Text("-", 1), *items] if negative else items
        return self._sum(args, depth, breakable)

    def _sym(self, t: Term) -> _Text:
        over = self.overrides.get(t)
        if over is not None:
            return _Text(over, len(over))
        return _name(*t.args)

    def _sum(self, args, depth: int, breakable: bool) -> list:
        const, terms = args
        items: list = []
        if const != 0:
            items.append(_number(const))
        for x, c in terms:
            if x.head is MUL and x not in self.atomic:
                pairs = self.rewrite.get(x, x.args)[1]
            else:
                pairs = ((x, 1),)
            negative, sub = self._product(c, pairs, depth + 1, breakable)
            if items:
                op = "-" if negative else "+"
                items.append(_Break(op) if breakable else _Text(f" {op} ", 2))
            elif negative:
                items.append(_Text("-", 1))
            items += sub
        return items

    def _product(self, coeff, pairs, depth: int, breakable: bool) -> tuple[bool, list]:
        """(negative, pieces) of ``coeff * prod(b**e)`` printed as a magnitude."""
        negative, cnum, cden, numer, denom = split_product(coeff, pairs)
        fraction = bool(denom) or cden != 1
        top: list = []
        if cnum != 1 or type(cnum) is float or not numer:
            top.append([_magnitude(cnum)])
        for b, e in numer:
            top.append(self._factor(b, e, depth, breakable and not fraction))
        items = _factors(top)
        if not fraction:
            return negative, items
        bottom = [[_magnitude(cden)]] if cden != 1 else []
        bottom += [self._factor(b, e, depth, False) for b, e in denom]
        num_t = _flat(self._lone_sum(top, numer) or items)
        den_t = _flat(self._lone_sum(bottom, denom) or _factors(bottom))
        return negative, [_Text(f"\\frac{{{num_t.text}}}{{{den_t.text}}}",
                                max(num_t.width, den_t.width))]

    def _lone_sum(self, groups: list, pairs) -> list | None:
        """The pieces of a numerator or denominator that is one sum, without
        its parentheses (the fraction bar groups it); None for any other."""
        if len(groups) == 1 and len(pairs) == 1 and pairs[0][1] == 1:
            b = pairs[0][0]
            if b.head is ADD and b not in self.atomic:
                return groups[0][1:-1]
        return None

    def _factor(self, b: Term, e, depth: int, breakable: bool) -> list:
        """The pieces of ``b**e`` (``e`` a positive number) as a factor."""
        if b in self.atomic:
            text = self.atomic[b]
            base = _Text(text, len(text))
            return [base if e == 1 else _sup(base, _exponent(e))]
        h = b.head
        if e == 1 and type(e) is int:
            if h is ADD:
                inner = self.pieces(b, depth + 1, breakable)
                return [_Text("(", 1), *inner, _Text(")", 1)]
            if h is NUM and (b.args[0] < 0 or type(b.args[0]) is not int):
                return [_paren(self.tex(b, depth + 1))]
            return self.pieces(b, depth + 1, False)
        if h is FN and type(e) is int and FUNCTIONS.get(b.args[0], (0, 0, False))[2]:
            return [self._function(b, depth, power=e)]
        if _is_half(e):
            return [self._sqrt(b, depth)]
        return [_sup(self._base(b, depth), _exponent(e))]

    def _sqrt(self, b: Term, depth: int) -> _Text:
        """``b**(1/2)`` (SQRT(b) is that power) as a square root."""
        before, after, _ = FUNCTIONS["SQRT"]
        inner = self.tex(b, depth + 1)
        return _Text(f"{before}{inner.text}{after}", inner.width + 2)

    def _base(self, b: Term, depth: int) -> _Text:
        """The text of ``b`` as the base of a power."""
        if b in self.atomic:
            text = self.atomic[b]
            return _Text(text, len(text))
        h = b.head
        text = self.tex(b, depth + 1)
        if h is SYM:
            return text
        if h is NUM and type(b.args[0]) is int and b.args[0] >= 0:
            return text
        if h is IMPL and not any(b.args[1]):
            return text
        if h is FN and b.args[0] == "ABS":
            return text
        return _paren(text)

    def _function(self, t: Term, depth: int, power: int = 1) -> _Text:
        name = t.args[0]
        rule = FUNCTIONS.get(name)
        if rule is None:
            raise NoRuleError(f"no LaTeX form for the function {name} (known: "
                              f"{', '.join(FUNCTIONS)})")
        before, after, _ = rule
        args = [self.tex(x, depth + 1) for x in t.args[1:]]
        inner = _Text(", ".join(x.text for x in args), sum(x.width + 1 for x in args))
        width = len(name) + inner.width + 2
        if power != 1:
            # \sin^{2}\left(: the exponent goes after the function's name
            cut = before.index("\\left(")
            before = f"{before[:cut]}^{{{power}}}{before[cut:]}"
            width += 0.7 * len(str(power))
        return _Text(f"{before}{inner.text}{after}", width)

    def _implicit(self, t: Term, depth: int) -> _Text:
        base, orders = t.args[0], t.args[1]
        f = self._sym(base)
        args = [self.tex(x, depth + 1) for x in t.args[2:]]
        call = _Text("\\left(" + ", ".join(x.text for x in args) + "\\right)",
                     sum(x.width + 1 for x in args) + 1)
        if not any(orders):
            return _cat(f, call)
        total = sum(orders)
        if _leibniz(t):
            d = "\\mathrm{d}" if len(orders) == 1 else "\\partial"
            top = f"{d} " if total == 1 else f"{d}^{{{total}}} "
            parts = []
            for x, n in zip(args, orders, strict=True):
                if n:
                    parts.append(f"{d} {x.text}" if n == 1 else f"{d} {x.text}^{{{n}}}")
            den = "\\,".join(parts)
            frac = _Text(f"\\frac{{{top}{f.text}}}{{{den}}}",
                         max(f.width + 2, sum(x.width + 2 for x in args)))
            return frac if len(args) == 1 else _cat(frac, call)
        label = ",".join(map(str, orders))
        return _Text(f"\\partial^{{({label})}} {f.text}{call.text}", 2 + f.width + call.width)


def _factors(groups: list) -> list:
    """The pieces of several factors (each a list of pieces), apart by ``\\,``,
    or ``\\cdot`` before a factor that starts with a digit."""
    out: list = []
    for g in groups:
        if out:
            first = g[0].text if g and type(g[0]) is _Text else ""
            out.append(_Text("\\cdot ", 1) if first[:1].isdigit() else _Text("\\,", 0.3))
        out += g
    return out


def _flat(items: list) -> _Text:
    """Pieces joined on one line (break points as the signs they stand before)."""
    text = []
    width = 0.0
    for p in items:
        if type(p) is _Break:
            text.append(f" {p.op} ")
            width += 2
        else:
            text.append(p.text)
            width += p.width
    return _Text("".join(text), width)


def latex(t: Term, overrides=None) -> str:
    """The LaTeX (math mode) of ``t`` on one line.

    ``overrides`` maps names (SYM terms) to the LaTeX to print for them.
    """
    return _Renderer(overrides=overrides).tex(t).text


def _lines(lhs: _Text | None, items: list, width: float) -> list[str]:
    """The lines of an ``align*`` row ``lhs &= items``, broken before terms."""
    head = "&" if lhs is None else f"{lhs.text} &="
    if not items:
        return [head]
    used = (0 if lhs is None else lhs.width + 3)
    lines: list[str] = []
    current = [head + ("" if lhs is None else " ")]
    chunk: list = []

    def chunks():  # (break before it or None, its text)
        brk = None
        for p in [*items, None]:
            if p is None or type(p) is _Break:
                yield brk, _flat(chunk)
                chunk.clear()
                brk = p
            else:
                chunk.append(p)

    first = True
    for brk, text in chunks():
        if first:
            current.append(text.text)
            used += text.width
            first = False
            continue
        if used + 2 + text.width > width and used > 0:
            lines.append("".join(current) + " \\\\")
            current = [f"&\\quad {{}}{brk.op} {text.text}"]
            used = 4 + 2 + text.width
        else:
            current.append(f" {brk.op} {text.text}")
            used += 2 + text.width
    lines.append("".join(current))
    return lines


def block(label: Term | None, value: Term | None, width: float = DOCUMENT_WIDTH,
          overrides=None) -> str:
    """One ``align*`` environment: ``label = value``, broken into lines of about
    ``width`` characters.  ``label`` None prints the value alone; ``value`` None
    prints ``label =`` alone (an ATOMIZEd name).

    >>> from formac import parse
    >>> print(block(parse("X(1,2)"), parse("A+B"), width=4), end="")
    \\begin{align*}
    X_{1,2} &= A \\\\
    &\\quad {}+ B
    \\end{align*}
    """
    r = _Renderer(overrides=overrides)
    return _block(r, None if label is None else r.tex(label), value, width)


def _block(r: _Renderer, lhs: _Text | None, value: Term | None, width: float,
           expand: bool = False) -> str:
    items = []
    if value is not None:
        if expand and value in r.atomic:  # the statement that computes a temporary
            name = r.atomic.pop(value)
            try:
                items = r.pieces(value, 0, breakable=True)
            finally:
                r.atomic[value] = name
        else:
            items = r.pieces(value, 0, breakable=True)
    rows = _lines(lhs, items, width)
    return "\\begin{align*}\n" + "\n".join(rows) + "\n\\end{align*}\n"


def _escape_text(text: str) -> str:
    """``text`` for LaTeX's text mode."""
    out = []
    for c in text:
        if c in "&%$#_{}":
            out.append("\\" + c)
        elif c == "~":
            out.append("\\textasciitilde{}")
        elif c == "^":
            out.append("\\textasciicircum{}")
        elif c == "\\":
            out.append("\\textbackslash{}")
        else:
            out.append(c)
    return "".join(out)


def document(assignments, name: str = "rotor", cse: bool = False, overrides=None,
             width: float = DOCUMENT_WIDTH) -> str:
    r"""A whole LaTeX document (``article``, with ``amsmath``) showing each of
    ``assignments`` (``(lhs, Term)`` pairs, ``lhs`` a name such as ``"X(1,1)"``
    or its Term) as an ``align*`` display, under the title ``name``.

    With ``cse``, shared subexpressions are shown once, as temporaries
    ``\mathrm{T1}, \mathrm{T2}, ...`` defined before the first value that uses
    them (the schedule of :func:`formac.printing.cse.schedule`).
    ``overrides`` maps names to the LaTeX printed for them.
    """
    pairs = [(cse_mod.lhs_term(lhs), rhs) for lhs, rhs in assignments]
    taken = {cse_mod.lhs_term(lhs).args[0] for lhs, _ in pairs}
    sched = cse_mod.schedule(pairs, cse=cse, taken=taken)
    over = {}
    for k, v in (overrides or {}).items():
        key = cse_mod.lhs_term(k)
        over[key] = v
    r = _Renderer(rewrite=sched.rewrite, overrides=over)
    temps = {}
    for t, v in sched.temps.items():
        temps[t] = f"\\mathrm{{{v}}}" if isinstance(v, str) else r.tex(v).text
    r.atomic = temps
    title = _escape_text(name)
    note = ", shared subexpressions as temporaries" if cse else ""
    lines = [f"% {title}: generated by formac (LaTeX){note}.", "\\documentclass{article}",
             "\\usepackage{amsmath}", "\\allowdisplaybreaks", "\\begin{document}",
             f"\\section*{{{title}}}", ""]
    body = []
    for step in sched.steps:
        if step.target is None:
            lhs = _Text(temps[step.rhs], len(step.temp))
        else:
            lhs = r.tex(step.target)
        body.append(_block(r, lhs, step.rhs, width, expand=step.expand))
    return "\n".join(lines) + "\n".join(body) + "\n\\end{document}\n"
