"""Monte-Carlo sweeps: draws, the [sweep] table's errors, the table and its summary.

* the draws depend only on the seed and the sample's index; each distribution
  has its law (moments against their closed forms, truncation bounds, the
  grid's product in order);
* a sweep of oscillators against the closed form ``q = cos(sqrt(K/M) t)``;
* the same per-trajectory table, byte for byte, with any chunk size, with
  one and two local processes, and on a Dask LocalCluster;
* every error of a file at its place; a draw the model refuses rejects the
  sweep before any trajectory runs; a trajectory that goes singular is
  reported while the others go on;
* the summary is the table's statistics; the files read back.
"""

import csv
import io
import json
import math
from itertools import pairwise

import numpy as np
import pytest
from scipy import special

import formac.numeric.sweep as sweep_module
from formac.numeric.scene import SceneError
from formac.numeric.status import SINGULAR, SUCCESS
from formac.numeric.sweep import PERCENTILES, load_sweep, parse_sweep
from tests.conftest import importable, unavailable
from tests.numeric import folders

OSCILLATORS = """\
[scene]
name = "oscillators"
model = "oscillator"
t_end = 4.0
output_step = 0.5

[integrator]
rtol = 1e-10

[sweep]
samples = 12
seed = 7

[sweep.parameters]
M = {distribution = "normal", mean = 2.0, std = 0.2, min = 1.0}
K = {distribution = "uniform", low = 4.0, high = 12.0}

[sweep.initial]
Q = {distribution = "values", values = [0.5, 1.0, 2.0]}

[sweep.collect]
final = ["Q", "E"]
max = ["Q"]
min = ["Q"]
drift = ["E"]
"""


_write = folders.write_text


def _checked(where, text):
    """The sweep of ``text`` checked against its model: ``(SweepScene, model)``."""
    s = load_sweep(_write(where, text))
    model = s.load_model()
    s.sweep.check(model, s.scene)
    return s, model


def test_a_sweep_of_oscillators_is_the_closed_form(where):
    s = load_sweep(_write(where, OSCILLATORS))
    r = s.run()
    assert len(r) == 12 and r.success.all()
    assert r.header() == ["sample", "M", "K", "Q", "Q.final", "E.final", "Q.max", "Q.min",
                          "E.drift", "status", "t", "nfev", "message"]
    m, k, q0 = r["M"], r["K"], r["Q"]
    w = np.sqrt(k / m)
    assert np.abs(r["Q.final"] - q0 * np.cos(w * 4.0)).max() <= 1e-8
    assert np.allclose(r["E.final"], k * q0**2 / 2, rtol=1e-9)  # energy K Q0^2 / 2
    times = np.arange(0, 4.01, 0.5)
    assert np.abs(r["Q.max"] - (q0[:, None] * np.cos(np.outer(w, times))).max(axis=1)).max() \
        <= 1e-8
    assert np.abs(r["Q.min"] - (q0[:, None] * np.cos(np.outer(w, times))).min(axis=1)).max() \
        <= 1e-8
    assert r["E.drift"].max() <= 1e-8 and (r["t"] == 4.0).all()
    assert set(q0.tolist()) <= {0.5, 1.0, 2.0} and (m >= 1.0).all()
    assert ((k >= 4.0) & (k < 12.0)).all()


def test_the_draws_depend_only_on_the_seed_and_the_index(where):
    s, model = _checked(where, OSCILLATORS)
    sw = s.sweep
    nominal = {"M": np.array([2.0]), "K": np.array([8.0]), "Q": np.array([1.0])}
    whole = sw.draws(np.arange(40), nominal)
    part = sw.draws(np.arange(25, 40), nominal)
    for key in whole:
        assert np.array_equal(whole[key][25:], part[key])
    # sample i's uniform numbers come from the i-th child of the seed
    u = np.random.Generator(np.random.PCG64(np.random.SeedSequence(7, spawn_key=(3,))))
    assert np.array_equal(sw.uniforms([3])[0], u.random(3))
    other = parse_sweep(OSCILLATORS.replace("seed = 7", "seed = 8"), "o.toml", where).sweep
    other.check(model, s.scene)
    assert not np.array_equal(other.draws(np.arange(40), nominal)["K"], whole["K"])


def _law(where, spec, n=20000, size=1):
    """``n`` draws of the distribution ``spec`` of the oscillator's M (or, with
    ``size`` 2, of a family of the pair's masses)."""
    text = (f'[scene]\nmodel = "oscillator"\n[sweep]\nsamples = {n}\n[sweep.parameters]\n'
            f'M = {spec}\n')
    s, _ = _checked(where, text)
    return s.sweep.draws(np.arange(n), {"M": np.full(size, 2.0)})["M"][:, 0]


@pytest.mark.slow
def test_each_distribution_has_its_law(where):
    n = 20000
    u = _law(where, '{distribution = "uniform", low = 1.0, high = 3.0}')
    assert ((u >= 1) & (u < 3)).all()
    assert abs(u.mean() - 2.0) <= 4 * (2 / math.sqrt(12)) / math.sqrt(n)
    assert abs(u.var() - 4 / 12) <= 0.02
    g = _law(where, '{distribution = "normal", std = 0.5}')  # the mean: the model's M = 2
    assert abs(g.mean() - 2.0) <= 4 * 0.5 / math.sqrt(n) and abs(g.std() - 0.5) <= 0.01
    for lo, hi in [(1.8, 2.6), (4.5, 5.0), (-1.0, -0.5)]:  # inside, far in both tails
        t = _law(where, f'{{distribution = "normal", std = 0.5, min = {lo}, max = {hi}}}')
        assert ((t >= lo) & (t <= hi)).all()
        a, b = (lo - 2.0) / 0.5, (hi - 2.0) / 0.5
        mass = special.ndtr(b) - special.ndtr(a)
        pdf = (math.exp(-a * a / 2) - math.exp(-b * b / 2)) / math.sqrt(2 * math.pi)
        exact = 2.0 + 0.5 * pdf / mass  # the truncated normal's mean
        assert abs(t.mean() - exact) <= 4 * t.std() / math.sqrt(n), (lo, hi)
    v = _law(where, '{distribution = "values", values = [1, 2, 5]}')
    counts = np.array([(v == x).sum() for x in (1, 2, 5)])
    assert counts.sum() == n and np.abs(counts / n - 1 / 3).max() <= 0.02


def test_grids_form_a_product_in_order(where):
    text = ('[scene]\nmodel = "oscillator"\n[sweep]\n[sweep.parameters]\n'
            'M = {distribution = "grid", values = [1, 2]}\n'
            'K = {distribution = "grid", low = 1, high = 3, points = 3}\n'
            '[sweep.initial]\nQ = {distribution = "uniform", low = 0, high = 1}\n')
    s, _ = _checked(where, text)
    assert s.sweep.count() == 6
    d = s.sweep.draws(np.arange(12), {"M": [2.0], "K": [8.0], "Q": [1.0]})
    pairs = list(zip(d["M"][:, 0].tolist(), d["K"][:, 0].tolist(), strict=True))
    assert pairs == [(1, 1), (1, 2), (1, 3), (2, 1), (2, 2), (2, 3)] * 2
    assert len(set(d["Q"][:, 0].tolist())) == 12  # the random ones differ in every sample
    bad = text.replace("[sweep]\n", "[sweep]\nsamples = 7\n")
    with pytest.raises(SceneError, match=r"s.toml:4:11: `samples` \(7\) must be a multiple of "
                       "the grid's 6 points"):
        _checked(where, bad)


@pytest.mark.slow
def test_tables_are_the_same_bytes_with_any_chunk(where):
    s = load_sweep(_write(where, OSCILLATORS))
    model = s.load_model()
    runs = [s.run(model, chunk=c) for c in (12, 5, 1)]
    for r in runs[1:]:
        assert r.csv_text() == runs[0].csv_text()
        assert r.json_text() == runs[0].json_text()
        assert r.npz_bytes() == runs[0].npz_bytes()
    fewer = s.run(model, samples=5)  # the first samples of a larger sweep are those of a smaller
    assert fewer.csv_text().splitlines() == runs[0].csv_text().splitlines()[:6]


def _moves_within_chunks(seen, chunk, total):
    """Progress reports: never back, ending at the total, and values between
    the chunks' ends."""
    assert all(a <= b for a, b in pairwise(seen)), [(a, b) for a, b in pairwise(seen) if a > b]
    assert seen[-1] == total
    assert any(0 < v < total and v % chunk for v in seen), seen


@pytest.mark.slow
def test_tables_are_the_same_bytes_in_local_processes(where, monkeypatch):
    s = load_sweep(_write(where, OSCILLATORS))
    model = s.load_model()
    one = s.run(model, chunk=5)
    monkeypatch.setattr(sweep_module, "PROGRESS_EVERY", 0.0)  # report every round of steps
    seen = []
    two = s.run(model, chunk=3, workers=2, progress=lambda done, total: seen.append(done))
    assert two.csv_text() == one.csv_text() and two.npz_bytes() == one.npz_bytes()
    _moves_within_chunks(seen, 3, 12)


def test_progress_moves_within_a_chunk_and_changes_nothing(where, monkeypatch):
    s = load_sweep(_write(where, OSCILLATORS))
    model = s.load_model()
    quiet = s.run(model, chunk=12)
    monkeypatch.setattr(sweep_module, "PROGRESS_EVERY", 0.0)
    seen = []
    followed = s.run(model, chunk=12, progress=lambda done, total: seen.append(done))
    assert followed.csv_text() == quiet.csv_text()
    _moves_within_chunks(seen, 12, 12)


def _distributed():
    """The distributed package (missing: the test fails in CI, is skipped elsewhere)."""
    try:
        import distributed
    except ImportError:
        unavailable("dask.distributed is not installed (pip install 'formac[cluster]')")
    return distributed


@pytest.mark.slow
def test_tables_are_the_same_bytes_on_a_dask_cluster(where):
    distributed = _distributed()
    s = load_sweep(_write(where, OSCILLATORS))
    model = s.load_model()
    here = s.run(model, chunk=4)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        there = s.run(model, chunk=3, dask=cluster.scheduler_address)
        with distributed.Client(cluster) as client:
            again = s.run(model, chunk=12, dask=client)
    assert there.csv_text() == here.csv_text() == again.csv_text()
    assert there.npz_bytes() == here.npz_bytes()


# (sweep text, [(line, column, fragment)] of every error: all that needs no model)
BAD = [
    ('[scene]\nmodel = "m"\n[sweep]\nsamples = 0\nseed = "x"\n[sweep.parameters]\n'
     'M = {distribution = "gaussian"}\nK = {distribution = "normal", std = -1}\n'
     'B = {distribution = "uniform", low = 2, high = 1}\nC = {distribution = "values", '
     'values = []}\nD = 3\nE = {distribution = "grid", low = 1}\n'
     'F = {distribution = "normal", std = 1, min = 3, max = 2, mode = 1}\n',
     [(4, 11, "`samples` must be at least 1"), (5, 8, "`seed` must be an integer"),
      (7, 21, "`distribution` must be one of uniform, normal, values, grid; got 'gaussian'"),
      (8, 37, "an impossible distribution: `std` must be positive, got -1"),
      (9, 48, "`high` must be above `low`, got the interval [2, 1]"),
      (10, 40, "`values` must not be empty"),
      (11, 5, "`D` must be a table with a `distribution`"),
      (12, 1, "the grid of `E` needs either `values`, or `low`, `high` and `points`"),
      (13, 55, "`max` must be above `min`, got the truncation [3, 2]"),
      (13, 58, "unknown key `mode` in [sweep.parameters.F]")]),
    ('[scene]\nmodel = "m"\n', [(1, 1, "a sweep needs a [sweep] table")]),
    ('[scene]\nmodel = "m"\n[sweep]\nsamples = 3\nseed = -2\n[sweep.parameters]\n'
     'K = {distribution = "uniform", low = 1, high = 2}\n',
     [(5, 8, "`seed` must be 0 or more, got -2")]),
    ('[scene]\nmodel = "m"\n[sweep]\nsamples = 3\n[sweep.collect]\nmean = ["X"]\n',
     [(3, 1, "[sweep] varies nothing"), (6, 1, "unknown key `mean` in [sweep.collect]")]),
]


@pytest.mark.parametrize(("text", "errors"), BAD, ids=[b[1][0][2][:30] for b in BAD])
def test_every_error_of_a_sweep_is_reported_at_its_place(text, errors):
    with pytest.raises(SceneError) as err:
        parse_sweep(text, "bad.toml")
    lines = str(err.value).splitlines()
    assert len(lines) == len(errors), str(err.value)
    for line, (ln, col, fragment) in zip(lines, errors, strict=True):
        assert line.startswith(f"bad.toml:{ln}:{col}: ") and fragment in line, line


def test_errors_against_the_model_are_placed_too(where):
    text = ('[scene]\nmodel = "pushed"\n[parameters]\nF = {value = 1.0, on = [[0, 1]]}\n'
            '[sweep]\nsamples = 4\n[sweep.parameters]\nMASS = {distribution = "uniform", '
            'low = 1, high = 2}\nF = {distribution = "uniform", low = 1, high = 2}\n'
            'M = {distribution = "normal", std = [1, 2]}\n'
            '[sweep.collect]\nfinal = ["KE", "XX"]\ndrift = ["KE"]\n')
    with pytest.raises(SceneError) as err:
        _checked(where, text)
    path = where / "s.toml"
    assert str(err.value).splitlines() == [
        f"{path}:8:1: unknown parameter `MASS`; the model pushed has M, F",
        f"{path}:9:1: `F` is scheduled in [parameters]; a sweep cannot vary it",
        f"{path}:10:37: `std` of `M` must be one number or 1 (one per member of M), got 2",
        f"{path}:12:16: unknown output 'XX' in `final`; the model pushed has KE, Q, U, W "
        "(states and integrals)",
        f"{path}:13:10: `drift` of 'KE': it is no conserved output of the model pushed "
        "(it has none)",
    ]


def test_a_draw_the_model_refuses_rejects_the_sweep_before_any_run(where, monkeypatch):
    text = OSCILLATORS.replace('M = {distribution = "normal", mean = 2.0, std = 0.2, min = 1.0}',
                               'M = {distribution = "normal", mean = 2.0, std = 1.5}')
    s = load_sweep(_write(where, text))
    model = s.load_model()

    def positive_mass(values):
        if values["M"] <= 0:
            raise ValueError(f"`M` (the mass) must be positive, got {values['M']:g}")

    model.checks.append(positive_mass)

    def no_run(*args):
        raise AssertionError("a trajectory ran")

    monkeypatch.setattr(sweep_module, "run_chunk", no_run)
    with pytest.raises(SceneError) as err:
        s.run(model, samples=200)
    (line,) = str(err.value).splitlines()
    assert line.startswith(f"{where / 's.toml'}:15:1: sample ")
    assert "draws M = -" in line and "which the model refuses: `M` (the mass) must be " \
        "positive" in line and "truncate the distribution with `min`" in line
    monkeypatch.undo()
    truncated = load_sweep(_write(where, text.replace("std = 1.5}", "std = 1.5, min = 0.1}")))
    r = truncated.run(model, samples=40)
    assert r.success.all() and r["M"].min() >= 0.1


def test_a_singular_trajectory_is_reported_and_the_others_go_on(where):
    text = ('[scene]\nmodel = "threshold"\nt_end = 3.0\noutput_step = 0.25\n[sweep]\n'
            'samples = 30\nseed = 1\n[sweep.parameters]\n'
            'L = {distribution = "uniform", low = 0.5, high = 8}\n')
    r = load_sweep(_write(where, text)).run()
    L = r["L"]
    singular = np.sqrt(2 * L) < 3.0
    assert singular.any() and (~singular).any()
    assert (r.status[singular] == SINGULAR).all() and (r.status[~singular] == SUCCESS).all()
    for i in np.flatnonzero(singular).tolist():
        t_stop = float(r["message"][i].split("t = ")[1].split()[0].rstrip(".()"))
        assert abs(t_stop - math.sqrt(2 * L[i])) <= 1e-5
        assert r["t"][i] == math.floor(math.sqrt(2 * L[i]) / 0.25) * 0.25
    s = r.summary()
    assert [f["sample"] for f in s["failed"]] == np.flatnonzero(singular).tolist()
    assert {f["status"] for f in s["failed"]} == {SINGULAR}
    assert s["failures_by_status"] == {"X singular or ill-conditioned": int(singular.sum())}
    assert s["statistics"]["L"]["count"] == int((~singular).sum())
    assert s["statistics"]["L"]["p1"] >= 4.5  # statistics over the successful runs only
    assert "failed: sample" in r.summary_text()


def test_the_summary_is_the_tables_statistics(where):
    r = load_sweep(_write(where, OSCILLATORS)).run()
    s = r.summary()
    assert s["trajectories"] == s["succeeded"] == 12 and s["failed"] == []
    for name in ("M", "K", "Q.final", "E.drift"):
        v = np.asarray(r[name])
        e = s["statistics"][name]
        assert e["count"] == 12 and e["mean"] == pytest.approx(v.mean(), rel=1e-14)
        assert e["std"] == pytest.approx(np.sqrt(((v - v.mean()) ** 2).sum() / 11), rel=1e-12)
        ordered = np.sort(v)
        for q in PERCENTILES:  # linear interpolation between order statistics
            pos = q / 100 * 11
            lo = math.floor(pos)
            hi = min(lo + 1, 11)
            want = ordered[lo] + (pos - lo) * (ordered[hi] - ordered[lo])
            assert e[f"p{q}"] == pytest.approx(want, rel=1e-12, abs=1e-300)


def test_the_files_read_back(where, tmp_path):
    r = load_sweep(_write(where, OSCILLATORS)).run()
    for suffix in ("csv", "json", "npz"):
        r.write(tmp_path / f"t.{suffix}")
    rows = list(csv.reader(io.StringIO((tmp_path / "t.csv").read_text())))
    assert rows[0] == r.header() and len(rows) == 13
    assert [float(x) for x in (row[4] for row in rows[1:])] == r["Q.final"].tolist()
    doc = json.loads((tmp_path / "t.json").read_text())
    assert doc["columns"] == r.header() and doc["rows"][3][2] == r["K"][3]
    assert doc["summary"]["succeeded"] == 12
    with np.load(tmp_path / "t.npz") as z:
        assert sorted(z.files) == sorted(r.header())
        assert np.array_equal(z["E.drift"], r["E.drift"]) and z["status"].dtype == np.int64
        assert z["message"][0] == r["message"][0]
    with pytest.raises(ValueError, match=r"\.csv, \.json or \.npz"):
        r.write(tmp_path / "t.txt")
    importable("matplotlib", "an optional extra: pip install -e '.[test]'")
    r.plot(tmp_path / "h.png")
    assert (tmp_path / "h.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_python_form_and_its_errors(system):
    osc = system("oscillator")
    r = osc.sweep(6, seed=2, vary={"K": {"distribution": "uniform", "low": 4, "high": 12}},
                  collect={"final": ["Q"]}, t_end=2.0, rtol=1e-10)
    w = np.sqrt(r["K"] / 2.0)
    assert np.abs(r["Q.final"] - np.cos(2.0 * w)).max() <= 1e-8
    assert r.header() == ["sample", "K", "Q.final", "status", "t", "nfev", "message"]
    with pytest.raises(ValueError, match="`distribution` must be one of"):
        osc.sweep(3, vary={"K": {"distribution": "gaussian"}})
    with pytest.raises(ValueError, match="unknown parameter `KK`"):
        osc.sweep(3, vary={"KK": {"distribution": "uniform", "low": 1, "high": 2}})
    with pytest.raises(ValueError, match="`method` must be one of DOP853, RK45, RK4"):
        osc.sweep(3, vary={"K": {"distribution": "uniform", "low": 1, "high": 2}},
                  method="LSODA")
    with pytest.raises(ValueError, match=r"`workers` must be an integer >= 1"):
        osc.sweep(3, vary={"K": {"distribution": "uniform", "low": 1, "high": 2}}, workers=0)
    # numpy integers are integers, and a message shows a plain number
    with pytest.raises(ValueError, match=r"`workers` must be an integer >= 1, got 0$"):
        osc.sweep(3, vary={"K": {"distribution": "uniform", "low": 1, "high": 2}},
                  workers=np.int64(0))


ROTOR_VARIED = {
    "MB": {"distribution": "normal", "std": 10.0, "min": 450.0},
    "MR": {"distribution": "uniform", "low": 9.0, "high": 11.0},
    "BETA": {"distribution": "normal", "std": 2.0},
    "RHO": {"distribution": "uniform", "low": [48.0, 43.0, 9.0], "high": [52.0, 47.0, 11.0]},
}
ROTOR_INITIAL = {"U(1)": {"distribution": "normal", "mean": 0.0, "std": 0.02},
                 "U(2)": {"distribution": "normal", "mean": 0.0, "std": 0.02},
                 "U(3)": {"distribution": "normal", "mean": 0.0, "std": 0.02}}


@pytest.mark.slow
def test_each_rotor_trajectory_agrees_with_its_own_simulation(paper_rotor):
    """The paper's 100 s case at rtol 1e-8, dispersed, against each sample's
    own ``Model.simulate``: the same number of right-hand sides (to 1 %),
    theta to 1e-9 rad, and the drift of K and |H| the single run's.  (The
    two take the same steps up to rounding: the solve and the stage sums
    round differently in the last bits, which the cancellation in the error
    estimate lifts to about 1e-5 of a step; the drifts then agree to about
    1e-5 of themselves.)"""
    model = paper_rotor
    r = model.sweep(6, seed=1977, vary=ROTOR_VARIED, vary_initial=ROTOR_INITIAL, rtol=1e-8,
                    collect={"final": ["THETA"], "max": ["THETA"], "min": ["THETA"],
                             "drift": ["KE", "HABS"]})
    assert r.success.all()
    for i in range(len(r)):
        params = {k: r[k][i] for k in r.varied if k in model.parameters}
        initial = {k: r[k][i] for k in r.varied if k not in model.parameters}
        s = model.simulate(params, initial=initial, rtol=1e-8)
        assert s.success
        assert abs(r["nfev"][i] - s.nfev) <= 0.01 * s.nfev, (i, r["nfev"][i], s.nfev)
        assert abs(r["THETA.final"][i] - s.THETA[-1]) <= 1e-9
        assert abs(r["THETA.max"][i] - s.THETA.max()) <= 1e-9
        assert abs(r["THETA.min"][i] - s.THETA.min()) <= 1e-9
        for c in ("KE", "HABS"):
            assert 0 < s.drift[c] < 1e-7
            assert abs(r[f"{c}.drift"][i] - s.drift[c]) <= 1e-3 * s.drift[c], \
                (c, r[f"{c}.drift"][i], s.drift[c])


@pytest.mark.slow
def test_a_rotor_trajectory_is_the_same_bytes_in_any_batch(paper_rotor):
    """The rotor's generated code, its Cholesky solve and the quaternion
    projection are element-wise over the batch: the same rows whatever the
    trajectory's companions."""
    def run(chunk):
        return paper_rotor.sweep(5, seed=3, vary=ROTOR_VARIED, vary_initial=ROTOR_INITIAL,
                                 rtol=1e-8, t_end=10.0, chunk=chunk)

    whole = run(5)
    assert whole.success.all()
    for chunk in (2, 1):
        assert run(chunk).csv_text() == whole.csv_text()


def test_a_name_varied_twice_is_refused(where):
    text = ('[scene]\nmodel = "rigid_body"\n[sweep]\nsamples = 3\n[sweep.parameters]\n'
            'I = {distribution = "uniform", low = 1, high = 2}\n'
            '"I(2)" = {distribution = "uniform", low = 1, high = 2}\n')
    with pytest.raises(SceneError) as err:
        _checked(where, text)
    assert str(err.value) == f"{where / 's.toml'}:7:1: `I(2)` is varied twice (also by `I`)"


def test_without_a_chunk_the_samples_are_shared_out_among_the_workers():
    bounds = sweep_module._bounds
    least = sweep_module.MIN_SHARE
    assert bounds(4 * least, None, 2) == [(0, 2 * least), (2 * least, 4 * least)]
    assert bounds(8 * least, None, 4) == [(k * least, (k + 2) * least) for k in (0, 2, 4, 6)]
    assert bounds(2 * least + 1, None, 2) == [(0, least + 1), (least + 1, 2 * least + 1)]
    assert bounds(12, None, 2) == [(0, 12)]  # (too few to share out)
    assert bounds(12, 5, 2) == [(0, 5), (5, 10), (10, 12)]
    most = sweep_module.DEFAULT_CHUNK
    assert bounds(3 * most, None, 1) == [(0, most), (most, 2 * most), (2 * most, 3 * most)]
