"""One entry point for every code generator (``formac emit --lang ...``).

>>> from formac import parse
>>> print(emit("c", [("Z", parse("A+B"))], name="f").splitlines()[4])
void f(double A, double B, double *Z)
"""

from __future__ import annotations

from formac.errors import NoRuleError
from formac.printing import c, fortran, numpy_code, pli

__all__ = ["LANGUAGES", "emit"]

#: language key -> (generator, default routine name, keyword arguments)
LANGUAGES = {
    "f77": (fortran.subroutine, "ROTOR", {"double": False}),
    "f77d": (fortran.subroutine, "ROTOR", {"double": True}),
    "pli": (pli.procedure, "ROTOR", {"double": False}),
    "plid": (pli.procedure, "ROTOR", {"double": True}),
    "c": (c.function, "rotor", {}),
    "numpy": (numpy_code.function_source, "rotor", {}),
}


def emit(lang: str, assignments, cse: bool = False, name: str | None = None,
         overrides=None) -> str:
    """The source of one routine computing ``assignments`` in ``lang``.

    Parameters
    ----------
    lang : str
        A key of :data:`LANGUAGES`: ``f77`` (FORTRAN, single precision),
        ``f77d`` (double), ``pli``, ``plid``, ``c``, ``numpy``.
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
        gen, default, kw = LANGUAGES[lang]
    except KeyError:
        raise NoRuleError(f"no code generator for {lang!r} (known: "
                          f"{', '.join(LANGUAGES)})") from None
    return gen(list(assignments), name=name or default, cse=cse, overrides=overrides, **kw)
