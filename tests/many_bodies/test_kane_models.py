"""The generator's models against a hand-written Newton-Euler computation.

Each system's program (``rotor_example.kane``) is derived by formac into a
model folder; its numpy ``rhs`` gives ``X`` and ``Y`` at a state.  At random
states, with every parameter drawn at random, they must equal what
``newton_euler.xy`` computes by the recursive Newton-Euler method (no formac,
no program text).  Also: the explicit and the abbreviated form agree, ``-X``
is symmetric positive definite, the outputs KE and H(1..3) are the reference's
kinetic energy and angular momentum, and a torque-free run conserves K and
|H|.  The reference itself is checked against the rotor example's reference
(which the paper's Appendix B deck checks).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotor_example import kane
from rotor_example.kane import Chain, Gyrostat, Link, Rotor
from tests.many_bodies import newton_euler
from tests.many_bodies.models import derive, random_table, spec_of, spec_xy
from tests.rotor_example import newton_euler as rotor_reference

#: a gyrostat whose axes are parameters, with an oblique rotor that turns
#: (three moments and an offset of its mass centre) among balanced ones
OBLIQUE = Gyrostat(rotors=(
    Rotor(axis=(0, 0, 1), point=(1, 0, 0), mass=3, inertia=(Fraction(1, 4), Fraction(1, 8)),
          parameters=True),
    Rotor(axis=(Fraction(2, 3), Fraction(-1, 3), Fraction(2, 3)), point=(0, 1, -1), mass=4,
          inertia=(2, 3, Fraction(3, 2)), offset=(Fraction(1, 10), 0, Fraction(-1, 5)),
          reference=(Fraction(2, 3), Fraction(2, 3), Fraction(-1, 3)), parameters=True),
    Rotor(axis=(Fraction(3, 5), Fraction(4, 5), 0), point=(-1, 0, 1), mass=2,
          inertia=(Fraction(1, 2), Fraction(1, 3))),
), name="OBLIQUE")

#: a manipulator arm on a fixed base: joints of both kinds about every axis
ARM = Chain(links=(Link("revolute", (3,), length=2, mass=3, inertia=(1, 1, Fraction(1, 5))),
                   Link("universal", (2, 1), length=Fraction(3, 2), mass=2,
                        inertia=(Fraction(1, 2), Fraction(2, 5), Fraction(1, 10)),
                        center=Fraction(1, 2)),
                   Link("revolute", (1,), length=1, mass=1,
                        inertia=(Fraction(1, 12), Fraction(1, 10), Fraction(1, 50)))),
            name="ARM")

SYSTEMS = {
    "paper_rotor": kane.PAPER,
    "reaction_wheels": kane.LIBRARY["reaction_wheels"],
    "dual_spin": kane.LIBRARY["dual_spin"],
    "oblique": OBLIQUE,
    "chain2": kane.universal_chain(2),
    "chain3": kane.universal_chain(3),
    "arm": ARM,
    "boom2": kane.LIBRARY["boom2"],
    "chain2_body": kane.universal_chain(2, base="body"),
}
#: the systems whose explicit form is derived too: the explicit chains grow
#: fast (as n**4.4), and writing the code of a large expanded Y takes seconds
#: (chain3: entries of thousands of terms, which model.py accumulates in
#: several statements, as Python cannot compile one such sum); the 6-link
#: chain's explicit X and Y are checked without their code, below
EXPLICIT = ["paper_rotor", "reaction_wheels", "dual_spin", "oblique", "chain2", "arm", "boom2",
            "chain3", "chain2_body"]
SLOW = {("oblique", "explicit"), ("boom2", "explicit"), ("chain3", "explicit"),
        ("chain2_body", "explicit")}
CASES = [(name, "abbreviated", "atoms") for name in SYSTEMS]
CASES += [(name, "explicit", "atoms") for name in EXPLICIT]
CASES += [("chain2", "explicit", "sincos"), ("arm", "abbreviated", "sincos")]


def _param(name, *rest, slow=False):
    marks = [pytest.mark.slow] if slow else []
    return pytest.param(name, *rest, marks=marks, id="-".join((name, *rest)))


PARAMS = [_param(*c, slow=c[:2] in SLOW) for c in CASES]


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    cache: dict = {}

    def get(name, form, cosines="atoms"):
        key = (name, form, cosines)
        if key not in cache:
            cache[key] = derive(SYSTEMS[name], form, tmp_path_factory.mktemp(
                f"{name}-{form}-{cosines}"), cosines=cosines)
        return cache[key]
    return get


def _close(a, b, scale=None):
    scale = max(np.abs(b).max(), 1.0) if scale is None else scale
    return np.abs(np.asarray(a) - np.asarray(b)).max() <= 1e-11 * scale


@pytest.mark.slow
@pytest.mark.parametrize(("name", "form", "cosines"), PARAMS)
def test_x_and_y_are_the_newton_euler_ones_at_random_states(models, name, form, cosines):
    model = models(name, form, cosines)
    rng = np.random.default_rng(sum(map(ord, name + form + cosines)))
    for _ in range(3):
        table = model.parameters(rng)
        y = model.state(rng)
        x, yy = model.xy(y, table)
        q, u = model.split(y)
        x_ref, y_ref = newton_euler.xy(model.system, table, q, u)
        assert _close(x, x_ref), np.abs(x - x_ref).max()
        assert _close(yy, y_ref), np.abs(yy - y_ref).max()
        assert np.abs(y_ref).max() > 1e-3  # the state has something to say
        # -X is the mass matrix: symmetric positive definite
        assert np.array_equal(x, x.T) or _close(x, x.T)
        assert np.linalg.eigvalsh(-x).min() > 0
        # the outputs: the kinetic energy and the angular momentum
        out = model.outputs(y, table)
        ke, h = newton_euler.invariants(model.system, table, q, u)
        assert _close(out["KE"], ke)
        assert _close([out["H(1)"], out["H(2)"], out["H(3)"]], h)
        assert _close(out["HABS"], np.linalg.norm(h))


@pytest.mark.slow
def test_the_explicit_six_link_chain_is_the_newton_euler_one():
    """The explicit form of the scale benchmark's 6-link chain (12 speeds,
    X and Y of some 57,000 terms in the mutual direction cosines C0 and R, the
    masses grouped in G): its terms evaluated at random states and parameters
    (so also the groups' definitions) against the Newton-Euler reference."""
    system = kane.universal_chain(6)
    spec = spec_of(system)
    assert len(spec.speeds) == 12
    rng = np.random.default_rng(6)
    for _ in range(2):
        table = random_table({str(p): float(v) for p, v in spec.parameters}, rng)
        q, u = rng.uniform(-3, 3, size=12), rng.normal(size=12)
        x, y = spec_xy(spec, table, np.concatenate([q, u]))
        x_ref, y_ref = newton_euler.xy(system, table, q, u)
        assert _close(x, x_ref), np.abs(x - x_ref).max()
        assert _close(y, y_ref), np.abs(y - y_ref).max()
        assert np.abs(y_ref).max() > 1e-3


@pytest.mark.parametrize("name", [_param(n, slow=(n, "explicit") in SLOW) for n in EXPLICIT])
def test_the_explicit_and_the_abbreviated_form_agree(models, name):
    _agree(models, name)


def _agree(models, name):
    explicit, abbreviated = models(name, "explicit"), models(name, "abbreviated")
    assert explicit.labels == abbreviated.labels
    assert explicit.meta["coordinates"] == abbreviated.meta["coordinates"]
    rng = np.random.default_rng(7)
    for _ in range(3):
        table, y = explicit.parameters(rng), explicit.state(rng)
        (x1, y1), (x2, y2) = explicit.xy(y, table), abbreviated.xy(y, table)
        assert _close(x1, x2) and _close(y1, y2)


def test_the_sines_written_out_give_the_same_model(models):
    atoms, sincos = models("chain2", "explicit"), models("chain2", "explicit", "sincos")
    rng = np.random.default_rng(3)
    table, y = atoms.parameters(rng), atoms.state(rng)
    (x1, y1), (x2, y2) = atoms.xy(y, table), sincos.xy(y, table)
    assert _close(x1, x2) and _close(y1, y2)


# The torque-free runs integrate the generated model.py with scipy directly;
# once ``formac simulate`` runs a model folder they should go through it.
CONSERVED = [_param(n, "abbreviated", slow=n not in ("paper_rotor", "chain3")) for n in SYSTEMS]
CONSERVED += [_param(n, "explicit", slow=True) for n in ("chain2", "boom2", "chain2_body")]


@pytest.mark.parametrize(("name", "form"), CONSERVED)
def test_a_torque_free_run_conserves_k_and_h(models, name, form):
    model = models(name, form)
    table = model.parameters()
    assert all(table.get(f"{f}({k})", 0) == 0 for f in "FT" for k in (1, 2, 3))
    y0 = np.zeros(len(model.meta["coordinates"]) + len(model.meta["speeds"]))
    names = model.meta["coordinates"] + model.meta["speeds"]
    for label, value in model.meta["initial"].items():
        y0[names.index(label)] = value
    run = solve_ivp(model.derivative(table), (0.0, 5.0), y0, method="DOP853", rtol=1e-11,
                    atol=1e-12, dense_output=False, t_eval=np.linspace(0.0, 5.0, 11))
    assert run.success, run.message
    first = model.outputs(run.y[:, 0], table)
    conserved = model.meta["conserved"]
    body = model.meta["quaternions"] != []
    assert conserved == (["KE", "HABS"] if body else ["KE", f"H({model.system.links[0].axes[0]})"])
    assert first["KE"] > 0 and first["HABS"] > 0
    moved = np.abs(run.y[model.angles, -1] - run.y[model.angles, 0]).max()
    assert moved > 1e-2  # something turned
    scale = {"KE": first["KE"]} | dict.fromkeys(conserved[1:], first["HABS"])
    for k in range(run.y.shape[1]):
        out = model.outputs(run.y[:, k], table)
        for name in conserved:
            assert abs(out[name] - first[name]) <= 1e-8 * scale[name], (name, k, out[name])
    if not body:
        # a joint at O exerts a torque normal to its fixed axis: |H| is not kept
        last = model.outputs(run.y[:, -1], table)
        assert abs(last["HABS"] - first["HABS"]) > 1e-6 * first["HABS"]


def test_the_reference_is_the_rotor_examples_reference_for_one_rotor():
    """The Newton-Euler reference and the rotor example's (checked against
    the paper's Appendix B) give the same X and Y for the paper's rotor."""
    rng = np.random.default_rng(11)
    for _ in range(3):
        table = {"MB": rng.uniform(100, 500), "MR(1)": rng.uniform(1, 20)}
        params = {"MB": table["MB"], "MR": table["MR(1)"]}
        for name, size in (("BETA", 3), ("RHO", 3), ("B", 3), ("R", 3), ("F", 3), ("T", 3)):
            values = rng.normal(size=size) + (5 if name in ("BETA", "RHO") else 0)
            params[name] = values
            for k, v in enumerate(values, 1):
                table[f"{name}({k})" if name in ("BETA", "F", "T") else f"{name}(1,{k})"] = v
        q, u = rng.uniform(-3, 3), rng.normal(size=7)
        x, y = newton_euler.xy(kane.PAPER, table, [q], u)
        x_ref, y_ref = rotor_reference.xy_newton_euler(q, u, params)
        assert _close(x, x_ref) and _close(y, y_ref)
        ke, h = newton_euler.invariants(kane.PAPER, table, [q], u)
        assert np.isclose(ke, rotor_reference.kinetic_energy(q, u, params), rtol=1e-12)
        assert np.allclose(h, rotor_reference.central_angular_momentum(q, u, params),
                           rtol=1e-12, atol=1e-10)
