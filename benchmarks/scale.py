"""Benchmark: how Kane's-method derivations grow with the number of bodies.

For the programs that ``rotor_example.kane`` writes:

* the gyrostat ``kane.gyrostat_family(N)`` (B with N balanced rotors on
  oblique axes), N = 1, 2, 4, 8, 16, 32, 50;
* the 3-D chain ``kane.universal_chain(n)`` (n rods on universal joints
  hanging from a fixed point), n = 1, 2, 3, 4, 6, 8, 12, 20;

each in its explicit and its abbreviated form, it measures in a fresh child
process (killed at ``--limit`` seconds; the limit is reported when hit):

* the derivation: parsing and running the program to its resolved model
  (``run_script`` and the model's resolution), from a swept intern table:
  the median CPU time (``time.process_time``) of up to three runs, and
  their wall time (the machine is shared: CPU time is what the derivation
  costs, wall time what waiting cost);
* the tracemalloc peak of a second run (when the first took under a quarter
  of the limit);
* the operation counts of the generated numpy ``rhs`` (X, Y, the rates and
  the intermediates it computes) without and with shared subexpressions
  (formac's own counter), and the time of the code generation; the same
  counts for X and Y alone (with the intermediates they use), which is what
  compares with SymPy's mass matrix and forcing;
* the CPU time of one evaluation of ``rhs`` on one state (median; the state as a
  numpy array and as a list of floats, the faster shown); for the abbreviated
  form also of X and Y as formac's C (CSE, the intermediates X and Y use),
  compiled with ``gcc -O2`` and called through ctypes, checked against the
  numpy code's X and Y;
* for the abbreviated form, the whole right-hand side of the first-order
  system (X, Y, the solve of X*UDOT = Y, the rates) through the C backend
  (``model.c`` compiled by gcc, :mod:`formac.numeric.compiled`) and through
  the numpy one (``f np``, ``f C``: the median time of one call, ctypes
  included), the time of the C code generation and gcc's CPU time.

With SymPy installed, ``sympy.physics.mechanics.KanesMethod`` derives the same
systems in the same run (a child process per size, killed at
``--sympy-limit``): its CPU and wall time (the frames, points and bodies
built and ``kanes_equations``, once), and the operation count of ``sympy.cse`` of its mass
matrix and forcing, read back into formac and counted by formac's counter
(one cost model for both).  Before any SymPy number is reported its
equations are checked numerically against formac's at a random state and
random parameters: ``X = -M`` and ``Y = -forcing``.  A size whose smaller
size hit the limit is not run.

It fits the growth exponents (time and CSE operation count against the size,
log-log least squares over the sizes that took 0.05 s or more) and checks
the targets:

* the 50-rotor gyrostat derives in <= 2 s;
* the abbreviated 20-link chain derives in <= 2 s and its CSE operation
  count grows no faster than n**3;
* the explicit 6-link chain derives in <= 2 s;
* the 3-link chain derives >= 20x faster than KanesMethod;
* at every size SymPy finishes, formac's CSE operation count is <= that of
  SymPy's cse of the mass matrix and forcing;
* one evaluation of the 20-link chain's rhs takes <= 100 us (the numpy
  ``rhs``, X and Y alone in C, and the whole rhs through the C backend).

Prints a table and writes ``benchmarks/results/scale.json``.

Usage::

    python benchmarks/scale.py [--limit 120] [--sympy-limit 120] [--no-sympy]
                               [--gyrostat 1 2 4 ...] [--chain 1 2 3 ...]
                               [--forms explicit abbreviated]
"""

from __future__ import annotations

import argparse
import gc
import io
import json
import math
import os
import platform
import re
import shutil
import signal
import statistics
import subprocess
import sys
import time
import tracemalloc
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

from formac.numeric.files import write_atomic  # noqa: E402

GYROSTAT = (1, 2, 4, 8, 16, 32, 50)
CHAIN = (1, 2, 3, 4, 6, 8, 12, 20)
FORMS = ("explicit", "abbreviated")
SOURCE = "kane_model.formac"


def system(kind: str, n: int):
    from rotor_example import kane

    return kane.gyrostat_family(n) if kind == "gyrostat" else kane.universal_chain(n)


def sympy_name(label: str) -> str:
    """A parameter's label as the SymPy peer names its symbol: ``IL(2,3)`` is
    ``IL_2_3``."""
    return re.sub(r"\((.*)\)", lambda m: "_" + m.group(1).replace(",", "_"), label)


# -- the children ----------------------------------------------------------------------
def emit(**record) -> None:
    """One stage's result, a JSON line (a child killed later keeps these)."""
    print(json.dumps(record), flush=True)


def _out_of_time(signum, frame):
    raise TimeoutError


def child_formac(kind: str, n: int, form: str, state: dict, limit: float,
                 codegen_limit: float) -> None:
    from formac.core.term import ADD, sweep
    from formac.derivation import model_code
    from formac.lang.interp import run_script
    from rotor_example import kane

    text = kane.program(system(kind, n), form=form)

    def derive():
        return run_script(text, SOURCE, out=io.StringIO()).model_spec()

    cpu, wall = [], []
    while not cpu or (len(cpu) < 3 and sum(wall) < limit / 8):
        sweep()
        gc.collect()
        t0, c0 = time.perf_counter(), time.process_time()
        spec = derive()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    seconds = statistics.median(cpu)
    terms = sum(len(v.args[1]) + (v.args[0] != 0) if v.head is ADD else 1
                for v in (*spec.x.values(), *spec.y.values()))
    emit(stage="derive", seconds=seconds, wall_seconds=statistics.median(wall), runs=len(cpu),
         lines=text.count("\n"), xy_terms=terms, intermediates=len(spec.intermediates))
    if sum(wall) < limit / 4:
        del spec
        sweep()
        gc.collect()
        tracemalloc.start()
        spec = derive()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        emit(stage="memory", peak_bytes=peak)
    if codegen_limit <= 0:
        emit(stage="codegen_skipped", reason="predicted over the codegen limit")
        return
    signal.signal(signal.SIGALRM, _out_of_time)
    signal.alarm(max(1, int(codegen_limit)))
    t0 = time.perf_counter()
    try:
        code = model_code(spec)
    except TimeoutError:
        emit(stage="codegen_skipped", reason=f"codegen limit {codegen_limit:g} s hit")
        return
    signal.alarm(0)
    codegen_seconds = time.perf_counter() - t0
    cse, plain = code.ops["rhs"]
    emit(stage="codegen", seconds=codegen_seconds, ops_plain=plain.operations,
         ops_cse=cse.operations)
    namespace: dict = {}
    exec(compile(code.source, "model.py", "exec"), namespace)
    rhs = namespace["rhs"]
    names = [str(x) for x in spec.state]
    y = np.zeros(len(names))
    for k, name in enumerate(names):
        y[k] = state["y"].get(name, 0.0)
    if "EPS(4)" in names:  # B's orientation: the Euler parameters of no turn
        y[names.index("EPS(4)")] = 1.0
    p = [state["p"].get(str(label), float(value)) for label, value in spec.parameters]
    x, yy, _, _ = rhs(0.0, y, p)
    # one state: y as a numpy array, and as a list of floats (numpy's scalars
    # are slower than Python's floats in the generated arithmetic)
    emit(stage="evaluate", rhs_seconds=per_call(rhs, 0.0, y, p),
         rhs_list_seconds=per_call(rhs, 0.0, y.tolist(), p), X=np.asarray(x).tolist(),
         Y=np.asarray(yy).tolist())
    if codegen_seconds > 30:  # (it shares subexpressions again: only where SymPy finishes)
        emit(stage="xy_skipped", reason="X, Y alone not counted: the codegen took over 30 s")
    else:
        cse, plain = xy_ops(spec)
        emit(stage="xy", ops_plain=plain.operations, ops_cse=cse.operations)
    if form == "abbreviated" and shutil.which("gcc"):
        seconds, x_c, y_c = c_rhs(spec, dict(zip(spec.state, y, strict=True))
                                  | {q: v for (q, _), v in zip(spec.parameters, p, strict=True)})
        emit(stage="c", xy_seconds=seconds,
             agrees=bool(np.allclose(x_c, x, rtol=1e-12, atol=1e-12 * np.abs(x).max())
                         and np.allclose(y_c, yy, rtol=1e-12, atol=1e-12 * np.abs(yy).max())))
    if form == "abbreviated" and shutil.which("gcc"):
        emit(stage="c_rhs", **c_backend(spec, y[:len(spec.coordinates) + len(spec.speeds)], p))


def c_backend(spec, y, p) -> dict:
    """The whole right-hand side (X, Y, the solve, the rates) through the C
    backend (``model.c`` compiled by gcc, called through ctypes) and through
    the numpy one, at one state: the time of the C code generation and of
    its compilation (gcc's CPU time), the median time of one call of each
    (the ctypes call and the copies included), their agreement."""
    import resource
    import tempfile

    from formac.derivation import write_model
    from formac.numeric.model import Model

    with tempfile.TemporaryDirectory() as tmp:
        summary = write_model(spec, tmp, c=True)
        numpy_model = Model.load(tmp)
        c0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime, time.perf_counter()
        c_model = Model.load(tmp, backend="c")
        compile_seconds = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - c0
        compile_wall = time.perf_counter() - t0
        pv = np.asarray(p, dtype=float)
        f_numpy, f_c = numpy_model.function(pv), c_model.function(pv)
        ref, got = f_numpy(0.0, y), f_c(0.0, y)
        return {"codegen_seconds": summary["c_codegen_seconds"],
                "compile_seconds": compile_seconds, "compile_wall_seconds": compile_wall,
                "ops_cse": summary["operations"]["model.c"]["cse"]["operations"],
                "rhs_seconds": per_call(f_c, 0.0, y),
                "numpy_rhs_seconds": per_call(f_numpy, 0.0, y),
                # (the rates come out of a solve of X*UDOT = Y, by Cholesky in C and
                # by LAPACK in numpy: at 40 speeds they differ by about 1e-12 of the
                # largest, rounding that the condition of X magnifies)
                "agrees": bool(np.allclose(got, ref, rtol=1e-10,
                                           atol=1e-10 * np.abs(ref).max()))}


def c_rhs(spec, values: dict):
    """X and Y of the model as formac's C (CSE), compiled with gcc -O2 and
    called through ctypes on one state: the median time of a call, X, Y."""
    import ctypes
    import tempfile

    from formac.core.graph import leaves
    from formac.printing import c
    from formac.printing import cse as cse_mod
    from formac.printing.names import Namer

    named = dict(spec.computed)
    needed, todo = set(), {a for v in (*spec.x.values(), *spec.y.values()) for a in leaves(v)}
    while todo:  # the definitions and intermediates X and Y use, and what those use
        a = todo.pop()
        if a in named and a not in needed:
            needed.add(a)
            todo |= set(leaves(named[a]))
    assignments = [(k, v) for k, v in spec.computed if k in needed]
    assignments += [(sym_of("X", ik), v) for ik, v in sorted(spec.x.items())]
    assignments += [(sym_of("Y", (i,)), v) for i, v in sorted(spec.y.items())]
    source = c.function(assignments, name="xy", cse=True)
    variables = cse_mod.plan(assignments, Namer("c")).variables  # (the same with CSE)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "xy.c").write_text(source)
        subprocess.run(["gcc", "-O2", "-shared", "-fPIC", "-o", f"{tmp}/xy.so", f"{tmp}/xy.c",
                        "-lm"], check=True)
        lib = ctypes.CDLL(f"{tmp}/xy.so")
    args, arrays = [], {}
    for v in variables:
        if v.dims:
            a = np.zeros(v.dims)
            if not v.output:
                for idx, leaf in v.leaves.items():
                    a[tuple(i - 1 for i in idx)] = values[leaf]
            arrays[v.ident] = a
            args.append(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
        elif v.output:
            arrays[v.ident] = ctypes.c_double()
            args.append(ctypes.byref(arrays[v.ident]))
        else:
            args.append(ctypes.c_double(values[next(iter(v.leaves.values()))]))
    fn = lib.xy
    fn.restype = None
    return per_call(fn, *args), arrays["X"], arrays["Y"]


def sym_of(name: str, idx: tuple):
    from formac.core.canon import sym

    return sym(name, idx)


def per_call(fn, *args) -> float:
    """The median CPU time of one call of ``fn(*args)`` (seven runs of 50 ms
    or 20 calls: CPU time, so that the other processes of a shared machine
    count less)."""
    per = []
    for _ in range(7):
        k, t0 = 0, time.process_time()
        while k < 20 or time.process_time() - t0 < 0.05:
            fn(*args)
            k += 1
        per.append((time.process_time() - t0) / k)
    return statistics.median(per)


def xy_ops(spec):
    """The operation counts (with CSE, without) of X and Y alone, with the
    intermediates they use: what compares with SymPy's mass matrix and
    forcing (the rhs adds the kinematical equations)."""
    from formac.printing.numpy_code import Function, Result, module

    names = {x: f"y[{i}]" for i, x in enumerate(spec.state)}
    names |= {x: f"p[{k}]" for k, (x, _) in enumerate(spec.parameters)}
    if spec.time is not None:
        names[spec.time] = "t"
    n = len(spec.speeds)
    results = (Result("X", (n, n), dict(spec.x)),
               Result("Y", (n,), {(i,): v for i, v in spec.y.items()}))
    code = module([Function("xy", ("t", "y", "p"), results, batch="y[0]", doc="X and Y")],
                  names, spec.computed, cse=True)
    return code.ops["xy"]


def child_sympy(kind: str, n: int, state: dict) -> None:
    import sympy as sp
    from sympy.physics.mechanics import msubs

    from rotor_example import kane

    t0, c0 = time.perf_counter(), time.process_time()
    if kind == "gyrostat":
        m, f, q, u = sympy_gyrostat([r.axis for r in kane.gyrostat_family(n).rotors])
    else:
        m, f, q, u = sympy_chain(n)
    emit(stage="derive", seconds=time.process_time() - c0, wall_seconds=time.perf_counter() - t0)
    qs = sp.symbols(f"q1:{len(q) + 1}")
    us = sp.symbols(f"u1:{len(u) + 1}")
    plain = dict(zip(q, qs, strict=True)) | dict(zip(u, us, strict=True))
    m, f = msubs(m, plain), msubs(f, plain)
    values = {s: state["y"][f"Q({k})"] for k, s in enumerate(qs, 1)}
    values |= {s: state["y"][f"U({k})"] for k, s in enumerate(us, 1)}
    symbols = set(m.free_symbols) | set(f.free_symbols)
    values |= {s: state["p"][label] for label in state["p"]
               for s in symbols if s.name == sympy_name(label)}
    missing = sorted(str(s) for s in symbols if s not in values)
    if missing:
        raise SystemExit(f"the SymPy peer's symbols {missing} have no value")
    args = sorted(values, key=str)
    fm = sp.lambdify(args, m, modules="numpy")
    ff = sp.lambdify(args, f, modules="numpy")
    point = [values[s] for s in args]
    emit(stage="evaluate", X=(-np.asarray(fm(*point), dtype=float)).tolist(),
         Y=(-np.asarray(ff(*point), dtype=float).reshape(-1)).tolist())
    t0 = time.perf_counter()
    repl, reduced = sp.cse(list(m) + list(f))
    seconds = time.perf_counter() - t0
    emit(stage="cse", seconds=seconds, ops_cse=sympy_ops(repl, reduced))


def sympy_ops(repl, reduced) -> int:
    """formac's operation count of SymPy's cse output: each replacement and
    each reduced entry one assignment, read back into formac (names in upper
    case, SymPy's sin and cos as SIN and COS)."""
    import formac
    from formac.printing import cse as cse_mod
    from formac.printing import fortran
    from formac.printing.infix import Renderer
    from formac.printing.names import Namer

    def text(e) -> str:
        return re.sub(r"[A-Za-z_][A-Za-z_0-9]*", lambda w: w.group(0).upper(), str(e))

    d = fortran.dialect(Namer("fortran"))
    total = cse_mod.OpCount()
    for e in [e for _, e in repl] + list(reduced):
        r = Renderer(d)
        r.tokens(formac.parse(text(e)))
        total = total + r.ops
        total.assigns += 1
    return total.operations


def sympy_chain(n: int):
    """The universal-joint chain in SymPy: link j turns about axis 1 of the
    body above by q(2j-1), then about its own axis 2 by q(2j); the speeds are
    the angle rates."""
    import sympy as sp
    from sympy.physics import mechanics as me

    q = me.dynamicsymbols(f"q1:{2 * n + 1}")
    u = me.dynamicsymbols(f"u1:{2 * n + 1}")
    frame_n = me.ReferenceFrame("N")
    joint = me.Point("O")
    joint.set_vel(frame_n, 0)
    parent, bodies = frame_n, []
    for j in range(1, n + 1):
        m, length, lc = sp.symbols(f"M_{j} L_{j} LC_{j}")
        moments = sp.symbols(f"IL_{j}_1 IL_{j}_2 IL_{j}_3")
        a = me.ReferenceFrame(f"A{j}")
        a.orient_axis(parent, parent.x, q[2 * j - 2])
        a.set_ang_vel(parent, u[2 * j - 2] * parent.x)
        link = me.ReferenceFrame(f"L{j}")
        link.orient_axis(a, a.y, q[2 * j - 1])
        link.set_ang_vel(a, u[2 * j - 1] * a.y)
        centre = joint.locatenew(f"C{j}", lc * link.z)
        centre.v2pt_theory(joint, frame_n, link)
        bodies.append(me.RigidBody(f"B{j}", centre, link, m, (me.inertia(link, *moments), centre)))
        nxt = joint.locatenew(f"O{j + 1}", length * link.z)
        nxt.v2pt_theory(joint, frame_n, link)
        parent, joint = link, nxt
    km = me.KanesMethod(frame_n, q_ind=q, u_ind=u, kd_eqs=[a.diff() - b for a, b in zip(q, u,
                                                                                     strict=True)])
    km.kanes_equations(bodies, [])
    return km.mass_matrix, km.forcing, q, u


def sympy_gyrostat(axes):
    """The gyrostat in SymPy: B's angular velocity U(1..3) in b, the rotors'
    rates, B*'s velocity in b; balanced axisymmetric rotors at the points
    B(i,1..3); a force F at B* and a torque T on B."""
    import sympy as sp
    from sympy.physics import mechanics as me
    from sympy.physics.vector import outer

    n = len(axes)
    u = me.dynamicsymbols(f"u1:{n + 7}")
    q = me.dynamicsymbols(f"q1:{n + 1}")
    frame_n, b = me.ReferenceFrame("N"), me.ReferenceFrame("B")
    b.set_ang_vel(frame_n, u[0] * b.x + u[1] * b.y + u[2] * b.z)
    bstar = me.Point("Bs")
    bstar.set_vel(frame_n, u[n + 3] * b.x + u[n + 4] * b.y + u[n + 5] * b.z)
    beta = sp.symbols("BETA_1 BETA_2 BETA_3")
    bodies = [me.RigidBody("B", bstar, b, sp.Symbol("MB"), (me.inertia(b, *beta), bstar))]
    force = sp.symbols("F_1 F_2 F_3")
    torque = sp.symbols("T_1 T_2 T_3")
    loads = [(bstar, force[0] * b.x + force[1] * b.y + force[2] * b.z),
             (b, torque[0] * b.x + torque[1] * b.y + torque[2] * b.z)]
    unit = outer(b.x, b.x) + outer(b.y, b.y) + outer(b.z, b.z)
    for i, axis in enumerate(axes, 1):
        av = sum((sp.Rational(x) * e for x, e in zip(axis, (b.x, b.y, b.z), strict=True)),
                 0 * b.x)
        rotor = me.ReferenceFrame(f"R{i}")
        rotor.orient_axis(b, av, q[i - 1])
        rotor.set_ang_vel(b, u[2 + i] * av)
        rho1, rho2 = sp.symbols(f"RHO_{i}_1 RHO_{i}_2")
        point = sp.symbols(f"B_{i}_1 B_{i}_2 B_{i}_3")
        hinge = bstar.locatenew(f"P{i}", point[0] * b.x + point[1] * b.y + point[2] * b.z)
        hinge.v2pt_theory(bstar, frame_n, b)
        dyadic = (rho1 - rho2) * outer(av, av) + rho2 * unit
        bodies.append(me.RigidBody(f"R{i}", hinge, rotor, sp.Symbol(f"MR_{i}"), (dyadic, hinge)))
    km = me.KanesMethod(frame_n, q_ind=q, u_ind=u,
                        kd_eqs=[a.diff() - u[2 + i] for i, a in enumerate(q, 1)])
    km.kanes_equations(bodies, loads)
    return km.mass_matrix, km.forcing, q, u


# -- the parent ------------------------------------------------------------------------
def run_child(args: list[str], limit: float) -> tuple[dict, str | None]:
    """Run a child; its stages by name, and None or why it stopped early."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", *args]
    env = dict(os.environ, PYTHONPATH=str(REPO))
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=limit, env=env)
        out, status = done.stdout, None if done.returncode == 0 else (
            f"failed: {done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ''}")
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        status = f"limit {limit:g} s hit"
    stages = {}
    for line in out.splitlines():
        if line.startswith("{"):
            record = json.loads(line)
            stages[record.pop("stage")] = record
    return stages, status


def random_state(kind: str, n: int) -> dict:
    """A random state and random parameters (the family's values scaled by a
    factor in [1/2, 3/2], random loads) by label, the same in every child."""
    from rotor_example import kane

    rng = np.random.default_rng(1000 * (kind == "gyrostat") + n)
    s = system(kind, n)
    text = kane.program(s, form="abbreviated")
    params = {}
    for group in re.findall(r"PARAMETER\((.*?)\);", text, re.S):
        for item in group.split(";"):
            label, value = (x.strip() for x in item.split("="))
            params[label] = float(rng.normal()) if label[:2] in ("F(", "T(") else (
                float(Fraction(value)) * float(rng.uniform(0.5, 1.5)))
    y = {f"U({k})": float(rng.normal()) for k in range(1, s.speeds + 1)}
    angles = len(s.rotors) if kind == "gyrostat" else s.joints
    y |= {f"Q({k})": float(rng.uniform(-3, 3)) for k in range(1, angles + 1)}
    return {"y": y, "p": params}


def agree(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.abs(a - b).max() <= 1e-9 * max(1.0, np.abs(b).max()))


def fit(points) -> float | None:
    """The exponent of ``value ~ size**k``, log-log least squares."""
    pts = [(math.log(s), math.log(v)) for s, v in points if v and s > 1]
    if len(pts) < 2:
        return None
    xs, ys = zip(*pts, strict=True)
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / den if den else None


def predict(points, n: int) -> float | None:
    """``value(n)`` extrapolated from the last two ``(size, value)`` points
    by their power law; None with fewer than two."""
    pts = [(m, v) for m, v in points if v and v > 0]
    if len(pts) < 2:
        return None
    (m1, v1), (m2, v2) = pts[-2:]
    k = math.log(v2 / v1) / math.log(m2 / m1)
    return v2 * (n / m2) ** k


def _run_sizes(rows, kind, form, sizes, limit, args_of) -> None:
    """Run the sizes in order, each in a child with ``limit``; a size whose
    derivation the smaller sizes predict over the limit is not run."""
    walls: list = []
    codegen: list = []
    for n in sizes:
        row = {"system": kind, "form": form, "n": n}
        rows.append(row)
        guess = predict(walls, n)
        if guess is not None and guess > limit:
            row["status"] = (f"not run: the smaller sizes predict {guess:.3g} s for the "
                             f"derivation, over the limit {limit:g} s")
            walls.append((n, guess))
            continue
        stages, status = run_child(args_of(n, predict(codegen, n)), limit)
        row.update(stages=stages, status=status)
        d = stages.get("derive", {})
        walls.append((n, d.get("wall_seconds", limit if "derive" not in stages else None)))
        c = stages.get("codegen", {}).get("seconds")
        if c is None and ("codegen_skipped" in stages or status):
            c = limit
        codegen.append((n, c))
        print(line(row), flush=True)


def measure(kinds: dict, forms, limit: float, codegen_limit: float,
            sympy_limit: float | None) -> list[dict]:
    rows: list = []
    for kind, sizes in kinds.items():
        for form in forms:
            def formac_args(n, codegen_guess, form=form, kind=kind):
                budget = 0 if codegen_guess and codegen_guess > codegen_limit else codegen_limit
                return ["formac", kind, str(n), form, json.dumps(random_state(kind, n)),
                        str(limit), str(budget)]
            _run_sizes(rows, kind, form, sizes, limit, formac_args)
        if sympy_limit is None:
            continue
        _run_sizes(rows, kind, "sympy", sizes, sympy_limit, lambda n, _, kind=kind: [
            "sympy", kind, str(n), json.dumps(random_state(kind, n))])
        for row in rows:
            if (row["system"], row["form"]) != (kind, "sympy"):
                continue
            theirs = row.get("stages", {}).get("evaluate")
            ours = [r["stages"]["evaluate"] for r in rows if r["system"] == kind
                    and r["n"] == row["n"] and r["form"] != "sympy"
                    and "evaluate" in r.get("stages", {})]
            if theirs and ours:
                row["agrees"] = all(agree(mine["X"], theirs["X"]) and agree(mine["Y"], theirs["Y"])
                                    for mine in ours)
    return rows


def line(row) -> str:
    st = row.get("stages", {})
    d, m, c, e, xy, cc, cr = (st.get(k, {}) for k in ("derive", "memory", "codegen", "evaluate",
                                                      "xy", "c", "c_rhs"))

    def num(v, fmt):
        return format(v, fmt) if v is not None else "-"

    if row["form"] == "sympy":
        cse = st.get("cse", {})
        text = (f"{row['system']:9} {'KanesMethod':12} {row['n']:3} {num(d.get('seconds'), '9.3f')}"
                f" {'':>8} {'':>9} {'':>9} {'':>9} {num(cse.get('ops_cse'), '9d')}"
                + (f"  agrees={row['agrees']}" if 'agrees' in row else ""))
    else:
        rhs = min((v for v in (e.get("rhs_seconds"), e.get("rhs_list_seconds")) if v),
                  default=None)
        text = (f"{row['system']:9} {row['form']:12} {row['n']:3} {num(d.get('seconds'), '9.3f')}"
                f" {num(m.get('peak_bytes') and m['peak_bytes'] / 2**20, '8.1f')}"
                f" {num(c.get('ops_plain'), '9d')} {num(c.get('ops_cse'), '9d')}"
                f" {num(rhs and rhs * 1e6, '9.1f')} {num(xy.get('ops_cse'), '9d')}"
                f" {num(cc.get('xy_seconds') and cc['xy_seconds'] * 1e6, '8.1f')}"
                f" {num(cr.get('numpy_rhs_seconds') and cr['numpy_rhs_seconds'] * 1e6, '9.1f')}"
                f" {num(cr.get('rhs_seconds') and cr['rhs_seconds'] * 1e6, '8.1f')}"
                f" {num(cr.get('codegen_seconds'), '7.2f')}"
                f" {num(cr.get('compile_seconds'), '7.2f')}"
                + ("" if cc.get("agrees", True) and cr.get("agrees", True) else " C DIFFERS"))
    notes = [row["status"]] if row.get("status") else []
    notes += [st[k]["reason"] for k in ("codegen_skipped", "xy_skipped") if k in st]
    return text + "".join(f"  [{note}]" for note in notes)


HEADER = (f"{'system':9} {'form':12} {'n':>3} {'derive s':>9} {'peak MB':>8} {'rhs ops':>9} "
          f"{'CSE':>9} {'rhs us':>9} {'X,Y CSE':>9} {'C us':>8} {'f np us':>9} {'f C us':>8} "
          f"{'C gen s':>7} {'gcc s':>7}")


def summary(rows) -> dict:
    def get(kind, form, n, stage, key):
        for r in rows:
            if (r["system"], r["form"], r["n"]) == (kind, form, n):
                return r.get("stages", {}).get(stage, {}).get(key)
        return None

    growth = {}
    for kind in ("gyrostat", "chain"):
        for form in (*FORMS, "sympy"):
            pts = [(r["n"], r["stages"]["derive"]["seconds"]) for r in rows
                   if (r["system"], r["form"]) == (kind, form)
                   and "derive" in r.get("stages", {})
                   and r["stages"]["derive"]["seconds"] >= 0.05]
            ops = [(r["n"], r["stages"][s]["ops_cse"]) for r in rows
                   if (r["system"], r["form"]) == (kind, form)
                   for s in ("xy", "cse") if s in r.get("stages", {})]
            growth[f"{kind}/{form}"] = {"time": fit(pts), "ops_cse": fit(
                [p for p in ops if p[0] >= 4])}
    targets = {}

    def target(name, value, limit, met, case=None):
        """``case``: the (system, form, n) measured; when it has no value
        because it hit a time limit, the target is missed, with the reason."""
        status = None
        if value is None and case is not None:
            status = next((r.get("status") or "no value" for r in rows
                           if (r["system"], r["form"], r["n"]) == case), None)
            if status is None:
                status = "not run"
        targets[name] = {"value": value, "limit": limit, "status": status,
                         "met": (False if status and ("limit" in status or "predict" in status)
                                 else None) if value is None else bool(met(value))}

    target("gyrostat N=50 derives <= 2 s", get("gyrostat", "abbreviated", 50, "derive",
                                                "seconds"), 2.0, lambda v: v <= 2,
           ("gyrostat", "abbreviated", 50))
    target("gyrostat N=50 explicit derives <= 2 s", get("gyrostat", "explicit", 50, "derive",
                                                         "seconds"), 2.0, lambda v: v <= 2,
           ("gyrostat", "explicit", 50))
    target("abbreviated chain n=20 derives <= 2 s",
           get("chain", "abbreviated", 20, "derive", "seconds"), 2.0, lambda v: v <= 2,
           ("chain", "abbreviated", 20))
    k = growth["chain/abbreviated"]["ops_cse"]
    target("abbreviated chain CSE ops grow <= n**3", k, 3.0, lambda v: v <= 3)
    target("explicit chain n=6 derives <= 2 s", get("chain", "explicit", 6, "derive",
                                                    "seconds"), 2.0, lambda v: v <= 2,
           ("chain", "explicit", 6))
    theirs = get("chain", "sympy", 3, "derive", "seconds")
    for form in FORMS:
        ours = get("chain", form, 3, "derive", "seconds")
        ratio = theirs / ours if theirs and ours else None
        target(f"chain n=3 {form} >= 20x faster than KanesMethod", ratio, 20.0,
               lambda v: v >= 20)
    worst = []
    for r in rows:
        if r["form"] != "sympy" or "cse" not in r.get("stages", {}):
            continue
        best = min((v for v in (get(r["system"], f, r["n"], "xy", "ops_cse")
                                for f in FORMS) if v is not None), default=None)
        if best is not None:
            worst.append(best / r["stages"]["cse"]["ops_cse"])
    target("CSE ops <= SymPy cse of KanesMethod (worst ratio, best form)",
           max(worst) if worst else None, 1.0, lambda v: v <= 1)
    rhs = [get("chain", "abbreviated", 20, "evaluate", k)
           for k in ("rhs_seconds", "rhs_list_seconds")]
    best = min((v for v in rhs if v is not None), default=None)
    target("chain n=20 rhs one evaluation <= 100 us", best and best * 1e6, 100.0,
           lambda v: v <= 100, ("chain", "abbreviated", 20))
    c20 = get("chain", "abbreviated", 20, "c", "xy_seconds")
    target("(the same X and Y as formac's C, gcc -O2) <= 100 us", c20 and c20 * 1e6, 100.0,
           lambda v: v <= 100, ("chain", "abbreviated", 20))
    f20 = get("chain", "abbreviated", 20, "c_rhs", "rhs_seconds")
    target("chain n=20 whole rhs (solve included), C backend <= 100 us", f20 and f20 * 1e6,
           100.0, lambda v: v <= 100, ("chain", "abbreviated", 20))
    return {"growth": growth, "targets": targets}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    ap.add_argument("--limit", type=float, default=900.0,
                    help="seconds per formac size (default 900)")
    ap.add_argument("--codegen-limit", type=float, default=400.0,
                    help="seconds for the code generation of one size (default 400)")
    ap.add_argument("--sympy-limit", type=float, default=120.0,
                    help="seconds per KanesMethod size (default 120)")
    ap.add_argument("--no-sympy", action="store_true")
    ap.add_argument("--gyrostat", type=int, nargs="*", default=list(GYROSTAT))
    ap.add_argument("--chain", type=int, nargs="*", default=list(CHAIN))
    ap.add_argument("--forms", nargs="+", default=["abbreviated", "explicit"], choices=FORMS)
    ap.add_argument("--output", type=Path, default=HERE / "results" / "scale.json")
    args = ap.parse_args(argv)
    if args.child:
        what, kind, n, *rest = args.child
        if what == "formac":
            child_formac(kind, int(n), rest[0], json.loads(rest[1]), float(rest[2]),
                         float(rest[3]))
        else:
            child_sympy(kind, int(n), json.loads(rest[0]))
        return 0
    sympy_limit = None
    if not args.no_sympy:
        try:
            import sympy

            sympy_version = sympy.__version__
            sympy_limit = args.sympy_limit
        except ImportError:
            sympy_version = None
            print("SymPy is not installed: no KanesMethod peer")
    print(HEADER)
    rows = measure({"gyrostat": args.gyrostat, "chain": args.chain}, args.forms, args.limit,
                   args.codegen_limit, sympy_limit)
    print()
    for r in rows:
        if r["form"] == "sympy":
            print(line(r))
    for r in rows:
        if r["form"] == "sympy" and r.get("agrees") is False:
            print(f"SymPy's equations differ from formac's: {r['system']} n={r['n']}")
            return 1
    result = summary(rows)
    print("\ngrowth exponents (time; CSE ops, n >= 4):")
    for key, g in result["growth"].items():
        print(f"  {key:22} time n^{g['time'] and round(g['time'], 2)}  "
              f"ops n^{g['ops_cse'] and round(g['ops_cse'], 2)}")
    print("\ntargets:")
    for name, t in result["targets"].items():
        value = "-" if t["value"] is None else f"{t['value']:.4g}"
        met = {True: "met", False: "MISSED", None: "not measured"}[t["met"]]
        why = f" ({t['status']})" if t["value"] is None and t["status"] else ""
        print(f"  {name:62} {value:>10}  (limit {t['limit']:g})  {met}{why}")
    for r in rows:
        r.get("stages", {}).get("evaluate", {}).pop("X", None)
        r.get("stages", {}).get("evaluate", {}).pop("Y", None)
    report = {"machine": platform.platform(), "python": platform.python_version(),
              "sympy": None if sympy_limit is None else sympy_version,
              "limit_s": args.limit, "sympy_limit_s": sympy_limit, "rows": rows} | result
    write_atomic(args.output, json.dumps(report, indent=2) + "\n", parents=True)
    print(f"\nwrote {args.output}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
