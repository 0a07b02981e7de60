"""The one-line FORMAC/FORTRAN form of a term: what ``str(term)`` gives and what
:func:`formac.parse` reads back (``parse(str(e)) is e``).

Examples: ``-BETA(1)-RHO(1)+MR*(2*CQ*B(3)*R(3)+...)``, ``A**2/(3*B)``,
``SIN(Q.(T))``, ``Q(1).(T)`` (dQ/dT), ``U(3)(1).(T)`` (dU(3)/dT).

Notation: the numeric coefficient leads a product (``2*A``); a rational
coefficient is split into numerator and denominator (``2*A/(3*B)``); negative
powers go to a denominator.  An implicit function of a *subscripted* name with
no derivative, ``U(3).(T)`` in a script, prints as ``U(3)(0).(T)`` so that the
text reads back unambiguously (``U(3).(T)`` alone would read as the third
derivative of ``U``); pass ``subscripted={"U"}`` to print the short form when
the reader knows ``U`` is subscripted (the interpreter does).

The printer walks the term with an explicit stack, so a term nested 10**5 deep
prints without recursion, in time linear in the printed length.  The texts
of sums are remembered across calls (until the next sweep), so values that
share subterms print their common parts once.
"""

from __future__ import annotations

from fractions import Fraction

from formac.core.term import ADD, FN, IMPL, MUL, NUM, POW, SYM, Term, term_cache

__all__ = ["linear", "number_text", "split_product", "sym_text"]

# contexts: what surrounds the term being printed
_TOP, _FACTOR, _BASE, _EXP = 0, 1, 2, 3


def number_text(v) -> str:
    if type(v) is int:
        return str(v)
    if type(v) is Fraction:
        return f"{v.numerator}/{v.denominator}"
    r = repr(float(v))
    return r


def sym_text(name: str, idx: tuple) -> str:
    if not idx:
        return name
    if len(idx) == 1:  # (the commonest ones without a join)
        return f"{name}({idx[0]})"
    if len(idx) == 2:
        return f"{name}({idx[0]},{idx[1]})"
    return f"{name}({','.join(map(str, idx))})"


def _needs_parens(t: Term, ctx: int) -> bool:
    if ctx == _TOP:
        return False
    h = t.head
    if h is SYM or h is FN or h is IMPL:
        return False
    if h is NUM:
        v = t.args[0]
        if ctx == _FACTOR:
            return v < 0 or type(v) is Fraction
        return not (type(v) is int and v >= 0)
    if h is ADD:
        return True
    if h is POW:
        return ctx != _FACTOR
    # MUL
    if ctx == _FACTOR:
        return t.args[0] < 0 or any(e < 0 for _, e in t.args[1]) or type(t.args[0]) is Fraction
    return True


def _exp_text(e) -> str:
    if type(e) is int and e >= 0:
        return str(e)
    return f"({number_text(e)})"


def split_product(coeff, pairs) -> tuple:
    """``(negative, cnum, cden, numer, denom)`` of ``coeff * prod(b**e)``: the sign,
    the coefficient's magnitude as numerator and denominator, and the factors
    with positive and (negated) negative exponents.  Shared by the printers."""
    negative = coeff < 0
    mag = -coeff if negative else coeff
    cnum, cden = (mag.numerator, mag.denominator) if type(mag) is Fraction else (mag, 1)
    numer = [(b, e) for b, e in pairs if e > 0]
    denom = [(b, -e) for b, e in pairs if e < 0]
    return negative, cnum, cden, numer, denom


def _product_items(coeff, pairs, leaf) -> tuple[bool, list]:
    """(negative, pieces) for coeff * prod(b**e) printed as a magnitude.

    A product whose numerator is a single sum, like ``2*(A+B)/C``, is printed
    ``2*((A+B)/C)``: read left to right, ``2*(A+B)`` would first be distributed
    (``2*A+2*B``) and give a different product.  ``leaf(b)`` is the text of a
    factor that never needs parentheses, or None.
    """
    negative, cnum, cden, numer, denom = split_product(coeff, pairs)
    lone_sum = (len(numer) == 1 and numer[0][0].head is ADD and numer[0][1] == 1
                and (denom or cden != 1))
    items: list = []
    wrap = False
    if cnum != 1 or type(cnum) is float or not numer:
        items.append(number_text(cnum))
        if lone_sum:
            items += ["*", "("]
            lone_sum = False
            wrap = True
    append = items.append
    for b, e in numer:
        if items and items[-1] != "(":
            append("*")
        _factor(append, b, e, leaf)
    nden = len(denom) + (cden != 1)
    if nden:
        append("/")
        if nden > 1:
            append("(")
        first = True
        if cden != 1:
            append(str(cden))
            first = False
        for b, e in denom:
            if not first:
                append("*")
            first = False
            _factor(append, b, e, leaf)
        if nden > 1:
            append(")")
    if wrap:
        append(")")
    if lone_sum and negative:
        # -(A+B)/C: a unary minus in front would distribute over the sum alone
        items = ["(", *items, ")"]
    return negative, items


def _factor(append, b: Term, e, leaf) -> None:
    """Append the pieces of ``b**e`` (e a positive number) as a factor."""
    text = leaf(b)
    if e == 1 and type(e) is int:
        append((b, _FACTOR) if text is None else text)
        return
    append((b, _BASE) if text is None else text)
    append("**" + _exp_text(e))


def _impl_text(t: Term, subscripted, clash) -> str:
    """``NAME(orders).(`` for an implicit function (the opening of its text)."""
    base, orders = t.args[0], t.args[1]
    name, idx = base.args
    text = sym_text(name, idx)
    if idx:
        if any(orders) or name not in subscripted:
            text += "(" + ",".join(map(str, orders)) + ")"
    elif any(orders):
        # Q(1).(T) would read as the function Q(1) if Q is also subscripted
        # somewhere: then the empty subscript list says "no subscripts"
        text += ("()" if name in clash() else "") + "(" + ",".join(map(str, orders)) + ")"
    return text + ".("


def _items(t: Term, subscripted, clash, leaf, monomial) -> list:
    """The pieces of ``t`` (strings and (child, context) pairs), in order."""
    h = t.head
    a = t.args
    if h is NUM:
        return [number_text(a[0])]
    if h is SYM:
        return [sym_text(a[0], a[1])]
    if h is FN or h is IMPL:
        first = 1 if h is FN else 2
        items: list = [a[0] + "(" if h is FN else _impl_text(t, subscripted, clash)]
        for i, x in enumerate(a[first:]):
            if i:
                items.append(",")
            text = leaf(x)
            items.append((x, _TOP) if text is None else text)
        items.append(")")
        return items
    if h is POW:
        return [(a[0], _BASE), "**", (a[1], _EXP)]
    if h is MUL:
        negative, items = _product_items(a[0], a[1], leaf)
        return ["-", *items] if negative else items
    # ADD
    items = []
    if a[0] != 0:
        items.append(number_text(a[0]))
    for x, c in a[1]:
        if x.head is MUL:
            text = monomial(x) if type(c) is not float else None
            if text is not None:  # names to positive integer powers: one string
                if c < 0:
                    items.append("-")
                    c = -c
                elif items:
                    items.append("+")
                if type(c) is int:
                    items.append(text if c == 1 else f"{c}*{text}")
                elif c.numerator == 1:
                    items.append(f"{text}/{c.denominator}")
                else:
                    items.append(f"{c.numerator}*{text}/{c.denominator}")
                continue
            negative, sub = _product_items(c, x.args[1], leaf)
        elif type(c) is int and (c == 1 or c == -1):
            text = leaf(x)
            negative, sub = c < 0, [(x, _FACTOR) if text is None else text]
        else:
            negative, sub = _product_items(c, ((x, 1),), leaf)
        if negative:
            items.append("-")
        elif items:
            items.append("+")
        items.extend(sub)
    return items


def _subscripted_in(t: Term) -> set:
    """Names ``t`` uses with subscripts (as names or implicit-function bases)."""
    from formac.core.graph import postorder

    found = set()
    for x in postorder(t):
        if x.head is SYM and x.args[1]:
            found.add(x.args[0])
        elif x.head is IMPL and x.args[0].args[1]:
            found.add(x.args[0].args[0])
    return found


# the texts of names and of products of names, the same in every call
# (emptied by sweep)
_name_texts = term_cache()
_name_monomials = term_cache()


def linear(t: Term, subscripted=frozenset()) -> str:
    """The one-line form of ``t``."""
    if t.head is SYM:  # (a name: a label, say)
        return sym_text(t.args[0], t.args[1])
    found: list = []

    def clash() -> frozenset:  # names used with subscripts: looked for only if needed
        if not found:
            found.append(frozenset(subscripted) | _subscripted_in(t))
        return found[0]

    texts: dict = {}  # leaf -> its text (implicit functions of names)
    names = _name_texts

    def leaf(x: Term):
        text = names.get(x)
        if text is not None:
            return text
        text = texts.get(x)
        if text is not None:
            return text
        h = x.head
        if h is SYM:  # the same in every call: remembered across them
            text = names[x] = sym_text(x.args[0], x.args[1])
            return text
        if h is IMPL and all(y.head is SYM for y in x.args[2:]):
            text = (_impl_text(x, subscripted, clash)
                    + ",".join([sym_text(y.args[0], y.args[1]) for y in x.args[2:]]) + ")")
        else:
            return None
        texts[x] = text
        return text

    monomials: dict = {}  # coefficient-free product of leaves -> its text, or ""
    name_monomials = _name_monomials

    def monomial(x: Term):
        """The text of a product of leaves to positive integer powers (``A*B**2``),
        or None for any other product."""
        text = name_monomials.get(x)
        if text is not None:
            return text
        text = monomials.get(x)
        if text is None:
            parts = []
            names_only = True
            for b, e in x.args[1]:
                bt = leaf(b)
                if bt is None or type(e) is not int or e < 0:
                    parts = None
                    break
                names_only = names_only and b.head is SYM
                parts.append(bt if e == 1 else f"{bt}**{e}")
            text = "" if parts is None else "*".join(parts)
            if names_only and text:  # the same in every call
                name_monomials[x] = text
            else:
                monomials[x] = text
        return text or None

    out: list[str] = []
    emit = out.append
    # The texts of sums are shared across calls (_subtree_texts: Appendix A's
    # E(J) hold the same accelerations, and Y(J) the unchanged parts of E(J)).
    # A text is the same in every call if no ``subscripted`` names are given
    # and it did not look at ``clash`` (which depends on the whole term): once
    # clash has been looked at, or a text is long (a deep nest would copy its
    # growing text at every level), this call remembers nothing more.
    shared = _subtree_texts if not subscripted else None
    record = shared is not None
    # a stack of the pieces still to print, one iterator per open node: a
    # string piece goes straight out, a (child, context) piece opens the child
    stack: list = [iter(((t, _TOP),))]
    opened: list = [None]  # per stack entry: (node, where its text starts, parens)
    while stack:
        for item in stack[-1]:
            if type(item) is str:
                emit(item)
                continue
            x, ctx = item
            parens = _needs_parens(x, ctx)
            if shared is not None:
                text = shared.get(x)
                if text is not None:
                    emit(f"({text})" if parens else text)
                    continue
            if parens:
                emit("(")
            stack.append(iter(_items(x, subscripted, clash, leaf, monomial)))
            opened.append((x, len(out), parens))
            break
        else:
            stack.pop()
            entry = opened.pop()
            if entry is None:
                break
            x, start, parens = entry
            if record and x.head is ADD:
                if found:  # clash was looked at
                    record = False
                else:
                    text = "".join(out[start:])
                    del out[start:]  # (one piece now: an enclosing sum joins fewer)
                    emit(text)
                    if len(text) > TEXT_MAX:
                        record = False
                    else:
                        shared.put(x, text, len(text))
            if parens:
                emit(")")
    return "".join(out)


REMEMBER_CHARS = 1_000_000  # what _subtree_texts holds at most
TEXT_MAX = 20_000  # the longest text remembered
_subtree_texts = term_cache(REMEMBER_CHARS)
