"""TOML scenes: one simulation of any model, and a checker that reports every error.

A scene names the model script, the effect files, the parameters, the initial
state, the integrator and the outputs::

    [scene]        name, description, model (the script, relative to the scene
                   file; or a model folder), effects (effect files), t_end,
                   output_step
    [constants]    outside values of the script's PL/I variables:  N = 6
    [parameters]   MB = 500.0;  BETA = [110, 100, 90];  "BETA(1)" = 110;  or a
                   schedule:  T = {times = [0, 5], values = [[0, 0, 1], [0, 0, 0]],
                   interpolation = "step", on = [[0, 8]]}
    [initial]      U = [0, 0, 0, 1, 0, 0, 0];  "E(4)" = 1.0
    [integrator]   method, rtol, atol, step, project, max_drift
    [outputs]      quantities = ["THETA", "KE", "HABS"]

Every error reads ``FILE:LINE:COLUMN: message``, at the key or value at
fault (:mod:`formac.numeric.tomlpos`), and every error of a file is reported,
one line each, not only the first: :func:`parse_scene` checks what needs no
model (kinds, ranges, the integrator's options), :meth:`Scene.check` the
names and sizes against the derived model.

The checker is driven by data: a *schema* maps each table to its
:class:`Field` s (or to :class:`Free` for a table of model names).  A client
with its own vocabulary (the rotor's ``[bodies]`` and ``[effects.<name>]``)
hands its own schema to the same :class:`Checker` and translates the result
into a general scene.
"""

from __future__ import annotations

import math
import re
import tomllib
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from pathlib import Path

from formac.numeric.integrators import METHODS
from formac.numeric.labels import Names
from formac.numeric.schedule import Schedule
from formac.numeric.tomlpos import positions

__all__ = ["GENERAL", "INVALID", "REQUIRED", "Checker", "Field", "Free", "Issue", "Scene",
           "SceneError", "kind_of", "load_scene", "parameters_file", "parse_scene",
           "read_document", "read_text"]

REQUIRED = object()
INVALID = object()  # the value of a field that failed its check


@dataclass(frozen=True, order=True)
class Issue:
    """One error of a scene file."""

    line: int
    column: int
    message: str
    source: str = ""

    def __str__(self) -> str:
        where = f"{self.source}:{self.line}:{self.column}" if self.line else self.source
        return f"{where}: {self.message}"


class SceneError(ValueError):
    """A scene that cannot run: one line ``FILE:LINE:COLUMN: message`` per error.

    ``errors`` lists them in the file's order; ``message``, ``line`` and
    ``column`` are the first one's."""

    def __init__(self, errors) -> None:
        self.errors = sorted(errors, key=lambda e: (e.line or 0, e.column or 0))
        first = self.errors[0]
        self.message, self.source = first.message, first.source
        self.line, self.column = (first.line, first.column) if first.line else (None, None)
        super().__init__("\n".join(str(e) for e in self.errors))


class _Invalid(Exception):
    """Unwinds a failed check to the nearest :meth:`Checker.guard`."""


@dataclass(frozen=True)
class Field:
    """One key of a table: its kind, default and constraints.

    Kinds: ``number``, ``integer``, ``string``, ``bool``, ``choice``
    (``choices``), ``vector`` (``size`` numbers), ``numbers`` (one or more),
    ``vectors`` (rows of ``size`` numbers, any equal size when 0),
    ``windows`` (``[[start, end], ...]``), ``names`` (strings, of ``choices``
    when given), ``strings``, ``number_or_numbers``.
    """

    name: str
    kind: str
    default: object = REQUIRED
    size: int = 0
    choices: tuple = ()
    minimum: float | None = None
    positive: bool = False


@dataclass(frozen=True)
class Free:
    """A table whose keys are names of the model (checked against it later);
    ``kind``: ``"value"`` (a number or numbers), ``"parameter"`` (those or a
    schedule), ``"integer"``."""

    kind: str


_SCHEDULE = (Field("value", "number_or_numbers", None), Field("times", "numbers", None),
             Field("values", "vectors", None),
             Field("interpolation", "choice", "linear", choices=("linear", "step")),
             Field("on", "windows", None))

#: The general scene's tables.
GENERAL = {
    "scene": (Field("name", "string", ""), Field("description", "string", ""),
              Field("model", "string"), Field("effects", "strings", ()),
              Field("t_end", "number", None, positive=True),
              Field("output_step", "number", None, positive=True)),
    "constants": Free("integer"),
    "parameters": Free("parameter"),
    "initial": Free("value"),
    "integrator": (Field("method", "choice", "DOP853", choices=tuple(METHODS)),
                   Field("rtol", "number", 1e-10, positive=True),
                   Field("atol", "number", 1e-12, minimum=0.0),
                   Field("step", "number", None, positive=True),
                   Field("project", "bool", True),
                   Field("max_drift", "number", None, positive=True)),
    "outputs": (Field("quantities", "names", None),),
}


def kind_of(v) -> str:
    """What a TOML value is, for a message: ``"string 'big'"``, ``"an array"``."""
    if isinstance(v, bool):
        return f"boolean {str(v).lower()}"
    if isinstance(v, str):
        return f"string {v!r}"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "an array"
    return f"{type(v).__name__} {v!r}"


class Checker:
    """Checks the tables of one document, collecting every error with its place.

    :meth:`fail` records an error and abandons the check at hand (up to the
    nearest :meth:`guard`, one per field); :meth:`note` records one and goes
    on.  :meth:`raise_errors` raises them all as one :class:`SceneError`.
    """

    def __init__(self, source: str, pos) -> None:
        self.source, self.pos = source, pos
        self.issues: list[Issue] = []

    def note(self, path, message: str, key: bool = False) -> None:
        where = (self.pos.key(path) if key else self.pos.value(path)) or (1, 1)
        issue = Issue(where[0], where[1], message, self.source)
        if issue not in self.issues:
            self.issues.append(issue)

    def fail(self, path, message: str, key: bool = False):
        self.note(path, message, key)
        raise _Invalid

    @contextmanager
    def guard(self):
        """Go on after a failed check inside (its value is then INVALID)."""
        try:
            yield
        except _Invalid:
            pass

    def raise_errors(self) -> None:
        if self.issues:
            raise SceneError(self.issues)

    # -- tables ----------------------------------------------------------------------
    def document(self, doc: dict, schema: dict) -> dict:
        """Every table of ``schema`` checked (absent ones with their defaults);
        unknown tables are errors."""
        for k in doc:
            if k not in schema:
                self.note((k,), f"unknown table [{k}]; allowed: {', '.join(schema)}", key=True)
        out = {}
        for name, fields in schema.items():
            value = doc.get(name, {})
            out[name] = INVALID
            with self.guard():
                out[name] = (self.free((name,), value, fields.kind) if isinstance(fields, Free)
                             else self.table((name,), value, fields))
        return out

    def table(self, path: tuple, value, fields) -> dict:
        """The keys of one table, each checked, with defaults filled in."""
        name = ".".join(str(p) for p in path)
        if not isinstance(value, dict):
            self.fail(path, f"[{name}] must be a table, got {kind_of(value)}")
        allowed = {f.name: f for f in fields}
        for k in value:
            if k not in allowed:
                self.note((*path, k), f"unknown key `{k}` in [{name}]; allowed: "
                          f"{', '.join(allowed) or 'none'}", key=True)
        out = {}
        for f in fields:
            out[f.name] = INVALID
            with self.guard():
                if f.name in value:
                    out[f.name] = self.check((*path, f.name), value[f.name], f)
                elif f.default is REQUIRED:
                    self.fail(path, f"[{name}] needs `{f.name}` (its keys: "
                              f"{', '.join(allowed)})", key=True)
                else:
                    out[f.name] = f.default
        return out

    def free(self, path: tuple, value, kind: str) -> dict:
        """A table of model names: ``{name: value}``, each value checked."""
        name = ".".join(str(p) for p in path)
        if not isinstance(value, dict):
            self.fail(path, f"[{name}] must be a table, got {kind_of(value)}")
        out = {}
        for k, v in value.items():
            with self.guard():
                out[k] = self.free_value((*path, k), k, v, kind)
        return out

    def free_value(self, path, key: str, v, kind: str):
        if kind == "integer":
            return self.check(path, v, Field(key, "integer"))
        if kind == "parameter" and isinstance(v, dict):
            return self.schedule(path, v)
        return self.check(path, v, Field(key, "number_or_numbers"))

    def schedule(self, path, value) -> Schedule:
        s = self.table(path, value, _SCHEDULE)
        if INVALID in s.values():
            raise _Invalid
        self.schedule_keys(path, s, f"the schedule of {path[-1]}")
        try:
            return Schedule(s["value"], s["times"], s["values"], s["interpolation"], s["on"])
        except ValueError as e:
            self.fail(path, str(e), key=True)

    def schedule_keys(self, path, s: dict, what: str) -> None:
        """The rules that tie a schedule's keys together (``s`` read by
        :meth:`table`): ``value`` or ``times`` with ``values``, the times
        increasing, one value per time; ``what`` names the schedule."""
        if (s["value"] is None) == (s["times"] is None):
            self.fail(path, f"{what} needs either `value` or `times` and `values`", key=True)
        if (s["times"] is None) != (s["values"] is None):
            self.fail((*path, "times" if s["times"] is not None else "values"),
                      "`times` and `values` go together", key=True)
        if s["times"] is not None:
            ts = s["times"]
            for i in range(1, len(ts)):
                if ts[i] <= ts[i - 1]:
                    self.fail((*path, "times", i), "`times` must increase strictly")
            if len(s["values"]) != len(ts):
                self.fail((*path, "values"), f"`values` must have one entry per time "
                          f"({len(ts)}), got {len(s['values'])}")

    # -- values --------------------------------------------------------------------------
    def check(self, path, v, f: Field):
        name = path[-1]
        if f.kind in ("number", "integer"):
            return self.number(path, v, f)
        if f.kind == "string":
            if not isinstance(v, str):
                self.fail(path, f"`{name}` must be a string, got {kind_of(v)}")
            return v
        if f.kind == "bool":
            if not isinstance(v, bool):
                self.fail(path, f"`{name}` must be true or false, got {kind_of(v)}")
            return v
        if f.kind == "choice":
            if not isinstance(v, str) or v not in f.choices:
                got = repr(v) if isinstance(v, str) else kind_of(v)
                self.fail(path, f"`{name}` must be one of {', '.join(f.choices)}; got {got}")
            return v
        if f.kind == "number_or_numbers" and not isinstance(v, list):
            return self.number(path, v, f)
        if not isinstance(v, list):
            self.fail(path, f"`{name}` must be an array, got {kind_of(v)}")
        if f.kind == "vector":
            if len(v) != f.size:
                self.fail(path, f"`{name}` must have {f.size} numbers, got {len(v)}")
            return tuple(self.number((*path, i), x, f) for i, x in enumerate(v))
        if f.kind in ("numbers", "number_or_numbers"):
            if not v:
                self.fail(path, f"`{name}` must not be empty")
            return tuple(self.number((*path, i), x, f) for i, x in enumerate(v))
        if f.kind == "vectors":
            return self.vectors(path, v, f)
        if f.kind == "windows":
            return self.windows(path, v)
        if f.kind in ("names", "strings"):
            for i, x in enumerate(v):
                if not isinstance(x, str) or (f.choices and x not in f.choices):
                    got = repr(x) if isinstance(x, str) else kind_of(x)
                    allowed = f"; allowed: {', '.join(f.choices)}" if f.choices else ""
                    what = "output" if f.kind == "names" else "entry"
                    self.note((*path, i), f"unknown {what} {got} in `{name}`{allowed}"
                              if isinstance(x, str) else
                              f"an entry of `{name}` must be a string, got {got}")
            return tuple(dict.fromkeys(x for x in v if isinstance(x, str)))
        raise AssertionError(f.kind)

    def vectors(self, path, v, f: Field) -> tuple:
        rows = []
        for i, x in enumerate(v):
            if isinstance(x, list):
                size = f.size or (len(rows[0]) if rows and isinstance(rows[0], tuple) else len(x))
                rows.append(self.check((*path, i), x, Field(path[-1], "vector", size=size)))
            elif f.size:
                self.fail((*path, i), f"`{path[-1]}` entry {i + 1} must be an array of "
                          f"{f.size} numbers, got {kind_of(x)}")
            else:
                rows.append(self.number((*path, i), x, f))
        if len({type(r) for r in rows}) > 1:
            self.fail(path, f"`{path[-1]}` must hold numbers, or arrays of numbers, not both")
        return tuple(rows)

    def windows(self, path, v) -> tuple:
        out = []
        for i, w in enumerate(v):
            a, b = self.check((*path, i), w, Field(path[-1], "vector", size=2, minimum=0.0))
            if b <= a:
                self.fail((*path, i), f"a window of `{path[-1]}` must end after it starts, "
                          f"got [{a:g}, {b:g}]")
            if out and a < out[-1][1]:
                self.fail((*path, i), f"the windows of `{path[-1]}` must be in increasing "
                          "order and not overlap")
            out.append((a, b))
        return tuple(out)

    def number(self, path, v, f: Field):
        name = next(p for p in reversed(path) if isinstance(p, str))
        idx = path[len(path) - path[::-1].index(name):]
        label = f"`{name}`"
        if len(idx) == 1:
            label += f" component {idx[0] + 1}"
        elif idx:
            label += f" entry {idx[0] + 1}, component {idx[1] + 1}"
        if f.kind == "integer":
            if isinstance(v, bool) or not isinstance(v, int):
                self.fail(path, f"{label} must be an integer, got {kind_of(v)}")
            return v
        if isinstance(v, bool) or not isinstance(v, int | float):
            self.fail(path, f"{label} must be a number, got {kind_of(v)}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(path, f"{label} must be finite, got {v}")
        if f.positive and v <= 0:
            self.fail(path, f"{label} must be positive, got {v:g}")
        if f.minimum is not None and v < f.minimum:
            self.fail(path, f"{label} must be at least {f.minimum:g}, got {v:g}")
        return v


def read_document(text: str, source: str):
    """``(doc, checker)`` of a TOML text; a syntax error is a :class:`SceneError`
    at tomllib's position."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\s*\(at line (\d+), column (\d+)\)$", msg)
        line, col = (int(m[1]), int(m[2])) if m else (1, 1)
        raise SceneError([Issue(line, col, msg[: m.start()] if m else msg, source)]) from None
    return doc, Checker(source, positions(text))


def read_text(path, what: str = "the scene") -> tuple[str, str]:
    """``(text, source)`` of a TOML file; a :class:`SceneError` if it cannot be
    read or is not UTF-8."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise SceneError([Issue(0, 0, f"cannot read {what}: {e.strerror or e}",
                                str(path))]) from None
    try:
        return data.decode("utf-8"), str(path)
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise SceneError([Issue(line, 1, f"{what} is not UTF-8 text", str(path))]) from None


@dataclass
class Scene:
    """A checked scene (see the module docstring); :meth:`check` it against
    its model, then :meth:`run` it."""

    source: str
    name: str
    description: str
    model: Path
    effects: tuple
    t_end: float | None
    output_step: float | None
    constants: dict
    parameters: dict
    initial: dict
    integrator: dict
    outputs: tuple | None = None
    checker: Checker | None = field(default=None, repr=False, compare=False)

    def load_model(self, use_cache: bool = True, folder=None):
        """The scene's model: its script derived with its effects and constants
        (or the model folder it names)."""
        from formac.numeric.model import load_model

        return load_model(self.model, effects=self.effects, constants=self.constants or None,
                          use_cache=use_cache, folder=folder)

    def check(self, model) -> None:
        """The names and sizes of the scene against ``model``: a
        :class:`SceneError` with every error, each at its key."""
        c = Checker(self.source, self.checker.pos) if self.checker else Checker(self.source,
                                                                                 _Nowhere())
        params = Names(model.parameters)
        values = {}
        for key, v in self.parameters.items():
            with c.guard():
                values[key] = _named(c, ("parameters", key), key, v, params, "parameter",
                                     model.name)
        with c.guard():
            if INVALID not in values.values():
                _placed(c, "parameters", values, model.params)
        state = Names(model.coordinates + model.speeds)
        init = {}
        for key, v in self.initial.items():
            with c.guard():
                init[key] = _named(c, ("initial", key), key, v, state,
                                   "coordinate or speed", model.name)
        with c.guard():
            _placed(c, "initial", init, model.state)
        known = Names(model.outputs + model.state_labels)
        for i, q in enumerate(self.outputs or ()):
            if q != "cond" and q not in known:
                c.note(("outputs", "quantities", i), f"unknown output {q!r} in `quantities`; "
                       f"the model {model.name} has {Names(model.outputs).describe()}, "
                       f"{Names(model.integrals).describe()} (integrals) and cond")
        method = self.integrator["method"]
        if METHODS[method].quaternions and not model.quaternions:
            c.note(("integrator", "method"), f"`method` {method!r} moves quaternion blocks; the "
                   f"model {model.name} declares none")
        used = getattr(model, "constants", {}) or {}
        for k in self.constants:
            if k not in used:
                c.note(("constants", k), f"`{k}` is no PL/I variable of the script (it takes "
                       f"{', '.join(used) or 'none'})", key=True)
        c.raise_errors()

    def simulate_options(self) -> dict:
        """The keyword arguments of :meth:`formac.numeric.model.Model.simulate`."""
        values = {k: v for k, v in self.parameters.items() if not isinstance(v, Schedule)}
        schedules = {k: v for k, v in self.parameters.items() if isinstance(v, Schedule)}
        i = self.integrator
        out = {"params": values or None, "initial": dict(self.initial) or None,
               "schedules": schedules or None, "method": i["method"], "rtol": i["rtol"],
               "atol": i["atol"], "step": i["step"], "project": i["project"],
               "max_drift": i["max_drift"], "output_step": self.output_step,
               "outputs": self.outputs}
        if self.t_end is not None:
            out["t_end"] = self.t_end
        return out

    def run(self, model=None, progress=None, use_cache: bool = True, **overrides):
        """Check and simulate the scene; ``overrides`` replace ``t_end``,
        ``method``, ``rtol``, ``atol``, ``step`` (and any other option of
        ``simulate``)."""
        model = self.load_model(use_cache) if model is None else model
        self.check(model)
        options = {**self.simulate_options(), **overrides}
        if "method" in overrides and "step" not in overrides and \
                not METHODS[overrides["method"]].fixed_step:
            options["step"] = None
        return model.simulate(progress=progress, **options)

    def with_options(self, **changes) -> Scene:
        return replace(self, **changes)


class _Nowhere:
    """Positions of a scene made without a file."""

    def key(self, path):
        return None

    def value(self, path):
        return None


def _named(c: Checker, path, key, v, names: Names, what: str, model: str):
    """A value of a name of the model: the name known, its size right."""
    pos = names.positions(key)
    if pos is None:
        c.fail(path, f"unknown {what} `{key}`; the model {model} has {names.describe()}",
               key=True)
    family = names.is_family(key)
    size = len(pos) if family else None
    if isinstance(v, Schedule):
        got = v.size
    else:
        got = len(v) if isinstance(v, tuple) else None
    if got != size:
        want = f"{size} numbers (the members of {key})" if size else "one number"
        c.fail(path, f"`{key}` takes {want}, got {got or 1}")
    return v


def _placed(c: Checker, table: str, values: dict, build) -> None:
    """``build(values)`` (the model's own checks); its error placed at the key
    whose name it gives in backticks."""
    try:
        build({k: v for k, v in values.items() if not isinstance(v, Schedule)})
    except ValueError as e:
        m = re.search(r"`([^`]+)`", str(e))
        key = m[1] if m else None
        path = (table, key) if key in values else (table,)
        if key not in values and key is not None:
            base = key.split("(")[0]
            path = (table, base) if base in values else (table,)
        c.fail(path, str(e), key=path == (table,))


def parse_scene(text: str, source: str = "<scene>", base=None) -> Scene:
    """Check the scene ``text`` (all that needs no model) and return it;
    :class:`SceneError` with every error otherwise.  ``base``: the folder the
    model and effect paths are relative to (default the current one)."""
    doc, c = read_document(text, source)
    t = c.document(doc, GENERAL)
    integ = t["integrator"]
    if integ is not INVALID and INVALID not in (integ["method"], integ["step"]):
        fixed = METHODS[integ["method"]].fixed_step
        if (integ["step"] is None) == fixed:
            where = ("integrator", "step") if integ["step"] is not None else \
                ("integrator", "method")
            c.note(where, f"`step` is needed by, and only used by, the fixed-step methods "
                   f"({', '.join(k for k, v in METHODS.items() if v.fixed_step)})")
    c.raise_errors()
    s = t["scene"]
    base = Path(base) if base is not None else Path()
    return Scene(source, s["name"], s["description"], base / s["model"],
                 tuple(base / e for e in s["effects"]), s["t_end"], s["output_step"],
                 t["constants"], t["parameters"], t["initial"], integ,
                 t["outputs"]["quantities"], c)


def load_scene(path) -> Scene:
    """Read and check a scene file (paths in it are relative to its folder)."""
    text, source = read_text(path)
    return parse_scene(text, source, Path(path).parent)


class _Within:
    """The positions of a document read as the table ``name`` of a scene."""

    def __init__(self, pos, name: str) -> None:
        self.pos, self.name = pos, name

    def key(self, path):
        return self.pos.key(path[1:]) if path[1:] else (1, 1)

    def value(self, path):
        return self.pos.value(path[1:]) if path[1:] else (1, 1)


def parameters_file(path) -> Scene:
    """A file of parameter values (``formac simulate --params FILE.toml``): its
    keys are those of a scene's ``[parameters]`` table (``MB = 450``, ``BETA =
    [110, 100, 90]``, a schedule), checked like them; :meth:`Scene.check` it
    against the model."""
    text, source = read_text(path, "the parameters file")
    doc, c = read_document(text, source)
    c.pos = _Within(c.pos, "parameters")
    t = c.document({"parameters": doc}, {"parameters": GENERAL["parameters"]})
    c.raise_errors()
    integrator = {f.name: f.default for f in GENERAL["integrator"]}
    return Scene(source, "", "", Path(source), (), None, None, {}, t["parameters"], {},
                 integrator, None, c)
