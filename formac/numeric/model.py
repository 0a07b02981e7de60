"""A derived model: its layout, its parameters, its evaluation and its simulation.

:meth:`Model.load` reads a model folder (written by :mod:`formac.derivation`):

* ``model.json``: the names of the coordinates, speeds, integrals,
  parameters (with their standard values), outputs, the standard initial
  state, the conserved outputs, the quaternion blocks, the locked speeds,
  whether ``-X`` is symmetric positive definite, the standard end time;
* ``model.py``: ``rhs(t, y, p) -> (X, Y, RATES, INTEGRANDS)`` and
  ``outputs(t, y, p)`` (:mod:`formac.numeric.evaluator`);
* ``model.c``, for the C backend: the whole right-hand side
  (:mod:`formac.numeric.compiled`).

The state layout is the coordinates, then the speeds, then (when asked for)
the integrals, in declared order; the parameter vector holds the parameters
in declared order.  Everywhere a name is looked up, a family's base name
(``BETA``, ``U``) stands for all its members in subscript order.

:func:`load_model` derives a script (or reads the cache) and loads the folder.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from formac.numeric import validate
from formac.numeric.compiled import BACKENDS, CompiledRhs
from formac.numeric.evaluator import ModelCode
from formac.numeric.labels import Names
from formac.numeric.schedule import Schedule
from formac.numeric.simulate import simulate
from formac.numeric.solve import fast_solver
from formac.numeric.sweep import sweep

__all__ = ["Model", "ModelFolderError", "load_model"]

DEFAULT_T_END = 10.0
#: Result fields a model label may not shadow.
RESERVED = frozenset({"t", "y", "status", "message", "nfev", "success", "method", "seconds",
                      "cond", "drift", "segments", "stability", "nfev_checks", "labels"})


class ModelFolderError(ValueError):
    """A model folder that cannot be loaded: ``FILE: message``."""


def _names(meta: dict, key: str, where: str) -> tuple:
    value = meta.get(key, [])
    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        raise ModelFolderError(f"{where}: `{key}` must be a list of names")
    return tuple(value)


def _position(index: dict, label, what: str, where: str) -> int:
    if label not in index:
        raise ModelFolderError(f"{where}: {label} is no {what} of the model")
    return index[label]


class OutputLabels(tuple):
    """The labels of a model's outputs, which, called, evaluate them:
    ``model.outputs`` is ``("KE", "THETA")`` and ``model.outputs(t, y, params)``
    is :meth:`Model.outputs_at`."""

    def __new__(cls, labels, model):
        self = super().__new__(cls, labels)
        self._model = model
        return self

    def __call__(self, t, y, params=None) -> dict:
        return self._model.outputs_at(t, y, params)


class Model:
    """A model folder, loaded: see the module docstring.

    Attributes
    ----------
    name, folder, source : str, Path, str
    coordinates, speeds, integrals, outputs : tuple of str
        Labels (``"Q"``, ``"U(4)"``, ``"WM"``, ``"THETA"``); ``outputs`` is
        also callable (:meth:`outputs_at`).
    parameters : dict
        Label -> standard value, in declared order.
    initial : dict
        Label -> standard initial value of every coordinate and speed.
    conserved : tuple of str
        Outputs expected to be conserved.
    quaternions : tuple of 4-tuples of int
        Positions of the quaternion blocks in the state.
    locked : tuple of int
        Positions (among the speeds) of the locked speeds.
    spd : bool
        ``-X`` is symmetric positive definite (Cholesky) or not (LU).
    t_end : float
        The standard end time (10 s when the script gives none).
    state_labels : tuple of str
        Coordinates, speeds, integrals: the layout of a state with every integral.
    backend : str
        What evaluates :meth:`function` (the right-hand side every run
        integrates): ``"numpy"`` (``model.py``) or ``"c"`` (``model.c``
        compiled, :attr:`compiled`: :mod:`formac.numeric.compiled`); the
        outputs and :meth:`xy` are ``model.py``'s either way.
    checks : list of callables
        Extra validation of a parameter set: ``check(values)`` with ``values``
        a dict label -> float, raising ValueError (a client's physics, say
        the triangle inequality of principal moments of inertia).
    """

    def __init__(self, meta: dict, source: str, folder: Path | None = None,
                 filename: str = "model.py", backend: str = "numpy") -> None:
        where = str(folder / "model.json") if folder is not None else "model.json"
        self.backend = validate.choice("backend", backend, BACKENDS)
        self.folder = folder
        self.metadata = meta
        try:
            self.name = str(meta.get("name", "model"))
            self.source = meta.get("source")
            self.coordinates = _names(meta, "coordinates", where)
            self.speeds = _names(meta, "speeds", where)
            if not self.speeds:
                raise ModelFolderError(f"{where}: a model needs at least one speed")
            self.integrals = _names(meta, "integrals", where)
            self.outputs = OutputLabels(_names(meta, "outputs", where), self)
            self.conserved = _names(meta, "conserved", where)
            pairs = meta.get("parameters", [])
            self.parameters = {str(k): float(v) for k, v in pairs}
            self._param_names = Names(self.parameters)
            self._base = Names(self.coordinates + self.speeds)
            self.state_labels = self.coordinates + self.speeds + self.integrals
            self._state_names = Names(self.state_labels)
            self._output_names = Names(self.outputs + self.integrals)
            initial = {str(k): float(v) for k, v in dict(meta.get("initial", {})).items()}
            coords = {label: i for i, label in enumerate(self.coordinates)}
            self.quaternions = tuple(tuple(_position(coords, e, "coordinate", where)
                                           for e in block)
                                     for block in meta.get("quaternions", []))
            speeds = {label: i for i, label in enumerate(self.speeds)}
            self.locked = tuple(_position(speeds, s, "speed", where)
                                for s in meta.get("locked", []))
            self.spd = bool(meta.get("spd", False))
            t_end = meta.get("t_end")
            self.t_end = DEFAULT_T_END if t_end is None else float(t_end)
            self.time = meta.get("time")
            self.constants = dict(meta.get("constants", {}))
            self.effects = tuple(meta.get("effects", ()))
        except (TypeError, ValueError, KeyError) as e:
            if isinstance(e, ModelFolderError):
                raise
            raise ModelFolderError(f"{where}: {e}") from None
        for label in self.conserved:
            if label not in self.outputs:
                raise ModelFolderError(f"{where}: the conserved {label} is no output")
        clash = sorted(RESERVED & set(self.state_labels + self.outputs))
        if clash:
            raise ModelFolderError(f"{where}: the names {', '.join(clash)} are fields of a "
                                   "result; rename them")
        if any(len(b) != 4 for b in self.quaternions):
            raise ModelFolderError(f"{where}: a quaternion block has four coordinates")
        unknown = sorted(set(initial) - set(self._base.labels))
        if unknown:
            raise ModelFolderError(f"{where}: initial values of {', '.join(unknown)}, which "
                                   "are no coordinates or speeds")
        self.initial = {label: initial.get(label, 0.0) for label in self._base.labels}
        self.free = tuple(i for i in range(len(self.speeds)) if i not in self.locked)
        self.checks: list = []
        self.code = ModelCode(source, filename)
        self._check_shapes()
        self.compiled = None
        if backend == "c":
            if folder is None or not (folder / "model.c").is_file():
                raise ModelFolderError(f"{where}: the C backend needs the folder's model.c "
                                       "(derive the script with the C backend)")
            self.compiled = CompiledRhs(folder / "model.c", len(self.speeds),
                                        len(self.coordinates), len(self.integrals), self.spd)

    # -- loading ------------------------------------------------------------------------
    @classmethod
    def load(cls, folder, backend: str = "numpy") -> Model:
        """Read the model folder ``folder`` (``model.json`` and ``model.py``;
        ``model.c`` too for the C backend)."""
        folder = Path(folder)
        try:
            meta = json.loads((folder / "model.json").read_text(encoding="utf-8"))
            source = (folder / "model.py").read_text(encoding="utf-8")
        except FileNotFoundError as e:
            raise ModelFolderError(f"{e.filename}: no such file (not a model folder)") from None
        except json.JSONDecodeError as e:
            raise ModelFolderError(f"{folder / 'model.json'}:{e.lineno}:{e.colno}: {e.msg}") \
                from None
        if not isinstance(meta, dict):
            raise ModelFolderError(f"{folder / 'model.json'}: must hold a JSON object")
        return cls(meta, source, folder, str(folder / "model.py"), backend)

    def _check_shapes(self) -> None:
        """One evaluation at the standard state: the generated code returns what
        the metadata says."""
        y = list(self.initial.values())  # (not checked: a model loads with any standard state)
        p = list(self.parameters.values())
        X, Y, R, I = self.code.rhs(0.0, y, p)
        ns, nc, ni = len(self.speeds), len(self.coordinates), len(self.integrals)
        shapes = {"X": (np.shape(X), (ns, ns)), "Y": (np.shape(Y), (ns,)),
                  "RATES": (np.shape(R), (nc,)), "INTEGRANDS": (np.shape(I), (ni,))}
        outs = self.code.outputs(0.0, y, p)
        shapes["outputs"] = ((len(outs),), (len(self.outputs),))
        for what, (got, want) in shapes.items():
            if got != want:
                raise ModelFolderError(f"{self.code.filename}: {what} has shape {got}, the "
                                       f"model's names need {want}")

    def __repr__(self) -> str:
        return (f"Model({self.name!r}: {len(self.coordinates)} coordinates, "
                f"{len(self.speeds)} speeds, {len(self.parameters)} parameters, "
                f"{len(self.outputs)} outputs)")

    # -- names and values ---------------------------------------------------------------
    @staticmethod
    def _merge(names: Names, base: list, values, what: str) -> list:
        """``base`` with ``values`` (labels or family base names) put in."""
        if values is None:
            return list(base)
        if not isinstance(values, dict):
            arr = validate.numbers(what, values)
            if arr.size != len(base):
                raise ValueError(f"`{what}` must be a dict of names, or {len(base)} numbers "
                                 f"({names.describe()}); got {arr.size}")
            return arr.tolist()
        out = list(base)
        for key, v in values.items():
            pos = names.positions(key) if isinstance(key, str) else None
            if pos is None:
                raise ValueError(f"`{what}`: unknown name {key!r}; the model has "
                                 f"{names.describe()}")
            if names.is_family(key):
                arr = validate.numbers(key, v, size=len(pos))
                for i, x in zip(pos, arr.tolist(), strict=True):
                    out[i] = x
            else:
                out[pos[0]] = validate.number(key, v)
        return out

    def params(self, values=None) -> np.ndarray:
        """The parameter vector: the standard values with ``values`` put in (a dict:
        labels ``"BETA(1)"``, or a family ``"BETA"`` with a value per member;
        or a whole vector)."""
        p = self._merge(self._param_names, list(self.parameters.values()), values, "params")
        for check in self.checks:
            check(dict(zip(self.parameters, p, strict=True)))
        return np.array(p, dtype=float)

    def state(self, values=None) -> np.ndarray:
        """The initial state (coordinates, then speeds): the standard initial
        values with ``values`` put in (labels or families: ``{"U": [...]}``).
        Quaternion blocks must have unit norm (to 1e-6; they are then
        normalised) and locked speeds must be 0."""
        y = np.array(self._merge(self._base, list(self.initial.values()), values, "initial"))
        for block in self.quaternions:
            norm = math.sqrt(sum(y[i] ** 2 for i in block))
            if abs(norm - 1) > 1e-6:
                labels = ", ".join(self._base.labels[i] for i in block)
                raise ValueError(f"`{self._base.labels[block[0]]}`: the quaternion {labels} must "
                                 f"have unit norm, its norm is {norm:.9g}")
            y[list(block)] /= norm
        for k in self.locked:
            label = self.speeds[k]
            if y[len(self.coordinates) + k] != 0:
                raise ValueError(f"`{label}` is locked and must start at 0, got "
                                 f"{y[len(self.coordinates) + k]:g}")
        return y

    def schedules(self, schedules) -> list:
        """``[(positions, Schedule)]`` of ``{name: Schedule}``, checked against
        the parameters."""
        out = []
        if schedules is None:
            return out
        if not isinstance(schedules, dict):
            raise ValueError("`schedules` must be a dict {parameter: Schedule}")
        for key, s in schedules.items():
            pos = self._param_names.positions(key) if isinstance(key, str) else None
            if pos is None:
                raise ValueError(f"`schedules`: unknown parameter {key!r}; the model has "
                                 f"{self._param_names.describe()}")
            if not isinstance(s, Schedule):
                raise ValueError(f"`schedules`: {key} must be a Schedule, got {s!r}")
            size = len(pos) if self._param_names.is_family(key) else None
            if s.size != size:
                raise ValueError(f"`{key}`: the schedule has {s.size or 1} number(s) per value, "
                                 f"the parameter {size or 1}")
            out.append((pos, s))
        return out

    def integral_rows(self, integrals) -> tuple:
        """The positions (in declared order) of the integrals named, or of all
        of them for ``True``."""
        if integrals is True:
            return tuple(range(len(self.integrals)))
        names = Names(self.integrals)
        rows = set()
        for name in integrals or ():
            pos = names.positions(name) if isinstance(name, str) else None
            if pos is None:
                raise ValueError(f"`integrals`: unknown integral {name!r}; the model has "
                                 f"{names.describe()}")
            rows.update(pos)
        return tuple(sorted(rows))

    # -- evaluation ---------------------------------------------------------------------
    def function(self, p, dynamic=(), rows=()):
        """``f(t, y)`` for the parameter vector ``p`` (no checks: see :meth:`rhs`),
        by the model's backend."""
        if self.compiled is not None:
            return self.compiled.function(p, self.free if self.locked else None, rows, dynamic)
        solve = fast_solver(len(self.speeds), self.spd, self.free if self.locked else None)
        return self.code.function(p, solve, rows, dynamic)

    def rhs(self, params=None, *, schedules=None, integrals=()):
        """``f(t, y)`` of the first-order system: the rates of the coordinates,
        the speeds' derivatives from ``X*UDOT = Y``, the integrands of
        ``integrals`` (names, or True for all), over the state layout.
        ``schedules`` (``{parameter: Schedule}``) are evaluated at each t."""
        p = self.params(params)
        dynamic = [(pos, _values(s)) for pos, s in self.schedules(schedules)]
        return self.function(p, dynamic, self.integral_rows(integrals))

    def xy(self, state=None, params=None, t: float = 0.0):
        """``(X, Y)`` at one state (default the standard initial state), over
        all declared speeds (locked ones included)."""
        y = self._one_state(state)
        X, Y, _, _ = self.code.rhs(float(t), y, self.params(params).tolist())
        return np.array(X, dtype=float), np.array(Y, dtype=float)

    def _one_state(self, state) -> list:
        if state is None or isinstance(state, dict):
            return self.state(state).tolist()
        y = validate.numbers("state", state)
        if y.size < len(self._base):
            raise ValueError(f"`state` must have at least {len(self._base)} numbers "
                             f"({self._base.describe()}), got {y.size}")
        return y.tolist()

    def outputs_at(self, t, y, params=None) -> dict:
        """The outputs at the states ``y`` (shape ``(n, m)``, or ``(n,)``) and times
        ``t``: ``{label: array of shape (m,)}`` (also ``model.outputs(t, y, params)``)."""
        y = np.asarray(y, dtype=float)
        p = self.params(params).tolist()
        return self.output_values(t, y, p)

    def output_values(self, t, y: np.ndarray, p: list, labels=None) -> dict:
        """:meth:`outputs` for a parameter list ``p`` whose entries are floats or
        arrays of the batch's shape; only ``labels`` when given."""
        one = y.ndim == 1
        yy = y[:, None] if one else y
        m = yy.shape[1]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            values = self.code.batch_outputs(np.broadcast_to(np.asarray(t, dtype=float), (m,)),
                                             yy, p)
        out = {}
        for label, v in zip(self.outputs, values, strict=True):
            if labels is None or label in labels:
                a = np.broadcast_to(np.asarray(v, dtype=float), (m,)).copy()
                out[label] = a[0] if one else a
        return out

    simulate = simulate
    sweep = sweep


def _values(schedule: Schedule):
    """``g(t)``: a schedule's value at t as a list (for :meth:`ModelCode.function`)."""
    def g(t):
        return np.atleast_1d(schedule(t)).tolist()

    return g


def load_model(path_or_text, *, effects=(), constants=None, use_cache: bool = True,
               folder=None, backend: str = "numpy") -> Model:
    """The model of a ``.formac`` script, derived now or read from the cache.

    Parameters
    ----------
    path_or_text : str or path
        A script file (when it names an existing file), a model folder (an
        existing folder with a ``model.json``), or else the script's text.
    effects : sequence
        Effect files: paths, or ``(source name, text)`` pairs.
    constants : dict, optional
        Outside values of the script's PL/I variables (``{"N": 6}``).
    use_cache, folder
        As :func:`formac.derivation.derive_model`.
    backend : str
        The right-hand side's: ``"numpy"`` (the generated Python), or ``"c"``
        (the whole right-hand side compiled by gcc: :mod:`formac.numeric.compiled`).
    """
    p = Path(path_or_text) if isinstance(path_or_text, str | Path) else None
    try:
        is_folder = p is not None and (p / "model.json").is_file()
        is_file = p is not None and not is_folder and p.is_file()
    except (OSError, ValueError):  # script text too long or odd for a path
        is_folder = is_file = False
    validate.choice("backend", backend, BACKENDS)
    if is_folder:
        return Model.load(p, backend)
    from formac.derivation import derive_model

    if is_file:
        text, source = p.read_text(encoding="utf-8"), str(p)
    else:
        text, source = str(path_or_text), "<script>"
    parts = []
    for e in effects:
        if isinstance(e, tuple):
            parts.append((str(e[0]), str(e[1])))
        else:
            parts.append((str(e), Path(e).read_text(encoding="utf-8")))
    where = derive_model(text, source, effects=tuple(parts), constants=constants,
                         folder=folder, use_cache=use_cache, backend=backend)
    return Model.load(where, backend)
