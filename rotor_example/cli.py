"""``python -m rotor_example``: derive, simulate, run (both), accuracy, sweep, library.

Shortcuts to the general commands (``formac simulate``, ``formac accuracy``,
:mod:`formac.numeric.command`) for the rotor: ``simulate`` and ``run`` run a
rotor scene (``--scene FILE.toml``, :mod:`rotor_example.scene`; without it
the paper's, ``scenes/paper.toml``), with ``--t-end``, ``--method``,
``--rtol``, ``--atol`` and ``--step`` over the scene's; ``derive`` writes the
model folder of a scene; ``accuracy`` is :func:`rotor_example.accuracy.accuracy_main`;
``sweep`` is ``formac sweep`` of a rotor sweep scene (default the shipped
dispersion of the paper's case, ``scenes/dispersion.toml``; a bare name is
looked up in ``scenes/``) with the rotor's physics among the checks of every
draw.

What the rotor adds is presentation: the report names the script's ``KE``
and ``HABS`` K and H, in SI units, shows theta in degrees every 10 s, and
the JSON and CSV files keep their keys (``t``, ``theta``, ``K``, ``H``,
``q``, ``u``, ``quat``, ``x``, ``work_<effect>``, ``cond``, ``status``,
``message``), one sample at each output time of the run (the scene's
``output_step``, or ``--output-step``).  The files' numbers are SI, angles in radians: the
JSON has a ``units`` table, the CSV header says each column's unit
(``theta[rad]``); the text table and the plot show theta in degrees and say
so.  Every error is one line on stderr and exit
status 2 (a scene's errors read ``FILE:LINE:COLUMN: message``); every file is
written atomically.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from formac import __version__
from formac.cli import debug_option, model_command, run_options, sweep_options
from formac.numeric.files import write_atomic
from formac.numeric.report import PLOT_FORMATS, Column, Presentation, write_plot
from formac.numeric.result import csv_text
from rotor_example import effects as fx

__all__ = ["PRESENTATION", "main", "write_csv", "write_json"]

DEG = 180.0 / math.pi


def _table_step(t_end: float) -> float:
    """theta every 10 s, or every power of ten that gives 10 to 100 rows."""
    return 10.0 if t_end <= 200 else 10.0 ** math.floor(math.log10(t_end / 10))


_WORK = {e.work: f"work done by {e.name}" for e in fx.EFFECTS.values() if e.work}
#: How the rotor's report, table and plot name the script's quantities.
PRESENTATION = Presentation(
    names={"KE": "K", "HABS": "H", "JAC": "Jacobi integral", **_WORK},
    units={"KE": "N-m", "HABS": "kg-m^2/s", "JAC": "N-m", **dict.fromkeys(_WORK, "N-m")},
    time="t (s)", table=(Column("THETA", "theta (deg)", DEG),),
    plot=(Column("THETA", r"$\theta$ (deg)", DEG),), title="",
    table_step=_table_step, units_note="units: SI (kg, m, s, N, N-m)",
    balance=("KE", tuple(_WORK)))


def _presentation(scene) -> Presentation:
    """The rotor's presentation with a plot title naming ``scene`` (only the
    paper's case is the paper's Fig. 2)."""
    name = scene.name or str(scene.source)
    title = "the paper's case (Levinson 1977, Fig. 2)" if name == "paper" else f"scene {name}"
    return dataclasses.replace(PRESENTATION, title=title)


# -- the files, in their former keys ------------------------------------------------------
#: (JSON key, former output name, CSV headers, result field)
COLUMNS = (("theta", "theta", ("theta",), "theta"), ("K", "K", ("K",), "K"),
           ("H", "H", ("H",), "H"), ("q", "q", ("q",), "q"),
           ("u", "u", tuple(f"u{j}" for j in range(1, 8)), "u"),
           ("quat", "quaternion", ("eps1", "eps2", "eps3", "eps4"), "quat"),
           ("x", "x", ("x1", "x2", "x3"), "x"))
#: The unit of each JSON key (u: B's angular velocity and the rotor's rate
#: relative to B, then the velocity of B*; quat: the Euler parameters).
UNITS = {"t": "s", "theta": "rad", "K": "N-m", "H": "kg-m^2/s", "q": "rad",
         "u": ["rad/s"] * 4 + ["m/s"] * 3, "quat": "1", "x": "m", "cond": "1",
         **{f"work_{e.name}": "N-m" for e in fx.EFFECTS.values() if e.work}}


def _unit(key: str, k: int = 0) -> str:
    unit = UNITS[key]
    return unit[k] if isinstance(unit, list) else unit


def _samples(res) -> np.ndarray:
    """Each output time once (the run's output times: every second, or the
    scene's ``output_step``)."""
    return np.unique(np.asarray(res.t), return_index=True)[1]


def _columns(res, i) -> list:
    """``(json key, csv headers, values (k, n))`` of the computed outputs."""
    cols = []
    for key, name, heads, fld in COLUMNS:
        values = np.asarray(getattr(res, fld))
        if name in res.outputs and values.size:
            if key == "x" and res.outputs == ("theta", "q", "u", "quaternion", "x", "K", "H"):
                continue  # the paper's file: without x, as it always was
            cols.append((key, heads, values.reshape(len(heads), -1)[:, i]))
    for name, w in res.work.items():
        cols.append((f"work_{name}", (f"work_{name}",), np.asarray(w)[None, i]))
    if "cond" in res.outputs and len(res.cond) == len(res.t):
        cols.append(("cond", ("cond",), np.asarray(res.cond)[None, i]))
    return cols


def write_json(res, path) -> None:
    """The result at each output time, in the former keys, with their ``units``."""
    i = _samples(res)
    data = {"t": res.t[i].tolist()}
    units = {"t": UNITS["t"]}
    for key, heads, values in _columns(res, i):
        data[key] = values[0].tolist() if len(heads) == 1 else values.T.tolist()
        units[key] = UNITS[key]
    data.update(units=units, status=int(res.status), message=str(res.message))
    write_atomic(path, json.dumps(data) + "\n")


def write_csv(res, path) -> None:
    """The same as CSV: ``t[s],theta[rad],K[N-m],H[kg-m^2/s],u1[rad/s],...``."""
    i = _samples(res)
    cols = _columns(res, i)
    heads = ["t[s]", *(f"{h}[{_unit(key, k)}]" for key, hs, _ in cols
                       for k, h in enumerate(hs))]
    data = [res.t[i], *(row for _, _, values in cols for row in values)]
    write_atomic(path, csv_text(heads, data, "{:.12g}".format))


# -- the commands ---------------------------------------------------------------------------
def _scene(args):
    """The scene of ``--scene``, else the paper's case with the former default
    outputs (theta, q, u, quaternion, x, K, H)."""
    from rotor_example.model import LEGACY_OUTPUTS
    from rotor_example.scene import load_scene

    if args.scene:
        return load_scene(args.scene)
    return load_scene("paper.toml").with_options(outputs=LEGACY_OUTPUTS)


def _simulate(args, scene) -> int:
    from formac.numeric.command import simulate_command
    from rotor_example.model import legacy_result
    from rotor_example.params import physics

    print(f"scene {scene.name or scene.source}: effects "
          f"{', '.join(scene.effect_names) or 'none'}")
    def files(res, args, model, presentation):
        res = legacy_result(res, scene.outputs, scene.effect_names)
        written = []
        for path, write in ((args.json, write_json), (args.csv, write_csv)):
            if path:
                write(res, path)
                written.append(path)
        if args.plot:
            if not len(res.theta):
                raise ValueError("--plot needs the theta output (add \"theta\" to [outputs] "
                                 "quantities)")
            write_plot(res, args.plot, ("THETA",), presentation)
        return written + [args.plot] * bool(args.plot)

    return simulate_command(args, _presentation(scene), scene.general(), files,
                            checks=(physics,))


def cmd_simulate(args) -> int:
    return _simulate(args, _scene(args))


def cmd_run(args) -> int:
    from formac.derivation import cache_dir

    t0 = time.perf_counter()
    scene = _scene(args)
    model = scene.model(use_cache=not args.no_cache)
    ready = f"model ready in {time.perf_counter() - t0:.3f} s"
    print(f"{ready} (derived now, the cache not used)" if args.no_cache else
          f"{ready} (derivation {model.summary['derive_seconds']:.3f} s, cache {cache_dir()})")
    return _simulate(args, scene)


def cmd_derive(args) -> int:
    scene = _scene(args)
    out = Path(args.output)
    model = scene.model(use_cache=False, folder=out)
    summary = model.summary
    if args.scene:
        print(f"scene {scene.name or scene.source}: effects "
              f"{', '.join(scene.effect_names) or 'none'}")
    entries = summary["entries"]
    terms = summary["terms"]
    print(f"derived {entries['X']} X(J,K), {entries['Y']} Y(J), the rates of "
          f"{entries['rates']} coordinates and {entries['outputs']} outputs in "
          f"{summary['derive_seconds']:.3f} s")
    print(f"terms: X {sum(v for k, v in terms.items() if k.startswith('X('))}, "
          f"Y {sum(v for k, v in terms.items() if k.startswith('Y('))}")
    for name, ops in summary["operations"].items():
        c = ops["cse"]
        print(f"operations ({name}, with CSE): {c['adds']} adds/subtracts, {c['mults']} "
              f"multiplies, {c['divs']} divides, {c['calls']} calls")
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    print("wrote " + ", ".join(str(out / f) for f in files))
    return 0


def cmd_accuracy(args) -> int:
    from rotor_example.accuracy import accuracy_main

    return int(accuracy_main(list(args.rest)) or 0)


def cmd_sweep(args) -> int:
    from formac.numeric.command import sweep_command
    from rotor_example.params import physics
    from rotor_example.scene import scene_path

    args.scene = str(scene_path(args.scene or "dispersion.toml"))
    return sweep_command(args, checks=(physics,))


def cmd_library(args) -> int:
    from rotor_example.library import write_library

    decks = write_library(args.output, only=args.only, log=print)
    print(f"wrote {len(decks)} configurations and the index to {args.output}")
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", metavar="FILE.toml",
                   help="a scene file (rotor_example/scenes/*.toml; a bare name such as "
                        "paper.toml, or paper, is also looked up there; default the paper's)")
    run_options(p, "100, or the scene's")
    p.add_argument("--json", metavar="PATH",
                   help="write t (s), theta (rad), K, H, q, u, quat at each output time "
                        "(the scene's output_step, or --output-step), with a units table")
    p.add_argument("--csv", metavar="PATH", help="write the same as CSV (each header names "
                                                 "its unit: theta[rad])")
    p.add_argument("--plot", metavar="PATH", help="write the plot of theta (deg) against t (s), "
                                                  f"titled by the scene ({PLOT_FORMATS}; "
                                                  "needs matplotlib)")
    p.add_argument("--no-cache", action="store_true", help="derive again, do not use the cache")


def build_parser() -> argparse.ArgumentParser:
    debug = debug_option()
    ap = argparse.ArgumentParser(prog="python -m rotor_example", parents=[debug],
                                 description="The rotor spacecraft of Levinson (1977).")
    ap.add_argument("--version", action="version", version=f"rotor_example {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser = functools.partial(sub.add_parser, parents=[debug])  # --debug after it too
    d = sub.add_parser("derive", help="derive the model folder: X, Y, rates, outputs, the "
                                      "FORTRAN deck and the numpy code")
    d.add_argument("-o", "--output", default="rotor_out", help="folder (default rotor_out)")
    d.add_argument("--scene", metavar="FILE.toml", help="derive this scene's effects")
    d.set_defaults(func=cmd_derive)
    s = sub.add_parser("simulate", help="simulate the paper's case, or a scene")
    _common(s)
    s.set_defaults(func=cmd_simulate)
    r = sub.add_parser("run", help="derive (or use the cache) and simulate: the paper's check")
    _common(r)
    r.set_defaults(func=cmd_run)
    a = sub.add_parser("accuracy", help="accuracy versus cost of the integrators (its options "
                       "are its own: accuracy --help)", add_help=False)
    a.set_defaults(func=cmd_accuracy, rest=())
    w = sub.add_parser("sweep", help="a Monte-Carlo sweep of a rotor scene with a [sweep] table "
                                     "(default the dispersion of the paper's case)")
    sweep_options(w, "scenes/dispersion.toml")
    w.set_defaults(func=cmd_sweep)
    lib = sub.add_parser("library", help="the library of decks: each configuration's "
                                         ".formac program, FORTRAN, C and numpy code, and "
                                         "an index")
    lib.add_argument("-o", "--output", required=True, metavar="DIR", help="the folder")
    lib.add_argument("--only", action="append", metavar="NAME",
                     help="only this configuration (repeatable)")
    lib.set_defaults(func=cmd_library)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args, rest = ap.parse_known_args(argv)
    if args.command == "accuracy":
        args.rest = rest
    elif rest:
        ap.error(f"unrecognized arguments: {' '.join(rest)}")
    try:
        return model_command(args.func, args)
    except KeyboardInterrupt:
        print("rotor_example: interrupted", file=sys.stderr)
        return 130
