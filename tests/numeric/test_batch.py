"""The batched integrators and the batched simulation.

* closed forms: the oscillator ``q = cos(w t)``, ``w = sqrt(K / M)`` for a
  batch of (M, K), with DOP853, RK45 and RK4;
* per-trajectory step control: every column takes the steps of the
  one-at-a-time ``Model.simulate`` of its sample, with the same integrals
  carried, up to rounding (SciPy's sums are BLAS dot products with fused
  multiply-adds, the batch's are written out, so a step at the edge of
  acceptance can go the other way): the right-hand sides counted agree to
  1 %, most exactly, and the samples to the tolerance;
* a trajectory's result does not depend on its companions: the same column
  in batches of other sizes and contents is bit-identical, also when a
  companion goes singular or fails;
* per-trajectory statuses: a singular X (-3) where ``t = sqrt(2 L)``, located as
  the one-at-a-time run locates it, the drift guard (-5), the RK4 stability
  guard (-4), a non-finite state (-2), while the others go on;
* the quaternion projection per trajectory (|eps| = 1 at every sample, the
  rigid body's energy and |H| conserved), a locked speed, LU (no SPD), a
  schedule with an integral, against ``Model.simulate``.
"""

import math

import numpy as np
import pytest

from formac.numeric.batch import integrate_batch, simulate_batch
from formac.numeric.driver import integrate
from formac.numeric.schedule import Schedule
from formac.numeric.status import (
    INVARIANT_DRIFT,
    NON_FINITE,
    SINGULAR,
    SOLVER_FAILED,
    SUCCESS,
    UNSTABLE_STEP,
)


def _batch(model, rows, initial=None, **options):
    """simulate_batch over ``rows`` (dicts of parameter values) and ``initial``
    (dicts of initial values), each column one sample; parameters named in any
    row are arrays, the others floats."""
    m = len(rows)
    initial = initial or [{}] * m
    varied = sorted({k for r in rows for k in r})
    p = list(model.params().tolist())
    for k in varied:
        i = list(model.parameters).index(k)
        p[i] = np.array([r.get(k, p[i]) for r in rows], dtype=float)
    Y0 = np.array([model.state(v) for v in initial]).T
    return simulate_batch(model, p, Y0, keep=True, **options)


def _single(model, row, initial=None, **options):
    return model.simulate(row or None, initial=initial or None, **options)


@pytest.mark.slow
@pytest.mark.parametrize("method,step,tol", [("DOP853", None, 1e-9), ("RK45", None, 1e-8),
                                             ("RK4", 1e-3, 1e-8)])
def test_a_batch_of_oscillators_is_the_closed_form(system, method, step, tol):
    osc = system("oscillator")
    rows = [{"M": m, "K": k} for m, k in [(2.0, 8.0), (1.0, 1.0), (3.0, 0.5), (0.5, 18.0)]]
    r = _batch(osc, rows, method=method, step=step, t_end=5.0, output_step=0.25)
    assert r.success.all(), r.message
    for j, row in enumerate(rows):
        w = math.sqrt(row["K"] / row["M"])
        assert np.abs(r.samples[0, j] - np.cos(w * r.times)).max() <= tol
        assert np.abs(r.samples[1, j] + w * np.sin(w * r.times)).max() <= tol * max(1, w)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["DOP853", "RK45"])
def test_each_column_takes_the_steps_of_its_own_run(system, method):
    osc = system("oscillator")
    rows = [{"M": m, "K": k} for m, k in [(2.0, 8.0), (1.0, 1.0), (3.0, 0.5), (0.5, 18.0)]]
    opts = {"method": method, "rtol": 1e-9, "atol": 1e-12, "t_end": 10.0, "output_step": 0.5}
    r = _batch(osc, rows, **opts)
    same = 0
    for j, row in enumerate(rows):
        s = _single(osc, row, **opts)
        assert abs(r.nfev[j] - s.nfev) <= 0.01 * s.nfev  # steps, rejections, dense outputs
        same += int(r.nfev[j] == s.nfev)
        assert np.abs(r.samples[:, j] - s.y).max() <= 1e-8 * max(1.0, np.abs(s.y).max())
    assert same >= 3


@pytest.mark.slow
def test_the_rotor_takes_the_steps_of_its_own_runs(paper_rotor):
    model = paper_rotor
    rows = [{"MB": 480.0}, {"MB": 500.0}, {"MB": 530.0}]
    initial = [{"U(1)": 0.02}, {}, {"U(3)": -0.03}]
    opts = {"method": "DOP853", "rtol": 1e-8, "t_end": 20.0}
    # the one-at-a-time run carries every integral (the work of F and T) as a
    # state, and so do these columns: the integrals take part in the error norm
    r = _batch(model, rows, initial, integrals=model.integral_rows(True), **opts)
    for j, row in enumerate(rows):
        s = _single(model, row, initial[j], **opts)
        assert r.status[j] == SUCCESS and abs(r.nfev[j] - s.nfev) <= 0.01 * s.nfev
        theta = model.output_values(r.times, r.samples[:, j], model.params(row).tolist())
        assert np.abs(theta["THETA"] - s.THETA).max() <= 1e-9
        assert np.abs(r.samples[-2:, j] - np.array([s.WF, s.WT])).max() <= 1e-9


def test_a_column_is_the_same_in_any_batch(system):
    """The same trajectory alone, among others, and beside one that goes
    singular and one that overflows: bit-identical samples and counts."""
    t3 = system("threshold")  # X singular at t = sqrt(2 L)
    opts = {"t_end": 3.0, "output_step": 0.1, "rtol": 1e-10}
    alone = _batch(t3, [{"L": 5.0}], **opts)
    crowd = _batch(t3, [{"L": 0.5}, {"L": 7.0}, {"L": 5.0}, {"L": 1.3}, {"L": 6.0}], **opts)
    assert crowd.status.tolist() == [SINGULAR, SUCCESS, SUCCESS, SINGULAR, SUCCESS]
    assert np.array_equal(alone.samples[:, 0], crowd.samples[:, 2])
    assert alone.nfev[0] == crowd.nfev[2] and alone.steps[0] == crowd.steps[2]
    rows = [{"M": 2.0, "K": 8.0}, {"M": 1e-300, "K": 1e300}, {"M": 0.7, "K": 3.0}]
    osc = system("oscillator")
    mixed = _batch(osc, rows, t_end=2.0, output_step=0.5)
    one = _batch(osc, [rows[2]], t_end=2.0, output_step=0.5)
    assert mixed.status[1] != SUCCESS and mixed.status[[0, 2]].tolist() == [SUCCESS] * 2
    assert np.array_equal(mixed.samples[:, 2], one.samples[:, 0])
    assert mixed.message[2] == one.message[0]


@pytest.mark.parametrize("spd", [True, False])
def test_a_singular_column_stops_where_its_own_run_stops(system, spd):
    t3 = system("threshold", spd=spd)
    rows = [{"L": 1.0}, {"L": 5.0}, {"L": 2.0}]  # singular at t = 1.41, 3.16 > 3, 2
    r = _batch(t3, rows, t_end=3.0, output_step=0.1)
    assert r.status.tolist() == [SINGULAR, SUCCESS, SINGULAR]
    for j in (0, 2):
        t_stop = float(r.message[j].split("t = ")[1].split()[0].rstrip(".()"))
        assert abs(t_stop - math.sqrt(2 * rows[j]["L"])) <= 1e-5
        s = _single(t3, rows[j], t_end=3.0, output_step=0.1)
        assert s.status == SINGULAR and r.message[j] == s.message
        assert r.reached[j] == s.t.size
        assert np.abs(r.samples[:, j, :s.t.size] - s.y).max() <= 1e-9
        assert np.all(np.isnan(r.samples[:, j, s.t.size:]))
    assert ("not positive definite" if spd else "singular matrix") in r.message[0]
    start = _batch(t3, [{"L": 0.5}, {"L": 2.0}], [{"Q(1)": 0.5}, {}], t_end=1.0)
    assert start.status.tolist() == [SINGULAR, SUCCESS]
    assert "at t = 0" in start.message[0] and start.reached[0] == 0


def test_quaternions_are_projected_per_trajectory(system):
    body = system("rigid_body")
    initial = [{"W(1)": math.cos(a), "W(3)": math.sin(a)} for a in (0.3, 1.1, 1.4)]
    r = _batch(body, [{}] * 3, initial, t_end=30.0, rtol=1e-10, output_step=1.0)
    assert r.success.all()
    for j in range(3):
        norm = np.sqrt((r.samples[:4, j] ** 2).sum(axis=0))
        assert np.abs(norm - 1).max() <= 4e-16  # (rounding of the norm itself)
        outs = body.output_values(r.times, r.samples[:, j], body.params().tolist())
        for label in ("KE", "HABS", "HN(1)", "HN(2)", "HN(3)"):
            v = outs[label]
            assert np.abs(v - v[0]).max() <= 1e-8 * max(1.0, abs(v[0]))
        s = _single(body, {}, initial[j], t_end=30.0, rtol=1e-10, output_step=1.0)
        assert abs(r.nfev[j] - s.nfev) <= 0.01 * s.nfev
        assert np.abs(r.samples[:, j] - s.y).max() <= 1e-8


def test_a_locked_speed_and_lu_agree_with_their_own_runs(system):
    for model in (system("pair", locked=["U(2)"]), system("pair", spd=False)):
        rows = [{"M1": 3.0}, {"M1": 5.0}]
        r = _batch(model, rows, t_end=4.0, output_step=0.5, rtol=1e-10)
        for j in range(2):
            s = _single(model, rows[j], t_end=4.0, output_step=0.5, rtol=1e-10)
            assert r.status[j] == SUCCESS and abs(r.nfev[j] - s.nfev) <= 0.01 * s.nfev
            assert np.abs(r.samples[:, j] - s.y).max() <= 1e-9
    locked = system("pair", locked=["U(2)"])
    r = _batch(locked, [{"M1": 3.0, "M2": 1.0}], t_end=4.0, output_step=0.5)
    w = math.sqrt(16.0 / 4.0)  # the pair moves as one body of mass 4
    assert np.abs(r.samples[0, 0] - 0.5 * np.cos(w * r.times)).max() <= 1e-8


def test_a_schedule_and_an_integral_agree_with_their_own_runs(system):
    pushed = system("pushed")
    force = Schedule(times=[0.0, 1.0, 2.0], values=[0.0, 2.0, 2.0], interpolation="linear")
    opts = {"t_end": 3.0, "output_step": 0.5, "schedules": {"F": force}, "rtol": 1e-11}
    r = _batch(pushed, [{"M": 2.0}, {"M": 4.0}], integrals=(0,), **opts)
    for j, m in enumerate((2.0, 4.0)):
        s = _single(pushed, {"M": m}, **opts)
        assert r.status[j] == SUCCESS
        assert np.abs(r.samples[:, j] - s.y).max() <= 1e-10
        ke = m * r.samples[1, j] ** 2 / 2
        assert np.abs(r.samples[2, j] - (ke - ke[0])).max() <= 1e-9  # W = change of KE


def test_the_guards_end_only_their_trajectories(system):
    unit = [{"M": 1.0, "K": 1.0}, {"M": 1.0, "K": 0.01}]  # w = 1, w = 0.1
    osc = system("oscillator")
    r = _batch(osc, unit, method="RK4", step=1.4, t_end=50.0, max_drift=1e-3,
               stability_every=2)
    assert r.status.tolist() == [INVARIANT_DRIFT, SUCCESS] and "drifted" in r.message[0]
    fast = [{"M": 2.0, "K": 200.0}, {"M": 2.0, "K": 8.0}]  # w = 10 and 2
    r = _batch(osc, fast, method="RK4", step=0.35, t_end=5.0)  # h w = 3.5 > 2 sqrt 2 > 0.7
    assert r.status.tolist() == [UNSTABLE_STEP, SUCCESS]
    assert "stability limit" in r.message[0]
    s = _single(osc, fast[1], method="RK4", step=0.35, t_end=5.0)
    assert np.abs(r.samples[:, 1] - s.y).max() <= 1e-13


def test_failures_of_a_plain_function_are_those_of_the_driver():
    """Column 1 blows up in finite time (the step shrinks to nothing, status
    -1), column 3 turns NaN at t > 0.5 (-2): as the one-at-a-time driver
    reports them; the others are the closed form."""
    def fun(t, y, cols):
        out = np.where(cols == 1, y**3, -y)
        return np.where((cols == 3) & (t > 0.5), np.nan, out)

    times = [0.0, 1.0, 2.0]
    run = integrate_batch(fun, (0.0, 2.0), np.full((1, 4), 2.0), t_eval=times, keep=True)
    for j in range(4):
        one = integrate(lambda t, y, j=j: fun(np.array([t]), y[:, None], np.array([j]))[:, 0],
                        (0.0, 2.0), [2.0], t_eval=times)
        assert (run.status[j], run.message[j]) == (one.status, one.message)
    assert run.status.tolist() == [SUCCESS, SOLVER_FAILED, SUCCESS, NON_FINITE]
    assert np.abs(run.samples[0, 0] - 2 * np.exp(-np.array(times))).max() <= 1e-9


def test_bad_arguments_are_named():
    def f(t, y, cols):
        return -y

    y0 = np.ones((2, 3))
    with pytest.raises(ValueError, match="`method` must be one of DOP853, RK45, RK4"):
        integrate_batch(f, (0, 1), y0, method="LSODA")
    with pytest.raises(ValueError, match="`step` is only used"):
        integrate_batch(f, (0, 1), y0, step=0.1)
    with pytest.raises(ValueError, match="`step`"):
        integrate_batch(f, (0, 1), y0, method="RK4")
    with pytest.raises(ValueError, match="`y0`"):
        integrate_batch(f, (0, 1), np.ones(3))
    with pytest.raises(ValueError, match="`t_span`"):
        integrate_batch(f, (1, 0), y0)
    with pytest.raises(ValueError, match="`rtol`"):
        integrate_batch(f, (0, 1), y0, rtol=0.0)
