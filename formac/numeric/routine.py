"""A generated numpy function, compiled and called by leaf.

:func:`compile_function` runs :func:`formac.printing.numpy_code.generate`
(the printer writes the text) and compiles the text here, where numpy is
at home: :class:`NumpyRoutine` calls the function with its arguments built
from values keyed by leaf (``{"B(1)": 3.0, ...}``), for one state or a batch.
"""

from __future__ import annotations

import numpy as np

from formac.core.labels import name_of
from formac.printing.numpy_code import generate

__all__ = ["NumpyRoutine", "compile_function"]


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
        their labels, ``"B(1)"``) to floats or arrays of one batch shape.
        Elements of an array not given are 0."""
        vals = {name_of(k) if isinstance(k, str) else k: v for k, v in values.items()}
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
    source, plan, ops = generate(assignments, name, cse, overrides)
    return NumpyRoutine(source, name, plan.variables, ops)
