"""Late-bound hooks so the kernel can print itself without importing a printer.

``formac`` (the package ``__init__``) installs the one-line printer and the
parser here; the kernel itself never imports :mod:`formac.printing` or
:mod:`formac.lang`.
"""

from __future__ import annotations

_printer = None
_parser = None


def install(printer, parser) -> None:
    global _printer, _parser
    _printer, _parser = printer, parser


def to_text(t) -> str:
    if _printer is None:  # kernel used on its own
        return f"<{t.head} {t.args!r}>"
    return _printer(t)


def unpickle(text: str):
    if _parser is None:
        import formac  # noqa: F401  (installs the hooks)
    return _parser(text)
