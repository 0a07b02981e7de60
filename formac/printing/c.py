"""C source for a deck: one ``void`` function over ``double`` arrays.

``function(assignments, name)`` returns a translation unit::

    #include <math.h>

    void rotor(const double B[3], ..., double CQ, ..., double X[7][7], double Y[2])
    {
        const double T1 = R[1]*R[1];
        X[0][0] = ...;
        /* operation counts */
    }

Subscripts: formac subscripts are 1-based, C's 0-based, so ``B(1)`` is
``B[0]`` and ``X(3,4)`` is ``X[2][3]``.  Arrays are dimensioned by the largest
subscript used (``X(7,7)`` is ``double X[7][7]``, row-major: pass a C-ordered
``numpy`` array of shape ``(7, 7)`` and ``X[j-1, k-1]`` is ``X(J,K)``).
Scalar inputs are passed by value (``double CQ``), scalar outputs by pointer
(``double *Z``, assigned as ``*Z``).  Inputs are ``const`` (one-dimensional
arrays only, so callers need no casts).  Arguments: inputs in alphabetical
order, then outputs in order of first assignment.

Integer powers of a name are products (``R[1]*R[1]``) up to the cube, else
``pow``; functions come from ``<math.h>`` (:data:`FUNCTIONS`); rationals are
``double`` quotients (``1.0/3.0``), never integer division.  Names follow
:mod:`formac.printing.names` (target ``"c"``); with ``cse=True`` shared
subexpressions become ``const double`` temporaries (:mod:`formac.printing.cse`).

:func:`block` writes a large routine for the body of a function instead
(the C backend's ``model.c``): its assigned variables are members of a
struct, its statements are split into functions of a bounded size (a C
compiler's time grows faster than a function's size), and a temporary read by
a later function than its own lives in the struct too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from formac.core.term import Term
from formac.errors import NoRuleError
from formac.printing import cse as cse_mod
from formac.printing.infix import Dialect, Renderer, wrap
from formac.printing.names import Namer

__all__ = ["FUNCTIONS", "Block", "block", "expression", "function", "generate"]

#: formac function -> C (math.h) function
FUNCTIONS = {
    "SIN": "sin",
    "COS": "cos",
    "TAN": "tan",
    "EXP": "exp",
    "LOG": "log",
    "SQRT": "sqrt",
    "ATAN": "atan",
    "ASIN": "asin",
    "ACOS": "acos",
    "SINH": "sinh",
    "COSH": "cosh",
    "TANH": "tanh",
    "ABS": "fabs",
    "ATAN2": "atan2",
}

WIDTH = 100
INT_MAX = 2**31 - 1


def _real(v) -> str:
    if type(v) is int:
        return f"{v}.0"
    if not math.isfinite(v):
        raise NoRuleError(f"C has no constant for {v!r}")
    return repr(float(v))


def _number(v, ctx: int) -> str:
    if type(v) is int:
        return str(v) if abs(v) <= INT_MAX else _real(v)
    if type(v) is Fraction:
        return f"{_real(v.numerator)}/{_real(v.denominator)}"
    return _real(v)


def _function(name: str) -> str:
    try:
        return FUNCTIONS[name]
    except KeyError:
        raise NoRuleError(f"no C function for {name}") from None


def element(ident: str, idx: tuple) -> str:
    """``B[0]`` for ``B(1)``; a scalar is its name."""
    return ident + "".join(f"[{i - 1}]" for i in idx)


def dialect(namer: Namer, scalar_outputs=frozenset()) -> Dialect:
    """The C dialect; names in ``scalar_outputs`` are read through their pointer."""

    def leaf(t: Term) -> str:
        ident, idx = namer.leaf(t)
        if not idx and ident in scalar_outputs:
            return f"(*{ident})"
        return element(ident, idx)

    return Dialect(leaf=leaf, number=_number, func=_function, one="1.0", int_pow="pow",
                   real_pow="pow", comma=", ")


def expression(t: Term) -> str:
    """``t`` as one C expression."""
    return "".join(Renderer(dialect(Namer("c"))).tokens(t))


def _body(sched, d: Dialect, namer: Namer, scalar_outputs) -> tuple[list[str], cse_mod.OpCount]:
    r = Renderer(d, sched.atomic(d.leaf), sched.rewrite)
    out: list[str] = []
    for step in sched.steps:
        if step.target is None:
            lhs = f"const double {step.temp}"
        else:
            ident, idx = namer.leaf(step.target)
            lhs = f"*{ident}" if ident in scalar_outputs else element(ident, idx)
        toks = r.tokens(step.rhs, step.expand)
        out += wrap(f"    {lhs} = ", toks, WIDTH, " " * 8, ";")
    ops = r.ops
    ops.assigns = len(sched.steps)
    return out, ops


def function(assignments, name: str = "rotor", cse: bool = False, overrides=None) -> str:
    """The source of :func:`generate`."""
    return generate(assignments, name, cse, overrides)[0]


#: The most tokens (names, numbers, operators) per function of a :func:`block`:
#: the time a C compiler takes grows faster than linearly with a function's size.
CHUNK = 4000


@dataclass
class Block:
    """A routine for the body of a C function, as :func:`block` writes it:
    the ``struct`` that holds everything it assigns (its lines), the
    ``functions`` that compute it (their source), the ``calls`` of them in
    order, the routine's ``variables`` (:class:`formac.printing.names.Variable`:
    the inputs it reads, which the caller binds, and the assigned ones) and
    the operation counts ``(with CSE, without CSE)``."""

    struct: list
    functions: list
    calls: list
    variables: list
    ops: tuple


def block(assignments, params: str, args: str, name: str = "formac", cse: bool = False,
          overrides=None, single: bool = False, chunk: int | None = None) -> Block:
    """``assignments`` as C for a large routine: ``static void NAME_1(PARAMS,
    struct NAME *restrict w)``, ``NAME_2``, ..., each of about ``chunk``
    tokens (default :data:`CHUNK`; a longer statement is a function of its
    own), never inlined into each other, called in order as ``NAME_k(ARGS, w)``.

    Every variable the routine assigns is a member of ``struct NAME`` (read
    and written through a ``restrict`` pointer, so no store can alias an
    input); a temporary (``cse``) is a local ``const double`` of the function
    that computes it, or, when a later function reads it too, an element of
    the struct's array of shared temporaries.  The inputs are read by their
    names: ``overrides`` may spell them as elements of the parameters
    (``"y(3)"`` for ``y[2]``).  ``single``: every variable is assigned once,
    before it is read (:func:`formac.printing.cse.schedule`)."""
    chunk = chunk or CHUNK
    namer = Namer("c", overrides)
    pl = cse_mod.plan(assignments, namer, cse, single)
    stored = [v for v in pl.variables if v.output]
    scalars = {v.ident for v in stored if not v.dims}
    d = dialect(namer, scalars)
    sched = pl.chosen
    r = Renderer(d, sched.atomic(d.leaf), sched.rewrite)
    rendered = [r.tokens(step.rhs, step.expand) for step in sched.steps]
    ops = r.ops
    ops.assigns = len(sched.steps)
    _, other = _body(pl.other, d, namer, scalars)
    part, size, parts = 0, 0, []  # the function of each statement
    for toks in rendered:
        if size and size + len(toks) > chunk:
            part, size = part + 1, 0
        size += len(toks)
        parts.append(part)
    # a temporary read by a later function than its own is kept in the struct
    temps = set(sched.temp_names)
    home: dict = {}
    shared: dict = {}
    for step, toks, k in zip(sched.steps, rendered, parts, strict=True):
        for tok in toks:
            if tok in temps and home[tok] != k and tok not in shared:
                shared[tok] = len(shared)
        if step.target is None:
            home[step.temp] = k
    taken = namer.idents() | temps | {name}
    store = "shared"
    while store in taken:
        store += "_"
    spelled = {tok: f"{store}[{i}]" for tok, i in shared.items()}
    struct = [f"struct {name} {{"]
    struct += [f"    double {v.ident}{''.join(f'[{n}]' for n in v.dims)};" for v in stored]
    if shared:
        struct.append(f"    double {store}[{len(shared)}];")
    struct.append("};")
    pointers = []
    for v in stored:
        if not v.dims:
            pointers.append(f"    double *restrict {v.ident} = &w->{v.ident};")
        else:
            rest = "".join(f"[{n}]" for n in v.dims[1:])
            star = f"(*restrict {v.ident}){rest}" if rest else f"*restrict {v.ident}"
            pointers.append(f"    double {star} = w->{v.ident};")
    if shared:
        pointers.append(f"    double *restrict {store} = w->{store};")
    statements: list[list] = [[] for _ in range(part + 1 if parts else 0)]  # per function
    for step, toks, k in zip(sched.steps, rendered, parts, strict=True):
        statements[k].append((step, toks))
    functions, calls = [], []
    for k, steps in enumerate(statements):
        fname = f"{name}_{k + 1}"
        lines = [f"__attribute__((noinline)) static void {fname}({params}, struct {name} "
                 "*restrict w)", "{", *pointers]
        for step, toks in steps:
            if step.target is None:
                lhs = spelled.get(step.temp) or f"const double {step.temp}"
            else:
                ident, idx = namer.leaf(step.target)
                lhs = f"*{ident}" if ident in scalars else element(ident, idx)
            toks = [spelled.get(t, t) for t in toks] if spelled else toks
            lines += wrap(f"    {lhs} = ", toks, WIDTH, " " * 8, ";")
        lines.append("}")
        functions.append("\n".join(lines) + "\n")
        calls.append(f"    {fname}({args}, w);")
    return Block(struct, functions, calls, pl.variables, (ops, other) if cse else (other, ops))


def generate(assignments, name: str = "rotor", cse: bool = False, overrides=None):
    """``(source, (with CSE, without CSE))``: a C translation unit defining
    ``void name(...)`` for ``assignments``, and its operation counts.

    Parameters
    ----------
    assignments : iterable of (lhs, Term)
        ``lhs`` a formac name (``"X(1,1)"``) or its Term; run in order.
    name : str
        The function name.
    cse : bool
        Shared subexpressions as temporaries.
    overrides : mapping, optional
        Leaf -> C name (see :mod:`formac.printing.names`).
    """
    namer = Namer("c", overrides)
    pl = cse_mod.plan(assignments, namer, cse)
    scalar_outputs = {v.ident for v in pl.variables if v.output and not v.dims}
    d = dialect(namer, scalar_outputs)
    body, ops = _body(pl.chosen, d, namer, scalar_outputs)
    _, other_ops = _body(pl.other, d, namer, scalar_outputs)
    fname = namer.routine(name, "the function name", pl.chosen.temp_names)
    params = []
    for v in pl.variables:
        dims = "".join(f"[{n}]" for n in v.dims)
        if v.output:
            params.append(f"double {v.ident}{dims}" if dims else f"double *{v.ident}")
        elif len(v.dims) == 1:
            params.append(f"const double {v.ident}{dims}")
        else:
            params.append(f"double {v.ident}{dims}")
    lines = [
        f"/* {fname}: generated by formac (C{', CSE' if cse else ''}).",
        "   Subscripts are 0-based: formac B(1) is B[0], X(3,4) is X[2][3]. */",
        "#include <math.h>",
        "",
    ]
    sig = [p + (", " if i < len(params) - 1 else ")") for i, p in enumerate(params)]
    lines += wrap(f"void {fname}(", sig or [")"], WIDTH, " " * 8)
    lines.append("{")
    lines += body
    for title, text in cse_mod.comment_lines(ops, other_ops, cse):
        lines.append(f"    /* {title}")
        lines.append(f"         {text} */")
    lines.append("}")
    return "\n".join(lines) + "\n", (ops, other_ops) if cse else (other_ops, ops)
