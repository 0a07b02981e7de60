"""Simulations of hand-written models against closed forms and conservation laws.

* the harmonic oscillator ``q = cos(2 t)`` with every method;
* exact output times, and ``t_eval`` beyond ``t_end`` refused;
* a locked speed (the pair of masses then moves as one: ``q1 = cos(2 t)/2``);
* a schedule with breakpoints (a step table, a linear table, windows) and
  switches, whose work ``W`` (an INTEGRAL state) is exact: equal to the
  change of the kinetic energy, and to the integral worked out here with
  fractions;
* the singular X, the RK4 stability limit (status -4) and the drift guard (-5).
"""

import math
from fractions import Fraction
from itertools import pairwise

import numpy as np
import pytest

from formac.numeric.integrators import METHODS
from formac.numeric.schedule import Schedule
from formac.numeric.status import INVARIANT_DRIFT, SINGULAR, SUCCESS, UNSTABLE_STEP

ADAPTIVE = [m for m, v in METHODS.items() if not v.fixed_step]


@pytest.mark.slow
@pytest.mark.parametrize("method", list(METHODS))
def test_oscillator_closed_form(system, method):
    osc = system("oscillator")  # M = 2, K = 8, Q(0) = 1: q = cos(2 t)
    if method == "LieRK4":
        with pytest.raises(ValueError, match=r"`method`.*declares none"):
            osc.simulate(method=method, step=0.01)
        return
    step = {"RK4": 1e-3, "Midpoint": 1e-3}.get(method)
    r = osc.simulate(method=method, step=step, output_step=0.5)
    assert r.success, r.message
    tol = {"Midpoint": 2e-5, "RK23": 1e-6, "BDF": 1e-6}.get(method, 1e-7)
    assert np.abs(r.Q - np.cos(2 * r.t)).max() <= tol
    assert np.abs(r.U + 2 * np.sin(2 * r.t)).max() <= 2 * tol
    if method == "Midpoint":  # the energy is a quadratic invariant
        assert r.drift["E"] <= 1e-13


def test_output_times_are_exact_decimal_multiples(system):
    r = system("oscillator").simulate(t_end=1.05, output_step=0.1)
    assert r.t.tolist() == [k / 10 for k in range(11)] + [1.05]
    assert r.t[3] == 0.3 and r.t[7] == 0.7  # not 0.30000000000000004, 0.7000000000000001
    r = system("oscillator").simulate(t_end=2.0)  # default 1 s
    assert r.t.tolist() == [0.0, 1.0, 2.0]


def test_t_eval_beyond_t_end_is_refused(system):
    osc = system("oscillator")
    with pytest.raises(ValueError, match="`t_eval` must lie within"):
        osc.simulate(t_end=1.0, t_eval=[0.0, 0.5, 1.5])
    with pytest.raises(ValueError, match="`t_eval` or `output_step`"):
        osc.simulate(t_end=1.0, t_eval=[0.5], output_step=0.1)
    r = osc.simulate(t_end=1.0, t_eval=[0.25, 0.5])
    assert r.t.tolist() == [0.25, 0.5] and r.success


def test_a_locked_speed_moves_the_pair_as_one_body(system):
    free = system("pair")  # M1 = 3, M2 = 1, K = 16, Q(1)(0) = 1/2
    r = free.simulate(t_end=5.0, output_step=0.25)
    w = math.sqrt(16 / 3)  # the second mass rides free: only M1 feels the spring
    assert np.abs(r["Q(1)"] - 0.5 * np.cos(w * r.t)).max() <= 1e-8
    locked = system("pair", locked=["U(2)"])
    assert locked.locked == (1,)
    r = locked.simulate(t_end=5.0, output_step=0.25)
    assert r.success, r.message
    assert np.abs(r["Q(1)"] - 0.5 * np.cos(2.0 * r.t)).max() <= 1e-8  # K / (M1 + M2) = 4
    assert np.all(r["U(2)"] == 0) and np.all(r["Q(2)"] == 0)
    assert r.drift["E"] <= 1e-9
    with pytest.raises(ValueError, match=r"`U\(2\)` is locked and must start at 0"):
        locked.simulate(initial={"U(2)": 1.0})


def _force(t, pieces):
    """The force of ``pieces`` [(t0, t1, a, b)] (a + b t on [t0, t1))."""
    for t0, t1, a, b in pieces:
        if t0 <= t < t1:
            return a + b * t
    return Fraction(0)


def _exact(pieces, times, m=Fraction(2), u0=Fraction(1)):
    """u(t) and the work W(t) = int F u dt of a force of affine pieces, exactly."""
    edges = sorted({Fraction(0), *(p[0] for p in pieces), *(p[1] for p in pieces),
                    *(Fraction(str(t)) for t in times)})
    u, w, out = u0, Fraction(0), {Fraction(0): (u0, Fraction(0))}
    for ta, tb in pairwise(edges):
        mid = (ta + tb) / 2
        a, b = Fraction(0), Fraction(0)
        for t0, t1, pa, pb in pieces:
            if t0 <= mid < t1:
                a, b = pa, pb
        # u' = (a + b t)/m: u(t) = u_a + (a (t - ta) + b (t^2 - ta^2)/2)/m
        def u_at(t, a=a, b=b, ta=ta, ua=u):
            return ua + (a * (t - ta) + b * (t * t - ta * ta) / 2) / m
        # W' = F u = (a + b t) u(t): integrate the cubic by Simpson's rule (exact)
        w += (tb - ta) / 6 * ((a + b * ta) * u_at(ta) + 4 * (a + b * mid) * u_at(mid)
                              + (a + b * tb) * u_at(tb))
        u = u_at(tb)
        out[tb] = (u, w)
    return [out[Fraction(str(t))] for t in times]


@pytest.mark.parametrize("interpolation", ["step", "linear"])
def test_a_scheduled_force_does_exact_work(system, interpolation):
    pushed = system("pushed")  # M = 2, U(0) = 1, W = int F U dt
    times, values = [0.0, 1.0, 2.0], [1.0, -2.0, 0.5]
    sched = Schedule(times=times, values=values, interpolation=interpolation, on=[[0.5, 2.5]])
    r = pushed.simulate(t_end=3.0, output_step=0.25, schedules={"F": sched})
    assert r.success, r.message
    assert [s[0] for s in r.segments] == [0.0, 0.5, 1.0, 2.0, 2.5]
    half, one, two, end = Fraction(1, 2), Fraction(1), Fraction(2), Fraction(5, 2)
    if interpolation == "step":  # 1 on [1/2, 1), -2 on [1, 2), 1/2 on [2, 5/2), 0 elsewhere
        pieces = [(half, one, Fraction(1), 0), (one, two, Fraction(-2), 0),
                  (two, end, half, 0)]
    else:  # 1 - 3 t on [1/2, 1), -2 + 5/2 (t - 1) on [1, 2), 1/2 on [2, 5/2)
        pieces = [(half, one, Fraction(1), Fraction(-3)),
                  (one, two, Fraction(-9, 2), Fraction(5, 2)), (two, end, half, 0)]
    for t in r.t:
        assert float(sched(t)) == pytest.approx(float(_force(Fraction(str(t)), pieces)))
    exact = _exact(pieces, r.t)
    assert np.abs(r.U - [float(u) for u, _ in exact]).max() <= 1e-13
    assert np.abs(r.W - [float(w) for _, w in exact]).max() <= 1e-13
    assert np.abs(r.W - (r.KE - r.KE[0])).max() <= 1e-13  # work-energy


def test_switches_split_the_run(system):
    pushed = system("pushed")
    r = pushed.simulate(t_end=3.0, output_step=0.5, switches=[(1.0, {"F": 3.0}),
                                                              (2.0, {"F": -1.0})])
    assert r.segments == [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)]
    pieces = [(Fraction(1), Fraction(2), Fraction(3), 0), (Fraction(2), Fraction(3), -1, 0)]
    exact = _exact(pieces, r.t)
    assert np.abs(r.U - [float(u) for u, _ in exact]).max() <= 1e-13
    assert np.abs(r.W - [float(w) for _, w in exact]).max() <= 1e-13


@pytest.mark.parametrize("spd", [True, False])
def test_a_singular_x_stops_the_run_with_a_named_status(system, spd):
    model = system("singular", spd=spd)  # X(2,2) = -(1 - Q1), Q1 = t^2 / 2
    r = model.simulate(t_end=3.0, output_step=0.1)
    assert r.status == SINGULAR and not r.success
    t_stop = float(r.message.split("t = ")[1].split()[0].rstrip(".()"))
    assert abs(t_stop - math.sqrt(2)) <= 1e-5  # located: the step is shortened to it
    assert ("not positive definite" if spd else "singular matrix") in r.message
    assert r.t[-1] < math.sqrt(2) and np.all(np.isfinite(r.y)) and np.all(np.isfinite(r.Q1))
    assert np.abs(r["Q(1)"] - r.t**2 / 2).max() <= 1e-9  # what is returned is right
    start = model.simulate(initial={"Q(1)": 1.0}, t_end=1.0)
    assert start.status == SINGULAR and "at t = 0" in start.message and start.t.size == 0


def test_rk4_beyond_the_stability_limit_is_status_minus_4(system):
    fast = system("oscillator", parameters=[["M", 2.0], ["K", 200.0]])  # w = 10
    limit = 2 * math.sqrt(2) / 10
    r = fast.simulate(method="RK4", step=1.1 * limit, t_end=5.0)
    assert r.status == UNSTABLE_STEP and "stability limit" in r.message
    assert r.stability[0].limit == pytest.approx(limit, rel=1e-3)
    ok = fast.simulate(method="RK4", step=0.05 * limit, t_end=5.0, max_drift=1e-4)
    assert ok.status == SUCCESS, ok.message


def test_the_drift_guard_is_status_minus_5(system):
    unit = system("oscillator", parameters=[["M", 1.0], ["K", 1.0]])  # w = 1
    # h w = 1.4: stable, but RK4 damps the oscillation by 4 % a step (|R(1.4 i)| = 0.96)
    r = unit.simulate(method="RK4", step=1.4, t_end=50.0, max_drift=1e-3, stability_every=2)
    assert r.status == INVARIANT_DRIFT and "drifted" in r.message
    assert r.t[-1] < 50.0
    assert unit.simulate(method="RK4", step=1.4, t_end=50.0).success  # unguarded: it runs


def test_progress_and_counts(system):
    seen = []
    r = system("oscillator").simulate(method="RK4", step=0.1, t_end=1.0, progress=seen.append)
    assert seen[-1] == 1.0 and np.all(np.diff(seen) > 0) and len(seen) == 10
    assert r.nfev == 1 + 4 * 10 and r.nfev_checks == 2 * 2  # one Jacobian of 2 states


def test_condition_numbers(system):
    r = system("pair").simulate(t_end=2.0, output_step=0.1)
    X, _ = system("pair").xy()
    assert r.cond.size == 11 and r.cond[0] == pytest.approx(np.linalg.cond(X))
    every = system("pair").simulate(t_end=2.0, output_step=0.1, outputs=["E", "cond"])
    assert every.cond.size == every.t.size == 21


def test_outputs_select_what_is_computed(system):
    pushed = system("pushed")
    r = pushed.simulate(t_end=1.0, outputs=["KE"])
    assert "W" not in r and r.y.shape == (2, 2) and "KE" in r
    r = pushed.simulate(t_end=1.0, outputs=["W"])
    assert "KE" not in r and r.y.shape == (3, 2)
    with pytest.raises(ValueError, match="`outputs`: unknown output 'X'"):
        pushed.simulate(outputs=["X"])
