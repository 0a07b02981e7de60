"""Python/numpy source for a deck: one function, for one state or a batch.

:func:`function_source` writes a module defining ``NAME(inputs...)`` that
returns a tuple of the outputs in order of first assignment
(``X, Y = rotor(...)``), its inputs named after the leaves;
:func:`module` writes a module of several functions whose leaves are bound to
positions of their arguments (``Q = y[0]``), for a model (see below).

* A scalar input (``MR``) is a float, or an array of shape ``batch`` for many
  states at once.  An array input (``B`` for ``B(1)..B(3)``) has shape
  ``dims`` (``(3,)``) for one state, or ``dims + batch`` (``(3, n)``): the formac
  subscripts come first, ``B(1)`` is ``B[0]``, and batch axes trail.  Arguments
  broadcast against each other as numpy arrays do.
* An array output (``X(7,7)``) has shape ``dims + batch`` (``(7, 7)`` or
  ``(7, 7, n)``); entries the deck never assigns are 0.  A scalar output is a
  float or an array of shape ``batch``.
* For one state, array inputs are turned into Python lists first, so the
  arithmetic runs on Python floats (several times faster than numpy scalars);
  functions are numpy's (``np.sin``, ``np.sqrt``), so the same code runs
  element-wise on arrays.  Integer powers are ``**``; other powers are
  ``np.power`` (NaN, not complex, for a negative base).

Leaves get Python names from :mod:`formac.printing.names` (target
``"python"``); an element ``B(1)`` is unpacked into the local ``B_1``.  With
``cse=True`` temporaries ``T1, T2, ...`` hold shared subexpressions
(:mod:`formac.printing.cse`).  The function ends with a comment counting its
operations with and without CSE.

A *module* (:func:`module`) holds functions whose arguments are positional
(``rhs(t, y, p)``): each leaf is bound to an expression such as ``y[3]`` or
``p[0]`` (``bindings``), so no two inputs can clash by name.  Quantities
computed from the leaves (``computed``: definitions, intermediates) are
assigned, each once, in every function that needs them, before what uses
them.  Each function returns a tuple of :class:`Result` values, built by
``_pack``: for one state (the function's ``batch`` expression, such as
``y[0]``, is a float) Python floats, lists of floats for vectors (their
constant entries are written as floats) and arrays for matrices; for a
batch, arrays of the result's shape followed by the batch shape (that of the
``batch`` expression), constant entries included.  The source does not
import numpy as ``np``: it uses ``np`` from the namespace it runs in when
that binds one (a caller may bind ``np`` to a namespace of Python's ``math``
functions for one state), else numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from formac.core import graph
from formac.core.canon import sym
from formac.core.term import ADD, NUM, Term
from formac.errors import NoRuleError
from formac.printing import cse as cse_mod
from formac.printing.infix import Dialect, Renderer, wrap
from formac.printing.names import RULES, Namer

__all__ = ["FUNCTIONS", "Function", "Module", "Result", "expression", "function_source",
           "generate", "module"]

#: formac function -> numpy function
FUNCTIONS = {
    "SIN": "np.sin",
    "COS": "np.cos",
    "TAN": "np.tan",
    "EXP": "np.exp",
    "LOG": "np.log",
    "SQRT": "np.sqrt",
    "ATAN": "np.arctan",
    "ASIN": "np.arcsin",
    "ACOS": "np.arccos",
    "SINH": "np.sinh",
    "COSH": "np.cosh",
    "TANH": "np.tanh",
    "ABS": "np.abs",
    "ATAN2": "np.arctan2",
}

WIDTH = 99
TERMS = 200  # the most terms of a sum in one Python statement

_HELPERS = '''\
def _state(a, rank):
    """An array argument as nested lists for one state (fast float arithmetic)."""
    if type(a) is np.ndarray and a.ndim == rank:
        return a.tolist()
    return a


def _pack(dims, values):
    """The entries of an output array, broadcast against each other."""
    try:
        a = np.array(values, dtype=float)
    except ValueError:
        a = np.array(np.broadcast_arrays(*values), dtype=float)
    return a.reshape(dims + a.shape[1:])
'''


def _number(v, ctx: int) -> str:
    if type(v) is int:
        return str(v)
    if type(v) is Fraction:
        return f"{v.numerator}/{v.denominator}"
    if not math.isfinite(v):
        raise NoRuleError(f"no Python constant for {v!r}")
    return repr(float(v))


def _function(name: str) -> str:
    try:
        return FUNCTIONS[name]
    except KeyError:
        raise NoRuleError(f"no numpy function for {name}") from None


def local(ident: str, idx: tuple) -> str:
    """The local name of an element: ``B_1``, ``X_3_4`` (a scalar keeps its name)."""
    return "_".join([ident, *map(str, idx)])


def dialect(namer: Namer) -> Dialect:
    return Dialect(
        leaf=lambda t: local(*namer.leaf(t)),
        number=_number,
        func=_function,
        one="1",
        int_pow="**",
        real_pow="np.power",
        comma=", ",
    )


def expression(t: Term) -> str:
    """``t`` as one Python/numpy expression (elements as locals ``B_1``)."""
    return "".join(Renderer(dialect(Namer("python"))).tokens(t))


def _body(sched, d: Dialect, namer: Namer) -> tuple[list[str], cse_mod.OpCount]:
    r = Renderer(d, sched.atomic(d.leaf), sched.rewrite)
    out: list[str] = []
    n = 0
    for step in sched.steps:
        lhs = step.temp if step.target is None else d.leaf(step.target)
        toks = r.tokens(step.rhs, step.expand)  # (and its operations)
        for part in _accumulated(r, lhs, step.rhs, step.expand, toks):
            n += 1
            line = f"    {lhs} = " + "".join(part)
            if len(line) <= WIDTH:
                out.append(line)
            else:
                out += wrap(f"    {lhs} = (", part, WIDTH, " " * 8, ")")
    ops = r.ops
    ops.assigns = n
    return out, ops


def _accumulated(r: Renderer, lhs: str, t: Term, expand: bool, toks: list) -> list:
    """The right-hand sides of the statements for ``lhs = t``: ``toks`` itself,
    or, for a sum of more than :data:`TERMS` terms, its terms :data:`TERMS` at
    a time, ``lhs = A + ...`` then ``lhs = lhs + ...``: Python compiles a sum
    as a chain of binary operations, and a few thousand of them exceed the
    depth its compiler can nest.  The same additions, in the same order."""
    if t.head is not ADD or len(toks) <= 2 * TERMS:
        return [toks]
    counted = r.ops
    r.ops = cse_mod.OpCount()
    parts = r.sum_parts(t, expand)  # (the operations were counted by the caller)
    r.ops = counted
    if len(parts) <= TERMS:
        return [toks]
    out = []
    for k in range(0, len(parts), TERMS):
        rhs = [] if k == 0 else [lhs]
        for negative, sub, _ in parts[k:k + TERMS]:
            if negative:
                rhs.append("-")
            elif rhs:
                rhs.append("+")
            rhs += sub
        out.append(rhs)
    return out


def function_source(assignments, name: str = "rotor", cse: bool = False,
                    overrides=None) -> str:
    """Python source of a module defining the function ``name``.

    Parameters
    ----------
    assignments : iterable of (lhs, Term)
        ``lhs`` a formac name (``"X(1,1)"``) or its Term; run in order.
    name : str
        The function's name.
    cse : bool
        Shared subexpressions as temporaries.
    overrides : mapping, optional
        Leaf -> Python name (see :mod:`formac.printing.names`).
    """
    return generate(assignments, name, cse, overrides)[0]


def generate(assignments, name: str = "rotor", cse: bool = False, overrides=None):
    """``(source, plan, ops)`` of :func:`function_source`: the module text,
    the :class:`formac.printing.cse.Plan` (its ``variables`` are the
    function's arguments and outputs) and the operation counts."""
    namer = Namer("python", overrides)
    pl = cse_mod.plan(assignments, namer, cse)
    d = dialect(namer)
    body, ops = _body(pl.chosen, d, namer)
    _, other_ops = _body(pl.other, d, namer)
    fname = namer.routine(name, "the function name", pl.chosen.temp_names)
    inputs = [v for v in pl.variables if not v.output]
    outputs = [v for v in pl.variables if v.output]
    defined = [fname, *pl.chosen.temp_names]
    for v in pl.variables:
        defined.append(v.ident)
        defined += [local(v.ident, idx) for idx in v.leaves if idx]
    for x in defined:
        if defined.count(x) > 1:
            raise NoRuleError(f"two names of the generated Python function are both {x!r}")
    def shape(v):
        return f"{v.ident}({', '.join(map(str, v.dims))})" if v.dims else v.ident

    def dims(v):
        return "(" + ", ".join(map(str, v.dims)) + ("," if len(v.dims) == 1 else "") + ")"

    doc = [
        f'    """{fname}: generated by formac (numpy{", CSE" if cse else ""}).',
        "",
        "    Inputs: " + (", ".join(shape(v) for v in inputs) or "none") + ".",
        "    Returns: (" + ", ".join(shape(v) for v in outputs) + ("," if len(outputs) == 1
                                                                 else "") + ").",
        "    Array arguments have the shape of their subscripts, then any batch axes;",
        "    scalars are floats or arrays of the batch shape.",
        '    """',
    ]
    lines = ["import numpy as np", "", "", _HELPERS, "",
             f"def {fname}({', '.join(v.ident for v in inputs)}):"]
    lines += doc
    for v in inputs:
        if not v.dims:
            continue
        lines.append(f"    {v.ident} = _state({v.ident}, {len(v.dims)})")
        for idx in sorted(v.leaves):
            ref = "".join(f"[{i - 1}]" for i in idx)
            lines.append(f"    {local(v.ident, idx)} = {v.ident}{ref}")
    lines += body
    results = []
    for v in outputs:
        if not v.dims:
            results.append(v.ident)
            continue
        entries = []
        for flat in range(math.prod(v.dims)):
            idx, rest = [], flat
            for dd in reversed(v.dims):
                idx.append(rest % dd + 1)
                rest //= dd
            idx = tuple(reversed(idx))
            entries.append(local(v.ident, idx) if idx in v.leaves else "0.0")
        lines += wrap(f"    {v.ident} = _pack({dims(v)}, [", _commas(entries), WIDTH, " " * 8,
                      "])")
        results.append(v.ident)
    for title, text in cse_mod.comment_lines(ops, other_ops, cse):
        lines.append(f"    # {title}")
        lines.append(f"    #   {text}")
    lines.append(f"    return ({', '.join(results)}{',' if len(results) == 1 else ''})")
    return "\n".join(lines) + "\n", pl, ops


# --- modules of functions with positional arguments ------------------------------------


@dataclass(frozen=True)
class Result:
    """One value a generated function returns: an array of shape ``dims``
    from ``entries`` (``{(i, k): Term}``, 1-based; entries not given are 0),
    or, with ``dims == ()``, the scalar ``entries[()]``.  ``name`` spells the
    locals of its entries (``_X_1_2``)."""

    name: str
    dims: tuple
    entries: dict


@dataclass(frozen=True)
class Function:
    """A generated function: its name, its parameters (the names the
    bindings use), what it returns, an expression whose shape is the batch
    shape (``"y[0]"``; a float for one state), and its docstring."""

    name: str
    params: tuple
    results: tuple
    batch: str = "0.0"
    doc: str = ""


@dataclass
class Module:
    """A generated module: its ``source``, and per function the operation
    counts ``(with CSE, without CSE)``."""

    source: str
    ops: dict


_MODULE_HEAD = '''import numpy as _numpy

try:  # np from the namespace this source runs in, if it binds one
    np
except NameError:
    np = _numpy


def _pack(dims, values, like):
    """The value of shape dims from its entries: for one state (like is a
    float) a float when dims is (), the list of floats itself when dims has
    one entry, else an array; for a batch an array of shape dims + the shape
    of like, every entry broadcast to it."""
    if isinstance(like, float):
        if not dims:
            return float(values[0])
        if len(dims) == 1:
            return values
        return _numpy.array(values, dtype=float).reshape(dims)
    batch = _numpy.shape(like)
    a = _numpy.empty((len(values),) + batch)
    for i, v in enumerate(values):
        a[i] = v
    return a.reshape(dims + batch)
'''


class _Locals:
    """The local name of every leaf of a module: the leaf's own name where
    it is a legal, unused Python name (``Q``, ``E_1`` for ``E(1)``), else
    ``_L1``, ``_L2``, ...; entries of results are ``_X_1_2``."""

    def __init__(self, reserved) -> None:
        self.namer = Namer("python")
        self.taken = set(reserved)
        self.names: dict[Term, str] = {}

    def __call__(self, t: Term) -> str:
        name = self.names.get(t)
        if name is None:
            name = self.names[t] = self._new(t)
        return name

    def _new(self, t: Term) -> str:
        rule = RULES.get(t.head)
        try:
            name = self.namer.check(local(*rule(t)))
        except (NoRuleError, TypeError):
            name = None
        if name is None or name in self.taken:
            n = 1
            while f"_L{n}" in self.taken:
                n += 1
            name = f"_L{n}"
        self.taken.add(name)
        return name

    def entry(self, result: Result, idx: tuple) -> Term:
        """The leaf that holds an entry (a name no script can write)."""
        t = sym("." + result.name, idx)
        name = "_".join(["_" + result.name, *map(str, idx)])
        if name in self.taken and self.names.get(t) != name:
            raise NoRuleError(f"two locals of the generated module are both {name!r}")
        self.names[t] = name
        self.taken.add(name)
        return t


def module(functions, bindings, computed=(), doc: str = "", cse: bool = True) -> Module:
    """Python/numpy source of a module of ``functions`` (see the module docstring).

    Parameters
    ----------
    functions : sequence of Function
    bindings : mapping of Term to str
        Each input leaf and the expression that gives it (``"y[3]"``).
    computed : sequence of (Term, Term)
        Quantities computed from the leaves, in an order in which each comes
        after what it uses; a function computes those it needs.
    doc : str
        The module's docstring.
    cse : bool
        Shared subexpressions as temporaries.
    """
    reserved = {"np", "_numpy", "_pack", *(f.name for f in functions),
                *(p for f in functions for p in f.params)}
    spell = _Locals(reserved)
    for leaf in [*bindings, *(name for name, _ in computed)]:
        spell(leaf)
    d = Dialect(leaf=spell, number=_number, func=_function, one="1", int_pow="**",
                real_pow="np.power", comma=", ")
    values = dict(computed)
    source = f'"""{doc or "Generated by formac (numpy)."}"""\n\n{_MODULE_HEAD}'
    ops = {}
    for f in functions:
        code, ops[f.name] = _module_function(f, bindings, computed, values, spell, d, cse)
        source += "\n\n" + code
    return Module(source, ops)


def _module_function(f: Function, bindings, computed, values, spell, d, cse):
    """The source of one function of a module, and its operation counts."""
    assignments, returned, roots = [], [], []
    for res in f.results:
        direct: dict = {}
        for idx, t in res.entries.items():
            if len(idx) != len(res.dims) or not all(1 <= i <= n for i, n in
                                                    zip(idx, res.dims, strict=True)):
                raise NoRuleError(f"{f.name}: the entry {idx} of {res.name} is outside its "
                                  f"shape {res.dims}")
            roots.append(t)
            if t.head is NUM or t in bindings or t in values:
                direct[idx] = t  # read as it is: no statement
            else:
                assignments.append((spell.entry(res, idx), t))
                direct[idx] = assignments[-1][0]
        returned.append((res, direct))
    needed = graph.needed(roots, values)
    assignments = [(n, v) for n, v in computed if n in needed] + assignments
    taken = set(spell.taken)
    schedules = [cse_mod.schedule(assignments, cse=c, taken=taken, single=True)
                 for c in (cse, not cse)]
    for leaf in schedules[0].leaves:
        if leaf not in bindings and leaf not in values:
            raise NoRuleError(f"{f.name}: {leaf} is neither bound to an input nor computed")
    used = set(schedules[0].leaves) | {t for t in roots if t in bindings}
    body, chosen = _body(schedules[0], d, None)
    _, other = _body(schedules[1], d, None)
    lines = [f"def {f.name}({', '.join(f.params)}):"]
    if f.doc:
        lines.append(f'    """{f.doc}"""')
    lines += [f"    {spell(t)} = {text}" for t, text in bindings.items() if t in used]
    lines += body
    for title, text in cse_mod.comment_lines(chosen, other, cse):
        lines += [f"    # {title}", f"    #   {text}"]
    items: list[str] = []
    for k, (res, direct) in enumerate(returned):
        items += _returned(res, direct, d, f.batch) + ([", "] if k < len(returned) - 1 else [])
    if len(returned) == 1:
        items.append(",")
    lines += wrap("    return (", items, WIDTH, " " * 8, ")")
    return "\n".join(lines) + "\n", (chosen, other) if cse else (other, chosen)


def _returned(res: Result, direct: dict, d: Dialect, batch: str) -> list[str]:
    """The tokens of one returned value: ``_pack(dims, [entries], batch)``."""
    def text(t):
        return "".join(Renderer(d).tokens(t)) if t.head is NUM else d.leaf(t)

    entries = []
    for idx in _indices(res.dims):
        t = direct.get(idx)
        if t is None or (t.head is NUM and t.args[0] == 0):
            entries.append("0.0")
        elif t.head is NUM and isinstance(t.args[0], int):
            entries.append(repr(float(t.args[0])))  # (a float, as every other entry is)
        else:
            entries.append(text(t))
    shape = "(" + ", ".join(map(str, res.dims)) + ("," if len(res.dims) == 1 else "") + ")"
    return [f"_pack({shape}, [", *_commas(entries), f"], {batch})"]


def _indices(dims: tuple) -> list:
    """Every 1-based index of an array of shape ``dims``, in C order."""
    out = [()]
    for n in dims:
        out = [(*idx, i) for idx in out for i in range(1, n + 1)]
    return out


def _commas(items: list[str]) -> list[str]:
    out: list[str] = []
    for i, x in enumerate(items):
        out.append(x + ("," if i < len(items) - 1 else ""))
        if i < len(items) - 1:
            out.append(" ")
    return out
