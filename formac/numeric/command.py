"""The commands ``formac simulate`` and ``formac accuracy`` (after the command line
of :mod:`formac.cli` has parsed their arguments).

``formac simulate SCRIPT.formac`` derives the script's model (or reads it from
the cache), simulates it and reports (:mod:`formac.numeric.report`):

* ``--effect FILE`` adds an effect file to the derivation;
* ``--set NAME=VALUE``: for a PL/I variable the script assigns plainly
  (``N = 4``) an outside constant of the derivation (a new model, cached by
  its key); for a parameter (``MB``, ``BETA(1)``, or a family ``BETA=1,2,3``)
  its value for the run; anything else is an error naming both kinds;
* ``--params FILE.toml``: parameter values, as a scene's ``[parameters]``;
* ``--scene FILE.toml``: a general scene (:mod:`formac.numeric.scene`), whose
  options the command line's override;
* ``--t-end``, ``--method``, ``--rtol``, ``--atol``, ``--step``,
  ``--output-step``: the run (default the model's end time, DOP853 at rtol
  1e-10, atol 1e-12, outputs every second);
* ``--json``, ``--csv``, ``--plot FILE.png`` (or ``.jpg``): the result's files;
* ``--backend c``: the right-hand side compiled by gcc
  (:mod:`formac.numeric.compiled`) instead of the numpy code.

``formac accuracy SCRIPT.formac`` runs the work-precision engine
(:mod:`formac.numeric.precision`) on the model's standard case.

Errors are ValueErrors (a message naming the argument), SceneErrors (``FILE:
LINE:COLUMN: message``, one line each) and FormacErrors of the derivation;
:mod:`formac.cli` prints them.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from formac.numeric import precision
from formac.numeric.files import write_atomic
from formac.numeric.integrators import METHODS
from formac.numeric.labels import Names
from formac.numeric.model import load_model
from formac.numeric.report import (
    GENERAL,
    check_plot_path,
    report,
    write_csv,
    write_json,
    write_plot,
)
from formac.numeric.scene import Scene, load_scene, parameters_file

__all__ = ["Progress", "Run", "accuracy_command", "prepare", "simulate_command", "split_sets",
           "sweep_command"]

#: The options of a run the command line may give (argument -> simulate's keyword).
RUN_OPTIONS = {"t_end": "t_end", "method": "method", "rtol": "rtol", "atol": "atol",
               "step": "step", "output_step": "output_step"}


class Progress:
    """A progress bar on stderr, shown once a run has lasted a second (and
    only on a terminal, or when ``FORMAC_PROGRESS=1``): of the time ``t`` up
    to ``t_end``, or, with a ``unit``, of a count (``12/100 trajectories``)."""

    def __init__(self, t_end: float, stream=None, unit: str | None = None) -> None:
        self.t_end = t_end
        self.unit = unit
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.shown = False
        self.enabled = os.environ.get("FORMAC_PROGRESS") == "1" or (
            hasattr(self.stream, "isatty") and self.stream.isatty())
        self._last = 0.0

    def __call__(self, t: float, total: float | None = None) -> None:
        now = time.perf_counter()
        end = t >= (self.t_end if total is None else total)
        if not self.enabled or now - self.start < 1.0 or (now - self._last < 0.1 and not end):
            return
        self._last = now
        frac = min(max(t / self.t_end, 0.0), 1.0)
        n = int(frac * 30)
        where = f"t = {t:8.2f}" if self.unit is None else \
            f"{int(t)}/{int(self.t_end)} {self.unit}"
        self.stream.write(f"\r[{'#' * n}{'.' * (30 - n)}] {100 * frac:5.1f}%  {where}")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _number(name: str, text: str):
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"--set {name}={text}: the value must be a number") from None


def parse_set(item: str) -> tuple[str, object]:
    """``"N=6"`` -> ``("N", 6)``; ``"BETA=1,2,3"`` -> ``("BETA", [1, 2, 3])``."""
    name, sep, text = item.partition("=")
    name = name.strip()
    if not sep or not name or not text.strip():
        raise ValueError(f"--set {item}: expected NAME=VALUE (NAME=V1,V2,... for a family)")
    parts = [p.strip() for p in text.split(",")]
    values = [_number(name, p) for p in parts]
    return name, values if len(values) > 1 else values[0]


def split_sets(items, plain) -> tuple[dict, dict]:
    """``(constants, run values)`` of ``--set`` items: the names in ``plain``
    (PL/I variables the script assigns) are constants, the others values."""
    constants, values = {}, {}
    for item in items or ():
        name, v = parse_set(item)
        (constants if name in plain else values)[name] = v
    return constants, values


def _plain_names(script: str, source: str, effects) -> list[str]:
    """The PL/I variables the script and its effect files assign plainly."""
    from formac.lang.interp import plain_assigned
    from formac.lang.parser import parse_effects, parse_program

    names = plain_assigned(parse_program(script, source))
    for name, text in effects:
        names += [n for n in plain_assigned(parse_effects(text, name)) if n not in names]
    return names


def _read(path: str, what: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such {what}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"{path}: cannot read the {what}: {getattr(e, 'strerror', None) or e}") \
            from None


@dataclass
class Run:
    """A prepared run: the model and the keyword arguments of its simulation."""

    model: object
    options: dict
    title: str
    extra: dict = field(default_factory=dict)


def _check_values(model, values: dict, plain) -> None:
    """Every ``--set`` run value names a parameter (label or family)."""
    names = Names(model.parameters)
    for name in values:
        if name not in names:
            raise ValueError(
                f"--set {name}=...: {name} is neither a PL/I variable the script assigns "
                f"({', '.join(plain) or 'none'}: outside constants of the derivation) nor a "
                f"parameter of the model {model.name} ({names.describe()}: values for the "
                "run)")


def _check_step(options: dict, step_arg) -> None:
    """``--step`` against the method: a fixed-step method needs one (from the
    command line or the scene), an adaptive one refuses ``--step`` (it would
    be ignored) and drops a scene's step."""
    method = options.get("method", "DOP853")
    m = METHODS.get(method)
    if m is None:
        return  # simulate names the known methods
    fixed = ", ".join(k for k, v in METHODS.items() if v.fixed_step)
    if m.fixed_step and options.get("step") is None:
        raise ValueError(f"--method {method} is a fixed-step method: give its step with "
                         "--step H (in the model's time unit), or choose an adaptive method "
                         "(the default DOP853)")
    if not m.fixed_step and step_arg is not None:
        raise ValueError(f"--step is only used by the fixed-step methods ({fixed}); --method "
                         f"{method} chooses its own steps from --rtol and --atol")
    if not m.fixed_step:
        options.pop("step", None)


def prepare(args, scene: Scene | None = None, checks=()) -> Run:
    """The model and the options of ``args`` (and of ``scene``, whose options
    the command line's override); ``checks`` are added to the model's checks
    of its parameters (a client's physics)."""
    if getattr(args, "plot", None):
        check_plot_path(args.plot)
    use_cache = not getattr(args, "no_cache", False)
    if scene is None and getattr(args, "scene", None):
        scene = load_scene(args.scene)
    effects = [(str(p), _read(p, "effect file")) for p in getattr(args, "effect", None) or ()]
    if scene is not None:
        script_path = str(scene.model)
        effects = [(str(p), _read(str(p), "effect file")) for p in scene.effects] + effects
    elif getattr(args, "script", None):
        script_path = args.script
    else:
        raise ValueError("give the script to simulate (SCRIPT.formac) or a scene (--scene)")
    folder = Path(script_path, "model.json").is_file()  # a model folder, derived before
    plain = [] if folder else _plain_names(_read(script_path, "script"), script_path, effects)
    constants, values = split_sets(getattr(args, "set", None), plain)
    if scene is not None:
        constants = {**scene.constants, **constants}
    model = load_model(script_path, effects=effects, constants=constants or None,
                       use_cache=use_cache, backend=getattr(args, "backend", None) or "numpy")
    model.checks.extend(checks)
    _check_values(model, values, plain)
    options = {}
    if scene is not None:
        scene.check(model)
        options = scene.simulate_options()
    if getattr(args, "params", None):
        pfile = parameters_file(args.params)
        pfile.check(model)
        file_options = pfile.simulate_options()
        for key in ("params", "schedules"):
            if file_options[key]:
                options[key] = {**(options.get(key) or {}), **file_options[key]}
    if values:
        options["params"] = {**(options.get("params") or {}), **values}
        if options.get("schedules"):
            options["schedules"] = {k: v for k, v in options["schedules"].items()
                                    if k not in values}
    for arg, key in RUN_OPTIONS.items():
        v = getattr(args, arg, None)
        if v is not None:
            options[key] = v
    _check_step(options, getattr(args, "step", None))
    title = scene.name if scene is not None and scene.name else model.name
    return Run(model, options, title)


def simulate_command(args, presentation=None, scene: Scene | None = None, files=None,
                     out=None, checks=()) -> int:
    """``formac simulate``: returns the exit status (0, or 1 for a run that
    stopped with a failure status).  ``files(res, args, model, presentation)``
    writes a client's
    own files instead of the general JSON, CSV and plot (see
    :func:`write_files`)."""
    run = prepare(args, scene, checks)
    presentation = presentation or GENERAL
    if not presentation.title:  # the plot names what was run
        presentation = dataclasses.replace(presentation, title=run.title)
    t_end = run.options.get("t_end", run.model.t_end)
    progress = Progress(t_end)
    try:
        res = run.model.simulate(progress=progress, **run.options)
    finally:
        progress.close()
    written = []
    if res["t"].size:  # (the files first: they are the product, the report follows)
        written = (files or write_files)(res, args, run.model, presentation)
    report(res, run.model, presentation, out=out)
    for path in written:
        print(f"wrote {path}", file=out)
    return 0 if res["success"] else 1


def sweep_command(args, checks=(), out=None) -> int:
    """``formac sweep SCENE.toml``: the scene's sweep (:mod:`formac.numeric.sweep`)
    run, its summary printed and its per-trajectory table written (``--csv``,
    ``--json`` with the summary, ``--npz``), histograms with ``--plot``;
    ``--samples`` and ``--seed`` override the scene's.  ``checks`` are added
    to the model's checks of its parameters (a client's physics).  Returns 0
    once the sweep has run: its failed trajectories are in the summary and the
    table, with their statuses."""
    from formac.numeric.sweep import load_sweep

    if args.plot:
        check_plot_path(args.plot, (".png",))  # the sweep's histograms are PNG
    s = load_sweep(args.scene)
    model = s.load_model(use_cache=not args.no_cache)
    model.checks.extend(checks)
    total = args.samples if args.samples is not None else s.sweep.count()
    progress = Progress(total, unit="trajectories")
    try:
        r = s.run(model, samples=args.samples, seed=args.seed, workers=args.workers,
                  dask=args.dask, chunk=args.chunk,
                  progress=progress if progress.enabled else None)
    finally:
        progress.close()
    written = []
    for path in (args.csv, args.json, args.npz):
        if path:
            r.write(path)
            written.append(path)
    if args.plot:
        r.plot(args.plot)
        written.append(args.plot)
    print(f"sweep {s.scene.name or model.name}: {r.summary_text()}", end="", file=out)
    for path in written:
        print(f"wrote {path}", file=out)
    return 0


def write_files(res, args, model, presentation=None) -> list:
    """``--json``, ``--csv`` and ``--plot`` of ``args`` for the result ``res``;
    returns the files written."""
    written = []
    if getattr(args, "json", None):
        write_json(res, args.json)
        written.append(args.json)
    if getattr(args, "csv", None):
        write_csv(res, args.csv)
        written.append(args.csv)
    if getattr(args, "plot", None):
        write_plot(res, args.plot, model.outputs, presentation)
        written.append(args.plot)
    return written


def accuracy_command(args, out=print) -> int:
    """``formac accuracy``: the work-precision report of the model's standard
    case (its parameters with ``--set``/``--params``, its end time or
    ``--t-end``), error measured on ``--error OUTPUT`` or on the state."""
    run = prepare(args)
    model = run.model
    methods = args.methods.split(",") if args.methods else None
    bad = [m for m in methods or () if m not in METHODS]
    if bad:
        raise ValueError(f"--methods: unknown {', '.join(bad)}; known: {', '.join(METHODS)}")
    if args.repeats < 1:
        raise ValueError("--repeats must be at least 1")
    ladders = precision.default_ladders(methods, bool(model.quaternions))
    if args.quick:
        ladders = {m: v[::2] for m, v in ladders.items()}
    problem = precision.model_problem(
        model, params=run.options.get("params"), t_end=run.options.get("t_end"),
        dt=run.options.get("output_step") or 0.5, error=args.error)

    def progress(pt):
        if not args.quiet:
            print(f"  {pt.method:8} {pt.setting:9.3g}  {1e3 * pt.seconds:9.1f} ms  "
                  f"{pt.error_text()}", file=sys.stderr)

    results = precision.report([problem], ladders, repeats=1 if args.quick else args.repeats,
                               progress=progress, plot=args.plot, out=out)
    out(f"total {results['seconds']:.1f} s")
    if args.json:
        write_atomic(args.json, json.dumps(results, indent=1) + "\n")
        out(f"wrote {args.json}")
    return 0
