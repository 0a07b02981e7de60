"""Rotor scenes: the rotor's own TOML vocabulary, checked by the general checker
and translated into a general scene (:mod:`formac.numeric.scene`).

A rotor scene has these tables, every one optional; whatever is absent takes
the paper's value, and an effect that is absent is off::

    [scene]        name, description, t_end (s), output_step (s)
    [bodies]       MB, MR, BETA, RHO, B, R         (the paper's names and units)
    [initial]      q, u (7), quaternion (4, scalar last), x (3)
    [integrator]   method, rtol, atol, step (fixed-step methods), renormalize
    [effects.<name>]   enabled (default true) and the effect's keys
    [outputs]      quantities = any of theta, q, u, quaternion, x, K, H, work, cond

The effects and their keys are the data table of :mod:`rotor_example.effects`;
:data:`TABLES` are the other tables' fields.  Both are handed to the general
:class:`~formac.numeric.scene.Checker`, which reports every error of a file,
one line ``FILE:LINE:COLUMN: message`` each, naming what is allowed; the
rules that tie keys together (a load's value or table, the motor's modes, the
orbit's directions, a locked rotor's u4) and the physics of the bodies
(:func:`rotor_example.params.physics`) are checked here, at their keys.
:meth:`Scene.general` is the same scene in the general vocabulary: the
script ``rotor.formac``, the effect files and constants of the switched-on
effects, parameters and schedules by the script's names.

The paper's scene, ``scenes/paper.toml``, switches on ``external_force`` and
``external_torque`` with zero values: its model is ``rotor.formac`` itself, so
it derives exactly Appendix B.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from formac.numeric import METHODS
from formac.numeric import scene as general
from formac.numeric.scene import INVALID, Field, SceneError
from formac.numeric.schedule import Schedule
from rotor_example import effects as fx
from rotor_example.model import GENERAL as GENERAL_OUTPUTS
from rotor_example.model import OUTPUTS, SCRIPT, STATE, legacy_result, load_model
from rotor_example.params import PAPER_PARAMS, validate_params

__all__ = ["SCENES", "TABLES", "Scene", "SceneError", "load_scene", "parse_scene"]

SCENES = Path(__file__).with_name("scenes")
_FIXED = tuple(k for k, v in METHODS.items() if v.fixed_step)

#: The fields of every table but [effects] (whose fields are the effects').
TABLES = {
    "scene": (Field("name", "string", ""), Field("description", "string", ""),
              Field("t_end", "number", 100.0, positive=True),
              Field("output_step", "number", None, positive=True)),
    "bodies": (Field("MB", "number", PAPER_PARAMS["MB"], positive=True),
               Field("MR", "number", PAPER_PARAMS["MR"], minimum=0.0),
               *(Field(n, "vector", PAPER_PARAMS[n], size=3) for n in ("BETA", "RHO", "B", "R"))),
    "initial": (Field("q", "number", 0.0), Field("u", "vector", (0, 0, 0, 1, 0, 0, 0), size=7),
                Field("quaternion", "vector", (0, 0, 0, 1), size=4),
                Field("x", "vector", (0, 0, 0), size=3)),
    "integrator": (Field("method", "choice", "DOP853", choices=tuple(METHODS)),
                   Field("rtol", "number", 1e-10, positive=True),
                   Field("atol", "number", 1e-12, minimum=0.0),
                   Field("step", "number", None, positive=True),
                   Field("renormalize", "bool", True)),
    "effects": (),
    "outputs": (Field("quantities", "names", ("theta", "K", "H"), choices=OUTPUTS),),
}


@dataclass
class Scene:
    """A checked rotor scene, in the rotor's names (see the module docstring)."""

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

    @property
    def modes(self) -> dict:
        return {n: s["mode"] for n, s in self.effects.items() if "mode" in s}

    def model(self, use_cache: bool = True, folder=None):
        """The derived model of exactly this scene's effects (a RotorModel)."""
        return load_model(self.effect_names, use_cache=use_cache, folder=folder, scene=True,
                          modes=self.modes)

    def step(self) -> float:
        """The output step: the scene's, else 0.1 s (1/10000 of runs over 1000 s)."""
        return self.output_step or (0.1 if self.t_end <= 1000 else self.t_end / 10000)

    def t_eval(self) -> np.ndarray:
        from formac.numeric.validate import exact_times

        return exact_times(self.step(), self.t_end)

    def general(self) -> general.Scene:
        """The scene in the general vocabulary (``rotor.formac``'s names)."""
        files, constants = fx.derivation(self.effect_names, self.modes)
        params = {k: v for k, v in self.params.items() if k not in ("F", "T")}
        schedules = {}
        for name, s in self.effects.items():
            e = fx.EFFECTS[name]
            params.update({e.parameters[s.get("mode")][k]: s[k]
                           for k in e.parameters.get(s.get("mode"), {})})
            if name in fx.LOADS and s["value"] is not None and s["on"] is None:
                params[e.schedule] = s["value"]
            elif name in fx.LOADS:
                schedules[e.schedule] = Schedule(s["value"], s["times"], s["values"],
                                                 s["interpolation"], s["on"])
            elif e.schedule and s.get("mode") == "constant":
                schedules[e.schedule] = Schedule(s["torque"], on=s["on"])
            if s.get("mode") == "pd":
                params["QREF"] = self.initial["q"]
        outputs = [g for o in self.outputs for g in GENERAL_OUTPUTS.get(o, ())]
        if "work" in self.outputs:
            outputs += [fx.EFFECTS[n].work for n in self.effect_names if fx.EFFECTS[n].work]
        i = self.integrator
        return general.Scene(
            self.source, self.name, self.description, SCRIPT, tuple(files), self.t_end,
            self.step(), constants, {**params, **schedules},
            {STATE[k]: v for k, v in self.initial.items()},
            {"method": i["method"], "rtol": i["rtol"], "atol": i["atol"], "step": i["step"],
             "project": i["renormalize"], "max_drift": None}, tuple(outputs))

    def run(self, model=None, progress=None, use_cache: bool = True, **overrides):
        """Simulate the scene (a SimulationResult); ``overrides`` replace
        ``t_end``, ``method``, ``rtol``, ``atol``, ``step``."""
        model = self.model(use_cache) if model is None else model
        res = self.general().run(model.model, progress=progress, **overrides)
        return legacy_result(res, self.outputs, self.effect_names)

    def with_options(self, **changes) -> Scene:
        return replace(self, **changes)


# -- reading and checking ------------------------------------------------------------------
def scene_path(path) -> Path:
    """The file of a scene: ``path`` itself, else, for a name without a folder,
    the shipped ``scenes/`` file of that name, with ``.toml`` added when it has
    no suffix (``spin_up`` is ``scenes/spin_up.toml``); ``path`` when none is."""
    p = Path(path)
    if not p.is_file() and not p.parent.name:
        shipped = [SCENES / p.name] + ([SCENES / f"{p.name}.toml"] if not p.suffix else [])
        p = next((f for f in shipped if f.is_file()), p)
    return p


def load_scene(path) -> Scene:
    """Read and check a scene file (found as :func:`scene_path` finds it)."""
    p = scene_path(path)
    text, source = general.read_text(p if p.is_file() else path)
    return parse_scene(text, source)


def parse_scene(text: str, source: str = "<scene>") -> Scene:
    """Check the scene ``text`` and return it; a :class:`SceneError` with every
    error otherwise."""
    doc, c = general.read_document(text, source)
    for k in doc:
        if k not in TABLES:
            c.note((k,), f"unknown table [{k}]; allowed: {', '.join(TABLES)}", key=True)
    t = {}
    for name, fields in TABLES.items():
        t[name] = INVALID
        if name != "effects":
            with c.guard():
                t[name] = c.table((name,), doc.get(name, {}), fields)
    with c.guard():
        t["effects"] = _effects(c, doc.get("effects", {}))
    _rules(c, doc, t)
    c.raise_errors()
    s, integ = t["scene"], t["integrator"]
    return Scene(source, s["name"], s["description"], s["t_end"], s["output_step"],
                 dict(PAPER_PARAMS, **t["bodies"]), t["initial"], integ, t["effects"],
                 t["outputs"]["quantities"])


def _effects(c, table) -> dict:
    if not isinstance(table, dict):
        c.fail(("effects",), f"[effects] must be a table, got {general.kind_of(table)}")
    out = {}
    for name, value in table.items():
        path = ("effects", name)
        with c.guard():
            if name not in fx.EFFECTS:
                c.fail(path, f"unknown effect `{name}`; allowed: {', '.join(fx.EFFECTS)}",
                       key=True)
            if isinstance(value, bool):  # `rotor_locked = true`
                value = {"enabled": value}
            e = fx.EFFECTS[name]
            settings = c.table(path, value, (Field("enabled", "bool", True), *e.fields))
            if INVALID in settings.values():
                continue
            if not settings.pop("enabled"):
                continue
            _effect(c, path, name, settings, value)
            clash = [n for n in out if {n, name} & set(fx.HINGE) and
                     "rotor_locked" in {n, name}]
            if clash:
                c.fail(path, f"{name} cannot be switched on with {clash[0]} (rotor_locked "
                       "makes u4 = 0: the hinge has no equation)", key=True)
            out[name] = settings
    return out


def _effect(c, path, name, s: dict, given: dict) -> None:
    """The rules that tie an effect's keys together."""
    if name in fx.LOADS:
        c.schedule_keys(path, s, name)
    elif name == "hinge_motor":
        need = ("torque",) if s["mode"] == "constant" else ("rate", "kd")
        unused = ("rate", "kp", "kd") if s["mode"] == "constant" else ("torque", "on")
        for k in unused:
            if k in given:
                c.fail((*path, k), f"`{k}` is not used with mode = {s['mode']!r}; that mode "
                       f"takes {', '.join(need)}", key=True)
        for k in need:
            if s[k] is None:
                c.fail(path, f"hinge_motor with mode = {s['mode']!r} needs `{k}`", key=True)
    elif name == "gravity_gradient":
        vecs = {}
        for k in ("normal", "radial"):
            v = np.asarray(s[k])
            if np.linalg.norm(v) == 0:
                c.fail((*path, k), f"`{k}` must not be zero")
            vecs[k] = v / np.linalg.norm(v)
            s[k] = tuple(vecs[k].tolist())
        if abs(float(vecs["normal"] @ vecs["radial"])) > 1e-9:
            c.fail((*path, "radial"), "`radial` must be perpendicular to `normal` (it lies in "
                   "the orbit plane)")


def _rules(c, doc: dict, t: dict) -> None:
    """The checks across tables, each at its key (once its values are valid)."""
    bodies, g, integ = t["bodies"], t["initial"], t["integrator"]
    if bodies is not INVALID and INVALID not in bodies.values():
        with c.guard():
            try:
                validate_params(dict(PAPER_PARAMS, **bodies))
            except ValueError as e:
                m = re.search(r"`(\w+)`", str(e))
                c.fail(("bodies", m[1]) if m else ("bodies",), str(e))
    if g is INVALID:
        return
    if g["quaternion"] is not INVALID:
        n = math.sqrt(sum(x * x for x in g["quaternion"]))
        if abs(n - 1) > 1e-6:
            c.note(("initial", "quaternion"), f"`quaternion` must have unit norm, its norm is "
                   f"{n:.9g}")
    effects = t["effects"] if t["effects"] is not INVALID else {}
    if "rotor_locked" in effects and g["u"] is not INVALID and g["u"][3] != 0:
        where = ("initial", "u", 3) if "u" in doc.get("initial", {}) else \
            ("effects", "rotor_locked")
        c.note(where, f"with rotor_locked the initial u4 must be 0, got {g['u'][3]:g} (the "
               "paper's default is 1)")
    if integ is not INVALID and INVALID not in (integ["method"], integ["step"]):
        if (integ["step"] is None) == (integ["method"] in _FIXED):
            c.note(("integrator", "step") if integ["step"] is not None else
                   ("integrator", "method"), f'`step` is needed by, and only used by, method = '
                   f'"{_FIXED[0]}" and the other fixed-step methods ({", ".join(_FIXED[1:])})')
