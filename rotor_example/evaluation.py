"""Evaluating a derived rotor model: X, Y, K, H, the powers, the right-hand side.

:class:`Evaluator` loads the generated numpy functions of one derivation
folder (:mod:`rotor_example.derivation`) and calls them with the right leaves:

* the parameters ``MB``, ``MR``, ``BETA``, ``RHO``, ``B``, ``R`` (and ``F``,
  ``T`` when no driver gives them);
* the state leaves ``CQ = cos q``, ``SQ = sin q``, ``U = u1..u7`` and the hinge
  angle ``QA = q`` (:data:`STATE_LEAVES`);
* the effects' atoms (``TM``, ``CH``, ``KS``, ``Q0``, ``N2``, ``O``, tabulated
  ``F``/``T``): fixed values or functions of ``(t, y)`` from
  :class:`rotor_example.drivers.Drivers`.

Only the leaves the generated code takes are computed: a model without
``gravity_gradient`` never evaluates the orbit direction, one without effects
evaluates exactly what the base program's code needs.
"""

from __future__ import annotations

import inspect
import json
import math
from pathlib import Path

import numpy as np
from scipy.linalg import lapack

import formac
from rotor_example.derivation import import_source
from rotor_example.params import VECTORS, validate_params

__all__ = ["ARRAY_LEAVES", "STATE_LEAVES", "Evaluator", "SingularMassMatrix"]

N_STATE = 15
STATE_LEAVES = ("CQ", "SQ", "U", "QA")
#: Leaves that are arrays of three (the rest are scalars).
ARRAY_LEAVES = ("F", "T", "O", "BETA", "RHO", "B", "R")
#: Powers the model computes numerically (the paper's F and T: F.v_B* + T.w_B).
NUMERIC_POWERS = {"external_force": "POWF", "external_torque": "POWT"}


class SingularMassMatrix(Exception):
    """-X stopped being positive definite during an integration."""

    def __init__(self, t, info) -> None:
        super().__init__(f"X is not positive definite at t = {t:.6g} (Cholesky pivot {info})")
        self.t = t


def _arguments(fn) -> list:
    return list(inspect.signature(fn).parameters)


def _owner(leaf: str) -> str:
    from rotor_example.effects import EFFECTS

    for e in EFFECTS.values():
        if leaf in e.symbols:
            return e.name
    return "?"


class Evaluator:
    """The generated functions of one derivation folder, and how to call them."""

    def __init__(self, folder: Path) -> None:
        from rotor_example.effects import EFFECTS, PAPER_EFFECTS, SPEEDS

        self.folder = Path(folder)
        self.summary = json.loads((self.folder / "summary.json").read_text())
        self.effects = tuple(self.summary.get("effects", sorted(PAPER_EFFECTS)))
        self.speeds = tuple(self.summary.get("speeds", SPEEDS))
        self.locked = 4 not in self.speeds
        self._xy = import_source(self.folder / "rotor_xy.py", "xy")
        self._inv = import_source(self.folder / "rotor_invariants.py", "invariants")
        self._xy_args = _arguments(self._xy)
        self._inv_args = _arguments(self._inv)
        self._power = None
        self._power_args: list = []
        self._power_names = list(self.summary.get("powers", []))
        if (self.folder / "rotor_power.py").is_file():
            self._power = import_source(self.folder / "rotor_power.py", "power")
            self._power_args = _arguments(self._power)
        derived = {EFFECTS[n].power: n for n in self.effects if EFFECTS[n].power}
        self._power_index = {derived[name]: i for i, name in enumerate(self._power_names)}

    # -- what the model is -----------------------------------------------------------------
    def working_effects(self) -> tuple:
        """The effects that do work, in registry order (the ``work`` outputs)."""
        from rotor_example.effects import EFFECTS

        return tuple(n for n in EFFECTS if n in self.effects and
                     (n in NUMERIC_POWERS or n in self._power_index))

    def outputs(self):
        """The derived terms, read back from ``outputs.txt``: ``{lhs: Term}``."""
        out = {}
        for line in (self.folder / "outputs.txt").read_text().splitlines():
            lhs, rhs = line.split(" = ", 1)
            out[lhs] = formac.parse(rhs)
        return out

    def source(self, name: str = "xy") -> str:
        """The generated numpy source (``"xy"``, ``"invariants"``, ``"power"``)."""
        return (self.folder / f"rotor_{name}.py").read_text()

    # -- leaves ----------------------------------------------------------------------------
    @staticmethod
    def _constants(p: dict, fixed: dict) -> dict:
        const = {"MB": p["MB"], "MR": p["MR"]}
        for name in VECTORS:
            const[name] = list(p[name])
        const.update(fixed)
        return const

    def _plan(self, names, p, fixed, dynamic, zeros=False):
        """Positional arguments for ``names``: constants filled in, the slots of
        the state leaves and of the dynamic ones (``(index, f(t, y))``)."""
        const = self._constants(p, fixed)
        dyn = dict(dynamic)
        base, slots, missing = [], [], []
        for i, n in enumerate(names):
            if n in dyn:
                slots.append((i, dyn[n]))
                base.append(None)
            elif n in STATE_LEAVES:
                base.append(None)
            elif n in const:
                base.append(const[n])
            elif zeros:
                base.append([0.0, 0.0, 0.0] if n in ARRAY_LEAVES else 0.0)
            else:
                missing.append(n)
        if missing:
            raise ValueError("the model needs " + ", ".join(
                f"{n} (effect {_owner(n)})" for n in missing) + ": give them with `drivers` "
                "(or as `leaves`)")
        state = {n: names.index(n) for n in STATE_LEAVES if n in names}
        return base, slots, state

    def _call(self, fn, names, q, u, p, leaves, zeros=False):
        base, _slots, state = self._plan(names, p, dict(leaves or {}), [], zeros)
        values = {"CQ": np.cos(q), "SQ": np.sin(q), "U": u, "QA": q}
        for n, i in state.items():
            base[i] = values[n]
        return fn(*base)

    def xy(self, q, u, params, leaves=None):
        """``X`` and ``Y`` at hinge angle ``q`` and speeds ``u`` (7 of them).

        ``X`` is (7, 7), or (6, 6) with ``rotor_locked`` (rows and columns for
        u1, u2, u3, u5, u6, u7).  ``leaves`` gives the effects' atoms
        (``{"TM": 2.0, "O": [1, 0, 0]}``); F and T default to ``params``.
        """
        p = validate_params(params)
        X, Y = self._call(self._xy, self._xy_args, float(q), np.asarray(u, dtype=float), p,
                          leaves)
        return np.asarray(X, dtype=float), np.asarray(Y, dtype=float)

    def invariants(self, q, u, params):
        """Kinetic energy ``K`` and central angular momentum ``H`` (b frame), for
        one state or a batch (``q`` of shape (m,), ``u`` of shape (7, m))."""
        p = validate_params(params)
        K, H = self._call(self._inv, self._inv_args, np.asarray(q, dtype=float),
                          np.asarray(u, dtype=float), p, None)
        return np.asarray(K, dtype=float), np.asarray(H, dtype=float)

    def power(self, q, u, params, leaves=None) -> dict:
        """The power of each working effect at one state: ``{effect: watts}``."""
        p = validate_params(params)
        u = np.asarray(u, dtype=float)
        const = self._constants(p, dict(leaves or {}))
        out = {}
        values = ()
        if self._power is not None:
            values = self._call(self._power, self._power_args, float(q), u, p, leaves)
        for name in self.working_effects():
            if name == "external_force":
                out[name] = float(np.dot(const["F"], u[4:7]))
            elif name == "external_torque":
                out[name] = float(np.dot(const["T"], u[0:3]))
            else:
                out[name] = float(values[self._power_index[name]])
        return out

    def condition(self, q, u, params) -> float:
        """Condition number of X at a state; inf if -X is not positive definite.
        (X depends on no effect atom, so none is needed.)"""
        p = validate_params(params)
        X, _ = self._call(self._xy, self._xy_args, float(q), np.asarray(u, dtype=float), p,
                          None, zeros=True)
        X = np.asarray(X, dtype=float)
        try:
            np.linalg.cholesky(-X)
        except np.linalg.LinAlgError:
            return math.inf
        return float(np.linalg.cond(X))

    # -- the right-hand side ---------------------------------------------------------------
    def rhs_function(self, params, drivers=None, *, fixed=None, dynamic=None, work=False):
        """``f(t, y)`` for the 15 states (q, u1..u7, eps1..eps4, x1..x3).

        Parameters
        ----------
        params : dict
            The body parameters (:func:`rotor_example.params.validate_params`).
        drivers : Drivers, optional
            The effects' atoms over the whole run (switching loads evaluated
            at t; :meth:`RotorModel.simulate` integrates between switches
            with ``fixed``/``dynamic`` of one segment instead).
        fixed, dynamic : optional
            Leaf values, and ``(leaf, f(t, y))`` pairs.
        work : bool
            Append the power of each working effect (states 15, 16, ...: their
            integrals are the work done).
        """
        p = validate_params(params)
        if drivers is not None:
            fixed, dynamic = drivers.whole()
        fixed, dynamic = dict(fixed or {}), list(dynamic or [])
        base, slots, state = self._plan(self._xy_args, p, fixed, dynamic)
        i_cq, i_sq, i_u, i_qa = (state.get(n) for n in STATE_LEAVES)
        xy = self._xy
        dposv = lapack.dposv
        cos, sin = math.cos, math.sin
        locked = self.locked
        working = self.working_effects() if work else ()
        out = np.empty(N_STATE + len(working))
        power_terms = self._power_terms(working, p, fixed, dynamic)

        def f(t, y):
            args = base.copy()
            q = y[0]
            if i_cq is not None:
                args[i_cq] = cos(q)
            if i_sq is not None:
                args[i_sq] = sin(q)
            if i_u is not None:
                args[i_u] = y[1:8].tolist()
            if i_qa is not None:
                args[i_qa] = q
            for i, fn in slots:
                args[i] = fn(t, y)
            X, Y = xy(*args)
            _, udot, info = dposv(-X, -Y)
            if info:
                raise SingularMassMatrix(t, info)
            u1, u2, u3, u4, u5, u6, u7, e1, e2, e3, e4 = y[1:12].tolist()
            out[0] = u4
            if locked:
                out[1:4] = udot[:3]
                out[4] = 0.0
                out[5:8] = udot[3:]
            else:
                out[1:8] = udot
            out[8] = 0.5 * (u1 * e4 - u2 * e3 + u3 * e2)   # Eq. 27
            out[9] = 0.5 * (u1 * e3 + u2 * e4 - u3 * e1)   # Eq. 28
            out[10] = 0.5 * (-u1 * e2 + u2 * e1 + u3 * e4)  # Eq. 29
            out[11] = 0.5 * (-u1 * e1 - u2 * e2 - u3 * e3)  # Eq. 30
            c11 = 1 - 2 * e2 * e2 - 2 * e3 * e3            # Eqs. 34-42
            c12 = 2 * (e1 * e2 - e3 * e4)
            c13 = 2 * (e3 * e1 + e2 * e4)
            c21 = 2 * (e1 * e2 + e3 * e4)
            c22 = 1 - 2 * e3 * e3 - 2 * e1 * e1
            c23 = 2 * (e2 * e3 - e1 * e4)
            c31 = 2 * (e3 * e1 - e2 * e4)
            c32 = 2 * (e2 * e3 + e1 * e4)
            c33 = 1 - 2 * e1 * e1 - 2 * e2 * e2
            out[12] = u5 * c11 + u6 * c12 + u7 * c13       # Eqs. 31-33
            out[13] = u5 * c21 + u6 * c22 + u7 * c23
            out[14] = u5 * c31 + u6 * c32 + u7 * c33
            if power_terms is not None:
                out[N_STATE:] = power_terms(t, y, args)
            return out.copy()

        return f

    def _power_terms(self, working, p, fixed, dynamic):
        """``g(t, y, xy_args) -> powers`` of the working effects, or None."""
        if not working:
            return None
        names = self._xy_args
        i_f = names.index("F") if "F" in names else None
        i_t = names.index("T") if "T" in names else None
        fn = self._power
        if fn is not None:
            pbase, pslots, pstate = self._plan(self._power_args, p, fixed, dynamic)
        order = [(n, self._power_index.get(n)) for n in working]

        def g(t, y, args):
            values = ()
            if fn is not None:
                a = pbase.copy()
                q = y[0]
                for n, i in pstate.items():
                    a[i] = (cos_(q) if n == "CQ" else sin_(q) if n == "SQ"
                            else y[1:8].tolist() if n == "U" else q)
                for i, h in pslots:
                    a[i] = h(t, y)
                values = fn(*a)
            res = []
            for n, k in order:
                if n == "external_force":
                    F = args[i_f]
                    res.append(F[0] * y[5] + F[1] * y[6] + F[2] * y[7])
                elif n == "external_torque":
                    T = args[i_t]
                    res.append(T[0] * y[1] + T[1] * y[2] + T[2] * y[3])
                else:
                    res.append(values[k])
            return res

        return g

    @staticmethod
    def initial_state(q0, u0, quat0, x0) -> np.ndarray:
        parts = {"q0": [q0], "u0": u0, "quat0": quat0, "x0": x0}
        sizes = {"q0": 1, "u0": 7, "quat0": 4, "x0": 3}
        vals = []
        for name, v in parts.items():
            try:
                a = np.asarray(v, dtype=float).ravel()
            except (TypeError, ValueError):
                raise ValueError(f"`{name}` must be numbers, got {v!r}") from None
            if a.size != sizes[name]:
                raise ValueError(f"`{name}` must have {sizes[name]} component(s), got {a.size}")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"`{name}` must be finite, got {v!r}")
            vals.append(a)
        n = np.linalg.norm(vals[2])
        if abs(n - 1) > 1e-6:
            raise ValueError(f"`quat0` must be a unit quaternion, its norm is {n!r}")
        return np.concatenate(vals)


cos_, sin_ = math.cos, math.sin
