"""The rotor spacecraft: derivation (cached), generated code, simulation.

:func:`load_model` runs ``rotor.formac`` (the port of the paper's Appendix A)
through formac, or reads the result from the derivation cache, and returns a
:class:`RotorModel`.  The derivation's products, written to the cache folder:

* ``rotor.f``: the PUNCH_F deck of the 49 ``X(J,K)``, 7 ``Y(J)``, ``KE`` and
  ``H(J)`` as a compilable FORTRAN SUBROUTINE;
* ``rotor_xy.py`` and ``rotor_invariants.py``: numpy source (with shared
  subexpressions) for ``X, Y`` and for ``K, H``;
* ``outputs.txt``: every derived value in the one-line form (formac.parse
  reads it back: this is how a cached model gets its terms without deriving);
* ``summary.json``: entries, terms, operation counts, derivation time.

The cache key is a hash of the script, the effect set and the formac version,
so editing the script or upgrading formac derives again.

The equations integrated (the paper's Eqs. 5, 26-33): ``q' = u4``;
``X(q, u) u' = Y(q, u)``; the Euler parameters ``eps`` of B in N by Eqs. 27-30;
the position ``x`` of B* in N by Eqs. 31-33 with the direction cosines of
Eqs. 34-42; ``theta = arccos(C11)`` (Eq. 43).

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
"""

from __future__ import annotations

import hashlib
import inspect
import io
import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from importlib import util as importlib_util
from pathlib import Path

import numpy as np
from scipy.linalg import lapack

import formac
from rotor_example import kinematics
from rotor_example.integrate import METHODS, integrate
from rotor_example.params import PAPER_PARAMS, VECTORS, validate_params

__all__ = ["MAX_COND", "RotorModel", "SimulationResult", "cache_dir", "derive", "load_model"]

SCRIPT = Path(__file__).with_name("rotor.formac")
CODEGEN_VERSION = "1"
MAX_COND = 1e13  # beyond this the solve of X u' = Y loses too many digits to trust
N_STATE = 15  # q, u1..u7, eps1..eps4, x1..x3


def cache_dir() -> Path:
    """Where derivations are cached: ``$FORMAC_CACHE``, else
    ``$XDG_CACHE_HOME/formac``, else ``~/.cache/formac``."""
    if os.environ.get("FORMAC_CACHE"):
        return Path(os.environ["FORMAC_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "formac"


def _key(script: str, effects: tuple) -> str:
    h = hashlib.sha256()
    for part in (script, "|".join(effects), formac.__version__, CODEGEN_VERSION):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def _write(path: Path, text: str) -> None:
    """Write atomically: a temporary file in the same folder, then a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


@dataclass
class Derivation:
    """What a run of the script produced."""

    outputs: dict  # lhs text -> Term, in the order the script produced them
    seconds: float
    printed: str = ""

    def group(self, prefix: str) -> list:
        return [(k, v) for k, v in self.outputs.items() if k.split("(")[0] == prefix]


def derive(script: str | None = None, source: str = "rotor.formac") -> Derivation:
    """Run the script through formac; its PRINT_OUT text goes to ``printed``."""
    from formac.lang.interp import run_script

    text = SCRIPT.read_text() if script is None else script
    out = io.StringIO()
    t0 = time.perf_counter()
    interp = run_script(text, source, out=out, printer="linear")
    seconds = time.perf_counter() - t0
    outputs: dict = {}
    for lhs, value in interp.outputs:
        outputs[lhs] = value
    return Derivation(outputs, seconds, out.getvalue())


def _import_source(path: Path, name: str):
    spec = importlib_util.spec_from_file_location(f"_formac_generated_{name}", path)
    mod = importlib_util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return getattr(mod, name)


def _summary(d: Derivation, ops: dict) -> dict:
    terms = {}
    for k, v in d.outputs.items():
        terms[k] = len(v.args[1]) if v.head == "ADD" else 1
    return {
        "entries": {"X": len(d.group("X")), "Y": len(d.group("Y")), "KE": len(d.group("KE")),
                    "H": len(d.group("H"))},
        "terms": terms,
        "operations": ops,
        "derive_seconds": d.seconds,
        "formac_version": formac.__version__,
    }


def write_products(d: Derivation, folder: Path) -> dict:
    """Write the deck, the numpy modules, the outputs and the summary."""
    from formac.printing import fortran, numpy_code

    xy = d.group("X") + d.group("Y")
    inv = d.group("KE") + d.group("H")
    folder.mkdir(parents=True, exist_ok=True)
    deck = fortran.subroutine(xy + inv, name="ROTOR", double=True, cse=False)
    _write(folder / "rotor.f", deck)
    ops = {}
    for fname, assignments in (("xy", xy), ("invariants", inv)):
        src, _, count = numpy_code._generate(assignments, fname, True, None)
        _write(folder / f"rotor_{fname}.py", src)
        ops[fname] = count.as_dict()
    _write(folder / "outputs.txt",
           "".join(f"{k} = {formac.linear(v)}\n" for k, v in d.outputs.items()))
    summary = _summary(d, ops)
    _write(folder / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary


def load_model(effects=(), use_cache: bool = True, folder: str | Path | None = None,
               script: str | None = None, verbose: bool = False) -> RotorModel:
    """The rotor model, derived now or read from the cache.

    Parameters
    ----------
    effects : tuple of str
        Part of the cache key (the scene issue's effect set; the paper's model
        is ``()``).
    use_cache : bool
        Read and write the derivation cache.
    folder : path, optional
        Write the products here (in addition to the cache).
    script : str, optional
        Script text instead of ``rotor.formac``.
    """
    text = SCRIPT.read_text() if script is None else script
    key = _key(text, tuple(effects))
    where = cache_dir() / f"rotor-{key}"
    derivation = None
    if not (use_cache and (where / "summary.json").is_file()):
        derivation = derive(text)
        if use_cache:
            write_products(derivation, where)
        if verbose:
            print(f"derived in {derivation.seconds:.3f} s", file=sys.stderr)
    if folder is not None:
        if derivation is None:
            derivation = derive(text)
        write_products(derivation, Path(folder))
    src = where if use_cache else Path(folder) if folder is not None else None
    if src is None:  # no cache, no folder: keep the products in a temporary folder
        tmp = Path(tempfile.mkdtemp(prefix="formac-rotor-"))
        write_products(derivation, tmp)
        src = tmp
    return RotorModel(src)


@dataclass
class SimulationResult:
    """A simulation's trajectory and its checks (one column per time)."""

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

    @property
    def success(self) -> bool:
        return self.status == 0


class RotorModel:
    """Generated X, Y, K and H for the rotor spacecraft, and its simulation."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.summary = json.loads((self.folder / "summary.json").read_text())
        self._xy = _import_source(self.folder / "rotor_xy.py", "xy")
        self._inv = _import_source(self.folder / "rotor_invariants.py", "invariants")
        self._xy_args = list(inspect.signature(self._xy).parameters)
        self._inv_args = list(inspect.signature(self._inv).parameters)

    # -- evaluation -------------------------------------------------------------------
    @staticmethod
    def _leaves(q, u, p: dict) -> dict:
        leaves = {"MB": p["MB"], "MR": p["MR"], "CQ": np.cos(q), "SQ": np.sin(q), "U": u}
        for name in VECTORS:
            leaves[name] = np.asarray(p[name], dtype=float)
        return leaves

    def outputs(self):
        """The derived terms, read back from ``outputs.txt``: ``{lhs: Term}``."""
        out = {}
        for line in (self.folder / "outputs.txt").read_text().splitlines():
            lhs, rhs = line.split(" = ", 1)
            out[lhs] = formac.parse(rhs)
        return out

    def xy(self, q, u, params):
        """``X`` (7, 7) and ``Y`` (7,) at hinge angle ``q`` and speeds ``u``."""
        p = validate_params(params)
        leaves = self._leaves(float(q), np.asarray(u, dtype=float), p)
        X, Y = self._xy(*[leaves[n] for n in self._xy_args])
        return np.asarray(X, dtype=float), np.asarray(Y, dtype=float)

    def invariants(self, q, u, params):
        """Kinetic energy ``K`` and central angular momentum ``H`` (b frame), for
        one state or a batch (``q`` of shape (m,), ``u`` of shape (7, m))."""
        p = validate_params(params)
        leaves = self._leaves(np.asarray(q, dtype=float), np.asarray(u, dtype=float), p)
        K, H = self._inv(*[leaves[n] for n in self._inv_args])
        return np.asarray(K, dtype=float), np.asarray(H, dtype=float)

    def rhs_function(self, params):
        """``f(t, y)`` for the 15 states (q, u1..u7, eps1..eps4, x1..x3)."""
        p = validate_params(params)
        fixed = {name: (list(p[name]) if name in VECTORS else p[name]) for name in
                 ("MB", "MR", *VECTORS)}
        xy = self._xy
        names = self._xy_args
        slot = {n: i for i, n in enumerate(names)}
        base = [fixed.get(n) for n in names]
        i_cq, i_sq, i_u = slot.get("CQ"), slot.get("SQ"), slot.get("U")
        dposv = lapack.dposv
        cos, sin = math.cos, math.sin
        out = np.empty(N_STATE)

        def f(t, y):
            args = list(base)
            q = y[0]
            if i_cq is not None:
                args[i_cq] = cos(q)
            if i_sq is not None:
                args[i_sq] = sin(q)
            if i_u is not None:
                args[i_u] = y[1:8].tolist()
            X, Y = xy(*args)
            _, udot, info = dposv(-X, -Y)
            if info:
                raise SingularMassMatrix(t, info)
            u1, u2, u3, u4, u5, u6, u7, e1, e2, e3, e4 = y[1:12].tolist()
            out[0] = u4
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
            return out.copy()

        return f

    def condition(self, q, u, params) -> float:
        """Condition number of X at a state; inf if -X is not positive definite."""
        X, _ = self.xy(q, u, params)
        try:
            np.linalg.cholesky(-X)
        except np.linalg.LinAlgError:
            return math.inf
        return float(np.linalg.cond(X))

    # -- simulation ---------------------------------------------------------------------
    def simulate(self, params=None, t_end: float = 100.0, q0: float = 0.0,
                 u0=(0, 0, 0, 1, 0, 0, 0), quat0=(0, 0, 0, 1), x0=(0, 0, 0),
                 method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12,
                 t_eval=None, step: float | None = None, renormalize: bool = True,
                 progress=None) -> SimulationResult:
        """Integrate the paper's Eqs. 5 and 26-33 from t = 0 to ``t_end``.

        ``renormalize`` projects the Euler parameters back to unit norm between
        accepted steps (the dynamics of u and q do not depend on them, so this
        changes no trajectory but the attitude's rounding drift).  ``step`` is
        the step of the fixed-step ``"RK4"``.  Bad arguments raise ValueError
        naming them; an integration that fails, or a mass matrix that is not
        positive definite or too ill-conditioned, is a result with a negative
        ``status`` and a ``message``.
        """
        p = validate_params(PAPER_PARAMS if params is None else params)
        if not (isinstance(t_end, int | float) and math.isfinite(t_end)) or t_end <= 0:
            raise ValueError(f"`t_end` must be a positive finite number, got {t_end!r}")
        if method not in METHODS:
            raise ValueError(f"`method` must be one of {', '.join(METHODS)}, got {method!r}")
        y0 = self.initial_state(q0, u0, quat0, x0)
        cond0 = self.condition(y0[0], y0[1:8], p)
        if not math.isfinite(cond0) or cond0 > MAX_COND:
            what = ("not positive definite (a massless rotor, say)" if not math.isfinite(cond0)
                    else f"ill-conditioned (condition number {cond0:.3g} > {MAX_COND:.0e})")
            return self._empty(y0, -3, f"X is singular or {what} at t = 0", cond0, method)
        rhs = self.rhs_function(p)
        norm = _normalize_quaternion if renormalize else None
        t0 = time.perf_counter()
        kwargs = {"step": step} if method == "RK4" else {}
        try:
            r = integrate(rhs, (0.0, float(t_end)), y0, method, rtol, atol, t_eval=t_eval,
                          renormalize=norm, progress=progress, **kwargs)
        except SingularMassMatrix as e:
            return self._empty(y0, -3, str(e), math.inf, method)
        seconds = time.perf_counter() - t0
        return self._result(r, p, method, seconds)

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

    def _empty(self, y0, status, message, cond, method) -> SimulationResult:
        e = np.zeros((0,))
        return SimulationResult(e, e, np.zeros((7, 0)), np.zeros((4, 0)), np.zeros((3, 0)), e,
                                e, e, np.zeros((3, 0)), status, message, 0, np.array([cond]),
                                method)

    def _result(self, r, p, method, seconds) -> SimulationResult:
        y = r.y
        q, u, quat, x = y[0], y[1:8], y[8:12], y[12:15]
        K, H = self.invariants(q, u, p) if y.shape[1] else (np.zeros(0), np.zeros((3, 0)))
        C = kinematics.direction_cosines(quat.T)
        theta = kinematics.theta(C)
        status, message = r.status, r.message
        conds = np.array([self.condition(q[i], u[:, i], p) for i in
                          np.linspace(0, y.shape[1] - 1, min(y.shape[1], 11)).astype(int)])
        if status == 0 and (not np.all(np.isfinite(conds)) or conds.max() > MAX_COND):
            status, message = -3, (f"X became singular or ill-conditioned (condition number "
                                   f"{conds.max():.3g})")
        return SimulationResult(r.t, q, u, quat, x, theta, np.asarray(K), np.linalg.norm(H, axis=0),
                                np.asarray(H), status, message, r.nfev, conds, method, seconds)


class SingularMassMatrix(Exception):
    """-X stopped being positive definite during an integration."""

    def __init__(self, t, info) -> None:
        super().__init__(f"X is not positive definite at t = {t:.6g} (Cholesky pivot {info})")
        self.t = t


def _normalize_quaternion(y):
    y = np.array(y, dtype=float)
    n = math.sqrt(float(y[8] ** 2 + y[9] ** 2 + y[10] ** 2 + y[11] ** 2))
    y[8:12] /= n
    return y
