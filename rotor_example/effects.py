"""The effects a rotor scene can switch on: a data table.

Each entry of :data:`EFFECTS` says what ``[effects.<name>]`` of a scene means
for the general layer: the effect files composed into ``rotor.formac`` by
the language (``effects/*.formac``, by mode), the scene's keys (the
:class:`~formac.numeric.scene.Field` s the general checker checks) and the
model parameters or schedules they give values to, the outside constants
of a scene *without* the effect, and the integral that is its work.

* ``external_force`` / ``external_torque``: the paper's loads F (on B
  through B*) and T (on B) are parameters of ``rotor.formac`` itself; a scene
  without them derives with the constants ``F(1..3) = 0`` / ``T(1..3) = 0``,
  so their terms vanish from the derivation.  Their keys make a schedule
  (a constant ``value``, or a table, switched on in windows ``on``).
* ``hinge_motor``: a torque TM on R about b1 (and -TM on B), ``mode =
  "constant"`` (``torque``, windows ``on``) or ``mode = "pd"`` (a PD law
  holding the rotor rate ``rate`` with gains ``kp``, ``kd``, from the
  initial hinge angle);
* ``hinge_friction`` (``c``), ``hinge_spring`` (``k``, ``q0``): viscous and
  elastic hinge torques;
* ``gravity_gradient``: the couples and tidal forces of a circular orbit of
  radius ``radius`` about a body of gravitational parameter ``mu``, orbit
  normal ``normal`` and radial direction ``radial`` at t = 0 (in N);
* ``rotor_locked``: U(4) held at 0.

The hinge effects act on u4 and cannot be switched on with ``rotor_locked``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from formac.numeric.scene import Field

__all__ = ["EFFECTS", "FOLDER", "HINGE", "LOADS", "PAPER_EFFECTS", "Effect", "canonical"]

FOLDER = Path(__file__).with_name("effects")


@dataclass(frozen=True)
class Effect:
    """One effect of a scene.

    Attributes
    ----------
    name, summary : str
        Its scene name (``[effects.<name>]``) and one line about it.
    files : dict
        Mode -> the effect files (in ``effects/``) that derive it; the mode
        ``None`` when it has no modes.
    fields : tuple of Field
        Its keys in a scene (``mode`` among them when it has modes).
    parameters : dict
        Mode -> {scene key: model parameter} for the keys that set parameters.
    schedule : str or None
        The model parameter (a family) that the keys ``value``, ``times``,
        ``values``, ``interpolation``, ``on`` (or ``torque``, ``on``) schedule.
    off : dict
        The outside constants of a scene without the effect.
    work : str or None
        The integral that is the work of its forces.
    """

    name: str
    summary: str
    files: dict = field(default_factory=dict)
    fields: tuple = ()
    parameters: dict = field(default_factory=dict)
    schedule: str | None = None
    off: dict = field(default_factory=dict)
    work: str | None = None

    def modes(self) -> tuple:
        return tuple(m for m in self.files if m is not None)


def _load(base: str) -> dict:
    return {
        "fields": (Field("value", "vector", None, size=3), Field("times", "numbers", None),
                   Field("values", "vectors", None, size=3),
                   Field("interpolation", "choice", "linear", choices=("linear", "step")),
                   Field("on", "windows", None)),
        "schedule": base,
        "off": {f"{base}({k})": 0 for k in (1, 2, 3)},
    }


EFFECTS = {e.name: e for e in (
    Effect("external_force", "force F on B through B* (b-frame components, N)",
           work="WF", **_load("F")),
    Effect("external_torque", "torque T on B (b-frame components, N m)",
           work="WT", **_load("T")),
    Effect("hinge_motor", "torque TM on R about b1, -TM on B (constant or PD law)",
           files={"constant": ("hinge_motor.formac",), "pd": ("hinge_motor_pd.formac",)},
           fields=(Field("mode", "choice", "constant", choices=("constant", "pd")),
                   Field("torque", "number", None), Field("rate", "number", None),
                   Field("kp", "number", 0.0, minimum=0.0),
                   Field("kd", "number", None, minimum=0.0), Field("on", "windows", None)),
           parameters={"constant": {}, "pd": {"rate": "RATE", "kp": "KP", "kd": "KD"}},
           schedule="TM", work="WM"),
    Effect("hinge_friction", "viscous hinge torque -c u4 on R, reaction on B",
           files={None: ("hinge_friction.formac",)},
           fields=(Field("c", "number", minimum=0.0),), parameters={None: {"c": "CH"}},
           work="WC"),
    Effect("hinge_spring", "hinge spring torque -k (q - q0) on R, reaction on B",
           files={None: ("hinge_spring.formac",)},
           fields=(Field("k", "number", minimum=0.0), Field("q0", "number", 0.0)),
           parameters={None: {"k": "KS", "q0": "Q0"}}, work="WS"),
    Effect("gravity_gradient", "gravity-gradient torques and tidal forces, circular orbit",
           files={None: ("gravity_gradient.formac",)},
           fields=(Field("radius", "number", positive=True),
                   Field("mu", "number", 3.986004418e14, positive=True),
                   Field("normal", "vector", (0.0, 0.0, 1.0), size=3),
                   Field("radial", "vector", (1.0, 0.0, 0.0), size=3)),
           parameters={None: {"radius": "RADIUS", "mu": "MU", "normal": "NRM",
                              "radial": "RAD"}},
           work="WG"),
    Effect("rotor_locked", "u4 = 0: the rotor is locked to B (a 6x6 system)",
           files={None: ("rotor_locked.formac",)}),
)}

#: The effects whose terms are in the paper's own program (with F and T).
LOADS = ("external_force", "external_torque")
#: The effect set whose program is exactly ``rotor.formac``.
PAPER_EFFECTS = frozenset(LOADS)
#: The hinge effects (they act on u4, so they are meaningless with rotor_locked).
HINGE = ("hinge_motor", "hinge_friction", "hinge_spring")


def canonical(effects) -> tuple:
    """The effect set in the table's order, checked: unknown names and the
    hinge effects together with ``rotor_locked`` raise ValueError."""
    names = set(effects)
    unknown = sorted(n for n in names if n not in EFFECTS)
    if unknown:
        raise ValueError(f"unknown effect(s) {', '.join(unknown)}; allowed: "
                         f"{', '.join(EFFECTS)}")
    if "rotor_locked" in names:
        clash = [n for n in HINGE if n in names]
        if clash:
            raise ValueError(f"{', '.join(clash)} cannot act with rotor_locked (u4 = 0: the "
                             "hinge does no work and has no equation)")
    return tuple(n for n in EFFECTS if n in names)


def derivation(effects, modes=None) -> tuple[list, dict]:
    """``(effect files, outside constants)`` that derive ``rotor.formac`` with
    ``effects`` (names) switched on; ``modes``: ``{name: mode}``."""
    files, constants = [], {}
    for name, e in EFFECTS.items():
        if name not in effects:
            constants.update(e.off)
            continue
        mode = (modes or {}).get(name, e.modes()[0] if e.modes() else None)
        files += [FOLDER / f for f in e.files.get(mode, ())]
    return files, constants
