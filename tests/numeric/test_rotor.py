"""The paper's rotor through the general numeric layer.

The model folder of tests/numeric/rotor_folder.py (today's derived X, Y, K, H
with the kinematics of Eqs. 27-33 written as formac terms) simulated by
formac.numeric reproduces rotor_example's own simulation: the right-hand
side at random states (up to the new state order), K(0) = 86.4500 N-m and
H(0) = 365.7642 kg-m^2/s, and theta every 10 s over the paper's 100 s run to
1e-9 rad.  rotor_example's state is (q, u1..u7, eps1..eps4, x1..x3); the
general layout is the coordinates (Q, E(1..4), XP(1..3)), then the speeds.
"""

import numpy as np
import pytest

from rotor_example import PAPER_PARAMS

#: general state position of each rotor_example state entry
ORDER = [0, *range(8, 15), 1, 2, 3, 4, 5, 6, 7]


def test_the_right_hand_side_is_rotor_examples(rotor):
    model, legacy = rotor
    f, g = model.rhs(), legacy.rhs_function(PAPER_PARAMS)
    rng = np.random.default_rng(3)
    for _ in range(20):
        eps = rng.normal(size=4)
        old = legacy.initial_state(rng.uniform(-3, 3), rng.normal(size=7),
                                   eps / np.linalg.norm(eps), rng.normal(size=3))
        new = np.empty(15)
        new[ORDER] = old
        expected = np.empty(15)
        expected[ORDER] = g(0.0, old)
        assert np.abs(f(0.0, new) - expected).max() <= 1e-12 * np.abs(expected).max()


def test_x_and_y_are_rotor_examples(rotor):
    model, legacy = rotor
    q, u = 0.7, np.array([0.3, -0.2, 0.5, 2.0, 0.1, -0.4, 0.2])
    X, Y = model.xy({"Q": q, "U": u})
    Xo, Yo = legacy.xy(q, u, PAPER_PARAMS)
    assert np.array_equal(X, Xo) and np.array_equal(Y, Yo)


@pytest.fixture(scope="module")
def runs(rotor):
    model, legacy = rotor
    new = model.simulate(t_end=100.0, output_step=10.0)
    old = legacy.simulate(PAPER_PARAMS, t_end=100.0, t_eval=np.arange(0.0, 100.01, 10.0))
    return new, old


def test_the_paper_case_k_and_h(runs):
    new, _ = runs
    assert new.success, new.message
    assert f"{new.KE[0]:.4f}" == "86.4500" and f"{new.HABS[0]:.4f}" == "365.7642"
    assert new.drift["KE"] <= 1e-9 and new.drift["HABS"] <= 1e-9


def test_theta_every_10_s_is_todays(runs):
    new, old = runs
    assert new.t.tolist() == [10.0 * k for k in range(11)]
    assert np.abs(new.THETA - old.theta).max() <= 1e-9
    assert np.abs(new.E - old.quat).max() <= 1e-9 and np.abs(new.XP - old.x).max() <= 1e-7


def test_the_same_work_as_today(runs):
    new, old = runs
    assert new.nfev == old.nfev
