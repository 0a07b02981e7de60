"""Scenes and effects against physics.

Every check is a law of mechanics computed independently of the generated
code (closed forms, the work-energy and momentum theorems, the Jacobi
integral, the rigid-body mass matrix and Euler's equations; K, H and the
partial velocities from tests/rotor_example/newton_euler.py, the direction
cosines from tests/rotor_example/kinematics.py, the orbit and the motor's
law written out here), never the code's own earlier output.  Scene-file
errors and the CLI are in test_scene_files.py.
"""

import math
import re

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson, simpson, solve_ivp

import formac
from formac.numeric.sweep import load_sweep
from rotor_example import effects as fx
from rotor_example.model import load_model
from rotor_example.params import PAPER_PARAMS
from rotor_example.scene import SCENES, load_scene, parse_scene
from tests.conftest import appendix_b_statements
from tests.rotor_example.kinematics import direction_cosines
from tests.rotor_example.newton_euler import (
    central_angular_momentum,
    kinetic_energy,
    partial_velocities,
    rotor_axes,
    velocities,
)

TERM_EFFECTS = ("external_force", "external_torque", "hinge_motor", "hinge_friction",
                "hinge_spring", "gravity_gradient")
#: The names each effect brings into the derivation (none of them is in a model without it;
#: the loads are the subscripted F(K), T(K), not the time T of the gravity gradient's orbit).
SYMBOLS = {"external_force": ("F(",), "external_torque": ("T(",), "hinge_motor": ("TM",),
           "hinge_friction": ("CH",), "hinge_spring": ("KS", "Q0"),
           "gravity_gradient": ("N2", "O"), "rotor_locked": ()}
#: Settings that switch each effect on in a scene file.
SETTINGS = {
    "external_force": "value = [1.0, -2.0, 0.5]",
    "external_torque": "value = [0.5, 1.0, -1.0]",
    "hinge_motor": "torque = 2.0",
    "hinge_friction": "c = 0.5",
    "hinge_spring": "k = 5.0\nq0 = 0.3",
    "gravity_gradient": "radius = 7.0e6",
    "rotor_locked": "",
}


_MODELS: dict = {}


def model(*effects):
    key = tuple(sorted(effects))
    if key not in _MODELS:
        _MODELS[key] = load_model(key, scene=True)
    return _MODELS[key]


def scene(effects: dict, extra: str = "") -> object:
    """A scene text switching on ``effects`` ({name: settings text})."""
    text = extra + "\n" + "".join(f"[effects.{n}]\n{s}\n" for n, s in effects.items())
    return parse_scene(text, "<test>")


def symbol_pattern(sym: str) -> re.Pattern:
    end = r"(?![A-Z0-9_])" if sym[-1].isalnum() else ""
    return re.compile(rf"(?<![A-Z0-9_]){re.escape(sym)}{end}")


def derived_text(m) -> str:
    return (m.folder / "outputs.txt").read_text()


def xy_ops(m) -> int:
    return m.summary["operations"]["rhs"]["cse"]["operations"]


def parameters(m) -> set:
    """The base names of the model's parameters (``BETA`` for ``BETA(1)``)."""
    return {label.split("(")[0] for label in m.model.parameters}


def values(m, p: dict) -> dict:
    """The entries of ``p`` that are parameters of the model ``m``."""
    return {k: v for k, v in p.items() if k in parameters(m)}


# -- what is derived ------------------------------------------------------------------------
def test_the_paper_scene_is_the_paper_program_and_derives_appendix_b():
    assert fx.derivation(fx.PAPER_EFFECTS) == ([], {})  # rotor.formac as it is
    sc = load_scene("paper.toml")
    assert sc.effect_names == ("external_force", "external_torque")
    assert sc.general().effects == () and sc.general().constants == {}
    outs = sc.model().outputs()
    for lhs, rhs in appendix_b_statements():
        assert outs[lhs] is formac.parse(rhs), lhs


@pytest.mark.slow
@pytest.mark.parametrize("effect", TERM_EFFECTS)
def test_a_scene_without_an_effect_has_none_of_its_terms(effect):
    base = model()
    others = model(*(e for e in TERM_EFFECTS if e != effect))
    on = model(effect)
    syms = SYMBOLS[effect]
    for m in (base, others):
        text = derived_text(m)
        for s in syms:
            assert not symbol_pattern(s).search(text), (effect, s)
            assert s.rstrip("(") not in parameters(m), (effect, s)
        assert effect not in m.effects
    for s in syms:  # switched on, every one of its atoms is there
        assert symbol_pattern(s).search(derived_text(on)), (effect, s)
    assert xy_ops(on) > xy_ops(base)
    # a scene that names the effect but switches it off derives the base program
    off = scene({effect: "enabled = false\n" + SETTINGS[effect]})
    assert off.effect_names == ()
    m_off = off.model()
    assert m_off.folder == base.folder
    assert xy_ops(m_off) == xy_ops(base)
    assert m_off.summary["operations"] == base.summary["operations"]


def test_each_effect_set_has_its_own_cache_entry():
    folders = {model(e).folder for e in TERM_EFFECTS}
    folders |= {model().folder, model("rotor_locked").folder}
    assert len(folders) == len(TERM_EFFECTS) + 2
    assert load_model().folder == model(*fx.PAPER_EFFECTS).folder  # the same program and set


def test_effect_terms_are_the_generalized_active_forces():
    """Y(with effect) - Y(base) = -F_r, with F_r from partial velocities."""
    rng = np.random.default_rng(3)
    p = dict(PAPER_PARAMS, B=(1.0, -2.0, 0.5), R=(0.3, 0.2, -1.5))
    base = model()
    for _ in range(4):
        q, u = rng.uniform(-3, 3), rng.normal(size=7)
        o = rng.normal(size=3)
        o /= np.linalg.norm(o)
        eps = rng.normal(size=4)
        eps /= np.linalg.norm(eps)
        # at t = 0 the orbit's radial direction is RAD: its b-frame components are o
        leaves = {"F": rng.normal(size=3), "T": rng.normal(size=3), "TM": 1.7, "CH": 0.4,
                  "KS": 3.0, "Q0": 0.2, "MU": 0.01, "RADIUS": 1.0,
                  "RAD": direction_cosines(eps) @ o}
        state = {"Q": q, "U": u, "EPS": eps}
        pw_b, pw_r, pv_b, pv_r = partial_velocities(q, p)
        axes = rotor_axes(q)
        i_r = axes @ np.diag(p["RHO"]) @ axes.T
        i_b = np.diag(p["BETA"])
        pos = np.array(p["B"]) - axes @ np.array(p["R"])
        mu = p["MB"] * p["MR"] / (p["MB"] + p["MR"])
        tidal = -0.01 * mu * (pos - 3 * (o @ pos) * o)  # on R*, and minus it on B*
        hinge = pw_r[:, 0] - pw_b[:, 0]
        expected = {
            "external_force": pv_b @ leaves["F"],
            "external_torque": pw_b @ leaves["T"],
            "hinge_motor": 1.7 * hinge,
            "hinge_friction": -0.4 * u[3] * hinge,
            "hinge_spring": -3.0 * (q - 0.2) * hinge,
            "gravity_gradient": (pw_b @ (0.03 * np.cross(o, i_b @ o))
                                 + pw_r @ (0.03 * np.cross(o, i_r @ o))
                                 + (pv_r - pv_b) @ tidal),
        }
        _, y0 = base.model.xy(state, values(base, p))
        for effect, f_r in expected.items():
            m = model(effect)
            given = values(m, {**p, **leaves})
            _, y = m.model.xy(state, given)
            assert np.abs((y - y0) + f_r).max() <= 1e-11 * max(1.0, np.abs(y0).max()), effect
            if effect in ("hinge_motor", "hinge_friction", "hinge_spring"):
                assert np.count_nonzero(y - y0) <= 1  # the u4 equation only
            f = m.model.rhs(given, integrals=[fx.EFFECTS[effect].work])
            power = f(0.0, np.r_[m.model.state(state), 0.0])[-1]  # the work's integrand
            assert power == pytest.approx(f_r @ u, rel=1e-11, abs=1e-12)


# -- rotor_locked ------------------------------------------------------------------------------
def composite(p, q):
    """Mass, mass-centre offset from B*, inertia about B* and about the mass centre."""
    axes = rotor_axes(q)
    i_r = axes @ np.diag(p["RHO"]) @ axes.T
    pos = np.array(p["B"]) - axes @ np.array(p["R"])
    m = p["MB"] + p["MR"]
    c = p["MR"] * pos / m
    i_bstar = np.diag(p["BETA"]) + i_r + p["MR"] * (pos @ pos * np.eye(3) - np.outer(pos, pos))
    i_cm = i_bstar - m * (c @ c * np.eye(3) - np.outer(c, c))
    return m, c, i_bstar, i_cm


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def test_locked_rotor_derives_the_rigid_body_mass_matrix():
    m = model("rotor_locked")
    # U(4) is locked: its row and column leave the solve, six speeds are free
    assert m.model.locked == (3,) and m.model.free == (0, 1, 2, 4, 5, 6)
    assert m.model.initial["U(4)"] == 0.0
    rng = np.random.default_rng(8)
    for _ in range(5):
        p = dict(PAPER_PARAMS, B=tuple(rng.uniform(-4, 4, 3)), R=tuple(rng.uniform(-4, 4, 3)))
        q = rng.uniform(-3, 3)
        X, Y = m.xy(q, rng.normal(size=7) * (np.arange(7) != 3), p)
        assert X.shape == (6, 6) and Y.shape == (6,)
        mass, c, i_bstar, _ = composite(p, q)
        # K = 1/2 w.I w + M v.(w x c) + 1/2 M v.v for (w, v) = (u1..u3, u5..u7)
        expected = np.block([[i_bstar, mass * skew(c)], [-mass * skew(c), mass * np.eye(3)]])
        assert np.abs(-X - expected).max() <= 1e-11 * np.abs(expected).max()


def _euler_rigid_body(inertia, w0, eps0, t, torque=None):
    """Euler's equations and Eqs. 27-30 for one rigid body (independent)."""
    inv = np.linalg.inv(inertia)

    def f(tt, y):
        w, e = y[:3], y[3:]
        m = np.zeros(3) if torque is None else torque(tt, e)
        dw = inv @ (np.cross(inertia @ w, w) + m)
        de = 0.5 * np.array([w[0] * e[3] - w[1] * e[2] + w[2] * e[1],
                             w[0] * e[2] + w[1] * e[3] - w[2] * e[0],
                             -w[0] * e[1] + w[1] * e[0] + w[2] * e[3],
                             -w[0] * e[0] - w[1] * e[1] - w[2] * e[2]])
        return np.concatenate([dw, de])

    sol = solve_ivp(f, (t[0], t[-1]), np.concatenate([w0, eps0]), method="DOP853",
                    rtol=1e-12, atol=1e-14, t_eval=t)
    return sol.y[:3]


def test_locked_rotor_is_a_torque_free_rigid_body():
    sc = scene({"rotor_locked": ""}, """
[scene]
t_end = 30.0
output_step = 0.5
[initial]
q = 0.7
u = [0.1, 0.2, 0.3, 0.0, 0.5, 0.6, 0.7]
[integrator]
rtol = 1e-12
atol = 1e-13
[outputs]
quantities = ["q", "u", "K", "H"]
""")
    r = sc.run()
    assert r.success, r.message
    assert np.all(r.q == 0.7) and np.all(r.u[3] == 0.0)
    assert np.abs(r.K / r.K[0] - 1).max() <= 1e-10
    assert np.abs(r.H / r.H[0] - 1).max() <= 1e-10
    _, _, _, i_cm = composite(sc.params, 0.7)
    w = _euler_rigid_body(i_cm, np.array([0.1, 0.2, 0.3]), np.array([0, 0, 0, 1.0]), r.t)
    assert np.abs(r.u[:3] - w).max() <= 1e-8
    assert np.abs(r.Hvec - i_cm @ r.u[:3]).max() <= 1e-9 * r.H[0]


# -- the hinge -------------------------------------------------------------------------------
def test_spin_up_under_constant_hinge_torque_is_the_closed_form():
    # R* on the hinge line through B* (b1 a principal axis of both bodies):
    # beta1 u1' = -TM, rho1 (u1 + u4)' = TM, the other speeds stay 0.
    tm, w0, s0 = 2.0, 0.05, 0.3
    sc = scene({"hinge_motor": f"torque = {tm}"}, f"""
[scene]
t_end = 10.0
output_step = 0.5
[bodies]
B = [3.0, 0.0, 0.0]
R = [-0.1, 0.0, 0.0]
[initial]
u = [{w0}, 0.0, 0.0, {s0}, 0.0, 0.0, 0.0]
[outputs]
quantities = ["q", "u", "K", "H", "work"]
""")
    r = sc.run()
    assert r.success
    b1, r1 = sc.params["BETA"][0], sc.params["RHO"][0]
    t = r.t
    assert np.abs(r.u[0] - (w0 - tm * t / b1)).max() <= 1e-10
    assert np.abs(r.u[0] + r.u[3] - (w0 + s0 + tm * t / r1)).max() <= 1e-10
    assert np.abs(r.q - (s0 * t + tm * t**2 / 2 * (1 / r1 + 1 / b1))).max() <= 1e-9
    assert np.abs(r.u[[1, 2, 4, 5, 6]]).max() <= 1e-12
    assert np.abs(r.H - ((b1 + r1) * w0 + r1 * s0)).max() <= 1e-10  # internal torque
    assert np.abs(r.K - r.K[0] - tm * r.q).max() <= 1e-9  # work TM q
    assert np.abs(r.work["hinge_motor"] - tm * r.q).max() <= 1e-9


def _h_in_n(r, p):
    return np.array([direction_cosines(r.quat[:, i]) @ central_angular_momentum(
        r.q[i], r.u[:, i], p) for i in range(len(r.t))]).T


def test_pd_motor_holds_the_rotor_rate():
    sc = load_scene("spin_up.toml")
    sc.t_end, sc.output_step, sc.outputs = 20.0, 0.5, ("u",)
    r = sc.run()
    assert r.success
    assert np.abs(r.u[3, r.t >= 5] - 1.0).max() <= 0.03


@pytest.mark.slow
def test_motor_in_the_paper_configuration_keeps_h_and_works():
    text = SCENES.joinpath("spin_up.toml").read_text()
    text = text.replace("kd = 2000.0", "kd = 200.0").replace("kp = 1000.0", "kp = 50.0")
    sc = parse_scene(text)  # softer gains: a transient that Simpson's rule resolves
    sc.t_end, sc.output_step = 20.0, 0.01
    sc.outputs = ("q", "u", "quaternion", "work")
    r = sc.run()
    assert r.success
    h = _h_in_n(r, sc.params)
    scale = sc.params["RHO"][0] * np.abs(r.u[0] + r.u[3]).max()  # the rotor's own momentum
    assert np.abs(h).max() <= 1e-9 * scale  # it starts at rest: H stays 0
    k = np.array([kinetic_energy(r.q[i], r.u[:, i], sc.params) for i in range(len(r.t))])
    s = sc.effects["hinge_motor"]  # the PD law, from the rotor angle that turns at the rate
    tm = s["kd"] * (s["rate"] - r.u[3]) + s["kp"] * (0.0 + s["rate"] * r.t - r.q)
    work = cumulative_simpson(tm * r.u[3], x=r.t, initial=0.0)
    assert k[-1] > 10.0
    assert np.abs(k - work).max() <= 1e-6 * k[-1]
    assert np.abs(r.work["hinge_motor"] - work).max() <= 1e-6 * k[-1]


def test_hinge_friction_dissipates_c_u4_squared():
    c = 0.5
    sc = load_scene("damped_rotor.toml")
    sc.t_end, sc.output_step = 20.0, 0.01
    sc.outputs = ("q", "u", "K", "H", "work")
    r = sc.run()
    assert r.success
    k = np.array([kinetic_energy(r.q[i], r.u[:, i], sc.params) for i in range(len(r.t))])
    dissipated = simpson(c * r.u[3] ** 2, x=r.t)
    assert k[0] - k[-1] > 1.0
    assert k[0] - k[-1] == pytest.approx(dissipated, rel=1e-7)
    assert r.work["hinge_friction"][-1] == pytest.approx(-dissipated, rel=1e-7)
    assert np.all(np.diff(r.K) <= 1e-9)  # never gains energy
    assert np.abs(r.H / r.H[0] - 1).max() <= 1e-9  # internal torque


def test_hinge_spring_conserves_k_plus_spring_energy():
    k_s, q0 = 5.0, 0.3
    sc = scene({"hinge_spring": f"k = {k_s}\nq0 = {q0}"}, """
[scene]
t_end = 20.0
output_step = 0.05
[outputs]
quantities = ["q", "u", "K", "H"]
""")
    r = sc.run()
    assert r.success
    k = np.array([kinetic_energy(r.q[i], r.u[:, i], sc.params) for i in range(len(r.t))])
    e = k + 0.5 * k_s * (r.q - q0) ** 2
    assert np.ptp(k) > 1.0  # the spring does store energy
    assert np.abs(e / e[0] - 1).max() <= 1e-9
    assert np.abs(r.H / r.H[0] - 1).max() <= 1e-9


# -- the loads ---------------------------------------------------------------------------------
def test_switched_force_changes_momentum_by_its_impulse_in_its_window():
    f = np.array([3.0, -2.0, 1.0])
    sc = scene({"external_force": f"value = {f.tolist()}\non = [[1.0, 2.0]]"}, """
[scene]
t_end = 3.0
output_step = 0.01
[outputs]
quantities = ["q", "u", "quaternion"]
""")
    r = sc.run()
    assert r.success
    p = sc.params
    mom = []
    for i in range(len(r.t)):
        _, _, v_b, v_r = velocities(r.q[i], r.u[:, i], p)
        mom.append(direction_cosines(r.quat[:, i]) @ (p["MB"] * v_b + p["MR"] * v_r))
    mom = np.array(mom).T  # in N (the spinning rotor gives the paper's state momentum)
    before, after = r.t <= 1.0, r.t >= 2.0
    scale = np.abs(mom).max()
    assert np.abs(mom[:, before] - mom[:, :1]).max() <= 1e-10 * scale
    assert np.abs(mom[:, after] - mom[:, after][:, :1]).max() <= 1e-10 * scale
    window = (r.t >= 1.0) & (r.t <= 2.0)
    impulse = np.array([direction_cosines(r.quat[:, i]) @ f for i in np.flatnonzero(window)]).T
    assert np.abs(mom[:, -1] - mom[:, 0] - simpson(impulse, x=r.t[window])).max() <= 1e-9 * scale


def test_tabulated_torque_does_the_work_of_its_table():
    sc = scene({"external_torque": "times = [0.0, 2.0, 4.0]\n"
                                   "values = [[0, 0, 0], [4.0, -2.0, 1.0], [0, 0, 0]]"}, """
[scene]
t_end = 5.0
output_step = 0.01
[outputs]
quantities = ["q", "u", "K", "work"]
""")
    r = sc.run()
    assert r.success
    table_t = np.array([0.0, 2.0, 4.0])
    table_v = np.array([[0, 0, 0], [4.0, -2.0, 1.0], [0, 0, 0]])
    torque = np.array([np.interp(r.t, table_t, table_v[:, j]) for j in range(3)])
    power = np.sum(torque * r.u[:3], axis=0)
    work = sum(simpson(power[m], x=r.t[m]) for m in ((r.t <= 2.0), (r.t >= 2.0) & (r.t <= 4.0)))
    assert r.K[-1] - r.K[0] == pytest.approx(work, rel=1e-7)
    assert r.work["external_torque"][-1] == pytest.approx(work, rel=1e-7)
    assert np.abs(r.K[r.t >= 4.0] / r.K[-1] - 1).max() <= 1e-9  # off after the table


# -- gravity gradient ----------------------------------------------------------------------------
def _gg_scene(extra_effects="", u="[0.01, -0.02, 0.03, 0.5, 0.0, 0.0, 0.0]", q=0.0):
    n = 0.02
    radius = 7.0e6
    return scene({}, f"""
[scene]
t_end = 60.0
output_step = 0.1
[initial]
q = {q}
u = {u}
[integrator]
rtol = 1e-12
atol = 1e-13
[effects.gravity_gradient]
radius = {radius}
mu = {n * n * radius**3}
normal = [0.0, 0.6, 0.8]
radial = [1.0, 0.0, 0.0]
{extra_effects}
[outputs]
quantities = ["q", "u", "quaternion"]
"""), n


def radial_n(sc, t):
    """The orbit's radial unit vector in N at t: it turns about the normal at the
    mean motion n = sqrt(mu / radius**3), from `radial` at t = 0."""
    g = sc.effects["gravity_gradient"]
    n = math.sqrt(g["mu"] / g["radius"] ** 3)
    normal, radial = np.array(g["normal"]), np.array(g["radial"])
    return math.cos(n * t) * radial + math.sin(n * t) * np.cross(normal, radial)


def test_gravity_gradient_conserves_the_jacobi_integral():
    sc, n = _gg_scene()
    r = sc.run()
    assert r.success
    p = sc.params
    normal = np.array([0.0, 0.6, 0.8])
    mu = p["MB"] * p["MR"] / (p["MB"] + p["MR"])
    jac, k_minus_l = [], []
    for i in range(len(r.t)):
        q, u = r.q[i], r.u[:, i]
        C = direction_cosines(r.quat[:, i])
        o = C.T @ radial_n(sc, r.t[i])  # b-frame radial direction
        axes = rotor_axes(q)
        i_r = axes @ np.diag(p["RHO"]) @ axes.T
        pos = np.array(p["B"]) - axes @ np.array(p["R"])
        v = (1.5 * n**2 * (o @ np.diag(p["BETA"]) @ o + o @ i_r @ o)
             + 0.5 * n**2 * mu * (pos @ pos - 3 * (o @ pos) ** 2))
        kl = kinetic_energy(q, u, p) - n * normal @ (C @ central_angular_momentum(q, u, p))
        k_minus_l.append(kl)
        jac.append(kl + v)
    jac, k_minus_l = np.array(jac), np.array(k_minus_l)
    assert np.ptp(k_minus_l) > 1e-3 * abs(jac[0])  # the gradient does act
    assert np.abs(jac - jac[0]).max() <= 1e-9 * abs(jac[0])


def test_gravity_gradient_on_the_locked_body_is_the_rigid_body_torque():
    sc, n = _gg_scene('[effects.rotor_locked]', u="[0.01, -0.02, 0.03, 0.0, 0.0, 0.0, 0.0]",
                      q=0.4)
    r = sc.run()
    assert r.success
    _, _, _, i_cm = composite(sc.params, 0.4)

    def torque(t, e):
        o = direction_cosines(e / np.linalg.norm(e)).T @ radial_n(sc, t)
        return 3 * n**2 * np.cross(o, i_cm @ o)

    w = _euler_rigid_body(i_cm, r.u[:3, 0], np.array([0, 0, 0, 1.0]), r.t, torque)
    free = _euler_rigid_body(i_cm, r.u[:3, 0], np.array([0, 0, 0, 1.0]), r.t)
    assert np.abs(w - free).max() > 1e-3  # the torque matters
    assert np.abs(r.u[:3] - w).max() <= 1e-8


# -- the paper's scene and the outputs ------------------------------------------------------------
@pytest.mark.slow
def test_paper_scene_reproduces_the_paper_and_plain_simulate():
    sc = load_scene("paper.toml")
    r = sc.run()
    assert r.success
    assert f"{r.K[0]:.4f}" == "86.4500" and f"{r.H[0]:.4f}" == "365.7642"
    assert np.abs(r.K / r.K[0] - 1).max() <= 1e-9 and np.abs(r.H / r.H[0] - 1).max() <= 1e-9
    plain = load_model().simulate(PAPER_PARAMS, t_end=100.0, t_eval=sc.t_eval())
    assert np.array_equal(r.t, plain.t)
    assert np.abs(r.theta - plain.theta).max() <= 1e-12
    assert math.degrees(np.abs(r.theta - plain.theta).max()) < 1e-10


def test_only_the_requested_outputs_are_computed():
    sc = scene({"hinge_friction": "c = 0.5"}, """
[scene]
t_end = 2.0
[outputs]
quantities = ["q"]
""")
    m = sc.model()
    r = sc.run(m)
    assert r.success and r.outputs == ("q",)
    assert r.K.size == r.H.size == r.theta.size == 0 and r.work == {}
    assert r.y.shape[0] == 15  # the work of the friction is not integrated
    given = values(m, {**sc.params, "CH": 0.5})
    f = m.model.rhs(given)
    y = m.model.state()
    assert f(0.0, y).shape == (15,)
    g = m.model.rhs(given, integrals=["WC"])
    assert g(0.0, np.r_[y, 0.0])[15] == pytest.approx(-0.5)  # -c u4^2 with u4 = 1


def test_shipped_scenes_are_valid():
    names = sorted(p.name for p in SCENES.glob("*.toml"))
    assert names == ["damped_rotor.toml", "dispersion.toml", "gravity_gradient.toml",
                     "paper.toml", "spin_up.toml"]
    sweeps = ["dispersion.toml"]  # general scenes with a [sweep] table (formac sweep)
    for n in sweeps:
        s = load_sweep(SCENES / n)
        s.sweep.check(s.load_model(), s.scene)
    effects = {n: load_scene(n).effect_names for n in names if n not in sweeps}
    assert effects["spin_up.toml"] == ("hinge_motor",)
    assert effects["damped_rotor.toml"] == ("hinge_friction",)
    assert effects["gravity_gradient.toml"] == ("gravity_gradient",)
