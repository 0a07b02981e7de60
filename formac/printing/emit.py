"""One entry point for every code generator (``formac emit --lang ...``).

>>> from formac import parse
>>> print(emit("c", [("Z", parse("A+B"))], name="f").splitlines()[4])
void f(double A, double B, double *Z)
"""

from __future__ import annotations

from typing import NamedTuple

from formac.errors import NoRuleError
from formac.printing import c, fortran, latex, numpy_code, pli

__all__ = ["LANGUAGES", "Language", "emit"]


class Language(NamedTuple):
    """An output language: the generator (called with the assignments and
    ``name``, ``cse``, ``overrides`` and ``options``), the routine's default
    name, fixed keyword arguments, and a one-line description."""

    generator: object
    default_name: str
    options: dict
    description: str


#: language key -> its :class:`Language`
LANGUAGES = {
    "f77": Language(fortran.subroutine, "ROTOR", {"double": False},
                    "FORTRAN SUBROUTINE on fixed-form cards, REAL (single precision), as the "
                    "paper's PUNCH_F deck"),
    "f77d": Language(fortran.subroutine, "ROTOR", {"double": True},
                     "the same in DOUBLE PRECISION (constants 1.D0, DSIN, ...)"),
    "pli": Language(pli.procedure, "ROTOR", {"double": False},
                    "PL/I PROCEDURE, FLOAT DECIMAL(6) (single precision)"),
    "plid": Language(pli.procedure, "ROTOR", {"double": True},
                     "the same in FLOAT DECIMAL(16) (double precision)"),
    "c": Language(c.function, "rotor", {}, "a C99 function of doubles (outputs by pointer)"),
    "numpy": Language(numpy_code.function_source, "rotor", {},
                      "a Python function on numpy arrays (batches of states at once)"),
    "latex": Language(latex.document, "rotor", {},
                      "a LaTeX document (article, amsmath) with each value as a display"),
}


def emit(lang: str, assignments, cse: bool = False, name: str | None = None,
         overrides=None) -> str:
    """The source of one routine computing ``assignments`` in ``lang``.

    Parameters
    ----------
    lang : str
        A key of :data:`LANGUAGES`: ``f77`` (FORTRAN, single precision),
        ``f77d`` (double), ``pli``, ``plid``, ``c``, ``numpy``, ``latex``.
    assignments : iterable of (lhs, Term)
        ``lhs`` a formac name such as ``"X(1,1)"``, or its Term.
    cse : bool
        Shared subexpressions as temporaries.
    name : str, optional
        The routine's name (default ``ROTOR`` or ``rotor``).
    overrides : mapping, optional
        Leaf -> target name (:mod:`formac.printing.names`).
    """
    try:
        gen, default, kw, _ = LANGUAGES[lang]
    except KeyError:
        raise NoRuleError(f"no code generator for {lang!r} (known: "
                          f"{', '.join(LANGUAGES)})") from None
    return gen(list(assignments), name=name or default, cse=cse, overrides=overrides, **kw)
