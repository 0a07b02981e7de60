"""Python/numpy source for a deck: one function, for one state or a batch.

The generated module defines ``NAME(inputs...)`` returning a tuple of the
outputs in order of first assignment (``X, Y = rotor(...)``).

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
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from formac.core.term import Term
from formac.errors import NoRuleError
from formac.printing import cse as cse_mod
from formac.printing.infix import Dialect, Renderer, wrap
from formac.printing.names import Namer

__all__ = ["FUNCTIONS", "NumpyRoutine", "compile_function", "expression", "function_source"]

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
}

WIDTH = 99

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
        toks = r.tokens(step.rhs, step.expand)
        n += 1
        line = f"    {lhs} = " + "".join(toks)
        if len(line) <= WIDTH:
            out.append(line)
        else:
            out += wrap(f"    {lhs} = (", toks, WIDTH, " " * 8, ")")
    ops = r.ops
    ops.assigns = n
    return out, ops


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
    return _generate(assignments, name, cse, overrides)[0]


def _generate(assignments, name, cse, overrides):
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


def _commas(items: list[str]) -> list[str]:
    out: list[str] = []
    for i, x in enumerate(items):
        out.append(x + ("," if i < len(items) - 1 else ""))
        if i < len(items) - 1:
            out.append(" ")
    return out


class NumpyRoutine:
    """A compiled generated function, with what is needed to call it by leaf.

    Attributes
    ----------
    source : str
        The generated module source.
    function : callable
        The generated function.
    variables : list of formac.printing.names.Variable
        Its arguments (inputs, in call order) and outputs.
    ops : formac.printing.cse.OpCount
        Operation counts of the generated code.
    """

    def __init__(self, source: str, name: str, variables, ops) -> None:
        self.source = source
        namespace: dict = {}
        exec(compile(source, f"<formac numpy {name}>", "exec"), namespace)
        self.function = namespace[name]
        self.variables = variables
        self.ops = ops

    @property
    def inputs(self) -> list:
        return [v for v in self.variables if not v.output]

    @property
    def outputs(self) -> list:
        return [v for v in self.variables if v.output]

    def __call__(self, *args, **kwargs):
        return self.function(*args, **kwargs)

    def arguments(self, values) -> list:
        """Positional arguments from ``values``: a mapping from leaves (Terms or
        their text, ``"B(1)"``) to floats or arrays of one batch shape.
        Elements of an array not given are 0."""
        from formac.printing.cse import lhs_term

        vals = {lhs_term(k) if isinstance(k, str) else k: v for k, v in values.items()}
        args = []
        for v in self.inputs:
            if not v.dims:
                args.append(vals[v.leaves[()]])
                continue
            given = [vals[t] for t in v.leaves.values() if t in vals]
            batch = np.shape(given[0]) if given else ()
            a = np.zeros(v.dims + batch)
            for idx, t in v.leaves.items():
                if t in vals:
                    a[tuple(i - 1 for i in idx)] = vals[t]
            args.append(a)
        return args

    def call_terms(self, values):
        """Call with ``values`` keyed by leaf (see :meth:`arguments`)."""
        return self.function(*self.arguments(values))


def compile_function(assignments, name: str = "rotor", cse: bool = False,
                     overrides=None) -> NumpyRoutine:
    """Generate and compile the numpy function for ``assignments``."""
    source, pl, ops = _generate(assignments, name, cse, overrides)
    return NumpyRoutine(source, name, pl.variables, ops)
