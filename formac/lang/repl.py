"""The interactive loop: ``formac repl``.

Statements are typed one at a time; a statement (or a DO loop, or an
F_PROCEDURE) may span lines and runs once it is complete.  Every LET shows
the values it assigns, a bare expression shows its value, and PRINT_OUT
works as in a script.  ``quit``, ``exit`` or end of input leaves.  Line
numbers in error messages count from the start of the session
(``<repl>:LINE:COLUMN``).  With :mod:`readline` available, earlier lines can
be recalled with the arrow keys (history within the session).
"""

from __future__ import annotations

import sys

from formac.errors import FormacError, FormacSyntaxError
from formac.lang.interp import Interpreter
from formac.lang.lexer import tokenize
from formac.lang.parser import parse_program

__all__ = ["SOURCE", "needs_more", "repl"]

SOURCE = "<repl>"
PROMPT = "FORMAC> "
MORE = "    ... "
QUIT = frozenset({"quit", "exit", "quit;", "exit;", "QUIT", "EXIT", "QUIT;", "EXIT;"})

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
        The session (a new one that echoes LET values by default).
    stdin, stdout, stderr : file-like, optional
        Streams (the ``sys`` ones by default).  Prompts are shown only when
        ``stdin`` is a terminal.
    debug : bool
        Show Python tracebacks for internal errors.

    Returns
    -------
    int
        0.  Errors are reported on ``stderr`` and the session goes on.
    """
    stdin = stdin or sys.stdin
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    interp = interp or Interpreter(out=stdout, echo=True)
    interactive = hasattr(stdin, "isatty") and stdin.isatty()
    if interactive:
        try:
            import readline  # noqa: F401  (gives input() line editing and history)
        except ImportError:  # pragma: no cover - platform without readline
            pass
    lines_before = 0
    buffer: list[str] = []
    try:
        while True:
            line = _read(stdin, stdout, interactive, MORE if buffer else PROMPT)
            if line is None:
                break
            if not buffer and line.strip() in QUIT:
                break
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
                print(str(e), file=stderr)
            except Exception as e:  # an internal error: report it, keep the session
                if debug:
                    raise
                where = getattr(e, "formac_where", (SOURCE, 1, 1))
                print(f"{where[0]}:{where[1]}:{where[2]}: internal error: "
                      f"{type(e).__name__}: {e}", file=stderr)
            stdout.flush()
        if buffer and "\n".join(buffer).strip():
            print(f"{SOURCE}:{lines_before + 1}:1: the input ended inside an unfinished "
                  "statement", file=stderr)
    finally:
        interp.close()
    return 0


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
