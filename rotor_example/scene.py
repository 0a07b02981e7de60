"""Scene files: a TOML description of one simulation and the effects it needs.

A scene (read with the standard library's :mod:`tomllib`) has these tables,
every one optional; whatever is absent takes the paper's value, and an
effect that is absent is off::

    [scene]        name, description, t_end (s), output_step (s)
    [bodies]       MB, MR, BETA, RHO, B, R         (the paper's names and units)
    [initial]      q, u (7), quaternion (4, scalar last), x (3)
    [integrator]   method, rtol, atol, step (RK4 only), renormalize
    [effects.<name>]   enabled (default true) and the effect's parameters
    [outputs]      quantities = any of theta, q, u, quaternion, x, K, H, work, cond

The effects (:data:`FIELDS` lists every parameter, with its default):

* ``external_force`` / ``external_torque``: the paper's F (on B through B*) and
  T (on B), b-frame components; ``value = [..]`` (constant) or ``times`` and
  ``values`` (a table, ``interpolation = "linear"`` or ``"step"``), and
  optionally ``on = [[t0, t1], ...]``, the windows in which the load acts;
* ``hinge_motor``: ``mode = "constant"`` with ``torque`` (and ``on``), or
  ``mode = "pd"`` holding the rotor rate ``rate`` with gains ``kp``, ``kd``;
* ``hinge_friction``: ``c`` (N m s); ``hinge_spring``: ``k`` (N m), ``q0``;
* ``gravity_gradient``: ``radius`` (m), ``mu`` (m^3/s^2), the orbit ``normal``
  and the ``radial`` direction at t = 0, in N;
* ``rotor_locked``: no parameters (the initial u4 must be 0).

Only the switched-on effects are derived (:meth:`Scene.model`), generated and
evaluated (:meth:`Scene.run`).  The paper's scene, ``scenes/paper.toml``,
switches on ``external_force`` and ``external_torque`` with zero values: its
program is ``rotor.formac`` itself, so it derives exactly Appendix B.

Errors (:class:`SceneError`, a ValueError) read ``FILE:LINE:COLUMN: message``:
syntax errors with tomllib's position, value errors with the position of the
offending key or value (:mod:`rotor_example.tomlpos`), and each names the
allowed keys or values.  :func:`load_scene` checks the whole scene before
anything runs.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rotor_example import effects as fx
from rotor_example.drivers import PD, Drivers, Orbit, Schedule
from rotor_example.integrate import METHODS
from rotor_example.model import OUTPUTS
from rotor_example.params import PAPER_PARAMS, validate_params
from rotor_example.tomlpos import positions

__all__ = ["FIELDS", "SCENES", "Scene", "SceneError", "load_scene", "parse_scene"]

SCENES = Path(__file__).with_name("scenes")
REQUIRED = object()


class SceneError(ValueError):
    """A scene that cannot run: ``FILE:LINE:COLUMN: message``."""

    def __init__(self, message: str, source: str, where=None) -> None:
        self.message, self.source = message, source
        self.line, self.column = where if where else (None, None)
        loc = f"{source}:{self.line}:{self.column}" if where else source
        super().__init__(f"{loc}: {message}")


@dataclass(frozen=True)
class Field:
    """One key of a table: its kind, default and constraints."""

    name: str
    kind: str  # number, string, bool, choice, vector, numbers, vectors, windows, names
    default: object = REQUIRED
    size: int = 0
    choices: tuple = ()
    minimum: float | None = None
    positive: bool = False


_LOAD = (Field("value", "vector", None, size=3), Field("times", "numbers", None),
         Field("values", "vectors", None), Field("interpolation", "choice", "linear",
                                                   choices=("linear", "step")),
         Field("on", "windows", None))
#: The keys of each table, and of each effect.
FIELDS = {
    "scene": (Field("name", "string", ""), Field("description", "string", ""),
              Field("t_end", "number", 100.0, positive=True),
              Field("output_step", "number", None, positive=True)),
    "bodies": (Field("MB", "number", PAPER_PARAMS["MB"], positive=True),
               Field("MR", "number", PAPER_PARAMS["MR"], minimum=0.0),
               *(Field(n, "vector", PAPER_PARAMS[n], size=3) for n in ("BETA", "RHO", "B", "R"))),
    "initial": (Field("q", "number", 0.0), Field("u", "vector", (0, 0, 0, 1, 0, 0, 0), size=7),
                Field("quaternion", "vector", (0, 0, 0, 1), size=4),
                Field("x", "vector", (0, 0, 0), size=3)),
    "integrator": (Field("method", "choice", "DOP853", choices=METHODS),
                   Field("rtol", "number", 1e-10, positive=True),
                   Field("atol", "number", 1e-12, minimum=0.0),
                   Field("step", "number", None, positive=True),
                   Field("renormalize", "bool", True)),
    "outputs": (Field("quantities", "names", ("theta", "K", "H"), choices=OUTPUTS),),
    "effects": (),
    "external_force": _LOAD,
    "external_torque": _LOAD,
    "hinge_motor": (Field("mode", "choice", "constant", choices=("constant", "pd")),
                    Field("torque", "number", None), Field("rate", "number", None),
                    Field("kp", "number", 0.0, minimum=0.0), Field("kd", "number", None,
                                                                   minimum=0.0),
                    Field("on", "windows", None)),
    "hinge_friction": (Field("c", "number", minimum=0.0),),
    "hinge_spring": (Field("k", "number", minimum=0.0), Field("q0", "number", 0.0)),
    "gravity_gradient": (Field("radius", "number", positive=True),
                         Field("mu", "number", 3.986004418e14, positive=True),
                         Field("normal", "vector", (0.0, 0.0, 1.0), size=3),
                         Field("radial", "vector", (1.0, 0.0, 0.0), size=3)),
    "rotor_locked": (),
}
TABLES = ("scene", "bodies", "initial", "integrator", "effects", "outputs")


@dataclass
class Scene:
    """A checked scene: everything :meth:`run` needs."""

    source: str
    name: str
    description: str
    t_end: float
    output_step: float | None
    params: dict
    initial: dict
    integrator: dict
    effects: dict = field(default_factory=dict)  # name -> settings, switched-on ones only
    outputs: tuple = ("theta", "K", "H")

    @property
    def effect_names(self) -> tuple:
        return fx.canonical(self.effects)

    def drivers(self) -> Drivers:
        """The run-time values of the effects' atoms."""
        d = Drivers()
        for name, s in self.effects.items():
            if name in ("external_force", "external_torque"):
                d.schedules["F" if name == "external_force" else "T"] = Schedule(
                    s["value"], s["times"], s["values"], s["interpolation"], s["on"])
            elif name == "hinge_motor" and s["mode"] == "constant":
                d.schedules["TM"] = Schedule(s["torque"], on=s["on"])
            elif name == "hinge_motor":
                d.laws["TM"] = PD(s["rate"], s["kp"], s["kd"], self.initial["q"])
            elif name == "hinge_friction":
                d.fixed["CH"] = s["c"]
            elif name == "hinge_spring":
                d.fixed.update(KS=s["k"], Q0=s["q0"])
            elif name == "gravity_gradient":
                d.orbit = Orbit(s["mu"], s["radius"], tuple(s["normal"]), tuple(s["radial"]))
        return d

    def model(self, use_cache: bool = True, folder=None):
        """The derived model of exactly this scene's effects."""
        from rotor_example.model import load_model

        return load_model(self.effect_names, use_cache=use_cache, folder=folder, scene=True)

    def t_eval(self) -> np.ndarray:
        dt = self.output_step or (0.1 if self.t_end <= 1000 else self.t_end / 10000)
        return np.linspace(0.0, self.t_end, max(2, round(self.t_end / dt) + 1))

    def run(self, model=None, progress=None, use_cache: bool = True, **overrides):
        """Simulate the scene; ``overrides`` replace ``t_end``, ``method``,
        ``rtol``, ``atol``, ``step``."""
        sc = self
        if overrides:
            integ = {**self.integrator, **{k: v for k, v in overrides.items() if k != "t_end"}}
            sc = replace(self, integrator=integ, t_end=overrides.get("t_end", self.t_end))
        model = sc.model(use_cache) if model is None else model
        i, g = sc.integrator, sc.initial
        return model.simulate(sc.params, t_end=sc.t_end, q0=g["q"], u0=g["u"],
                              quat0=g["quaternion"], x0=g["x"], method=i["method"],
                              rtol=i["rtol"], atol=i["atol"], t_eval=sc.t_eval(),
                              step=i["step"], renormalize=i["renormalize"], progress=progress,
                              drivers=sc.drivers(), outputs=sc.outputs)


# -- reading and checking ------------------------------------------------------------------
def load_scene(path) -> Scene:
    """Read and check a scene file (a name without a folder is also looked up in
    the shipped ``scenes/``)."""
    p = Path(path)
    if not p.is_file() and not p.parent.name and (SCENES / p.name).is_file():
        p = SCENES / p.name
    try:
        data = p.read_bytes()
    except OSError as e:
        raise SceneError(f"cannot read the scene: {e.strerror or e}", str(path)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise SceneError("the scene is not UTF-8 text", str(path), (line, 1)) from None
    return parse_scene(text, str(path))


def parse_scene(text: str, source: str = "<scene>") -> Scene:
    """Check the scene ``text`` and return it; :class:`SceneError` otherwise."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\s*\(at line (\d+), column (\d+)\)$", msg)
        if m:
            raise SceneError(msg[: m.start()], source, (int(m[1]), int(m[2]))) from None
        raise SceneError(msg, source, (1, 1)) from None
    return _Checker(source, positions(text)).scene(doc)


class _Checker:
    def __init__(self, source: str, pos) -> None:
        self.source, self.pos = source, pos

    def fail(self, path, message, key: bool = False):
        where = self.pos.key(path) if key else self.pos.value(path)
        raise SceneError(message, self.source, where or (1, 1))

    def table(self, path: tuple, value, fields) -> dict:
        """The keys of one table, checked and with defaults filled in."""
        name = ".".join(path)
        if not isinstance(value, dict):
            self.fail(path, f"[{name}] must be a table, got {_kind(value)}")
        allowed = {f.name: f for f in fields}
        for k in value:
            if k not in allowed:
                self.fail((*path, k), f"unknown key `{k}` in [{name}]; allowed: "
                          f"{', '.join(allowed) or 'none'}", key=True)
        out = {}
        for f in fields:
            if f.name in value:
                out[f.name] = self.check((*path, f.name), value[f.name], f)
            elif f.default is REQUIRED:
                self.fail(path, f"[{name}] needs `{f.name}` (its keys: {', '.join(allowed)})",
                          key=True)
            else:
                out[f.name] = f.default
        return out

    def check(self, path, v, f: Field):
        name = path[-1]
        if f.kind == "number":
            return self.number(path, v, f)
        if f.kind == "string":
            if not isinstance(v, str):
                self.fail(path, f"`{name}` must be a string, got {_kind(v)}")
            return v
        if f.kind == "bool":
            if not isinstance(v, bool):
                self.fail(path, f"`{name}` must be true or false, got {_kind(v)}")
            return v
        if f.kind == "choice":
            if not isinstance(v, str) or v not in f.choices:
                got = repr(v) if isinstance(v, str) else _kind(v)
                self.fail(path, f"`{name}` must be one of {', '.join(f.choices)}; got {got}")
            return v
        if not isinstance(v, list):
            self.fail(path, f"`{name}` must be an array, got {_kind(v)}")
        if f.kind == "vector":
            if len(v) != f.size:
                self.fail(path, f"`{name}` must have {f.size} numbers, got {len(v)}")
            return tuple(self.number((*path, i), x, f) for i, x in enumerate(v))
        if f.kind == "numbers":
            if not v:
                self.fail(path, f"`{name}` must not be empty")
            return tuple(self.number((*path, i), x, f) for i, x in enumerate(v))
        if f.kind == "vectors":
            inner = Field(name, "vector", size=3)
            return tuple(self.check((*path, i), x, inner) for i, x in enumerate(v))
        if f.kind == "windows":
            out = []
            for i, w in enumerate(v):
                a, b = self.check((*path, i), w, Field(name, "vector", size=2, minimum=0.0))
                if b <= a:
                    self.fail((*path, i), f"a window of `{name}` must end after it starts, "
                              f"got [{a}, {b}]")
                if out and a < out[-1][1]:
                    self.fail((*path, i), f"the windows of `{name}` must be in increasing "
                              "order and not overlap")
                out.append((a, b))
            return tuple(out)
        if f.kind == "names":
            for i, x in enumerate(v):
                if not isinstance(x, str) or x not in f.choices:
                    got = repr(x) if isinstance(x, str) else _kind(x)
                    self.fail((*path, i), f"unknown output {got} in `{name}`; allowed: "
                              f"{', '.join(f.choices)}")
            return tuple(dict.fromkeys(v))
        raise AssertionError(f.kind)

    def number(self, path, v, f: Field) -> float:
        name = next(p for p in reversed(path) if isinstance(p, str))
        idx = path[len(path) - path[::-1].index(name):]
        label = f"`{name}`"
        if len(idx) == 1:
            label += f" component {idx[0] + 1}"
        elif idx:
            label += f" entry {idx[0] + 1}, component {idx[1] + 1}"
        if isinstance(v, bool) or not isinstance(v, int | float):
            self.fail(path, f"{label} must be a number, got {_kind(v)}")
        v = float(v)
        if not math.isfinite(v):
            self.fail(path, f"{label} must be finite, got {v}")
        if f.positive and v <= 0:
            self.fail(path, f"{label} must be positive, got {v:g}")
        if f.minimum is not None and v < f.minimum:
            self.fail(path, f"{label} must be at least {f.minimum:g}, got {v:g}")
        return v

    # -- the scene --------------------------------------------------------------------------
    def scene(self, doc: dict) -> Scene:
        for k, _v in doc.items():
            if k not in TABLES:
                self.fail((k,), f"unknown table [{k}]; allowed: {', '.join(TABLES)}", key=True)
        t = {name: self.table((name,), doc.get(name, {}), FIELDS[name]) for name in TABLES
             if name != "effects"}
        params = dict(PAPER_PARAMS, **t["bodies"])
        try:
            validate_params(params)
        except ValueError as e:
            m = re.search(r"`(\w+)`", str(e))
            self.fail(("bodies", m[1]) if m else ("bodies",), str(e))
        effects = self.effects(doc.get("effects", {}))
        g = t["initial"]
        n = math.sqrt(sum(x * x for x in g["quaternion"]))
        if abs(n - 1) > 1e-6:
            self.fail(("initial", "quaternion"), f"`quaternion` must have unit norm, its norm is "
                      f"{n:.9g}")
        if "rotor_locked" in effects and g["u"][3] != 0:
            where = ("initial", "u", 3) if "u" in doc.get("initial", {}) else \
                ("effects", "rotor_locked")
            self.fail(where, f"with rotor_locked the initial u4 must be 0, got {g['u'][3]:g} "
                      "(the paper's default is 1)")
        integ = t["integrator"]
        if (integ["step"] is None) == (integ["method"] == "RK4"):
            self.fail(("integrator", "step") if integ["step"] is not None else
                      ("integrator", "method"), "`step` is needed by, and only used by, "
                      "method = \"RK4\"")
        if integ["renormalize"] and integ["method"] == "LSODA":
            self.fail(("integrator", "renormalize"), "renormalize = true is not supported by "
                      "LSODA (set it to false)")
        s = t["scene"]
        return Scene(self.source, s["name"], s["description"], s["t_end"], s["output_step"],
                     params, g, integ, effects, t["outputs"]["quantities"])

    def effects(self, table) -> dict:
        if not isinstance(table, dict):
            self.fail(("effects",), f"[effects] must be a table, got {_kind(table)}")
        out = {}
        for name, value in table.items():
            path = ("effects", name)
            if name not in fx.EFFECTS:
                self.fail(path, f"unknown effect `{name}`; allowed: {', '.join(fx.EFFECTS)}",
                          key=True)
            if isinstance(value, bool):  # `rotor_locked = true`
                value = {"enabled": value}
            settings = self.table(path, value, (Field("enabled", "bool", True),
                                                *FIELDS[name]))
            if not settings.pop("enabled"):
                continue
            self.effect(path, name, settings, value)
            clash = [n for n in out if {n, name} & set(fx.HINGE) and
                     "rotor_locked" in {n, name}]
            if clash:
                self.fail(path, f"{name} cannot be switched on with {clash[0]} (rotor_locked "
                          "makes u4 = 0: the hinge has no equation)", key=True)
            out[name] = settings
        return out

    def effect(self, path, name, s: dict, given: dict) -> None:
        """The rules that tie an effect's keys together."""
        if name in ("external_force", "external_torque"):
            if (s["value"] is None) == (s["times"] is None):
                self.fail(path, f"{name} needs either `value` or `times` and `values`",
                          key=True)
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
        elif name == "hinge_motor":
            need = ("torque",) if s["mode"] == "constant" else ("rate", "kd")
            unused = ("rate", "kp", "kd") if s["mode"] == "constant" else ("torque", "on")
            for k in unused:
                if k in given:
                    self.fail((*path, k), f"`{k}` is not used with mode = {s['mode']!r}; "
                              f"that mode takes {', '.join(need)}", key=True)
            for k in need:
                if s[k] is None:
                    self.fail(path, f"hinge_motor with mode = {s['mode']!r} needs `{k}`",
                              key=True)
        elif name == "gravity_gradient":
            vecs = {}
            for k in ("normal", "radial"):
                v = np.asarray(s[k])
                if np.linalg.norm(v) == 0:
                    self.fail((*path, k), f"`{k}` must not be zero")
                vecs[k] = v / np.linalg.norm(v)
                s[k] = tuple(vecs[k].tolist())
            if abs(float(vecs["normal"] @ vecs["radial"])) > 1e-9:
                self.fail((*path, "radial"), "`radial` must be perpendicular to `normal` (it "
                          "lies in the orbit plane)")


def _kind(v) -> str:
    if isinstance(v, bool):
        return f"boolean {str(v).lower()}"
    if isinstance(v, str):
        return f"string {v!r}"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "an array"
    return f"{type(v).__name__} {v!r}"
