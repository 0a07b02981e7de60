r"""A reader of the LaTeX that formac writes, for round-trip tests.

It knows only the notation of :mod:`formac.printing.latex` (its docstring is
the specification this reader was written from), parses it by recursive
descent and builds terms with the kernel's constructors, so
``read(latex(t)) is t`` checks the printer against an independent reading.
Products are built from all their factors at once (``mul_seq``), as the
printer's ``\frac{2\,(A + B)}{C}`` means one product, not ``2*(A+B)``
distributed and then divided.
"""

from __future__ import annotations

import re
from fractions import Fraction

from formac.core.canon import add_seq, fn, impl, mul_seq, neg, num, power, sym
from formac.core.term import Term

GREEK = ("alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi pi rho "
         "sigma tau upsilon phi chi psi omega").split()
FUNCTIONS = {"sin": "SIN", "cos": "COS", "tan": "TAN", "exp": "EXP", "ln": "LOG",
             "arctan": "ATAN", "arcsin": "ASIN", "arccos": "ACOS", "sinh": "SINH",
             "cosh": "COSH", "tanh": "TANH", "operatorname{atan2}": "ATAN2"}

_TOKEN = re.compile(r"""
    \s*(?:
      (?P<mathit>\\mathit\{(?:[^{}\\]|\\[_#$])*\})
    | (?P<mathrm>\\mathrm\{[^{}]*\})
    | (?P<opname>\\operatorname\{[a-z0-9]+\})
    | (?P<left>\\left[(|])
    | (?P<right>\\right[)|])
    | (?P<cmd>\\[A-Za-z]+)
    | (?P<sym>\\[,\\])
    | (?P<real>\d+\.\d+)
    | (?P<int>\d+)
    | (?P<letter>[A-Za-z])
    | (?P<op>[{}^_()+\-,&=/|])
    )""", re.VERBOSE)


class LatexSyntaxError(ValueError):
    pass


def tokens(text: str) -> list[str]:
    out = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise LatexSyntaxError(f"cannot read {text[pos:pos + 20]!r}")
        out.append(m.group(m.lastgroup))
        pos = m.end()
    return out


class _Reader:
    def __init__(self, text: str, temps: dict | None = None) -> None:
        self.ts = tokens(text)
        self.i = 0
        self.temps = temps or {}

    # -- helpers ------------------------------------------------------------------
    def peek(self, k: int = 0) -> str | None:
        j = self.i + k
        return self.ts[j] if j < len(self.ts) else None

    def take(self, want: str | None = None) -> str:
        tok = self.peek()
        if tok is None or (want is not None and tok != want):
            raise LatexSyntaxError(f"expected {want!r} at token {self.i}, found {tok!r}")
        self.i += 1
        return tok

    def done(self) -> bool:
        return self.i >= len(self.ts)

    # -- grammar ------------------------------------------------------------------
    def expr(self) -> Term:
        terms = []
        sign = 1
        if self.peek() == "-":
            self.take()
            sign = -1
        while True:
            t = mul_seq(self.product())
            terms.append(neg(t) if sign < 0 else t)
            if self.peek() == "{" and self.peek(1) == "}":  # "{}+" of a continuation line
                self.i += 2
            if self.peek() in ("+", "-"):
                sign = 1 if self.take() == "+" else -1
                continue
            return add_seq(terms)

    def product(self) -> list[Term]:
        factors = self.factor()
        while self.peek() in ("\\,", "\\cdot"):
            self.take()
            factors += self.factor()
        return factors

    def factor(self) -> list[Term]:
        """A factor, as a list of the factors of the product it stands for (a
        fraction is several)."""
        tok = self.peek()
        if tok == "\\frac":
            return self.fraction()
        base = self.primary()
        if self.peek() == "^":
            self.take()
            return [power(base, self.exponent())]
        return [base]

    def exponent(self) -> Term:
        self.take("{")
        ts, i = self.ts, self.i
        m = re.fullmatch(r"(-?)(\d+)/(\d+)", "".join(ts[i:i + 4]))
        if m is None:
            m = re.fullmatch(r"(-?)(\d+)/(\d+)", "".join(ts[i:i + 3]))
            n = 3
        else:
            n = 4
        if m and ts[i + n] == "}":
            self.i += n + 1
            v = Fraction(int(m.group(2)), int(m.group(3)))
            return num(-v if m.group(1) else v)
        e = self.expr()
        self.take("}")
        return e

    def group(self) -> Term:
        self.take("{")
        e = self.expr()
        self.take("}")
        return e

    def fraction(self) -> list[Term]:
        self.take("\\frac")
        leibniz = self.peek(1) == "\\mathrm{d}" or (
            self.peek(1) == "\\partial" and self.peek(4) != "(")  # not \partial^{(1,0)} F(..)
        if leibniz:
            return [self.derivative()]
        top = self.fraction_part()
        bottom = self.fraction_part()
        return top + [power(d, -1) for d in bottom]

    def fraction_part(self) -> list[Term]:
        """``{...}`` of a fraction: the factors of a product, or one sum."""
        self.take("{")
        start = self.i
        factors = None if self.peek() == "-" else self.product()
        if factors is None or self.peek() != "}":
            self.i = start
            factors = [self.expr()]
        self.take("}")
        return factors

    def derivative(self) -> Term:
        self.take("{")
        d = self.take()
        if self.peek() == "^":
            self.take()
            self.group()  # the total order: implied by the denominator
        base = self.name()
        self.take("}")
        self.take("{")
        variables = []
        while True:
            self.take(d)
            x = self.name()
            n = 1
            if self.peek() == "^":
                self.take()
                n = self.group().args[0]
            variables.append((x, n))
            if self.peek() != "\\,":
                break
            self.take()
        self.take("}")
        if d == "\\mathrm{d}":
            (x, n), = variables
            return impl(base, [x], (n,))
        args = self.call()
        orders = dict(variables)
        return impl(base, args, tuple(orders.get(a, 0) for a in args))

    def call(self) -> list[Term]:
        self.take("\\left(")
        args = [self.expr()]
        while self.peek() == ",":
            self.take()
            args.append(self.expr())
        self.take("\\right)")
        return args

    def name(self) -> Term:
        tok = self.take()
        if tok.startswith("\\mathit{"):
            text = re.sub(r"\\([_#$])", r"\1", tok[len("\\mathit{"):-1])
        elif tok.startswith("\\") and tok[1:] in GREEK:
            text = tok[1:].upper()
        elif len(tok) == 1 and tok.isalpha():
            text = tok
        else:
            raise LatexSyntaxError(f"expected a name, found {tok!r}")
        idx = ()
        if self.peek() == "_":
            self.take()
            self.take("{")
            idx = self.integers()
            self.take("}")
        return sym(text, idx)

    def integers(self) -> tuple[int, ...]:
        """``1,2,3``."""
        out = [int(self.take())]
        while self.peek() == ",":
            self.take()
            out.append(int(self.take()))
        return tuple(out)

    def primary(self) -> Term:
        tok = self.peek()
        if tok is None:
            raise LatexSyntaxError("unexpected end")
        if tok == "(":
            self.take()
            e = self.expr()
            self.take(")")
            return e
        if tok == "\\left(":
            self.take()
            e = self.expr()
            self.take("\\right)")
            return e
        if tok == "\\left|":
            self.take()
            e = self.expr()
            self.take("\\right|")
            return fn("ABS", e)
        if tok == "\\sqrt":
            self.take()
            return fn("SQRT", self.group())
        if tok.startswith("\\mathrm{"):
            self.take()
            return self.temps[tok[len("\\mathrm{"):-1]]
        if tok == "\\partial":
            self.take()
            self.take("^")
            self.take("{")
            self.take("(")
            orders = self.integers()
            self.take(")")
            self.take("}")
            base = self.name()
            return impl(base, self.call(), orders)
        if tok.isdigit() or re.fullmatch(r"\d+\.\d+", tok):
            return self.number()
        if tok.startswith("\\") and tok[1:] in FUNCTIONS:
            self.take()
            n = 1
            if self.peek() == "^":
                self.take()
                n = int(self.group().args[0])
            f = fn(FUNCTIONS[tok[1:]], *self.call())
            return power(f, n) if n != 1 else f
        base = self.name()
        if self.peek() == "\\left(":
            return impl(base, self.call())
        return base

    def number(self) -> Term:
        tok = self.take()
        if "." not in tok:
            return num(int(tok))
        if self.peek() == "\\times":
            self.take()
            self.take("10")
            self.take("^")
            self.take("{")
            sign = -1 if self.peek() == "-" else 1
            if sign < 0:
                self.take()
            e = int(self.take())
            self.take("}")
            return num(float(f"{tok}e{sign * e}"))
        return num(float(tok))


def read(text: str, temps: dict | None = None) -> Term:
    """The term of a one-line LaTeX formula."""
    r = _Reader(text, temps)
    e = r.expr()
    if not r.done():
        raise LatexSyntaxError(f"unread tokens: {r.ts[r.i:r.i + 5]}")
    return e


BLOCK = re.compile(r"\\begin\{align\*\}\n(.*?)\n\\end\{align\*\}\n", re.S)


def split_rows(body: str) -> tuple[str | None, str]:
    """``(left side or None, right side)`` of an ``align*`` body, its rows joined."""
    text = body.replace("\\\\\n", " ").replace("&\\quad", " ")
    if "&=" in text:
        lhs, rhs = text.split("&=", 1)
        return lhs.strip(), rhs
    return None, text.replace("&", "", 1)


def read_blocks(text: str) -> list[tuple[Term | str | None, Term | None]]:
    """Every ``align*`` display of ``text``, in order, as ``(label, value)``
    (``value`` None for ``label =`` alone).  A label ``\\mathrm{T...}`` defines
    a temporary, which later displays may use; it is given as its text."""
    temps: dict = {}
    out = []
    for m in BLOCK.finditer(text):
        lhs, rhs = split_rows(m.group(1))
        value = read(rhs, temps) if rhs.strip() else None
        if lhs is not None and lhs.startswith("\\mathrm{"):
            temps[lhs[len("\\mathrm{"):-1]] = value
            out.append((lhs, value))
        else:
            out.append((None if lhs is None else read(lhs, temps), value))
    return out
