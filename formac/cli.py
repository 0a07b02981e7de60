"""The ``formac`` command line (also ``python -m formac``).

::

    formac run FILE.formac [--print 2d|linear|latex] [--width N] [--trace]
                           [--punch DECK] [--output FILE] [--max-steps N]
    formac check FILE.formac          parse only
    formac emit FILE.formac --lang f77|f77d|pli|plid|c|numpy|latex [--cse]
                [--name NAME] [-o OUT]  the PUNCH_F'd values as one routine
    formac repl [--print 2d|linear|latex] [--width N] [--trace]
    formac simulate SCRIPT.formac [--set NAME=VALUE ...] [--params FILE.toml]
                [--effect FILE ...] [--scene FILE.toml] [--t-end T] [--method M]
                [--rtol R] [--atol A] [--step H] [--output-step DT]
                [--json F] [--csv F] [--plot F.png] [--no-cache]
    formac accuracy SCRIPT.formac [the model options] [--methods M,...] [--error OUTPUT]
                [--repeats N] [--quick] [--json F] [--plot DIR]
    formac sweep SCENE.toml [--samples N] [--seed S] [--workers W] [--dask ADDRESS]
                [--chunk N] [--csv F] [--json F] [--npz F] [--plot F.png] [--no-cache]
    formac --version

``run`` and ``emit`` end the run as :func:`formac.lang.interp.run_script`
does (:meth:`~formac.lang.interp.Interpreter.finish`): a script with model
statements (``DYNAMICS``, ...) is resolved as a model, so its model errors
are errors of the command.
``simulate``, ``accuracy`` and ``sweep`` derive a model script (docs/model.md)
or read it from the cache, and simulate it (:mod:`formac.numeric.command`;
numpy is imported only by them); ``sweep`` runs a scene's Monte-Carlo sweep
(its ``[sweep]`` table: :mod:`formac.numeric.sweep`) and prints its summary.
Their errors are one line each, ``FILE:LINE:COLUMN: message`` where there is
a place (a script's statement, a key of a TOML file), with exit status 2; a
run that stops with a failure status exits with 1 (a sweep exits with 0 once
it has run: its failed trajectories are in its summary).
``--debug`` (before or after the command) shows Python tracebacks.  Every
error is ``FILE:LINE:COLUMN: message`` on stderr, then the source line with a
caret under the column (and, for an error inside an F_PROCEDURE, each call
that led there), with exit status 2; a Python traceback is shown only with
``--debug``.  Ctrl-C stops with status 130, without a traceback.  The deck of
``--punch`` is written only when the whole script has run; the file of
``--output`` gets what was printed, also when a later statement fails (the
message says where the script stopped).  Both are written through a temporary
file and a rename, so a half-written file never replaces an earlier one.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from formac.errors import FormacError
from formac.numeric.files import write_atomic as write_atomically

__all__ = ["file_options", "main", "model_command", "model_options", "routine_name",
           "run_options", "sweep_options", "write_atomically"]

EXIT_OK = 0
EXIT_ERROR = 2


def _width(text: str) -> int:
    n = int(text)
    if n < 20:
        raise argparse.ArgumentTypeError("the width must be at least 20")
    return n


def _positive(text: str) -> int:
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError("must be a positive integer")
    return n


def _lang_help() -> str:
    from formac.printing.emit import LANGUAGES

    return "; ".join(f"{key}: {lang.description}" for key, lang in LANGUAGES.items())


def debug_option() -> argparse.ArgumentParser:
    """A parent parser with ``--debug``, for a program and each of its commands
    (so that it goes before or after the command)."""
    debug = argparse.ArgumentParser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show Python tracebacks (before or after the command)")
    return debug


def _parser() -> argparse.ArgumentParser:
    from formac import __version__
    from formac.lang.interp import PRINTERS

    debug = debug_option()
    p = argparse.ArgumentParser(prog="formac", parents=[debug],
                                description="Run FORMAC (PL/I-FORMAC subset) scripts: the "
                                "symbolic derivation of Levinson (1977).")
    p.add_argument("--version", action="version", version=f"formac {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    def printing(q):
        q.add_argument("--print", dest="printer", choices=PRINTERS, default="2d",
                       help="how PRINT_OUT shows values: 2d, the paper's layout with raised "
                            "exponents (default); linear, one line per value that formac "
                            "reads back; latex, one align* display per value")
        q.add_argument("--width", type=_width, default=72,
                       help="line width in characters of the 2d layout, of LaTeX displays "
                            "and of --trace (default 72)")
        q.add_argument("--trace", action="store_true",
                       help="step by step: before each value a statement assigns, print "
                            "FILE:LINE and the statement's text, then the value in the "
                            "--print style; also DO passes, DIFF rules, SAVE and ATOMIZE")

    r = sub.add_parser("run", parents=[debug], help="run a script")
    r.add_argument("file")
    printing(r)
    r.add_argument("--punch", metavar="DECK", help="write the PUNCH_F cards to DECK")
    r.add_argument("--output", "-o", metavar="FILE",
                   help="write the printed output to FILE instead of stdout (what was "
                        "printed before an error too)")
    r.add_argument("--max-steps", type=_positive, metavar="N",
                   help="stop after N statements and loop iterations")

    c = sub.add_parser("check", parents=[debug], help="parse a script without running it")
    c.add_argument("file")

    q = sub.add_parser("repl", parents=[debug], help="type statements one at a time "
                                                     "(help inside lists what it does)")
    printing(q)

    e = sub.add_parser("emit", parents=[debug],
                       help="run a script and write its PUNCH_F'd values as one routine in "
                            "another language")
    e.add_argument("file")
    e.add_argument("--lang", required=True, choices=_languages(), help=_lang_help())
    e.add_argument("--cse", action="store_true", help="shared subexpressions as temporaries")
    e.add_argument("--name", help="the routine's name (default: the script's file name, "
                                  "rotor for rotor.formac)")
    e.add_argument("-o", "--output", metavar="OUT", help="write to OUT instead of stdout")

    m = sub.add_parser("simulate", parents=[debug],
                       help="derive a model script (or read the cache) and simulate it")
    m.add_argument("script", nargs="?", metavar="SCRIPT.formac",
                   help="the model's script, or a model folder (optional with --scene)")
    m.add_argument("--scene", metavar="FILE.toml", help="a scene: the model, its effects, "
                   "parameters, initial state, integrator and outputs (docs/model.md)")
    model_options(m)
    run_options(m)
    file_options(m)

    a = sub.add_parser("accuracy", parents=[debug],
                       help="what accuracy costs: every integrator over a ladder of "
                            "tolerances or steps on the model's standard case")
    a.add_argument("script", metavar="SCRIPT.formac")
    model_options(a)
    a.add_argument("--t-end", type=float, help="the run's end time (default the model's)")
    a.add_argument("--output-step", type=float, help="the grid of the error (default 0.5)")
    a.add_argument("--methods", help="comma-separated integrators (default all)")
    a.add_argument("--error", metavar="OUTPUT",
                   help="measure the error on this output (default: on the whole state)")
    a.add_argument("--repeats", type=int, default=3, help="runs per point, the median "
                                                          "time is reported (default 3)")
    a.add_argument("--quick", action="store_true", help="every other setting, one run each")
    a.add_argument("--quiet", action="store_true", help="no progress on stderr")
    a.add_argument("--json", metavar="F", help="write the results as JSON")
    a.add_argument("--plot", metavar="DIR", help="write PNG plots into DIR (needs matplotlib)")

    w = sub.add_parser("sweep", parents=[debug],
                       help="a Monte-Carlo sweep: a scene run over the distributions of its "
                            "[sweep] table, many trajectories at once")
    sweep_options(w)
    return p


def sweep_options(p: argparse.ArgumentParser, default: str | None = None) -> None:
    """The options of a sweep (formac sweep; a client's sweep command with a
    ``default`` scene)."""
    what = ("a scene with a [sweep] table: samples, seed, the distributions of parameters "
            "and initial values, what to collect")
    if default is None:
        p.add_argument("scene", metavar="SCENE.toml", help=what)
    else:
        p.add_argument("scene", metavar="SCENE.toml", nargs="?", help=f"{what} (default "
                       f"{default})")
    p.add_argument("--samples", type=_positive, help="trajectories (default the scene's)")
    p.add_argument("--seed", type=int, help="the seed of the draws (default the scene's)")
    p.add_argument("--workers", type=_positive, default=1,
                   help="local processes running chunks of trajectories (default 1)")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="run the chunks on the Dask scheduler at ADDRESS (tcp://host:8786; "
                        "needs the cluster extra: pip install 'formac[cluster]')")
    p.add_argument("--chunk", type=_positive,
                   help="trajectories integrated together (memory and speed, never the "
                        "results; default the samples shared out, 1000 to 5000 together)")
    p.add_argument("--csv", metavar="F", help="write the per-trajectory table as CSV")
    p.add_argument("--json", metavar="F", help="write the table and its summary as JSON")
    p.add_argument("--npz", metavar="F", help="write the table as a numpy .npz archive")
    p.add_argument("--plot", metavar="F.png",
                   help="histograms of the collected quantities (PNG; needs matplotlib)")
    p.add_argument("--no-cache", action="store_true", help="derive again, do not use the cache")


def model_options(p: argparse.ArgumentParser) -> None:
    """The options that say which model, with which values (simulate, accuracy)."""
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a PL/I variable the script assigns (N=6: an outside constant of the "
                        "derivation), or a parameter (MB=450, BETA=110,100,90: its value "
                        "for the run); may be repeated")
    p.add_argument("--params", metavar="FILE.toml",
                   help="parameter values: NAME = number, BASE = [numbers] for a family, or "
                        "a schedule table, as a scene's [parameters]")
    p.add_argument("--effect", action="append", metavar="FILE",
                   help="an effect file composed into the script (may be repeated)")
    p.add_argument("--no-cache", action="store_true", help="derive again, do not use the cache")
    p.add_argument("--backend", choices=("numpy", "c"), default="numpy",
                   help="what evaluates the right-hand side: the generated numpy code "
                        "(default), or c: the whole right-hand side as C, compiled once by "
                        "gcc into the model's folder")


def run_options(p: argparse.ArgumentParser, defaults: str = "the model's") -> None:
    """The options of one run."""
    p.add_argument("--t-end", type=float, help=f"end time (default {defaults})")
    p.add_argument("--method", help="the integrator (default DOP853; an unknown name lists "
                                    "the known ones)")
    p.add_argument("--rtol", type=float, help="relative tolerance (default 1e-10)")
    p.add_argument("--atol", type=float, help="absolute tolerance (default 1e-12)")
    p.add_argument("--step", type=float, help="the step of the fixed-step methods")
    p.add_argument("--output-step", type=float, metavar="DT",
                   help="output times k*DT, exactly (default 1)")


def file_options(p: argparse.ArgumentParser) -> None:
    """The result's files."""
    p.add_argument("--json", metavar="F", help="write t, every coordinate, speed and output, "
                                               "status and message as JSON")
    p.add_argument("--csv", metavar="F", help="write the same columns as CSV")
    p.add_argument("--plot", metavar="F.png", help="plot the outputs against t, titled by the "
                                                   "scene or the model (PNG or JPEG, by the "
                                                   "suffix; needs matplotlib)")


def model_command(run, args) -> int:
    """``run(args)`` of a model command, with its errors as one line each on
    stderr and exit status 2 (a traceback only with ``--debug``)."""
    from formac.numeric.model import ModelFolderError

    try:
        return run(args)
    except BrokenPipeError:  # the reader (| head) went away: stop quietly
        return _broken_pipe()
    except (FormacError, ModelFolderError, ValueError, OSError) as e:
        if getattr(args, "debug", False):
            traceback.print_exception(e)
        if isinstance(e, FormacError) and e.line is None:
            text = f"{e.source or getattr(args, 'script', None) or 'formac'}:1:1: {e.msg}"
        elif isinstance(e, FormacError | ValueError):
            text = str(e)
        else:
            text = f"{getattr(e, 'filename', None) or 'formac'}: {e.strerror or e}"
        print(text, file=sys.stderr)
        return EXIT_ERROR


def _languages() -> tuple:
    from formac.printing.emit import LANGUAGES

    return tuple(LANGUAGES)


def routine_name(path: str) -> str:
    """The default routine name for the script ``path``: its file name without
    the extension, with every character that is not a letter, digit or ``_``
    made ``_`` (``R`` in front if it does not start with a letter), at most 31
    characters.

    >>> routine_name("rotor_example/rotor.formac"), routine_name("2-body.formac")
    ('rotor', 'R2_body')
    """
    stem = os.path.splitext(os.path.basename(path))[0]
    name = "".join(ch if ch.isascii() and (ch.isalnum() or ch == "_") else "_" for ch in stem)
    if not name[:1].isalpha():
        name = "R" + name
    return name[:31]


def _read_script(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except FileNotFoundError:
        raise FormacError("file not found", source=path, line=1, column=1) from None
    except IsADirectoryError:
        raise FormacError("is a directory, not a script", source=path, line=1,
                          column=1) from None
    except UnicodeDecodeError as e:
        raise FormacError(f"the file is not UTF-8 text (byte {e.start})", source=path, line=1,
                          column=1) from None
    except OSError as e:
        raise FormacError(f"cannot read the file: {e.strerror}", source=path, line=1,
                          column=1) from None


def _write(path: str, text: str, script: str) -> None:
    try:
        write_atomically(path, text)
    except OSError as e:
        raise FormacError(f"cannot write {path}: {e.strerror or e}", source=script, line=1,
                          column=1) from None


def _report(err: BaseException, path: str, debug: bool) -> int:
    if debug:
        traceback.print_exception(err)
    if isinstance(err, FormacError):
        text = err.report() if err.line is not None else f"{path}:1:1: {err.msg}"
    else:
        src, line, col = getattr(err, "formac_where", (path, 1, 1))
        text = f"{src or path}:{line}:{col}: internal error: {type(err).__name__}: {err}"
    print(text, file=sys.stderr)
    return EXIT_ERROR


def _broken_pipe() -> int:
    """Standard output to /dev/null (the reader went away), status 1."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 1


def _cmd_check(args) -> int:
    from formac.lang.parser import parse_program

    try:
        program = parse_program(_read_script(args.file), args.file)
    except Exception as e:
        return _report(e, args.file, args.debug)
    print(f"{args.file}: ok, {len(program.body)} top-level statement(s)")
    return EXIT_OK


def _cmd_run(args) -> int:
    import io

    from formac.lang.interp import Interpreter, _statement_cards
    from formac.lang.parser import parse_program

    out = io.StringIO() if args.output else sys.stdout
    interp = Interpreter(printer=args.printer, width=args.width, out=out, trace=args.trace,
                         max_steps=args.max_steps, make_cards=bool(args.punch),
                         keep_outputs=False)
    status = EXIT_OK
    started = False  # the script parsed and started: --output gets what it printed
    stopped = None  # where it stopped early, if it did
    try:
        program = parse_program(_read_script(args.file), args.file)
        started = True
        how = "stopped"
        try:
            interp.run(program)
            how = "ended, and the model's checks failed,"
            interp.finish()  # the end of the run: the model's checks
        except KeyboardInterrupt:
            stopped = "was interrupted"
            raise
        except Exception as e:
            stopped = _stop_place(e, args.file, how)
            raise
        if args.punch:
            if interp.punched and _statement_cards() is None:
                raise FormacError("--punch: the FORTRAN printer (formac.printing.fortran) is "
                                  "not available", source=args.file, line=1, column=1)
            _write(args.punch, "".join(card + "\n" for card in interp.cards), args.file)
    except KeyboardInterrupt:
        print(f"{args.file}: interrupted", file=sys.stderr)
        status = 130
    except BrokenPipeError:  # the reader (| head) went away: stop quietly
        return _broken_pipe()
    except Exception as e:
        status = _report(e, args.file, args.debug)
    finally:
        interp.close()
        if not args.output:
            sys.stdout.flush()
    if args.output and started:
        try:
            _write(args.output, out.getvalue(), args.file)
        except FormacError as e:
            return _report(e, args.file, args.debug)
        if stopped is not None:
            print(f"{args.output}: the output printed before the script {stopped}",
                  file=sys.stderr)
    return status


def _stop_place(err: BaseException, path: str, how: str = "stopped") -> str:
    """Where a failed run stopped: ``stopped at FILE:LINE:COLUMN`` (``how``
    says what happened there)."""
    if isinstance(err, FormacError) and err.line is not None:
        return f"{how} at {err.source or path}:{err.line}:{err.column}"
    src, line, col = getattr(err, "formac_where", (path, 1, 1))
    return f"{how} at {src or path}:{line}:{col}"


def _cmd_emit(args) -> int:
    import io

    from formac.lang.interp import Interpreter
    from formac.lang.parser import parse_program
    from formac.printing.emit import emit

    interp = Interpreter(printer="linear", out=io.StringIO())
    try:
        program = parse_program(_read_script(args.file), args.file)
        interp.run(program)
        interp.finish()
        if not interp.punched:
            raise FormacError("the script punches nothing (no PUNCH_F): nothing to emit",
                              source=args.file, line=1, column=1)
        text = emit(args.lang, interp.punched, cse=args.cse,
                    name=args.name or routine_name(args.file))
        if args.output:
            _write(args.output, text, args.file)
        else:
            sys.stdout.write(text)
    except Exception as e:
        return _report(e, args.file, args.debug)
    finally:
        interp.close()
    return EXIT_OK


def _cmd_repl(args) -> int:
    from formac.lang.interp import Interpreter
    from formac.lang.repl import repl

    interp = Interpreter(printer=args.printer, width=args.width, out=sys.stdout,
                         trace=args.trace, echo=True, show_cards=True)
    return repl(interp, debug=args.debug)


def main(argv=None) -> int:
    """Entry point of the ``formac`` command; returns the exit status."""
    try:
        args = _parser().parse_args(argv)
        args.debug = getattr(args, "debug", False)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "check":
            return _cmd_check(args)
        if args.command == "emit":
            return _cmd_emit(args)
        if args.command in ("simulate", "accuracy", "sweep"):
            from formac.numeric import command

            run = {"simulate": command.simulate_command, "accuracy": command.accuracy_command,
                   "sweep": command.sweep_command}[args.command]
            return model_command(run, args)
        return _cmd_repl(args)
    except KeyboardInterrupt:
        print("formac: interrupted", file=sys.stderr)
        return 130
