"""The C backend (:mod:`formac.numeric.compiled`): the whole right-hand side
as formac's C, compiled by gcc, against the numpy code of the same model.

The numpy backend is the reference: at random states and parameters the two
agree to 1e-12 (relative to the largest entry of the value: the entries
near 0 of a solved system carry the rounding of the largest ones); a
simulation of the paper's model through ``formac simulate --backend c``
reproduces the numpy run's trajectory and its drift of K and H; a singular X
stops the run at the time worked out by hand (``-COS(Q)`` at pi/2), by the
Cholesky and by the LU solve; the library and the files are the same on
every run.  Every test here needs gcc: without it they fail in CI.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from formac.cli import main
from formac.derivation import derive_model
from formac.numeric.compiled import BackendError, CompiledRhs, library
from formac.numeric.model import Model, ModelFolderError, load_model
from formac.numeric.status import NonFinite, Singular
from rotor_example import kane
from tests.conftest import assert_same_for_every_hash_seed, installed

REPO = Path(__file__).resolve().parents[2]
ROTOR = REPO / "rotor_example" / "rotor.formac"
DOUBLE = REPO / "examples" / "double_pendulum.formac"

# X(1,1) = -COS(Q) with Q = t: X is singular at t = pi/2 (see tests/test_simulate.py)
SINGULAR = """\
COORDINATE(Q = U); SPEED(U);
INITIAL(U = 1);
LET(X(1,1) = -COS(Q); Y(1) = 0);
DYNAMICS(X, Y{spd});
TIME(T, 3);
OUTPUT(C = COS(Q));
"""


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMAC_CACHE", str(tmp_path / "cache"))


@pytest.fixture
def gcc():
    return installed("gcc", "the C backend is not tested")


def both(script, **kw) -> tuple[Model, Model]:
    return load_model(script, **kw), load_model(script, backend="c", **kw)


def random_points(model: Model, rng, count: int = 5):
    """States and parameter vectors: the standard ones, each entry moved by
    a random factor in [1/2, 3/2], speeds from a normal law; unit quaternions."""
    base_y, base_p = model.state(), model.params()
    nq = len(model.coordinates)
    for _ in range(count):
        y = base_y * rng.uniform(0.5, 1.5, base_y.size)
        y[nq:] = rng.normal(size=len(model.speeds))
        for block in model.quaternions:
            y[list(block)] /= np.linalg.norm(y[list(block)])
        yield y, base_p * rng.uniform(0.5, 1.5, base_p.size)


def assert_agrees(f_numpy, f_c, t, y):
    ref, got = f_numpy(t, y), f_c(t, y)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("name", ["rotor", "boom2", "dual_spin"])
def test_the_c_rhs_agrees_with_numpy_at_random_states(gcc, name, tmp_path):
    script = ROTOR if name == "rotor" else kane.program(kane.LIBRARY[name],
                                                        form="abbreviated")
    mn, mc = both(script)
    assert (mn.backend, mc.backend) == ("numpy", "c")
    rng = np.random.default_rng(16)
    rows = tuple(range(len(mn.integrals)))
    for y, p in random_points(mn, rng):
        y = np.concatenate([y, rng.normal(size=len(rows))])  # (the integrals carried)
        assert_agrees(mn.function(p, rows=rows), mc.function(p, rows=rows), 0.3, y)
    with pytest.raises(ValueError, match="the state has 1 numbers"):
        mc.function(p)(0.0, np.zeros(1))


# Y(1) = -SIN(T) reads the time itself, and the two integrands differ
TIMED = """\
COORDINATE(Q = U); SPEED(U);
LET(X(1,1) = -1; Y(1) = -SIN(T));
DYNAMICS(X, Y, SPD);
TIME(T, 3);
INTEGRAL(W1 = U; W2 = 2*U*Q);
"""


def test_the_time_and_the_integrands_asked_for_reach_the_c_rhs(gcc, tmp_path):
    # by hand, at t = 0.7, Q = 0.25, U = 1.5: -UDOT = -SIN(0.7), so UDOT = SIN(0.7);
    # the rate of Q is U = 1.5; W1' = U = 1.5 and W2' = 2*U*Q = 0.75
    mc = load_model(TIMED, backend="c")
    y = np.array([0.25, 1.5, 0.0, 0.0])
    p = mc.params()
    got = mc.function(p, rows=(0, 1))(0.7, y)
    np.testing.assert_allclose(got, [1.5, math.sin(0.7), 1.5, 0.75], rtol=1e-15)
    got = mc.function(p, rows=(1,))(0.7, y[:3])  # W2 only: its integrand, 0.75
    np.testing.assert_allclose(got, [1.5, math.sin(0.7), 0.75], rtol=1e-15)
    with pytest.raises(ValueError, match=r"^the state has 4 numbers, the right-hand side "
                                         r"reads 2$"):
        mc.function(p)(0.0, y)


def test_locked_speeds_schedules_and_integrals_follow_the_numpy_path(gcc, tmp_path):
    effect = REPO / "rotor_example" / "effects" / "rotor_locked.formac"
    mn, mc = both(ROTOR, effects=[effect])
    assert mn.locked
    y = mn.state()
    y[len(mn.coordinates):] = [0.1, -0.2, 0.3, 0.0, 0.5, 0.1, -0.4][:len(mn.speeds)]
    for k in mn.locked:
        y[len(mn.coordinates) + k] = 0.0
    p = mn.params()
    wave = [((0,), lambda t: [p[0] * (1 + 0.1 * math.sin(t))])]  # a parameter in time
    rows = tuple(range(len(mn.integrals)))
    fn, fc = mn.function(p, wave, rows), mc.function(p, wave, rows)
    for t in (0.0, 0.7, 2.0):
        assert_agrees(fn, fc, t, np.concatenate([y, np.zeros(len(rows))]))
    udot = fc(0.0, np.concatenate([y, np.zeros(len(rows))]))[len(mn.coordinates):]
    assert all(udot[k] == 0.0 for k in mn.locked)


def test_lu_agrees_with_numpy(gcc, tmp_path):
    text = DOUBLE.read_text().replace("DYNAMICS(X, Y, SPD);", "DYNAMICS(X, Y);")
    mn, mc = both(text)
    assert not mc.spd
    for y, p in random_points(mn, np.random.default_rng(2)):
        assert_agrees(mn.function(p), mc.function(p), 0.0, y)


def test_failures_raise_as_the_numpy_path_does(gcc, tmp_path):
    mn, mc = both(DOUBLE.read_text())
    p = mn.params()
    y = mn.state()
    masses = p.copy()
    masses[:2] = -1.0  # M(1), M(2): -X is not positive definite
    for f in (mn.function(masses), mc.function(masses)):
        with pytest.raises(Singular, match=r"not positive definite at t = 0\.5 \(Cholesky "
                                            r"pivot 1\)") as e:
            f(0.5, y)
        assert e.value.t == 0.5  # (where the driver's stop is)
    nan = p.copy()
    nan[4] = math.nan  # G: Y is not finite; X is, and its Cholesky gives UDOT = NaN
    for f in (mn.function(nan), mc.function(nan)):
        with pytest.raises(NonFinite, match=r"^The state or its derivative became non-finite "
                                            r"at t = 0\.$"):
            f(0.0, y)
    nan = p.copy()
    nan[0] = math.nan  # M(1): X(1,1) is NaN, so the C Cholesky fails at its first pivot
    with pytest.raises(NonFinite, match=r"^X or Y became non-finite at t = 0\.$"):
        mc.function(nan)(0.0, y)
    # (the numpy path's words depend on the LAPACK: OpenBLAS's Cholesky does not stop
    # at a NaN pivot, and the NaN derivative is then what is found)
    with pytest.raises(NonFinite):
        mn.function(nan)(0.0, y)


@pytest.mark.parametrize("spd, message", [(", SPD", "not positive definite"),
                                          ("", "passed through a singular matrix")])
def test_a_singular_x_stops_the_c_run_at_pi_over_2(gcc, spd, message, tmp_path, capsys):
    script = tmp_path / "singular.formac"
    script.write_text(SINGULAR.format(spd=spd))
    js = tmp_path / "s.json"
    code = main(["simulate", str(script), "--backend", "c", "--output-step", "0.1",
                 "--json", str(js)])
    capsys.readouterr()
    assert code == 1
    data = json.loads(js.read_text())
    assert data["status"] == -3 and message in data["message"]
    t_stop = float(data["message"].split("t = ")[1].split()[0])
    assert abs(t_stop - math.pi / 2) <= 1e-5


def test_a_sign_change_of_det_x_is_singular_at_its_time(gcc, tmp_path):
    # LU: X = -COS(Q) is -1 at Q = 0 and -COS(2) = 0.416... > 0 at Q = 2: det X changed sign
    mc = load_model(SINGULAR.format(spd=""), backend="c")
    f = mc.function(mc.params())
    np.testing.assert_allclose(f(0.0, np.array([0.0, 1.0])), [1.0, 0.0], atol=0)  # UDOT = 0
    with pytest.raises(Singular, match=r"^X passed through a singular matrix by t = 2 \(the "
                                       r"sign of its determinant changed\)$") as e:
        f(2.0, np.array([2.0, 1.0]))
    assert e.value.t == 2.0


def _drifts(out: str) -> dict:
    """``{"KE": (value, drift), "HABS": ...}`` of simulate's report."""
    found = {}
    for line in out.splitlines():
        if "largest drift" in line:
            name = line.split("(0)")[0]
            value = float(line.split("=")[1].split()[0])
            found[name] = (value, float(line.split("largest drift")[1].split()[0]))
    return found


def test_the_paper_run_through_c_reproduces_the_numpy_run(gcc, tmp_path, capsys):
    runs = {}
    for backend in ("numpy", "c", "c"):
        js = tmp_path / f"{backend}.json"
        code = main(["simulate", str(ROTOR), "--backend", backend, "--output-step", "10",
                     "--json", str(js)])
        out = "\n".join(x for x in capsys.readouterr().out.splitlines()
                        if not x.startswith("method "))  # (the line with the run's time)
        assert code == 0
        first = runs.setdefault(backend, (js.read_bytes(), out))
        assert (js.read_bytes(), out) == first  # the second C run, from the cache: the same
    (jn, on), (jc, oc) = runs["numpy"], runs["c"]
    dn, dc = _drifts(on), _drifts(oc)
    # the paper's K = 86.4500 and H = 365.7642, conserved to roundoff by both
    assert set(dn) == set(dc) == {"KE", "HABS"}
    assert round(dc["KE"][0], 4) == 86.45 and round(dc["HABS"][0], 4) == 365.7642
    for name, (value, drift) in dn.items():
        assert dc[name][0] == value
        assert abs(dc[name][1] - drift) <= 1e-12 * value
        assert dc[name][1] <= 1e-9 * value
    a, b = json.loads(jn), json.loads(jc)
    assert a["t"] == b["t"] and a["status"] == b["status"] == 0
    for key, va in a.items():
        if isinstance(va, list) and key != "t":
            va, vb = np.asarray(va), np.asarray(b[key])
            np.testing.assert_allclose(vb, va, rtol=0, atol=1e-11 * max(1.0, np.abs(va).max()))


def test_the_files_and_the_library_are_the_same_on_every_derivation(gcc, tmp_path):
    text = kane.program(kane.LIBRARY["boom2"], form="abbreviated")
    folders = [derive_model(text, "boom2.formac", folder=tmp_path / f"d{k}", backend="c")
               for k in (1, 2)]
    sources = [(f / "model.c").read_bytes() for f in folders]
    assert sources[0] == sources[1]
    libraries = []
    for f in folders:
        m = Model.load(f, backend="c")
        libraries.append(m.compiled.path.read_bytes())
        assert m.compiled.path.parent == f and m.compiled.path.name.startswith("model-")
    assert libraries[0] == libraries[1]
    # a numpy derivation into the same folder drops model.c and its library
    derive_model(text, "boom2.formac", folder=folders[0], use_cache=False)
    assert not list(folders[0].glob("model*.c")) and not list(folders[0].glob("*.so"))
    with pytest.raises(ModelFolderError, match=r"needs the folder's model\.c"):
        Model.load(folders[0], backend="c")


def test_model_c_is_the_same_for_every_hash_seed():
    code = ("import io\n"
            "from formac.derivation import rhs_c\n"
            "from formac.lang.interp import run_script\n"
            "from rotor_example import kane\n"
            "text = kane.program(kane.LIBRARY['dual_spin'], form='abbreviated')\n"
            "print(rhs_c(run_script(text, 'd.formac', out=io.StringIO()).model_spec())[0])\n")
    out = assert_same_for_every_hash_seed(code, seeds=range(3))
    assert b"int formac_rhs(" in out


def test_without_gcc_the_command_says_so_in_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))  # (no gcc there)
    code = main(["simulate", str(DOUBLE), "--backend", "c"])
    err = capsys.readouterr().err
    assert code != 0 and "Traceback" not in err
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1 and "C backend needs gcc" in lines[0], err


def test_a_library_that_fails_to_compile_is_one_line(gcc, tmp_path):
    source = tmp_path / "model.c"
    source.write_text("int formac_rhs(void) { return x; }\n")
    with pytest.raises(BackendError, match=r"^the C backend: gcc failed on .*model\.c: .*"
                                           r"error") as e:
        CompiledRhs(source, 1, 1, 0, True)
    assert "\n" not in str(e.value)
    assert not list(tmp_path.glob("*.so"))


# the least a model library holds: its dimensions (1 speed, 2 coordinates, 3 integrals,
# no workspace) and a right-hand side that does nothing
TINY = "const int formac_dims[4] = {1, 2, 3, 0};\nint formac_rhs(void) { return 0; }\n"


def test_a_changed_source_is_compiled_again_beside_the_first(gcc, tmp_path):
    source = tmp_path / "model.c"
    source.write_text(TINY)
    first = library(source)
    assert library(source) == first  # (the same source: the library that is there)
    source.write_text(TINY + "/* another model */\n")
    second = library(source)
    assert second != first and first.is_file() and second.is_file()
    # a library is executable, as gcc itself leaves it
    assert second.stat().st_mode & 0o777 == 0o755


def test_a_library_of_other_dimensions_is_refused(gcc, tmp_path):
    source = tmp_path / "model.c"
    source.write_text(TINY)
    CompiledRhs(source, 1, 2, 3, True)
    with pytest.raises(BackendError, match=r"^the C backend: .*model\.c has 1 speeds, 2 "
                                           r"coordinates and 3 integrals; the model has 4, 5 "
                                           r"and 6$"):
        CompiledRhs(source, 4, 5, 6, True)
    other = tmp_path / "other" / "model.c"
    other.parent.mkdir()
    other.write_text("int formac_rhs(void) { return 0; }\n")  # no formac_dims
    with pytest.raises(BackendError, match=r"^the C backend: .*\.so is no model library: "):
        CompiledRhs(other, 1, 2, 3, True)


@pytest.mark.parametrize("script, said", [
    ("echo 'one' >&2; echo 'two' >&2; echo 'three' >&2; exit 1", "three"),  # the last line
    ("exit 1", "no message"),
    ("echo 'x.c:1: warning: w' >&2; echo 'x.c:2: error: e' >&2; echo 'more' >&2; exit 1",
     "x.c:2: error: e"),  # the first line that names an error
])
def test_what_a_failing_compiler_said_is_one_line(tmp_path, monkeypatch, script, said):
    gcc = tmp_path / "bin" / "gcc"  # a gcc of our own, on PATH alone
    gcc.parent.mkdir()
    gcc.write_text(f"#!/bin/sh\n{script}\n")
    gcc.chmod(0o755)
    monkeypatch.setenv("PATH", str(gcc.parent))
    source = tmp_path / "model.c"
    source.write_text(TINY)
    with pytest.raises(BackendError) as e:
        library(source)
    assert str(e.value) == f"the C backend: gcc failed on {source}: {said}"
    gcc.write_bytes(b"\x7fELF not a program")  # executable, but no program: exec fails
    with pytest.raises(BackendError, match=r"^the C backend: gcc could not run: Exec format "
                                           r"error$"):
        library(source)
    assert not list(tmp_path.glob("*.so"))


def test_an_unknown_backend_is_named_before_anything_is_derived(tmp_path):
    script = SINGULAR.format(spd="")
    message = r"^`backend` must be one of numpy, c; got 'fortran'$"
    with pytest.raises(ValueError, match=message):
        load_model(script, backend="fortran")
    assert not (tmp_path / "cache").exists()  # (the check comes before the derivation)
    folder = load_model(script).folder
    with pytest.raises(ValueError, match=message):
        Model.load(folder, backend="fortran")
