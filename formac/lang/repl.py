"""The interactive loop: ``formac repl``.

Statements are typed one at a time; a statement (or a DO loop, or an
F_PROCEDURE) may span lines and runs once it is complete.  Every LET shows
the values it assigns (not the import of a loop variable, ``LET(J="J")``, nor
the LETs inside a procedure), a bare expression shows its value, PRINT_OUT
works as in a script, and PUNCH_F shows the FORTRAN cards it punches.
``help`` says all this; ``quit``, ``exit`` (also ``quit()``, ``exit()``, at any
prompt, dropping an unfinished statement) or end of input leaves.  Ctrl-C
drops the statement being typed, or stops the one running (what it assigned
before stays); at an empty prompt it leaves.  Line numbers in error messages
count from the start of the session (``<repl>:LINE:COLUMN``).  With
:mod:`readline` available, earlier lines can be recalled with the arrow keys
(history within the session).

The exit status is 0, or 2 when the input is not a terminal (a file or a
pipe) and a statement failed, so a script fed to the REPL can be checked.
"""

from __future__ import annotations

import sys

from formac.errors import FormacError, FormacSyntaxError
from formac.lang.interp import Interpreter
from formac.lang.lexer import tokenize
from formac.lang.parser import parse_program

__all__ = ["HELP", "SOURCE", "needs_more", "repl"]

SOURCE = "<repl>"
PROMPT = "FORMAC> "
MORE = "    ... "
QUIT = frozenset(w + end for word in ("quit", "exit") for w in (word, word.upper())
                 for end in ("", ";", "()", "();"))
HELP_WORDS = frozenset({"help", "help;", "HELP", "HELP;", "help()"})
EXIT_ERRORS = 2  # the status when piped input had an error
EXIT_INTERRUPTED = 130

HELP = """\
Type FORMAC statements, each ending in ';', such as LET(A = (X+1)**2); or an
expression, such as EXPAND(A); to see its value.  A statement may span lines;
a DO loop or an F_PROCEDURE runs when its END arrives.  Keywords and function
names are upper case.
  LET(...);        shows the values it assigns
  PRINT_OUT(...);  prints as in a script (formac repl --print 2d|linear|latex)
  PUNCH_F(...);    shows the FORTRAN cards it punches, here (formac run
                   --punch DECK writes a script's cards to a file)
  help             this text
  quit, exit       leave (also quit(), exit(), end of input)
  Ctrl-C           drop the statement being typed or stop the one running;
                   at an empty prompt, leave
"""

_OPENERS = frozenset({"DO", "PROCEDURE", "PROC", "F_PROCEDURE"})
_CLOSERS = frozenset({"END", "F_END"})


def needs_more(text: str) -> bool:
    """True while ``text`` is an unfinished statement: an open comment or
    string, no final ``;``, or a DO / procedure without its END.

    >>> needs_more("LET(A = 1")
    True
    >>> needs_more("DO J=1 TO 3; PRINT_OUT(J);")
    True
    >>> needs_more("DO J=1 TO 3; PRINT_OUT(J); END;")
    False
    """
    try:
        ts = tokenize(text)
    except FormacSyntaxError as e:
        return "never closed" in e.msg
    significant = ts[:-1]
    if not significant:
        return False
    if not (significant[-1].kind == "OP" and significant[-1].text == ";"):
        return True
    depth = 0
    at_start = True
    for tok in significant:
        if at_start and tok.kind == "NAME":
            if tok.text in _OPENERS:
                depth += 1
            elif tok.text in _CLOSERS:
                depth -= 1
        at_start = tok.kind == "OP" and tok.text in (";", ":")
    return depth > 0


def repl(interp: Interpreter | None = None, stdin=None, stdout=None, stderr=None,
         debug: bool = False) -> int:
    """Read, run and show statements until ``quit`` or end of input.

    Parameters
    ----------
    interp : Interpreter, optional
        The session (a new one that echoes LET values and shows PUNCH_F cards
        by default).
    stdin, stdout, stderr : file-like, optional
        Streams (the ``sys`` ones by default).  Prompts are shown only when
        ``stdin`` is a terminal.
    debug : bool
        Show Python tracebacks for internal errors.

    Returns
    -------
    int
        0; 2 if ``stdin`` is not a terminal and a statement failed; 130 if
        Ctrl-C stopped input that is not a terminal.  Errors are reported on
        ``stderr`` and the session goes on.
    """
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    interp = interp or Interpreter(out=stdout, echo=True, show_cards=True)
    interactive = hasattr(stdin, "isatty") and stdin.isatty()
    if interactive:
        try:
            import readline  # noqa: F401  (gives input() line editing and history)
        except ImportError:  # pragma: no cover - platform without readline
            pass
    lines_before = 0
    buffer: list[str] = []
    failed = False
    try:
        while True:
            try:
                line = _read(stdin, stdout, interactive, MORE if buffer else PROMPT)
            except KeyboardInterrupt:
                stdout.write("\n")
                if not interactive:
                    return EXIT_INTERRUPTED
                if not buffer:
                    break  # Ctrl-C at an empty prompt leaves
                print("(the unfinished statement is dropped)", file=stderr)
                lines_before += len(buffer)
                buffer = []
                continue
            if line is None or line.strip() in QUIT:
                break
            if not buffer and line.strip() in HELP_WORDS:
                stdout.write(HELP)
                lines_before += 1
                continue
            buffer.append(line)
            text = "\n".join(buffer)
            if not text.strip():
                lines_before += len(buffer)
                buffer = []
                continue
            if needs_more(text):
                continue
            src = "\n" * lines_before + text
            lines_before += len(buffer)
            buffer = []
            try:
                interp.run(parse_program(src, SOURCE, allow_expr=True))
            except FormacError as e:
                failed = True
                print(e.report(), file=stderr)
            except KeyboardInterrupt:
                failed = True
                print(f"{SOURCE}: interrupted: the statement stopped (what it assigned "
                      "before stays)", file=stderr)
                if not interactive:
                    return EXIT_INTERRUPTED
            except Exception as e:  # an internal error: report it, keep the session
                if debug:
                    raise
                failed = True
                where = getattr(e, "formac_where", (SOURCE, 1, 1))
                print(f"{where[0]}:{where[1]}:{where[2]}: internal error: "
                      f"{type(e).__name__}: {e}", file=stderr)
            stdout.flush()
        if line is None and buffer and "\n".join(buffer).strip():
            failed = True
            print(f"{SOURCE}:{lines_before + 1}:1: the input ended inside an unfinished "
                  "statement", file=stderr)
    finally:
        interp.close()
    return EXIT_ERRORS if failed and not interactive else 0


def _read(stdin, stdout, interactive: bool, prompt: str) -> str | None:
    if interactive and stdin is sys.stdin:
        try:
            return input(prompt)
        except EOFError:
            stdout.write("\n")
            return None
    if interactive:
        stdout.write(prompt)
        stdout.flush()
    line = stdin.readline()
    if not line:
        return None
    return line.rstrip("\n")
