"""A model folder's generated ``model.py``, compiled for one state and for batches.

``model.py`` defines ``rhs(t, y, p) -> (X, Y, RATES, INTEGRANDS)`` and
``outputs(t, y, p) -> tuple``, written with ``np.sin`` and the like.  The
source is compiled twice:

* with ``np`` bound to numpy: for batches, ``y`` an array of shape
  ``(n_state, m)`` (``y[i]`` a row), element-wise;
* with ``np`` bound to a namespace whose elementary functions are those of
  Python's :mod:`math` (everything else is numpy's): for one state, ``y`` a
  list of floats, where Python float arithmetic is several times faster than
  numpy's scalars.  Where ``math`` raises (``acos(1.0000001)``, ``log(0)``,
  an overflow, a division by zero) the call is repeated with numpy's
  functions and numpy scalars, which give NaN or inf instead; the driver
  reports those as a non-finite state.

:meth:`ModelCode.function` assembles the right-hand side of the first-order
system from them: the rates of the coordinates, the speeds' derivatives from
the solve of ``X*UDOT = Y`` (:func:`formac.numeric.solve.fast_solver`), and
the integrands of the integrals asked for.
"""

from __future__ import annotations

import builtins
import math

import numpy as np

from formac.numeric.status import NonFinite

__all__ = ["MathNumpy", "ModelCode", "ModelCodeError"]

#: numpy names that Python's math computes faster for one float
_MATH = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "exp": math.exp, "log": math.log,
    "sqrt": math.sqrt, "arctan": math.atan, "arcsin": math.asin, "arccos": math.acos,
    "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "arctan2": math.atan2,
    "hypot": math.hypot, "log10": math.log10, "log2": math.log2, "log1p": math.log1p,
    "expm1": math.expm1, "arcsinh": math.asinh, "arccosh": math.acosh,
    "arctanh": math.atanh, "abs": abs, "absolute": abs, "fabs": math.fabs,
    "power": math.pow, "deg2rad": math.radians, "rad2deg": math.degrees,
}
_MATH_ERRORS = (ArithmeticError, ValueError)


class ModelCodeError(ValueError):
    """A model.py that does not define what a model folder must."""


class MathNumpy:
    """numpy, except that its elementary functions are :mod:`math`'s."""

    def __init__(self) -> None:
        self.__dict__.update(_MATH)

    def __getattr__(self, name: str):
        value = getattr(np, name)
        setattr(self, name, value)  # found once, then a plain attribute
        return value


def _builtins(np_module) -> dict:
    """Builtins whose ``import numpy`` gives ``np_module``."""
    real = builtins.__import__

    def importer(name, globals=None, locals=None, fromlist=(), level=0):
        if name == "numpy" and level == 0:
            return np_module
        return real(name, globals, locals, fromlist, level)

    return {**builtins.__dict__, "__import__": importer}


def _compile(source: str, filename: str, np_module) -> dict:
    namespace = {"__name__": "formac_model", "__file__": filename, "np": np_module,
                 "__builtins__": _builtins(np_module)}
    exec(compile(source, filename, "exec"), namespace)
    for name in ("rhs", "outputs"):
        if not callable(namespace.get(name)):
            raise ModelCodeError(f"{filename}: defines no function {name}(t, y, p)")
    return namespace


class ModelCode:
    """The compiled functions of one ``model.py``.

    Parameters
    ----------
    source : str
        The module's text.
    filename : str
        For tracebacks and messages.
    """

    def __init__(self, source: str, filename: str = "model.py") -> None:
        self.source = source
        self.filename = filename
        batch = _compile(source, filename, np)
        single = _compile(source, filename, MathNumpy())
        self.batch_rhs, self.batch_outputs = batch["rhs"], batch["outputs"]
        self._rhs, self._outputs = single["rhs"], single["outputs"]

    # -- one state --------------------------------------------------------------------------
    def rhs(self, t, y: list, p: list):
        """``(X, Y, RATES, INTEGRANDS)`` at one state (``y``, ``p`` lists of floats)."""
        try:
            return self._rhs(t, y, p)
        except _MATH_ERRORS:
            return self._numpy_one(self.batch_rhs, t, y, p)

    def outputs(self, t, y: list, p: list) -> tuple:
        """The outputs at one state, a tuple of floats."""
        try:
            return self._outputs(t, y, p)
        except _MATH_ERRORS:
            return self._numpy_one(self.batch_outputs, t, y, p)

    @staticmethod
    def _numpy_one(fn, t, y, p):
        """``fn`` on numpy scalars: NaN and inf where Python's arithmetic raises."""
        with np.errstate(all="ignore"):
            return fn(np.float64(t), list(np.asarray(y, dtype=float)),
                      list(np.asarray(p, dtype=float)))

    # -- the right-hand side ----------------------------------------------------------------
    def function(self, p, solve, integrals=(), dynamic=()):
        """``f(t, y)`` of the first-order system.

        Parameters
        ----------
        p : sequence of float
            The parameter vector.
        solve : callable
            ``solve(X, Y, t) -> UDOT`` (:func:`formac.numeric.solve.fast_solver`).
        integrals : sequence of int
            Positions in INTEGRANDS of the integrals carried as states, in
            state order after the speeds.
        dynamic : sequence of (positions, g)
            Parameters that change with time: ``g(t)`` gives the values of
            the parameters at ``positions``.

        The state is the coordinates, the speeds, then the integrals; so is
        the value: ``(RATES, UDOT, INTEGRANDS[integrals])``.  The returned
        function raises :class:`~formac.numeric.status.NonFinite`
        when its value is not finite, and the solve's Singular.
        """
        single, batch, numpy_one = self._rhs, self.batch_rhs, self._numpy_one
        base = [float(v) for v in p]
        rows = tuple(int(i) for i in integrals)
        dynamic = tuple((tuple(pos), g) for pos, g in dynamic)
        isfinite, array, ndarray = math.isfinite, np.array, np.ndarray

        def params(t):
            q = base.copy()
            for pos, g in dynamic:
                for k, v in zip(pos, g(t), strict=True):
                    q[k] = v
            return q

        if not dynamic and not rows:
            def f(t, y):
                yl = y.tolist()
                try:
                    X, Y, R, _ = single(t, yl, base)
                except _MATH_ERRORS:
                    X, Y, R, _ = numpy_one(batch, t, yl, base)
                out = [*(R.tolist() if type(R) is ndarray else R), *solve(X, Y, t).tolist()]
                if not isfinite(sum(out)):
                    raise NonFinite(t)
                return array(out)
        else:
            def f(t, y):
                yl, q = y.tolist(), params(t) if dynamic else base
                try:
                    X, Y, R, I = single(t, yl, q)
                except _MATH_ERRORS:
                    X, Y, R, I = numpy_one(batch, t, yl, q)
                out = [*(R.tolist() if type(R) is ndarray else R), *solve(X, Y, t).tolist(),
                       *(I[k] for k in rows)]
                if not isfinite(sum(out)):
                    raise NonFinite(t)
                return array(out, dtype=float)

        f.finite_checked = True
        return f
