"""The rotor spacecraft: derivation (cached), generated code, simulation.

:func:`load_model` runs a rotor program through formac, or reads the result
from the derivation cache (:mod:`rotor_example.derivation`), and returns a
:class:`RotorModel`.  The program is the paper's ``rotor.formac`` (the port of
Appendix A, with the loads F and T), or, with ``scene=True``, the program of
a scene's effect set (:func:`rotor_example.effects.program`: the base program
without F and T plus the switched-on effects' fragments).  The cache key is a
hash of the program, the effect set and the formac version.

The equations integrated (the paper's Eqs. 5, 26-33): ``q' = u4``;
``X(q, u) u' = Y(q, u)``; the Euler parameters ``eps`` of B in N by Eqs. 27-30;
the position ``x`` of B* in N by Eqs. 31-33 with the direction cosines of
Eqs. 34-42; ``theta = arccos(C11)`` (Eq. 43).  With ``rotor_locked`` the
program derives X (6x6) and Y for ``u1, u2, u3, u5, u6, u7``; the state keeps
its 15 entries, with ``u4 = 0`` and ``q`` constant.

The solve of ``X u' = Y``: ``-X`` is the mass matrix, symmetric positive
definite, so the right-hand side solves ``(-X) u' = -Y`` by Cholesky
(LAPACK ``dposv`` through ``scipy.linalg.lapack``).  Cholesky is backward
stable for SPD matrices, costs half an LU, and its failure is exactly the
loss of positive definiteness, which it reports for free at every call; the
LAPACK wrapper is called directly because ``numpy.linalg.solve`` spends about
8 µs of Python overhead on a 7x7 system and ``dposv`` under 1 µs.  The
condition number of ``X`` is reported at the start and at sampled output
times; the simulation stops with a named status if X is not positive
definite or its condition number exceeds :data:`MAX_COND`.

The effects' atoms (``TM``, ``O(K)``, a tabulated ``F(K)`` ...) get their values
from a :class:`rotor_example.drivers.Drivers`; loads that switch are
integrated segment by segment between their switching times.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

import numpy as np

from rotor_example import kinematics
from rotor_example.derivation import (  # noqa: F401  (re-exported, the former API)
    CODEGEN_VERSION,
    SCRIPT,
    Derivation,
    cache_dir,
    derive,
    import_source,
    key,
    write_atomic,
    write_products,
)
from rotor_example.evaluation import Evaluator, SingularMassMatrix
from rotor_example.integrate import METHODS, integrate
from rotor_example.params import PAPER_PARAMS, validate_params

__all__ = ["MAX_COND", "OUTPUTS", "RotorModel", "SimulationResult", "SingularMassMatrix",
           "cache_dir", "derive", "load_model"]

MAX_COND = 1e13  # beyond this the solve of X u' = Y loses too many digits to trust
N_STATE = 15  # q, u1..u7, eps1..eps4, x1..x3
#: What a simulation can report beyond the state (q, u, quaternion, x are the state).
OUTPUTS = ("theta", "q", "u", "quaternion", "x", "K", "H", "work", "cond")
LEGACY_OUTPUTS = ("theta", "q", "u", "quaternion", "x", "K", "H")

_write = write_atomic  # the former private names
_key = key
_import_source = import_source


def load_model(effects=(), use_cache: bool = True, folder: str | Path | None = None,
               script: str | None = None, verbose: bool = False, *,
               scene: bool = False) -> RotorModel:
    """The rotor model, derived now or read from the cache.

    Parameters
    ----------
    effects : iterable of str
        With ``scene=False`` (the default) this must be empty: the model is
        the paper's program ``rotor.formac`` (with F and T).  With
        ``scene=True``: the switched-on effects (names of
        :data:`rotor_example.effects.EFFECTS`; the empty set is the base
        program, without F and T).
    use_cache : bool
        Read and write the derivation cache.
    folder : path, optional
        Write the products here (in addition to the cache).
    script : str, optional
        Program text instead of ``rotor.formac`` (the effects' fragments are
        applied to it when ``scene=True``).
    scene : bool
        Build the program from ``effects``.
    """
    from rotor_example import effects as fx

    if scene:
        names = fx.canonical(effects)
        text = fx.program(names, script)
    else:
        if tuple(effects):
            raise ValueError("`effects` need scene=True (without it the model is the paper's "
                             "program, whose effects are external_force and external_torque)")
        names = tuple(sorted(fx.PAPER_EFFECTS))
        text = SCRIPT.read_text() if script is None else script
    speeds = fx.speeds(names)
    where = cache_dir() / f"rotor-{key(text, names)}"
    derivation = None
    if not (use_cache and (where / "summary.json").is_file()):
        derivation = derive(text)
        if use_cache:
            write_products(derivation, where, names, speeds)
        if verbose:
            print(f"derived in {derivation.seconds:.3f} s", file=sys.stderr)
    if folder is not None:
        if derivation is None:
            derivation = derive(text)
        write_products(derivation, Path(folder), names, speeds)
    src = where if use_cache else Path(folder) if folder is not None else None
    if src is None:  # no cache, no folder: keep the products in a temporary folder
        src = Path(tempfile.mkdtemp(prefix="formac-rotor-"))
        write_products(derivation, src, names, speeds)
    return RotorModel(src)


@dataclass
class SimulationResult:
    """A simulation's trajectory and its checks (one column per time).

    Outputs that were not asked for (``outputs`` of :meth:`RotorModel.simulate`)
    are empty arrays; ``work`` maps each effect that does work to the work it
    has done since t = 0 (only with the ``work`` output).
    """

    t: np.ndarray
    q: np.ndarray
    u: np.ndarray  # (7, m)
    quat: np.ndarray  # (4, m): eps1, eps2, eps3, eps4
    x: np.ndarray  # (3, m): position of B* in N
    theta: np.ndarray
    K: np.ndarray
    H: np.ndarray  # |H|
    Hvec: np.ndarray  # (3, m), b-frame components
    status: int
    message: str
    nfev: int
    cond: np.ndarray = field(default_factory=lambda: np.zeros(0))
    method: str = ""
    seconds: float = 0.0
    work: dict = field(default_factory=dict)
    outputs: tuple = LEGACY_OUTPUTS

    @property
    def success(self) -> bool:
        return self.status == 0


class RotorModel(Evaluator):
    """Generated X, Y, K, H (and the effects' powers) for the rotor spacecraft,
    and its simulation.  Evaluation: :class:`rotor_example.evaluation.Evaluator`."""

    def simulate(self, params=None, t_end: float = 100.0, q0: float = 0.0,
                 u0=(0, 0, 0, 1, 0, 0, 0), quat0=(0, 0, 0, 1), x0=(0, 0, 0),
                 method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12,
                 t_eval=None, step: float | None = None, renormalize: bool = True,
                 progress=None, *, drivers=None, outputs=None) -> SimulationResult:
        """Integrate the paper's Eqs. 5 and 26-33 from t = 0 to ``t_end``.

        ``renormalize`` projects the Euler parameters back to unit norm between
        accepted steps (the dynamics of u and q do not depend on them, so this
        changes no trajectory but the attitude's rounding drift).  ``step`` is
        the step of the fixed-step ``"RK4"``.  ``drivers`` gives the effects'
        atoms their values (:class:`rotor_example.drivers.Drivers`; without
        it F and T come from ``params``); the run is split at its switching
        times.  ``outputs`` (names of :data:`OUTPUTS`; default theta, K, H and
        the state) selects what is computed beyond the state: ``work`` adds one
        state per working effect, the integral of its power.  Bad arguments
        raise ValueError naming them; an integration that fails, or a mass
        matrix that is not positive definite or too ill-conditioned, is a
        result with a negative ``status`` and a ``message``.
        """
        p = validate_params(PAPER_PARAMS if params is None else params)
        if not (isinstance(t_end, int | float) and math.isfinite(t_end)) or t_end <= 0:
            raise ValueError(f"`t_end` must be a positive finite number, got {t_end!r}")
        if method not in METHODS:
            raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {method!r}")
        wanted = LEGACY_OUTPUTS if outputs is None else tuple(outputs)
        bad = [o for o in wanted if o not in OUTPUTS]
        if bad:
            raise ValueError(f"`outputs`: unknown {', '.join(bad)}; allowed: {', '.join(OUTPUTS)}")
        y0 = self.initial_state(q0, u0, quat0, x0)
        if self.locked and y0[4] != 0:
            raise ValueError("`u0`: u4 must be 0 with rotor_locked, got " + repr(float(y0[4])))
        cond0 = self.condition(y0[0], y0[1:8], p)
        if not math.isfinite(cond0) or cond0 > MAX_COND:
            what = ("not positive definite (a massless rotor, say)" if not math.isfinite(cond0)
                    else f"ill-conditioned (condition number {cond0:.3g} > {MAX_COND:.0e})")
            return self._empty(-3, f"X is singular or {what} at t = 0", cond0, method, wanted)
        work = "work" in wanted
        working = self.working_effects() if work else ()
        y0 = np.concatenate([y0, np.zeros(len(working))])
        norm = _normalize_quaternion if renormalize else None
        kwargs = {"step": step} if method == "RK4" else {}
        edges = [0.0, *(drivers.breakpoints(0.0, float(t_end)) if drivers else ()), float(t_end)]
        t_eval = None if t_eval is None else np.asarray(t_eval, dtype=float)
        ts, ys, nfev = [], [], 0
        status, message = 0, ""
        t0 = time.perf_counter()
        y = y0
        for i, (ta, tb) in enumerate(pairwise(edges)):
            fixed, dynamic = drivers.segment(ta, tb) if drivers else ({}, [])
            rhs = self.rhs_function(p, fixed=fixed, dynamic=dynamic, work=work)
            keep = None
            te = None
            if t_eval is not None:
                lo = t_eval >= ta if i == 0 else t_eval > ta
                te = t_eval[lo & (t_eval <= tb)]
                keep = np.ones(te.size, dtype=bool)
                if te.size == 0 or te[-1] != tb:  # the segment's end state, not an output
                    te = np.append(te, tb)
                    keep = np.append(keep, False)
            try:
                r = integrate(rhs, (ta, tb), y, method, rtol, atol, t_eval=te,
                              renormalize=norm, progress=progress, **kwargs)
            except SingularMassMatrix as e:
                status, message = -3, str(e)
                break
            nfev += r.nfev
            rt, ry = r.t, r.y
            if t_eval is None and i > 0:
                rt, ry = rt[1:], ry[:, 1:]  # the first point is the previous segment's last
            if r.status != 0:
                status, message = r.status, r.message
            else:
                y = r.y[:, -1]
            if keep is not None:
                m = keep[: rt.size]
                rt, ry = rt[m], ry[:, m]
            ts.append(rt)
            ys.append(ry)
            message = message or r.message
            if r.status != 0:
                break
        seconds = time.perf_counter() - t0
        if not ts or sum(a.size for a in ts) == 0:
            return self._empty(status or -1, message, math.inf, method, wanted)
        t = np.concatenate(ts)
        yy = np.concatenate(ys, axis=1)
        return self._result(t, yy, status, message, nfev, p, method, seconds, wanted, working)

    def _empty(self, status, message, cond, method, wanted=LEGACY_OUTPUTS) -> SimulationResult:
        e = np.zeros((0,))
        return SimulationResult(e, e, np.zeros((7, 0)), np.zeros((4, 0)), np.zeros((3, 0)), e,
                                e, e, np.zeros((3, 0)), status, message, 0, np.array([cond]),
                                method, outputs=tuple(wanted))

    def _result(self, t, y, status, message, nfev, p, method, seconds, wanted,
                working) -> SimulationResult:
        q, u, quat, x = y[0], y[1:8], y[8:12], y[12:15]
        m = y.shape[1]
        empty, empty3 = np.zeros(0), np.zeros((3, 0))
        K, Hn, Hvec = empty, empty, empty3
        if "K" in wanted or "H" in wanted:
            K, Hvec = (np.asarray(v) for v in self.invariants(q, u, p))
            Hn = np.linalg.norm(Hvec, axis=0)
            if "K" not in wanted:
                K = empty
            if "H" not in wanted:
                Hn, Hvec = empty, empty3
        theta = (kinematics.theta(kinematics.direction_cosines(quat.T)) if "theta" in wanted
                 else empty)
        if "cond" in wanted:
            idx = np.arange(m)
        else:  # the health check: 11 samples
            idx = np.linspace(0, m - 1, min(m, 11)).astype(int)
        conds = np.array([self.condition(q[i], u[:, i], p) for i in idx])
        if status == 0 and (not np.all(np.isfinite(conds)) or conds.max() > MAX_COND):
            status, message = -3, (f"X became singular or ill-conditioned (condition number "
                                   f"{conds.max():.3g})")
        work = {name: y[N_STATE + k] for k, name in enumerate(working)}
        return SimulationResult(t, q, u, quat, x, theta, K, Hn, Hvec, status, message, nfev,
                                conds, method, seconds, work, tuple(wanted))


def _normalize_quaternion(y):
    y = np.array(y, dtype=float)
    n = math.sqrt(float(y[8] ** 2 + y[9] ** 2 + y[10] ** 2 + y[11] ** 2))
    y[8:12] /= n
    return y

