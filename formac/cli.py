"""The ``formac`` command line (also ``python -m formac``).

::

    formac run FILE.formac [--print 2d|linear] [--width N] [--punch DECK]
                           [--output FILE] [--trace] [--max-steps N] [--debug]
    formac check FILE.formac          parse only
    formac emit FILE.formac --lang f77|f77d|pli|plid|c|numpy [--cse] [-o OUT]
                                      the PUNCH_F'd values as one routine
    formac repl [--print 2d|linear] [--width N] [--trace] [--debug]

Every error is one line ``FILE:LINE:COLUMN: message`` on stderr and exit
status 2; a Python traceback is shown only with ``--debug``.  Files named by
``--punch`` and ``--output`` are written only when the whole script has run,
through a temporary file and a rename, so a script that fails midway never
replaces an earlier good file.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from formac.errors import FormacError
from formac.numeric.files import write_atomic as write_atomically

__all__ = ["main", "write_atomically"]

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


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="formac", description="Run FORMAC (PL/I-FORMAC subset) "
                                "scripts: the symbolic derivation of Levinson (1977).")
    sub = p.add_subparsers(dest="command", required=True)

    def printing(q):
        q.add_argument("--print", dest="printer", choices=("2d", "linear"), default="2d",
                       help="PRINT_OUT style: the paper's 2-D layout (default) or one "
                            "re-readable line per value")
        q.add_argument("--width", type=_width, default=72, help="2-D line width (default 72)")
        q.add_argument("--trace", action="store_true", help="print every LET as it runs")
        q.add_argument("--debug", action="store_true", help="show Python tracebacks")

    r = sub.add_parser("run", help="run a script")
    r.add_argument("file")
    printing(r)
    r.add_argument("--punch", metavar="DECK", help="write the PUNCH_F cards to DECK")
    r.add_argument("--output", "-o", metavar="FILE",
                   help="write the printed output to FILE instead of stdout")
    r.add_argument("--max-steps", type=_positive, metavar="N",
                   help="stop after N statements and loop iterations")

    c = sub.add_parser("check", help="parse a script without running it")
    c.add_argument("file")
    c.add_argument("--debug", action="store_true", help="show Python tracebacks")

    q = sub.add_parser("repl", help="type statements one at a time")
    printing(q)

    e = sub.add_parser("emit", help="run a script and write its PUNCH_F'd values as one "
                                    "routine in another language")
    e.add_argument("file")
    e.add_argument("--lang", required=True, choices=("f77", "f77d", "pli", "plid", "c", "numpy"))
    e.add_argument("--cse", action="store_true", help="shared subexpressions as temporaries")
    e.add_argument("--name", help="the routine's name (default ROTOR / rotor)")
    e.add_argument("-o", "--output", metavar="OUT", help="write to OUT instead of stdout")
    e.add_argument("--debug", action="store_true", help="show Python tracebacks")
    return p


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
        text = str(err) if err.line is not None else f"{path}:1:1: {err.msg}"
    else:
        src, line, col = getattr(err, "formac_where", (path, 1, 1))
        text = f"{src or path}:{line}:{col}: internal error: {type(err).__name__}: {err}"
    print(text, file=sys.stderr)
    return EXIT_ERROR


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
    try:
        program = parse_program(_read_script(args.file), args.file)
        interp.run(program)
        if args.punch:
            if interp.punched and _statement_cards() is None:
                raise FormacError("--punch: the FORTRAN printer (formac.printing.fortran) is "
                                  "not available", source=args.file, line=1, column=1)
            _write(args.punch, "".join(card + "\n" for card in interp.cards), args.file)
        if args.output:
            _write(args.output, out.getvalue(), args.file)
    except KeyboardInterrupt:
        print(f"{args.file}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader (| head) went away: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except Exception as e:
        return _report(e, args.file, args.debug)
    finally:
        interp.close()
        if not args.output:
            sys.stdout.flush()
    return EXIT_OK


def _cmd_emit(args) -> int:
    import io

    from formac.lang.interp import Interpreter
    from formac.lang.parser import parse_program
    from formac.printing.emit import emit

    interp = Interpreter(printer="linear", out=io.StringIO())
    try:
        program = parse_program(_read_script(args.file), args.file)
        interp.run(program)
        if not interp.punched:
            raise FormacError("the script punches nothing (no PUNCH_F): nothing to emit",
                              source=args.file, line=1, column=1)
        text = emit(args.lang, interp.punched, cse=args.cse, name=args.name)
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
                         trace=args.trace, echo=True)
    return repl(interp, debug=args.debug)


def main(argv=None) -> int:
    """Entry point of the ``formac`` command; returns the exit status."""
    args = _parser().parse_args(argv)
    if args.command == "run":
        return _cmd_run(args)
    if args.command == "check":
        return _cmd_check(args)
    if args.command == "emit":
        return _cmd_emit(args)
    return _cmd_repl(args)
