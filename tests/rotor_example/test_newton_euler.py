"""Self-checks of the numeric Newton-Euler/Kane reference (no formac code).

The reference ``newton_euler.xy_newton_euler`` is compared with the FORTRAN
statements of Appendix B (``appendix_b.f``, evaluated numerically by Python's
``eval``), checked for the symmetry of ``X``, for the paper's reported
kinetic energy and central angular momentum, and for the conservation laws
that ``F = T = 0`` implies (which exercise all seven rows of ``Y``, whereas the
paper only prints ``Y(2)``).
"""

import re

import numpy as np
import pytest

from tests.conftest import paper_file
from tests.rotor_example.newton_euler import (
    central_angular_momentum,
    kinetic_energy,
    velocities,
    xy_newton_euler,
)

PAPER_PARAMS = {
    "MB": 500.0,
    "MR": 10.0,
    "BETA": (110.0, 100.0, 90.0),
    "RHO": (50.0, 45.0, 10.0),
    "B": (3.0, 4.0, 5.0),
    "R": (-0.1, -0.2, -3.5),
    "F": (0.0, 0.0, 0.0),
    "T": (0.0, 0.0, 0.0),
}
PAPER_U0 = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


_STATEMENT = re.compile(r"^\s+([XY])\((\d)(?:,(\d))?\)\s*=\s*(.+)$")


def _read_appendix_b():
    """Return ``{('X', i, j) or ('Y', i, None): expression}`` from appendix_b.f."""
    statements = {}
    for line in paper_file("appendix_b.f").read_text().splitlines():
        if not line.strip() or line[0] in "Cc*":
            continue
        match = _STATEMENT.match(line)
        assert match, f"unparsed FORTRAN line: {line!r}"
        name, i, j, expr = match.groups()
        statements[(name, int(i), int(j) if j else None)] = expr
    return statements


class _Fortran1Based:
    """A FORTRAN array: ``A(i)`` returns the 1-based element ``i``."""

    def __init__(self, values):
        self.values = [float(v) for v in values]

    def __call__(self, i):
        return self.values[i - 1]


def _namespace(q, u, params):
    ns = {key: _Fortran1Based(params[key]) for key in ("BETA", "RHO", "B", "R", "F", "T")}
    ns.update(U=_Fortran1Based(u), MB=params["MB"], MR=params["MR"], CQ=np.cos(q), SQ=np.sin(q))
    return ns


def _appendix_xy2(q, u, params):
    statements = _read_appendix_b()
    ns = _namespace(q, u, params)
    x = np.empty((7, 7))
    for i in range(1, 8):
        for j in range(1, 8):
            x[i - 1, j - 1] = eval(statements[("X", i, j)], {"__builtins__": {}}, ns)
    y2 = eval(statements[("Y", 2, None)], {"__builtins__": {}}, ns)
    return x, y2


def _random_params(rng, loads=False):
    params = {
        "MB": rng.uniform(10.0, 1000.0),
        "MR": rng.uniform(1.0, 100.0),
        "BETA": rng.uniform(10.0, 200.0, 3),
        "RHO": rng.uniform(1.0, 100.0, 3),
        "B": rng.uniform(-6.0, 6.0, 3),
        "R": rng.uniform(-4.0, 4.0, 3),
        "F": np.zeros(3),
        "T": np.zeros(3),
    }
    if loads:
        params["F"] = rng.uniform(-50.0, 50.0, 3)
        params["T"] = rng.uniform(-50.0, 50.0, 3)
    return params


def _rel_err(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))


def test_appendix_b_has_all_statements():
    statements = _read_appendix_b()
    assert len(statements) == 50
    assert ("Y", 2, None) in statements


@pytest.mark.parametrize("seed", range(20))
def test_x_matches_appendix_b(seed):
    rng = np.random.default_rng(seed)
    params = _random_params(rng)
    q = rng.uniform(-np.pi, np.pi)
    u = rng.uniform(-2.0, 2.0, 7)
    x_ne, _ = xy_newton_euler(q, u, params)
    x_paper, _ = _appendix_xy2(q, u, params)
    assert _rel_err(x_ne, x_paper) < 1e-12


@pytest.mark.parametrize("loads", [False, True])
@pytest.mark.parametrize("seed", range(20))
def test_y2_matches_appendix_b(seed, loads):
    rng = np.random.default_rng(100 + seed)
    params = _random_params(rng, loads=loads)
    q = rng.uniform(-np.pi, np.pi)
    u = rng.uniform(-2.0, 2.0, 7)
    _, y_ne = xy_newton_euler(q, u, params)
    _, y2_paper = _appendix_xy2(q, u, params)
    assert abs(y_ne[1] - y2_paper) <= 1e-12 * max(1.0, abs(y2_paper))


def test_y2_load_term_is_minus_t2():
    rng = np.random.default_rng(7)
    params = _random_params(rng)
    q, u = 0.4, rng.uniform(-1.0, 1.0, 7)
    loaded = dict(params, T=np.array([0.0, 3.0, 0.0]), F=np.array([1.0, 2.0, 3.0]))
    _, y_free = xy_newton_euler(q, u, params)
    _, y_loaded = xy_newton_euler(q, u, loaded)
    assert y_loaded[1] - y_free[1] == pytest.approx(-3.0, abs=1e-12)


@pytest.mark.parametrize("seed", range(10))
def test_x_is_symmetric_and_negative_definite(seed):
    rng = np.random.default_rng(200 + seed)
    x, _ = xy_newton_euler(rng.uniform(-np.pi, np.pi), rng.uniform(-2, 2, 7), _random_params(rng))
    np.testing.assert_allclose(x, x.T, rtol=0, atol=1e-12 * np.max(np.abs(x)))
    assert np.all(np.linalg.eigvalsh(x) < 0)


def test_paper_initial_energy_and_momentum():
    k = kinetic_energy(0.0, PAPER_U0, PAPER_PARAMS)
    h = np.linalg.norm(central_angular_momentum(0.0, PAPER_U0, PAPER_PARAMS))
    assert round(k, 4) == 86.4500
    assert round(h, 4) == 365.7642


def _rates(q, u, params):
    x, y = xy_newton_euler(q, u, params)
    return u[3], np.linalg.solve(x, y)


@pytest.mark.parametrize("seed", range(5))
def test_energy_and_central_momentum_are_conserved(seed):
    """With F = T = 0: dK/dt = 0, and H and the linear momentum are constant in N."""
    rng = np.random.default_rng(300 + seed)
    params = _random_params(rng)
    q, u = rng.uniform(-np.pi, np.pi), rng.uniform(-1.0, 1.0, 7)
    qdot, udot = _rates(q, u, params)
    h = 1e-6
    dk = (
        kinetic_energy(q + h * qdot, u + h * udot, params)
        - kinetic_energy(q - h * qdot, u - h * udot, params)
    ) / (2 * h)
    assert abs(dk) < 1e-6 * max(1.0, kinetic_energy(q, u, params))
    # Transport theorem: N dH/dt = B dH/dt + w_B x H = 0 (b components).
    hb = central_angular_momentum(q, u, params)
    dhb = (
        central_angular_momentum(q + h * qdot, u + h * udot, params)
        - central_angular_momentum(q - h * qdot, u - h * udot, params)
    ) / (2 * h)
    np.testing.assert_allclose(dhb + np.cross(u[:3], hb), 0.0, atol=1e-6 * np.linalg.norm(hb))
    # Linear momentum L = MB v_B* + MR v_R* is constant in N too.
    lin = [
        params["MB"] * np.asarray(v[2]) + params["MR"] * np.asarray(v[3])
        for v in (
            velocities(q + h * qdot, u + h * udot, params),
            velocities(q, u, params),
            velocities(q - h * qdot, u - h * udot, params),
        )
    ]
    dlin = (lin[0] - lin[2]) / (2 * h)
    np.testing.assert_allclose(
        dlin + np.cross(u[:3], lin[1]), 0.0, atol=1e-6 * np.linalg.norm(lin[1])
    )


def test_loads_do_work_at_the_expected_rate():
    """dK/dt equals the power F . v_B* + T . w_B of the applied loads."""
    rng = np.random.default_rng(9)
    params = _random_params(rng, loads=True)
    q, u = 0.7, rng.uniform(-1.0, 1.0, 7)
    qdot, udot = _rates(q, u, params)
    h = 1e-6
    dk = (
        kinetic_energy(q + h * qdot, u + h * udot, params)
        - kinetic_energy(q - h * qdot, u - h * udot, params)
    ) / (2 * h)
    power = params["F"] @ u[4:7] + params["T"] @ u[0:3]
    assert dk == pytest.approx(power, rel=1e-6, abs=1e-6)
