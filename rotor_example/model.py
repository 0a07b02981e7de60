"""The rotor spacecraft as a model of the general layer, with its former names.

:func:`load_model` derives ``rotor.formac`` (or reads the cache) through
:func:`formac.load_model`: the paper's program, with the loads F and T, or,
with ``scene=True``, the program of a scene's effect set (the effect files
of :mod:`rotor_example.effects` composed by the language, and the constants
``F(1..3) = 0`` / ``T(1..3) = 0`` of a scene without loads).  The result is a
:class:`RotorModel`: the general :class:`~formac.numeric.model.Model`
(``.model``) with the rotor's physics among its checks, and the names this
package had before the general layer, argument for argument:
``xy(q, u, params)``, ``invariants(q, u, params)``, ``simulate(params,
t_end, q0, u0, quat0, x0, ...)`` returning a :class:`SimulationResult`.

Everything numeric happens in the general layer: the state is the script's
(the coordinates ``Q``, ``EPS(1..4)``, ``XB(1..3)``, then ``U(1..7)``), the
kinematical equations are the script's (Eqs. 5, 27-33), ``THETA`` (Eq. 43) is
an output of the script, and so are ``KE``, ``H(1..3)`` and ``HABS``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import formac
from formac.numeric import validate
from formac.numeric.result import Result
from rotor_example import effects as fx
from rotor_example.params import PAPER_PARAMS, physics, validate_params

__all__ = ["LEGACY_OUTPUTS", "OUTPUTS", "SCRIPT", "RotorModel", "SimulationResult",
           "load_model"]

SCRIPT = Path(__file__).with_name("rotor.formac")
#: What a simulation can report beyond the state (q, u, quaternion, x are the state).
OUTPUTS = ("theta", "q", "u", "quaternion", "x", "K", "H", "work", "cond")
LEGACY_OUTPUTS = ("theta", "q", "u", "quaternion", "x", "K", "H")
#: The general outputs of each of those (the state is always there).
GENERAL = {"theta": ("THETA",), "K": ("KE",), "H": ("H", "HABS"), "cond": ("cond",)}
#: The state's families: the former names of the initial state and of the result.
STATE = {"q": "Q", "u": "U", "quaternion": "EPS", "x": "XB"}


def load_model(effects=(), use_cache: bool = True, folder: str | Path | None = None,
               script: str | None = None, verbose: bool = False, *, scene: bool = False,
               modes=None) -> RotorModel:
    """The rotor model, derived now or read from the cache.

    Parameters
    ----------
    effects : iterable of str
        With ``scene=False`` (the default) this must be empty: the model is
        the paper's program ``rotor.formac`` (with F and T).  With
        ``scene=True``: the switched-on effects (names of
        :data:`rotor_example.effects.EFFECTS`; the empty set derives without
        F and T).
    use_cache, folder
        As :func:`formac.load_model`.
    script : str, optional
        Program text instead of ``rotor.formac``.
    modes : dict, optional
        ``{effect: mode}`` (``{"hinge_motor": "pd"}``).
    """
    if scene:
        names = fx.canonical(effects)
    else:
        if tuple(effects):
            raise ValueError("`effects` need scene=True (without it the model is the paper's "
                             "program, whose effects are external_force and external_torque)")
        names = fx.canonical(fx.PAPER_EFFECTS)
    files, constants = fx.derivation(names, modes)
    source = SCRIPT if script is None else script
    model = formac.load_model(source, effects=files, constants=constants or None,
                              use_cache=use_cache, folder=folder)
    if verbose:
        print(f"model {model.folder} ({model.metadata.get('derive_seconds', 0):.3f} s)")
    return RotorModel(model, names)


class SimulationResult(Result):
    """The general :class:`~formac.numeric.result.Result` with the former
    field names, in SI units (m the number of output times):

    ``t`` : (m,), s
        The output times.
    ``q`` : (m,), rad
        The rotor's angle relative to B (about b1).
    ``u`` : (7, m)
        ``u[0:3]`` B's angular velocity (b-frame, rad/s), ``u[3]`` the rotor's
        rate relative to B (rad/s), ``u[4:7]`` the velocity of B* (b-frame, m/s).
    ``quat`` : (4, m), dimensionless
        The Euler parameters of B in N, ``quat[3]`` the scalar part.
    ``x`` : (3, m), m
        The N-coordinates of B*.
    ``theta`` : (m,), rad
        The angle between n1 and b1 (Eq. 43; the command line shows degrees).
    ``K`` : (m,), N-m
        The kinetic energy.
    ``H`` : (m,), kg-m^2/s
        ``|H|``, the central angular momentum's magnitude; ``Hvec`` (3, m) its
        b-frame components.
    ``work`` : dict
        Effect name -> its work since t = 0 (m,), N-m (with the ``work`` output).
    ``outputs`` : tuple of str
        What was asked for; outputs not asked for are empty arrays.

    and the general fields (``status``, ``message``, ``success``, ``nfev``,
    ``cond``, ``drift``, ...: :class:`~formac.numeric.result.Result`)."""

    def _field(self, label):
        return self[label] if label in self else np.zeros(0)

    def _family(self, base, n):
        value = self.family(base)
        return value if value is not None else np.zeros((n, 0))

    q = property(lambda self: self["Q"])
    u = property(lambda self: self._family("U", 7))
    quat = property(lambda self: self._family("EPS", 4))
    x = property(lambda self: self._family("XB", 3))
    theta = property(lambda self: self._field("THETA"))
    K = property(lambda self: self._field("KE"))
    H = property(lambda self: self._field("HABS"))
    Hvec = property(lambda self: self._family("H", 3) if "H(1)" in self else np.zeros((3, 0)))
    outputs = property(lambda self: self["asked"])

    @property
    def work(self) -> dict:
        return {name: self[fx.EFFECTS[name].work] for name in self["effects"]
                if fx.EFFECTS[name].work in self}


class RotorModel:
    """The rotor's general model (``.model``) and the former names (see the
    module docstring).  ``effects``: the switched-on effects."""

    def __init__(self, model, effects=()) -> None:
        self.model = model
        self.effects = tuple(effects)
        if physics not in model.checks:
            model.checks.append(physics)

    def __repr__(self) -> str:
        return f"RotorModel({self.model!r}, effects {', '.join(self.effects) or 'none'})"

    @property
    def folder(self) -> Path:
        return self.model.folder

    @property
    def summary(self) -> dict:
        import json

        return json.loads((self.folder / "summary.json").read_text(encoding="utf-8"))

    @property
    def locked(self) -> bool:
        return bool(self.model.locked)

    def outputs(self) -> dict:
        """The derived terms by label (``"X(1,1)"``, ``"RATE(Q)"``, ``"KE"``), as
        written to ``outputs.txt``."""
        out = {}
        for line in (self.folder / "outputs.txt").read_text(encoding="utf-8").splitlines():
            lhs, _, rhs = line.partition(" = ")
            out[lhs] = formac.parse(rhs)
        return out

    # -- values in the former names ------------------------------------------------------
    def values(self, params=None) -> dict:
        """A parameter dict in the paper's names, over the paper's values
        (``{"MB": 450}`` changes MB only; checked by :func:`validate_params`),
        as values of the model's parameters; F and T of a model derived
        without them must be 0."""
        p = validate_params(_over_paper(params))
        names = {label.split("(")[0] for label in self.model.parameters}
        for key in ("F", "T"):
            if key not in names and any(p[key]):
                effect = fx.LOADS[("F", "T").index(key)]
                raise ValueError(f"`{key}`: the model was derived without {effect} "
                                 f"({key} = 0); got {p[key]}")
        return {k: v for k, v in p.items() if k in names}

    def initial(self, q0=0.0, u0=(0, 0, 0, 1, 0, 0, 0), quat0=(0, 0, 0, 1),
                x0=(0, 0, 0)) -> dict:
        """The initial state in the model's names (``{"Q": .., "U": [..], ..}``)."""
        return {"Q": validate.number("q0", q0), "U": validate.numbers("u0", u0, 7).tolist(),
                "EPS": validate.numbers("quat0", quat0, 4).tolist(),
                "XB": validate.numbers("x0", x0, 3).tolist()}

    def _states(self, q, u) -> np.ndarray:
        """The general states of hinge angles ``q`` (m) and speeds ``u`` (7, m)."""
        q = np.atleast_1d(np.asarray(q, dtype=float))
        u = np.asarray(u, dtype=float).reshape(7, -1)
        y = np.zeros((len(self.model.state_labels), q.size))
        labels = self.model.state_labels
        y[labels.index("Q")] = q
        y[labels.index("EPS(4)")] = 1.0
        for k in range(7):
            y[labels.index(f"U({k + 1})")] = u[k]
        return y

    def xy(self, q, u, params=None):
        """``(X, Y)`` of ``X u' = Y`` at the hinge angle ``q`` and the speeds
        ``u`` (seven; of a locked rotor, the six free ones' rows and columns)."""
        y = self._states(q, u)[:, 0]
        X, Y = self.model.xy(y, self.values(params))
        free = list(self.model.free)
        return X[np.ix_(free, free)], Y[free]

    def invariants(self, q, u, params=None):
        """``(K, H)``: the kinetic energy and the central angular momentum's
        b-frame components (shape (3,), or (3, m) for arrays ``q``, ``u``)."""
        y = self._states(q, u)
        outs = self.model.outputs(0.0, y, self.values(params))
        K = outs["KE"]
        H = np.array([outs[f"H({k})"] for k in (1, 2, 3)])
        return (float(K[0]), H[:, 0]) if np.ndim(q) == 0 else (K, H)

    def simulate(self, params=None, t_end: float = 100.0, q0: float = 0.0,
                 u0=(0, 0, 0, 1, 0, 0, 0), quat0=(0, 0, 0, 1), x0=(0, 0, 0),
                 method: str = "DOP853", rtol: float = 1e-10, atol: float = 1e-12,
                 t_eval=None, step: float | None = None, renormalize: bool = True,
                 progress=None, *, outputs=None, **options) -> SimulationResult:
        """:meth:`formac.numeric.model.Model.simulate` in the former names.

        Parameters (SI units)
        ---------------------
        params : dict, optional
            Values in the paper's names over :data:`PAPER_PARAMS` (``{"MB":
            450}`` changes MB only): ``MB``, ``MR`` (kg), ``BETA``, ``RHO``
            (3 each, kg-m^2), ``B``, ``R`` (3 each, m), ``F`` (N), ``T`` (N-m).
        t_end : float
            The end time, s (default 100).
        q0, u0, quat0, x0
            The initial rotor angle (rad), the seven speeds (``u0[0:3]``
            rad/s, ``u0[3]`` rad/s, ``u0[4:7]`` m/s), the Euler parameters
            (4, scalar last) and B*'s position (3, m).
        method, rtol, atol, step
            The integrator (:data:`formac.numeric.integrators.METHODS`), its
            tolerances (adaptive methods) or its step in s (fixed-step ones).
        t_eval : array_like, optional
            Output times in s, increasing, within ``[0, t_end]`` (else a
            ValueError naming ``t_eval``); default every second
            (``output_step`` in ``options``).
        renormalize : bool
            Project the Euler parameters to unit norm between steps.
        progress : callable, optional
            ``progress(t)`` after every step.
        outputs : sequence of str, optional
            Of :data:`OUTPUTS` (default :data:`LEGACY_OUTPUTS`).
        options
            The general ones (``switches``, ``schedules``, ``max_drift``,
            ``output_step``, ...).

        Returns
        -------
        SimulationResult
            Its fields, units and shapes are in :class:`SimulationResult`.
        """
        values = self.values(params)
        initial = self.initial(q0, u0, quat0, x0)
        asked = LEGACY_OUTPUTS if outputs is None else tuple(outputs)
        bad = [o for o in asked if o not in OUTPUTS]
        if bad:
            raise ValueError(f"`outputs`: unknown {', '.join(bad)}; allowed: {', '.join(OUTPUTS)}")
        wanted = [g for o in asked for g in GENERAL.get(o, ())]
        if "work" in asked:
            wanted += [fx.EFFECTS[e].work for e in self.effects if fx.EFFECTS[e].work]
        switches, p = [], _over_paper(params)
        for t, change in validate.switches(options.pop("switches", ()),
                                           validate.number("t_end", t_end, positive=True)):
            p = {**p, **change}
            switches.append((t, self.values(p)))
        try:
            self.model.state(initial)
        except ValueError as e:
            raise ValueError(f"`quat0`, `u0`: {e}") from None
        res = self.model.simulate(values, initial=initial, t_end=t_end, method=method,
                                  rtol=rtol, atol=atol, step=step, t_eval=t_eval,
                                  outputs=wanted, progress=progress, project=renormalize,
                                  switches=switches, **options)
        return legacy_result(res, asked, self.effects)


def _over_paper(params) -> dict:
    """``params`` (the paper's names) over :data:`PAPER_PARAMS`."""
    if params is None:
        return dict(PAPER_PARAMS)
    if not isinstance(params, dict):
        raise ValueError(f"`params` must be a dict, got {type(params).__name__}")
    return {**PAPER_PARAMS, **params}


def legacy_result(res: Result, asked, effects) -> SimulationResult:
    """A general result as a :class:`SimulationResult` (``asked``: the former
    output names, ``effects``: the switched-on effects)."""
    out = SimulationResult(res)
    out.update(asked=tuple(asked), effects=tuple(effects))
    return out
