"""Monte-Carlo sweeps: a scene run over drawn parameters and initial values.

A *sweep* is a scene (:mod:`formac.numeric.scene`) plus a ``[sweep]`` table::

    [sweep]
    samples = 1000              # how many trajectories (default: the grid's size)
    seed = 1977                 # the draws are a function of the seed and the sample's index
    chunk = 1000                # trajectories integrated together (memory and speed, never
                                #   the results; default: the samples shared out among the
                                #   workers, 1000 to 5000 together)

    [sweep.parameters]          # distributions of parameters (labels or families)
    MB = {distribution = "normal", mean = 500, std = 10, min = 450}
    BETA = {distribution = "uniform", low = [105, 95, 85], high = [115, 105, 95]}
    MR = {distribution = "values", values = [9.5, 10, 10.5]}
    "RHO(3)" = {distribution = "grid", low = 8, high = 12, points = 5}

    [sweep.initial]             # distributions of initial values
    "U(1)" = {distribution = "normal", mean = 0, std = 0.01}

    [sweep.collect]             # per trajectory (default: every output; drift of the
    final = ["THETA", "KE"]     #   conserved ones)
    max = ["THETA"]
    min = ["THETA"]
    drift = ["KE", "HABS"]

Distributions (:data:`DISTRIBUTIONS`; adding one is one entry):

``uniform``  ``low``, ``high``: uniform on ``[low, high)``.
``normal``   ``mean`` (default the value the scene or the model gives), ``std``,
             optionally truncated to ``[min, max]`` (drawn by the inverse CDF of
             the truncated normal, so every draw lies inside: no rejection loop).
``values``   one of ``values``, each as likely.
``grid``     ``values``, or ``points`` values from ``low`` to ``high``: the grids of
             a sweep form a Cartesian product (the last varying fastest) that the
             samples go through in order, as often as ``samples`` allows (it must be
             a multiple of the product's size).

For a family (``BETA``, ``U``) ``low``, ``high``, ``mean``, ``std``, ``min`` and
``max`` are one number or one per member (each member drawn on its own), and
``values`` are vectors of the family's size.

Draws: sample ``i`` has its own generator, seeded by ``SeedSequence(seed,
spawn_key=(i,))`` (the ``i``-th child of the seed), from which it takes one
uniform number per random member, in the order of the table; so what sample
``i`` draws does not depend on how the sweep is chunked or run.

Before any run every sample is drawn and checked by the model, as a
simulation checks its arguments (:meth:`formac.numeric.model.Model.params`
with the model's parameter checks, such as a client's positive masses, and
:meth:`~formac.numeric.model.Model.state`): a draw the model refuses (a
negative mass drawn from an untruncated normal) rejects the sweep with an
error at the distribution, naming the sample and the value, and suggesting a
truncation; no draw is silently redrawn.  Every error of a file is reported,
each at its key, as for scenes.

Per trajectory the sweep collects the varied values, the quantities asked for
(``NAME.final`` at the last output time reached, ``NAME.max`` and ``NAME.min``
over the output times, ``NAME.drift`` the largest relative change of a
conserved output from its value at t = 0), the status and its message, the
time reached and the right-hand sides spent: :class:`SweepResult`, with its
summary (mean, standard deviation, the 1/5/50/95/99 percentiles over the
successful runs, and the failed runs with their statuses), written as CSV,
JSON or ``.npz``, and histograms (matplotlib, optional).

Runs: :func:`run_sweep` integrates the samples in chunks with the batched
integrator (:mod:`formac.numeric.batch`), in this process, in ``workers``
local processes (:mod:`concurrent.futures`), or on an existing Dask
distributed scheduler (``dask=ADDRESS``; the optional extra ``[cluster]``).
A trajectory's row is the same bytes however it is run.
"""

from __future__ import annotations

import csv
import io
import json
import math
import time
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy import special

from formac.numeric import validate
from formac.numeric.batch import batch_options, simulate_batch
from formac.numeric.labels import Names
from formac.numeric.result import relative_change
from formac.numeric.scene import (
    GENERAL,
    INVALID,
    Checker,
    Field,
    Scene,
    SceneError,
    _Invalid,
    _Nowhere,
    kind_of,
    read_document,
    read_text,
    scene_from_tables,
)
from formac.numeric.schedule import Schedule
from formac.numeric.simulate import carried
from formac.numeric.status import STATUS, SUCCESS

__all__ = ["DISTRIBUTIONS", "PERCENTILES", "Distribution", "Sweep", "SweepResult",
           "SweepScene", "load_sweep", "parse_sweep", "run_sweep", "sweep"]

#: The percentiles of the summary.
PERCENTILES = (1, 5, 50, 95, 99)
#: The most trajectories integrated together when no chunk is given (numpy's
#: cost per call is spread over the batch; a chunk's arrays stay some MB).
DEFAULT_CHUNK = 5000
#: The fewest trajectories a chunk is given when the samples are shared out:
#: numpy's cost per call is spread over a chunk, so two chunks of 500 cost
#: nearly twice the CPU of one of 1000 (benchmarks/sweep.py).
MIN_SHARE = 1000
QUANTITIES = ("final", "max", "min")


# -- distributions ---------------------------------------------------------------------


@dataclass(frozen=True)
class Distribution:
    """A checked distribution of one name (``size`` members, 1 for a label).

    ``spec`` holds its table's values (numbers, or tuples of one per member;
    ``values`` a tuple of vectors); ``random`` says whether it takes uniform
    numbers (one per member) or, for a grid, a position in the grid.
    """

    kind: str
    spec: dict

    @property
    def random(self) -> bool:
        return self.kind != "grid"

    def points(self, size: int) -> np.ndarray:
        """A grid's or a list's values, shape (count, size)."""
        if "values" in self.spec and self.spec["values"] is not None:
            rows = [np.broadcast_to(np.asarray(v, dtype=float), (size,))
                    for v in self.spec["values"]]
            return np.array(rows)
        lo = np.broadcast_to(np.asarray(self.spec["low"], dtype=float), (size,))
        hi = np.broadcast_to(np.asarray(self.spec["high"], dtype=float), (size,))
        k = self.spec["points"]
        s = np.linspace(0.0, 1.0, k) if k > 1 else np.zeros(1)
        return lo + np.outer(s, hi - lo)

    def draw(self, u: np.ndarray, nominal: np.ndarray) -> np.ndarray:
        """Values of shape (n, size) from uniform numbers ``u`` in [0, 1) of that
        shape (random kinds) or grid positions ``u`` of shape (n,) (grids);
        ``nominal``: the value the scene or the model gives (size,)."""
        return DISTRIBUTIONS[self.kind].draw(self, u, np.atleast_1d(np.asarray(nominal,
                                                                                dtype=float)))


def _vector(spec, key, size, default=None) -> np.ndarray:
    v = spec.get(key)
    if v is None:
        return default
    return np.broadcast_to(np.asarray(v, dtype=float), (size,))


def _uniform(d: Distribution, u, nominal):
    size = nominal.size
    lo, hi = _vector(d.spec, "low", size), _vector(d.spec, "high", size)
    return lo + (hi - lo) * u


def _normal_bounds(d: Distribution, nominal):
    """``(mean, std, lower CDF, upper CDF)`` per member."""
    size = nominal.size
    mean = _vector(d.spec, "mean", size, nominal)
    std = _vector(d.spec, "std", size)
    lo = _vector(d.spec, "min", size, np.full(size, -np.inf))
    hi = _vector(d.spec, "max", size, np.full(size, np.inf))
    return mean, std, lo, hi


def _normal(d: Distribution, u, nominal):
    """The inverse CDF of the normal truncated to ``[min, max]``; in the upper
    tail by the mirror image, so that a truncation far from the mean keeps its
    digits."""
    mean, std, lo, hi = _normal_bounds(d, nominal)
    a, b = (lo - mean) / std, (hi - mean) / std
    upper = a > 0  # mirror: draw -x from [-b, -a]
    a2, b2 = np.where(upper, -b, a), np.where(upper, -a, b)
    ca, cb = special.ndtr(a2), special.ndtr(b2)
    q = ca + (cb - ca) * (u + 2.0**-54)  # in (ca, cb): never 0 or 1
    z = special.ndtri(q)
    z = np.where(upper, -z, z)
    return np.clip(mean + std * z, lo, hi)


def _values(d: Distribution, u, nominal):
    pts = d.points(nominal.size)
    idx = np.minimum((u[:, 0] * len(pts)).astype(int), len(pts) - 1)
    return pts[idx]


def _grid(d: Distribution, position, nominal):
    return d.points(nominal.size)[position]


@dataclass(frozen=True)
class _Kind:
    """One distribution: its keys and how it draws."""

    fields: tuple
    draw: object
    per_member: bool = True  # random numbers: one per member (else one per draw)
    summary: str = ""


_NUMS = "number_or_numbers"

#: Every distribution, by name: its keys (checked as a scene's), and its draw.
DISTRIBUTIONS = {
    "uniform": _Kind((Field("low", _NUMS), Field("high", _NUMS)), _uniform,
                     summary="uniform on [low, high)"),
    "normal": _Kind((Field("mean", _NUMS, None), Field("std", _NUMS),
                     Field("min", _NUMS, None), Field("max", _NUMS, None)), _normal,
                    summary="normal (mean, std), optionally truncated to [min, max]"),
    "values": _Kind((Field("values", "vectors"),), _values, per_member=False,
                    summary="one of the values, each as likely"),
    "grid": _Kind((Field("values", "vectors", None), Field("low", _NUMS, None),
                   Field("high", _NUMS, None), Field("points", "integer", None)), _grid,
                  summary="the points of a grid, in order"),
}

_SWEEP = (Field("samples", "integer", None), Field("seed", "integer", 0),
          Field("chunk", "integer", None))
_COLLECT = tuple(Field(q, "names", None) for q in (*QUANTITIES, "drift"))
_TABLES = {"parameters": "parameter", "initial": "coordinate or speed"}


def _distribution(c: Checker, path, value) -> Distribution:
    """A distribution table checked (all that needs no model)."""
    name = path[-1]
    if not isinstance(value, dict):
        c.fail(path, f"`{name}` must be a table with a `distribution` (one of "
               f"{', '.join(DISTRIBUTIONS)}), got {kind_of(value)}")
    kind = value.get("distribution")
    if kind not in DISTRIBUTIONS:
        got = f"got {kind!r}" if isinstance(kind, str) else "none given" if kind is None \
            else f"got {kind_of(kind)}"
        where = (*path, "distribution") if "distribution" in value else path
        c.fail(where, f"`{name}`: `distribution` must be one of {', '.join(DISTRIBUTIONS)}; "
               f"{got}", key="distribution" not in value)
    fields = (Field("distribution", "string"), *DISTRIBUTIONS[kind].fields)
    spec = c.table(path, value, fields)
    if INVALID in spec.values():
        raise _Invalid
    spec.pop("distribution")
    check = _CHECKS.get(kind)
    if check is not None:
        check(c, path, spec)
    return Distribution(kind, spec)


def _pairs(a, b):
    """Both as tuples of equal length (numbers become 1-tuples), or None."""
    ta = a if isinstance(a, tuple) else (a,)
    tb = b if isinstance(b, tuple) else (b,)
    if len(ta) == 1:
        ta = ta * len(tb)
    if len(tb) == 1:
        tb = tb * len(ta)
    return (ta, tb) if len(ta) == len(tb) else None


def _check_order(c, path, spec, lo_key, hi_key, what):
    lo, hi = spec[lo_key], spec[hi_key]
    if lo is None or hi is None:
        return
    pair = _pairs(lo, hi)
    if pair is None:
        c.fail((*path, hi_key), f"`{lo_key}` and `{hi_key}` must have as many numbers")
    for i, (a, b) in enumerate(zip(*pair, strict=True)):
        if not a < b:
            which = f" (member {i + 1})" if len(pair[0]) > 1 else ""
            c.fail((*path, hi_key), f"an impossible distribution: `{hi_key}` must be above "
                   f"`{lo_key}`{which}, got {what} [{a:g}, {b:g}]")


def _check_uniform(c, path, spec):
    _check_order(c, path, spec, "low", "high", "the interval")


def _check_normal(c, path, spec):
    stds = spec["std"] if isinstance(spec["std"], tuple) else (spec["std"],)
    for s in stds:
        if not s > 0:
            c.fail((*path, "std"), f"an impossible distribution: `std` must be positive, "
                   f"got {s:g}")
    _check_order(c, path, spec, "min", "max", "the truncation")


def _check_values(c, path, spec):
    if not spec["values"]:
        c.fail((*path, "values"), "an impossible distribution: `values` must not be empty")


def _check_grid(c, path, spec):
    given = spec["values"] is not None
    ranged = [spec[k] is not None for k in ("low", "high", "points")]
    if given == any(ranged) or (not given and not all(ranged)):
        c.fail(path, f"the grid of `{path[-1]}` needs either `values`, or `low`, `high` and "
               "`points`", key=True)
    if given:
        _check_values(c, path, spec)
        return
    if spec["points"] < 1:
        c.fail((*path, "points"), f"`points` must be at least 1, got {spec['points']}")
    if spec["points"] > 1:
        _check_order(c, path, spec, "low", "high", "the range")


_CHECKS = {"uniform": _check_uniform, "normal": _check_normal, "values": _check_values,
           "grid": _check_grid}


# -- a sweep ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Varied:
    """One varied name: its table, key, distribution and (once checked against
    the model) the labels of its members and their positions."""

    table: str  # "parameters" or "initial"
    key: str
    distribution: Distribution
    labels: tuple = ()
    positions: tuple = ()


@dataclass
class Sweep:
    """A checked ``[sweep]`` table (see the module docstring)."""

    samples: int | None
    seed: int
    chunk: int
    varied: tuple
    collect: dict  # quantity -> tuple of names, or None (the defaults)
    checker: Checker | None = field(default=None, repr=False, compare=False)

    # -- against the model -------------------------------------------------------------
    def check(self, model, scene: Scene | None = None) -> None:
        """Names, sizes and draws against ``model``: a :class:`SceneError` with
        every error, each at its key.  Fills in the members of each varied name."""
        c = Checker(self.checker.source, self.checker.pos) if self.checker else \
            Checker("sweep", _Nowhere())
        names = {"parameters": Names(model.parameters),
                 "initial": Names(model.coordinates + model.speeds)}
        scheduled = set()
        if scene is not None:
            for k, v in scene.parameters.items():
                if isinstance(v, Schedule):
                    pos = names["parameters"].positions(k) or ()
                    scheduled.update(pos)
        out = []
        seen: dict = {}  # (table, position) -> the key that varies it
        for v in self.varied:
            with c.guard():
                member = self._members(c, v, names[v.table], model, scheduled)
                twice = [seen[v.table, k] for k in member.positions if (v.table, k) in seen]
                if twice:
                    c.fail(("sweep", v.table, v.key), f"`{v.key}` is varied twice (also by "
                           f"`{twice[0]}`)", key=True)
                seen.update({(v.table, k): v.key for k in member.positions})
                out.append(member)
        self.varied = tuple(out) if len(out) == len(self.varied) else self.varied
        self._check_collect(c, model)
        c.raise_errors()
        n = self.cells()
        if self.samples is not None and self.grids() and self.samples % n:
            c.note(("sweep", "samples"), f"`samples` ({self.samples}) must be a multiple of "
                   f"the grid's {n} points")
        if self.samples is None and not self.grids():
            c.note(("sweep",), "[sweep] needs `samples` (a number of trajectories) when it "
                   "varies nothing on a grid", key=True)
        c.raise_errors()

    def _members(self, c, v: _Varied, names: Names, model, scheduled) -> _Varied:
        path = ("sweep", v.table, v.key)
        pos = names.positions(v.key)
        if pos is None:
            what = _TABLES[v.table]
            c.fail(path, f"unknown {what} `{v.key}`; the model {model.name} has "
                   f"{names.describe()}", key=True)
        if v.table == "parameters" and scheduled & set(pos):
            c.fail(path, f"`{v.key}` is scheduled in [parameters]; a sweep cannot vary it",
                   key=True)
        size = len(pos)
        d = v.distribution
        for k, val in d.spec.items():
            if k in ("values", "points") or val is None:
                continue
            n = len(val) if isinstance(val, tuple) else 1
            if n not in (1, size):
                c.fail((*path, k), f"`{k}` of `{v.key}` must be one number or {size} (one per "
                       f"member of {v.key}), got {n}")
        if d.spec.get("values") is not None:
            for i, row in enumerate(d.spec["values"]):
                n = len(row) if isinstance(row, tuple) else 1
                if n != size:
                    want = f"vectors of {size} numbers (the members of {v.key})" if size > 1 \
                        else "numbers"
                    c.fail((*path, "values", i), f"the values of `{v.key}` must be {want}")
        labels = tuple(names.labels[i] for i in pos)
        return _Varied(v.table, v.key, d, labels, tuple(pos))

    def _check_collect(self, c, model) -> None:
        known = Names(model.outputs + model.state_labels)
        for q, picked in (self.collect or {}).items():
            for i, name in enumerate(picked or ()):
                if q == "drift":
                    if name not in Names(model.conserved):
                        c.note(("sweep", "collect", q, i), f"`drift` of {name!r}: it is no "
                               f"conserved output of the model {model.name} (it has "
                               f"{Names(model.conserved).describe()})")
                elif name not in known:
                    c.note(("sweep", "collect", q, i), f"unknown output {name!r} in `{q}`; "
                           f"the model {model.name} has {Names(model.outputs).describe()}, "
                           f"{Names(model.state_labels).describe()} (states and integrals)")

    # -- grids and draws -------------------------------------------------------------------
    def grids(self) -> list:
        return [v for v in self.varied if not v.distribution.random]

    def cells(self) -> int:
        """The number of points of the grids' product (1 without grids)."""
        return math.prod(len(v.distribution.points(len(v.positions) or 1))
                         for v in self.grids())

    def count(self) -> int:
        """The number of samples."""
        return self.samples if self.samples is not None else self.cells()

    def uniforms(self, indices) -> np.ndarray:
        """The uniform numbers of the samples ``indices``, one row each: sample
        ``i``'s from its own generator (``SeedSequence(seed, spawn_key=(i,))``)."""
        width = sum((len(v.positions) if DISTRIBUTIONS[v.distribution.kind].per_member else 1)
                    for v in self.varied if v.distribution.random)
        out = np.empty((len(indices), width))
        for r, i in enumerate(indices):
            seq = np.random.SeedSequence(self.seed, spawn_key=(int(i),))
            out[r] = np.random.Generator(np.random.PCG64(seq)).random(width)
        return out

    def draws(self, indices, nominal: dict) -> dict:
        """``{varied key: values of shape (len(indices), members)}``;
        ``nominal``: key -> the value the scene or the model gives (members,)."""
        indices = np.asarray(indices, dtype=np.int64)
        u = self.uniforms(indices)
        out, col = {}, 0
        grids = self.grids()
        sizes = [len(v.distribution.points(len(v.positions))) for v in grids]
        cell = indices % max(1, math.prod(sizes)) if grids else None
        for v in self.varied:
            d = v.distribution
            if d.random:
                w = len(v.positions) if DISTRIBUTIONS[d.kind].per_member else 1
                out[v.key] = d.draw(u[:, col:col + w], nominal[v.key])
                col += w
            else:
                g = grids.index(v)
                stride = math.prod(sizes[g + 1:])
                out[v.key] = d.draw((cell // stride) % sizes[g], nominal[v.key])
        return out


def _sweep_tables(c: Checker, doc: dict) -> Sweep | None:
    """The ``[sweep]`` table of a document checked (all that needs no model)."""
    value = doc.get("sweep", {})
    if not isinstance(value, dict):
        c.fail(("sweep",), f"[sweep] must be a table, got {kind_of(value)}")
    top = {k: v for k, v in value.items() if k not in (*_TABLES, "collect")}
    s = c.table(("sweep",), top, _SWEEP)
    for k in ("samples", "chunk"):
        if s[k] is not INVALID and s[k] is not None and s[k] < 1:
            c.note(("sweep", k), f"`{k}` must be at least 1, got {s[k]}")
    if s["seed"] is not INVALID and s["seed"] < 0:
        c.note(("sweep", "seed"), f"`seed` must be 0 or more, got {s['seed']}")
    varied = []
    given = False
    for table in _TABLES:
        t = value.get(table, {})
        if not isinstance(t, dict):
            c.note(("sweep", table), f"[sweep.{table}] must be a table, got {kind_of(t)}")
            continue
        for key, spec in t.items():
            given = True
            with c.guard():
                varied.append(_Varied(table, key, _distribution(c, ("sweep", table, key), spec)))
    collect = None
    if "collect" in value:
        with c.guard():
            collect = INVALID
            collect = c.table(("sweep", "collect"), value["collect"], _COLLECT)
    if not given and "sweep" in doc:
        c.note(("sweep",), "[sweep] varies nothing: give [sweep.parameters] or "
               "[sweep.initial] distributions", key=True)
    if INVALID in s.values() or collect is INVALID or INVALID in (collect or {}).values():
        raise _Invalid
    return Sweep(s["samples"], s["seed"], s["chunk"], tuple(varied), collect, c)


@dataclass
class SweepScene:
    """A scene and its sweep, checked (all that needs no model): :meth:`run` it."""

    scene: Scene
    sweep: Sweep

    def load_model(self, use_cache: bool = True, folder=None):
        return self.scene.load_model(use_cache, folder)

    def run(self, model=None, *, samples=None, seed=None, workers: int = 1, dask=None,
            chunk=None, progress=None, use_cache: bool = True) -> SweepResult:
        """Check the scene and its sweep against the model and run it;
        ``samples`` and ``seed`` override the table's."""
        model = self.load_model(use_cache) if model is None else model
        self.scene.check(model)
        sw = self.sweep
        if samples is not None:
            sw = replace(sw, samples=_positive("samples", samples))
        if seed is not None:
            sw = replace(sw, seed=validate.integer("seed", seed, minimum=0))
        return run_sweep(model, sw, self.scene, workers=workers, dask=dask,
                         chunk=chunk, progress=progress)


def parse_sweep(text: str, source: str = "<sweep>", base=None) -> SweepScene:
    """Check the sweep scene ``text`` (all that needs no model); a
    :class:`SceneError` with every error otherwise."""
    doc, c = read_document(text, source)
    rest = {k: v for k, v in doc.items() if k != "sweep"}
    scene = None
    with c.guard():
        scene = scene_from_tables(rest, c, base, schema=GENERAL, extra=("sweep",))
    if "sweep" not in doc:
        c.note((), "a sweep needs a [sweep] table (samples, seed, and the distributions in "
               "[sweep.parameters] or [sweep.initial])")
    sw = None
    with c.guard():
        sw = _sweep_tables(c, doc)
    c.raise_errors()
    return SweepScene(scene, sw)


def load_sweep(path) -> SweepScene:
    """Read and check a sweep scene file (paths in it relative to its folder)."""
    text, source = read_text(path, "the sweep")
    return parse_sweep(text, source, Path(path).parent)


def _positive(name, v) -> int:
    return validate.integer(name, v, minimum=1)


# -- the run ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Plan:
    """What every chunk needs (picklable: the model travels as its folder's text)."""

    meta: dict
    source: str
    params: tuple  # the parameter vector (floats)
    varied_params: tuple  # positions of the varied parameters
    options: dict  # simulate_batch's
    final: tuple  # labels
    extremes: tuple  # labels whose maxima and minima are tracked
    drift: tuple  # conserved labels
    integrals: tuple  # integral positions carried
    maxima: tuple = ()  # labels whose maximum goes into the table
    minima: tuple = ()


_MODELS: dict = {}


def _model_of(plan: _Plan):
    from formac.numeric.model import Model

    key = (json.dumps(plan.meta, sort_keys=True), plan.source)
    model = _MODELS.get(key)
    if model is None:
        model = _MODELS[key] = Model(plan.meta, plan.source)
    return model


def run_chunk(plan: _Plan, P: np.ndarray, Y0: np.ndarray, progress=None) -> dict:
    """Integrate one chunk: ``P`` the varied parameters (one row each, a
    column per trajectory), ``Y0`` the initial states; the per-trajectory
    columns of the table (arrays over the chunk).  ``progress(fraction)``
    follows the chunk's integration (:func:`simulate_batch`)."""
    model = _model_of(plan)
    m = Y0.shape[1]
    p = list(plan.params)
    for row, k in enumerate(plan.varied_params):
        p[k] = np.ascontiguousarray(P[row])
    rows = {label: i for i, label in enumerate(model.state_labels)}
    outs = {label: i for i, label in enumerate(model.outputs)}
    wanted = sorted(set(plan.final) | set(plan.extremes) | set(plan.drift), key=str)
    state_rows = {}
    for j, k in enumerate(plan.integrals):
        state_rows[model.integrals[k]] = len(model.coordinates) + len(model.speeds) + j
    for label in wanted:
        if label not in outs and label not in state_rows:
            state_rows[label] = rows[label]
    final = {q: np.full(m, np.nan) for q in wanted}
    hi = {q: np.full(m, -np.inf) for q in plan.extremes}
    lo = {q: np.full(m, np.inf) for q in plan.extremes}
    v0 = {q: np.full(m, np.nan) for q in plan.drift}
    drift = {q: np.zeros(m) for q in plan.drift}
    use_outputs = any(q in outs for q in wanted)

    def observe(cols, k, t, y, pk):
        values = {}
        if use_outputs:
            with np.errstate(all="ignore"):
                o = model.code.batch_outputs(t, y, pk)
            for q in wanted:
                if q in outs:
                    values[q] = np.broadcast_to(np.asarray(o[outs[q]], dtype=float),
                                                (cols.size,))
        for q, r in state_rows.items():
            if q in final:
                values[q] = y[r]
        for q in wanted:
            final[q][cols] = values[q]
        for q in plan.extremes:
            hi[q][cols] = np.fmax(hi[q][cols], values[q])
            lo[q][cols] = np.fmin(lo[q][cols], values[q])
        for q in plan.drift:
            first = k == 0
            if first.any():
                v0[q][cols[first]] = values[q][first]
            drift[q][cols] = np.fmax(drift[q][cols], relative_change(values[q], v0[q][cols]))

    res = simulate_batch(model, p, Y0, integrals=plan.integrals, observe=observe,
                         progress=progress, **plan.options)
    out = {}
    for q in plan.final:
        out[f"{q}.final"] = final[q]
    for q in plan.maxima:
        out[f"{q}.max"] = np.where(res.reached > 0, hi[q], np.nan)
    for q in plan.minima:
        out[f"{q}.min"] = np.where(res.reached > 0, lo[q], np.nan)
    for q in plan.drift:
        out[f"{q}.drift"] = np.where(res.reached > 0, drift[q], np.nan)
    out["status"] = res.status.astype(np.int64)
    out["t"] = np.where(res.reached > 0, res.times[np.maximum(res.reached - 1, 0)], np.nan)
    out["nfev"] = res.nfev.astype(np.int64)
    out["message"] = list(res.message)
    return out


def _nominal(base_p, base_y, v: _Varied) -> np.ndarray:
    """The value the scene or the model gives the members of ``v``."""
    src = base_p if v.table == "parameters" else base_y
    return np.array([src[i] for i in v.positions], dtype=float)


def _scene_options(scene: Scene | None, model, overrides: dict) -> dict:
    """simulate_batch's options from the scene (its integrator, end time, output
    step and schedules) and ``overrides``."""
    if scene is None:
        opts = {}
    else:
        o = scene.simulate_options()
        opts = {k: o[k] for k in ("method", "rtol", "atol", "step", "project", "max_drift",
                                  "output_step", "schedules") if k in o}
        if "t_end" in o:
            opts["t_end"] = o["t_end"]
    opts.update(overrides)
    return opts


def _checked_draws(model, sw: Sweep, base_params: dict, base_initial: dict, n: int):
    """Every sample drawn and checked by the model: ``(positions, P, Y0, drawn)``
    with ``P`` the varied parameters (a row per position), ``Y0`` the initial
    states (columns) and ``drawn`` ``{label: values}``; a :class:`SceneError`
    at the first sample the model refuses, for each distribution that drew it.

    The samples are put together as arrays; each goes through the model's
    checks on its own (:meth:`Model.params` of its parameter vector when the
    model has parameter checks, :meth:`Model.state` of its initial state when
    initial values are drawn)."""
    c = Checker(sw.checker.source, sw.checker.pos) if sw.checker else \
        Checker("sweep", _Nowhere())
    p0 = model.params(base_params or None)
    y0 = model.state(base_initial or None)
    nominal = {v.key: _nominal(p0, y0, v) for v in sw.varied}
    values = sw.draws(np.arange(n), nominal)
    drawn = {label: values[v.key][:, j] for v in sw.varied for j, label in enumerate(v.labels)}
    par = [v for v in sw.varied if v.table == "parameters"]
    ini = [v for v in sw.varied if v.table == "initial"]
    positions = tuple(sorted({k for v in par for k in v.positions}))
    P_all = np.repeat(p0[:, None], n, axis=1)
    Y0 = np.repeat(y0[:, None], n, axis=1)
    for v in sw.varied:
        target = P_all if v.table == "parameters" else Y0
        for j, k in enumerate(v.positions):
            target[k] = values[v.key][:, j]
    refused = set()
    for v in sw.varied:  # (a distribution whose arithmetic overflows)
        bad = np.flatnonzero(~np.isfinite(values[v.key]).all(axis=1))
        if bad.size:
            _refused(c, [v], ValueError(f"`{v.key}` must be finite"), int(bad[0]),
                     _sample(drawn, v.labels, int(bad[0])), refused, v.table)
    c.raise_errors()
    for table, varied, check, data in (("parameters", par, model.params, P_all),
                                       ("initial", ini, model.state, Y0)):
        if not varied or (table == "parameters" and not model.checks):
            continue
        labels = [label for v in varied for label in v.labels]
        for i in range(n):
            try:
                out = check(data[:, i])
            except ValueError as e:
                _refused(c, varied, e, i, _sample(drawn, labels, i), refused, table)
                if all(v.key in refused for v in varied):
                    break
                continue
            if table == "initial":
                data[:, i] = out  # (quaternion blocks normalised)
    c.raise_errors()
    return positions, P_all[list(positions)], Y0, drawn


def _sample(drawn: dict, labels, i: int) -> dict:
    """``{label: value}`` of sample ``i``."""
    return {label: float(drawn[label][i]) for label in labels}


def _refused(c: Checker, varied, error, i, values, refused, table) -> None:
    """The model refused sample ``i``: the error at the distribution its message
    names (in backticks), or at every distribution of the table."""
    text = str(error)
    named = [v for v in varied if any(f"`{x}`" in text for x in (v.key, *v.labels))]
    for v in named or varied:
        if v.key in refused:
            continue
        refused.add(v.key)
        shown = ", ".join(f"{label} = {values[label]:.6g}" for label in v.labels)
        hint = (" (truncate the distribution with `min` or `max`)"
                if v.distribution.kind == "normal" else "")
        c.note(("sweep", table, v.key), f"sample {i} draws {shown}, which the model refuses: "
               f"{text}{hint}", key=True)


def run_sweep(model, sw: Sweep, scene: Scene | None = None, *, params=None, initial=None,
              workers: int = 1, dask=None, chunk=None, progress=None,
              **options) -> SweepResult:
    """Run the sweep ``sw`` of ``model`` (see the module docstring).

    Parameters
    ----------
    scene : Scene, optional
        Its fixed parameters, initial values, schedules, integrator, end time
        and output step (else ``params``, ``initial`` and ``options``).
    workers : int
        Local processes running chunks (1: this process).
    dask : str or distributed.Client, optional
        The address of a Dask distributed scheduler (or a client of one)
        to run the chunks on.
    chunk : int, optional
        Trajectories integrated together (default the sweep's, else the
        samples shared out among the workers, :data:`MIN_SHARE` to
        :data:`DEFAULT_CHUNK` together); it changes the memory and the speed,
        never the table.
    progress : callable, optional
        ``progress(done, total)`` as the chunks are integrated: ``done`` the
        trajectories' worth of time integrated so far (a float; ``total``
        when every chunk has finished), on local processes too (on a Dask
        scheduler: after every chunk).  It never changes the table.
    options
        ``t_end``, ``method``, ``rtol``, ``atol``, ``step``, ``output_step``,
        ``project``, ``max_drift``, ``max_cond``, ``schedules`` (over the scene's).
    """
    workers = _positive("workers", workers)
    chunk = _positive("chunk", chunk) if chunk is not None else sw.chunk
    if progress is not None and not callable(progress):
        raise ValueError(f"`progress` must be callable or None, got {progress!r}")
    sw.check(model, scene)
    n = sw.count()
    base_params = dict(params or {})
    base_initial = dict(initial or {})
    sched = {}
    if scene is not None:
        base_params.update({k: v for k, v in scene.parameters.items()
                            if not isinstance(v, Schedule)})
        sched = {k: v for k, v in scene.parameters.items() if isinstance(v, Schedule)}
        base_initial.update(scene.initial)
    opts = _scene_options(scene, model, options)
    if sched and "schedules" not in options:
        opts["schedules"] = sched
    batch_options(model, **_batch_options(opts))  # every option checked before any run
    positions, P, Y0, drawn = _checked_draws(model, sw, base_params, base_initial, n)
    final, maxima, minima, drift, integrals = _collected(model, sw, scene)
    extremes = tuple(dict.fromkeys((*maxima, *minima)))
    p0 = model.params(base_params or None)
    plan = _Plan(model.metadata, model.code.source, tuple(p0.tolist()), positions,
                 _batch_options(opts), final, extremes, drift, integrals, maxima, minima)
    parts = _execute(plan, P, Y0, chunk, workers, dask, progress)
    columns = _assemble(parts, n)
    varied = {label: drawn[label] for v in sw.varied for label in v.labels}
    return SweepResult(np.arange(n), varied, columns)


def _batch_options(opts: dict) -> dict:
    keep = ("t_end", "method", "rtol", "atol", "step", "output_step", "schedules", "project",
            "max_drift", "max_cond")
    return {k: opts[k] for k in keep if k in opts and opts[k] is not None}


def _collected(model, sw: Sweep, scene: Scene | None):
    """``(final, maxima, minima, drift, integral positions)`` of the sweep: its
    ``[sweep.collect]``, else the scene's outputs (else every output), and the
    drift of every conserved output.  The integrals carried as states are
    those collected and those the one-at-a-time run of the scene carries (of
    its outputs, else every integral): they take part in the error control,
    so without them a trajectory would take other steps than its own run."""
    def labels(names):
        out = []
        known = Names(model.outputs + model.state_labels)
        for name in names:
            pos = known.positions(name)
            out += [known.labels[i] for i in pos]
        return tuple(dict.fromkeys(out))

    default = scene.outputs if (scene is not None and scene.outputs) else model.outputs
    default = tuple(q for q in default if q != "cond")
    col = sw.collect
    if col is None:
        col = {"final": default, "max": default, "min": default, "drift": model.conserved}
    final = labels(col.get("final") or ())
    maxima, minima = labels(col.get("max") or ()), labels(col.get("min") or ())
    drift = labels(col.get("drift") or ())
    collected = model.integral_rows([q for q in (*final, *maxima, *minima)
                                     if q in model.integrals])
    rows = carried(model, scene.outputs if scene is not None and scene.outputs else None)[1]
    return final, maxima, minima, drift, tuple(sorted({*collected, *rows}))


def _bounds(n: int, chunk: int | None, parallel: int) -> list:
    """The chunks ``[(start, end)]`` of ``n`` samples: ``chunk`` each, or (None)
    the samples shared out among ``parallel`` workers, at least
    :data:`MIN_SHARE` and at most :data:`DEFAULT_CHUNK` together."""
    if chunk is None:
        chunk = max(1, min(DEFAULT_CHUNK, max(MIN_SHARE, -(-n // parallel))))
    return [(a, min(a + chunk, n)) for a in range(0, n, chunk)]


#: Seconds between two progress reports of a chunk.
PROGRESS_EVERY = 0.2


class _Throttled:
    """``report(i, fraction)`` of chunk ``i``, at most every ``every`` seconds."""

    def __init__(self, i: int, report, every: float) -> None:
        self.i, self.report, self.every, self.last = i, report, every, -math.inf

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        if now - self.last >= self.every:
            self.last = now
            self.report(self.i, fraction)


_QUEUE = None  # a worker process's queue of progress reports to its parent


def _worker_start(queue, every: float) -> None:
    """A worker process leaves Ctrl-C to its parent, which ends it, and sends
    its progress through ``queue`` every ``every`` seconds (None: no
    progress wanted)."""
    import signal

    global _QUEUE
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _QUEUE = None if queue is None else (queue, every)


def _run_chunk_in_worker(i: int, plan: _Plan, P: np.ndarray, Y0: np.ndarray) -> dict:
    follow = None
    if _QUEUE is not None:
        queue, every = _QUEUE
        follow = _Throttled(i, lambda j, f: queue.put((j, f)), every)
    return run_chunk(plan, P, Y0, follow)


def _execute(plan, P, Y0, chunk, workers, dask, progress) -> list:
    """The chunks run here, in local processes or on a Dask scheduler; their
    results in chunk order."""
    n = Y0.shape[1]
    done = 0
    partial: dict = {}  # chunk -> the trajectories' worth of time integrated
    client = own = None
    if dask is not None:
        client, own = _dask_client(dask)
        workers = max(1, sum(client.nthreads().values()))
    bounds = _bounds(n, chunk, workers)
    results = [None] * len(bounds)

    def size(i):
        return bounds[i][1] - bounds[i][0]

    def show():
        if progress is not None:
            progress(min(done + sum(partial.values()), n), n)

    def report(i, part):
        nonlocal done
        results[i] = part
        partial.pop(i, None)
        done += size(i)
        show()

    def follow(i, fraction):
        partial[i] = fraction * size(i)
        show()

    args = [(plan, P[:, a:b], Y0[:, a:b]) for a, b in bounds]
    if client is not None:
        try:
            shared = client.scatter(plan, broadcast=True)
            futures = [client.submit(run_chunk, shared, Pc, Yc, pure=False)
                       for _, Pc, Yc in args]
            index = {f.key: i for i, f in enumerate(futures)}
            from distributed import as_completed

            for f in as_completed(futures):
                report(index[f.key], f.result())
        finally:
            if own:
                client.close()
        return results
    if workers == 1 or len(bounds) == 1:
        for i, a in enumerate(args):
            watch = _Throttled(i, follow, PROGRESS_EVERY) if progress is not None else None
            report(i, run_chunk(*a, watch))
        return results
    import concurrent.futures as cf
    import multiprocessing
    import queue as queues

    ctx = multiprocessing.get_context("spawn")
    reports = ctx.Queue() if progress is not None else None
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(bounds)), mp_context=ctx,
                                  initializer=_worker_start, initargs=(reports, PROGRESS_EVERY))
    try:
        futures = {pool.submit(_run_chunk_in_worker, i, *a): i for i, a in enumerate(args)}
        pending = set(futures)
        while pending:
            finished, pending = cf.wait(pending, timeout=PROGRESS_EVERY,
                                        return_when=cf.FIRST_COMPLETED)
            while reports is not None:
                try:
                    i, fraction = reports.get_nowait()
                except queues.Empty:
                    break
                if results[i] is None:
                    follow(i, fraction)
            for f in sorted(finished, key=futures.get):
                report(futures[f], f.result())
    except BaseException:  # Ctrl-C here, or a chunk failed: the workers stop too
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results


def _dask_client(dask):
    """A client of the scheduler ``dask`` (an address), or ``dask`` itself (a client)."""
    try:
        import distributed
    except ImportError:
        raise ValueError("`dask`: running on a Dask scheduler needs dask and distributed "
                         "(pip install 'formac[cluster]')") from None
    if isinstance(dask, distributed.Client):
        return dask, False
    if not isinstance(dask, str):
        raise ValueError(f"`dask` must be a scheduler address or a distributed.Client, got "
                         f"{dask!r}")
    try:
        return distributed.Client(dask, timeout="30s"), True
    except OSError as e:
        raise ValueError(f"`dask`: cannot reach the scheduler at {dask}: {e}") from None


def _assemble(parts: list, n: int) -> dict:
    out = {}
    for key in parts[0]:
        if key == "message":
            out[key] = [msg for part in parts for msg in part[key]]
        else:
            out[key] = np.concatenate([part[key] for part in parts])
    return out


# -- the result ----------------------------------------------------------------------------


class SweepResult:
    """A sweep's per-trajectory table and its summary.

    Attributes
    ----------
    sample : ndarray of int
        The samples' indices.
    varied : dict
        Label -> the drawn values.
    columns : dict
        ``NAME.final``, ``NAME.max``, ``NAME.min``, ``NAME.drift``, ``status``,
        ``t`` (the last output time reached), ``nfev`` -> arrays; ``message``
        -> list of str.
    """

    def __init__(self, sample, varied, columns) -> None:
        self.sample = np.asarray(sample)
        self.varied = dict(varied)
        self.columns = dict(columns)

    def __len__(self) -> int:
        return int(self.sample.size)

    def __repr__(self) -> str:
        failed = int(np.sum(self.status != SUCCESS))
        return f"SweepResult({len(self)} trajectories, {failed} failed)"

    @property
    def status(self) -> np.ndarray:
        return self.columns["status"]

    @property
    def success(self) -> np.ndarray:
        return self.status == SUCCESS

    def quantities(self) -> list:
        """The collected numeric columns (those the summary covers)."""
        return [k for k in self.columns if k not in ("status", "t", "nfev", "message")]

    def header(self) -> list:
        return ["sample", *self.varied, *self.columns]

    def __getitem__(self, name):
        if name == "sample":
            return self.sample
        if name in self.varied:
            return self.varied[name]
        return self.columns[name]

    # -- summary --------------------------------------------------------------------------
    def summary(self) -> dict:
        """Per varied value and collected quantity, over the successful runs:
        ``count``, ``mean``, ``std`` (ddof 1), ``p1`` .. ``p99``; and ``failed``:
        the failed runs with their statuses and messages."""
        ok = self.success
        stats = {}
        for name in [*self.varied, *self.quantities()]:
            v = np.asarray(self[name], dtype=float)[ok]
            v = v[np.isfinite(v)]
            entry = {"count": int(v.size)}
            if v.size:
                entry["mean"] = float(np.mean(v))
                entry["std"] = float(np.std(v, ddof=1)) if v.size > 1 else 0.0
                for q, value in zip(PERCENTILES, np.percentile(v, PERCENTILES), strict=True):
                    entry[f"p{q}"] = float(value)
            stats[name] = entry
        failed = [{"sample": int(self.sample[i]), "status": int(self.status[i]),
                   "status_name": STATUS.get(int(self.status[i]), "unknown"),
                   "message": self.columns["message"][i], "t": _num(self.columns["t"][i])}
                  for i in np.flatnonzero(~ok).tolist()]
        by_status = {}
        for f in failed:
            by_status[f["status_name"]] = by_status.get(f["status_name"], 0) + 1
        return {"trajectories": len(self), "succeeded": int(ok.sum()), "failed": failed,
                "failures_by_status": by_status, "statistics": stats}

    def summary_text(self, limit: int = 10) -> str:
        """The summary as a table of text."""
        s = self.summary()
        lines = [f"{s['trajectories']} trajectories, {s['succeeded']} succeeded, "
                 f"{len(s['failed'])} failed"]
        cols = ["count", "mean", "std", *(f"p{q}" for q in PERCENTILES)]
        width = max([len(k) for k in s["statistics"]] + [8])
        lines.append(f"{'':{width}}  " + "  ".join(f"{c:>12}" for c in cols))
        for name, e in s["statistics"].items():
            cells = [f"{e['count']:>12d}"] + [f"{e[c]:>12.6g}" if c in e else f"{'':>12}"
                                              for c in cols[1:]]
            lines.append(f"{name:{width}}  " + "  ".join(cells))
        for f in s["failed"][:limit]:
            lines.append(f"failed: sample {f['sample']}: status {f['status']} "
                         f"({f['status_name']}): {f['message']}")
        if len(s["failed"]) > limit:
            lines.append(f"... and {len(s['failed']) - limit} more failed runs")
        return "\n".join(lines) + "\n"

    # -- files ------------------------------------------------------------------------------
    def rows(self):
        """The table row by row (Python values)."""
        names = self.header()
        data = [self[name] for name in names]
        for i in range(len(self)):
            yield [_cell(d[i]) for d in data]

    def csv_text(self) -> str:
        """A header and one row per trajectory (floats as ``repr``, NaN as ``nan``)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.header())
        for row in self.rows():
            w.writerow(["nan" if isinstance(v, float) and math.isnan(v) else
                        repr(v) if isinstance(v, float) else v for v in row])
        return buf.getvalue()

    def to_json(self) -> dict:
        return {"columns": self.header(),
                "rows": [[None if isinstance(v, float) and not math.isfinite(v) else v
                          for v in row] for row in self.rows()],
                "summary": self.summary()}

    def json_text(self) -> str:
        return json.dumps(self.to_json(), indent=1, allow_nan=False) + "\n"

    def npz_bytes(self) -> bytes:
        """The columns as a ``.npz`` archive (``message`` as strings), with fixed
        dates inside, so the same table gives the same bytes."""
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
            for name in self.header():
                a = np.asarray(self[name])
                if name == "message":
                    a = np.array(self[name], dtype=str)
                data = io.BytesIO()
                np.lib.format.write_array(data, np.ascontiguousarray(a), allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                z.writestr(info, data.getvalue())
        return buf.getvalue()

    def write(self, path) -> None:
        """Write the table (atomically): ``.csv``, ``.json`` or ``.npz`` by the suffix."""
        from formac.numeric.files import write_atomic

        suffix = Path(path).suffix.lower()
        writers = {".csv": self.csv_text, ".json": self.json_text, ".npz": self.npz_bytes}
        if suffix not in writers:
            raise ValueError(f"`path` {str(path)!r}: the table is written as .csv, .json or "
                             ".npz")
        write_atomic(path, writers[suffix]())

    def plot(self, path, names=None, bins: int = 40) -> None:
        """Histograms of the collected quantities (successful runs) in a PNG
        (needs matplotlib)."""
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            raise ValueError("histograms need matplotlib (pip install matplotlib)") from None
        from formac.numeric.files import write_atomic

        names = list(names) if names is not None else self.quantities()
        k = max(1, len(names))
        ncol = min(3, k)
        nrow = math.ceil(k / ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(4 * ncol, 3 * nrow), squeeze=False)
        ok = self.success
        for ax, name in zip(axes.flat, names, strict=False):
            v = np.asarray(self[name], dtype=float)[ok]
            v = v[np.isfinite(v)]
            ax.hist(v, bins=bins)
            ax.set_title(name)
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        fig.suptitle(f"{int(ok.sum())} of {len(self)} trajectories")
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", metadata={"Software": None})
        plt.close(fig)
        write_atomic(path, buf.getvalue())


def _cell(v):
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating | float):
        return float(v)
    return v


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


# -- the Python form -------------------------------------------------------------------------


def sweep(model, samples: int | None = None, *, seed: int = 0, vary=None, vary_initial=None,
          collect=None, params=None, initial=None, workers: int = 1, dask=None, chunk=None,
          progress=None, **options) -> SweepResult:
    """``Model.sweep``: run ``samples`` trajectories of ``model`` over drawn values.

    Parameters
    ----------
    samples : int, optional
        The number of trajectories (default: the grids' size).
    seed : int
        What sample ``i`` draws depends only on the seed and ``i``.
    vary, vary_initial : dict
        ``{name: distribution}`` of parameters and of initial values, each
        distribution a dict as in a scene's ``[sweep.parameters]``:
        ``{"distribution": "normal", "mean": 500, "std": 10, "min": 400}``.
    collect : dict, optional
        ``{"final": [...], "max": [...], "min": [...], "drift": [...]}``
        (default every output, and the drift of the conserved ones).
    params, initial : dict, optional
        Fixed values over the model's standard ones (as for ``simulate``).
    workers, dask, chunk, progress
        As :func:`run_sweep`.
    options
        ``t_end``, ``method`` (DOP853, RK45 or RK4), ``rtol``, ``atol``,
        ``step``, ``output_step``, ``project``, ``max_drift``, ``max_cond``,
        ``schedules``.

    Returns
    -------
    SweepResult
    """
    table = {"seed": seed}
    if chunk is not None:
        table["chunk"] = chunk
    if samples is not None:
        table["samples"] = samples
    table["parameters"] = dict(vary or {})
    table["initial"] = dict(vary_initial or {})
    table["collect"] = dict(collect or {})
    c = Checker("sweep", _Nowhere())
    sw = None
    try:
        with c.guard():
            sw = _sweep_tables(c, {"sweep": table})
        c.raise_errors()
    except SceneError as e:
        raise ValueError(_python_message(e)) from None
    try:
        return run_sweep(model, sw, None, params=params, initial=initial, workers=workers,
                         dask=dask, chunk=chunk, progress=progress, **options)
    except SceneError as e:
        raise ValueError(_python_message(e)) from None


def _python_message(e: SceneError) -> str:
    return "\n".join(issue.message for issue in e.errors)
