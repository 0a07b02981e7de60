"""``formac.parse``: read one expression in the one-line form."""

from __future__ import annotations

from formac.core.term import Term
from formac.lang.evaluate import Resolver, run
from formac.lang.expr import parse_expr, subscripted_names
from formac.lang.lexer import syntax_error, tokenize
from formac.ops.deriv import ChainRules

__all__ = ["parse"]


def parse(text: str, *, subscripted=(), rules: ChainRules | None = None,
          source: str | None = None) -> Term:
    """The canonical term for ``text`` (``parse(str(e)) is e``).

    Names are atoms, ``B(1)`` is a subscripted name, ``SIN(X)`` and the FORMAC
    operations (``EXPAND(...)``, ``DERIV(...)``, ...) are applied.
    ``subscripted`` names implicit functions known to be subscripted, so that
    ``U(3).(T)`` is read as the function ``U(3)`` rather than a derivative of
    ``U`` (names the text itself uses with subscripts are added).
    """
    if not isinstance(text, str):
        raise TypeError(f"parse() needs a string, not {type(text).__name__}")
    ts = tokenize(text, source)
    i, expr = parse_expr(ts, 0, text, source)
    if ts[i].kind != "END":
        raise syntax_error(text, ts[i].pos, f"unexpected {ts[i].text!r} after the expression",
                           source)
    names = set(subscripted) | subscripted_names(ts)
    return run(expr, Resolver(text, source, names, rules))
