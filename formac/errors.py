"""The exceptions formac raises.

There is one root, :class:`FormacError`.  Each subclass also derives from the
builtin exception that fits, so callers may catch either.  Errors that come
from a script or a piece of text carry a position (``source``, ``line``,
``column``) and print as ``FILE:LINE:COLUMN: message``.
"""

from __future__ import annotations

__all__ = [
    "FormacError",
    "FormacEvalError",
    "FormacSyntaxError",
    "FormacZeroDivisionError",
    "NoRuleError",
    "NotAKernelError",
    "ReplaceLimitError",
    "UnknownFunctionError",
    "excerpt",
]


class FormacError(Exception):
    """Root of every error formac raises on purpose.

    ``msg`` is the message without a position; ``source``, ``line`` and
    ``column`` say where (1-based), when known, and ``text`` is that source
    line.  ``calls`` lists the F_PROCEDURE calls the error happened in,
    innermost first, as ``(source, line, column, text, procedure name)``.
    ``str(err)`` is one line, ``FILE:LINE:COLUMN: message``;
    :meth:`report` adds the source lines with a caret under the column.
    """

    def __init__(self, msg: str, *, source: str | None = None, line: int | None = None,
                 column: int | None = None, text: str | None = None) -> None:
        self.msg = msg
        self.source = source
        self.line = line
        self.column = column
        self.text = text
        self.calls: list[tuple] = []
        super().__init__(self._render())

    def _render(self) -> str:
        if self.line is None:
            return self.msg
        return f"{_where(self.source, self.line, self.column)}: {self.msg}"

    def located(self, source: str | None, line: int, column: int,
                text: str | None = None) -> FormacError:
        """Return a copy of this error that points at ``source:line:column``
        (``text``: the source line)."""
        err = type(self).__new__(type(self))
        FormacError.__init__(err, self.msg, source=source, line=line, column=column, text=text)
        err.calls = list(self.calls)
        return err

    def report(self) -> str:
        """The message as the command line shows it: ``str(err)``, the source
        line with a caret under the column, then each procedure call the
        error happened in, the same way.

        >>> err = FormacError("division by zero", source="s.formac", line=2, column=10,
        ...                   text="LET(B = 1/0);")
        >>> print(err.report())
        s.formac:2:10: division by zero
            LET(B = 1/0);
                     ^
        """
        lines = [str(self), *excerpt(self.text, self.column)]
        for source, line, column, text, name in self.calls:
            lines.append(f"{_where(source, line, column)}: in the call of {name}")
            lines += excerpt(text, column)
        return "\n".join(lines)


def _where(source: str | None, line: int, column: int | None) -> str:
    return f"{source or '<input>'}:{line}:{column}"


EXCERPT_WIDTH = 100  # characters of a long source line shown around the column


def excerpt(text: str | None, column: int | None) -> list[str]:
    """The source line ``text`` indented by four blanks, and a caret under
    ``column`` (1-based; tabs are kept so the caret lines up); a line longer
    than :data:`EXCERPT_WIDTH` is cut around the column, ``...`` marking the
    cuts.  Nothing if the line is not known.

    >>> excerpt("LET(A = SINE(X));", 9)
    ['    LET(A = SINE(X));', '            ^']
    """
    if text is None or column is None:
        return []
    text = text.rstrip("\r\n")
    col = max(1, min(column, len(text) + 1)) - 1
    start = 0
    if len(text) > EXCERPT_WIDTH:
        start = max(0, min(col - EXCERPT_WIDTH // 2, len(text) - EXCERPT_WIDTH))
        shown = text[start:start + EXCERPT_WIDTH]
        lead = "..." if start else ""
        tail = "..." if start + EXCERPT_WIDTH < len(text) else ""
        text = lead + shown + tail
        col = col - start + len(lead)
    pad = "".join("\t" if c == "\t" else " " for c in text[:col])
    return [f"    {text}", f"    {pad}^"]


class FormacSyntaxError(FormacError, ValueError):
    """Text that does not follow the grammar (``formac.parse`` or a script)."""


class FormacEvalError(FormacError, ValueError):
    """A well-formed request the engine cannot carry out."""


class FormacZeroDivisionError(FormacEvalError, ZeroDivisionError):
    """Division by an exact zero (``1/0``, ``0**-1``)."""


class NotAKernelError(FormacEvalError):
    """COEFF, HIGHPOW or LOWPOW was asked about something that is not a kernel.

    A kernel is an atom, a subscripted name, a function reference such as
    ``SIN(Q)``, an implicit function or derivative kernel such as
    ``Q(1).(T)``, or an integer power of one of those.
    """


class NoRuleError(FormacEvalError):
    """An operation met a head it has no rule for (for example a printer with no
    name for a function)."""


class UnknownFunctionError(FormacEvalError):
    """A function name that is not in the function registry."""


class ReplaceLimitError(FormacEvalError):
    """A REPLACE rule kept applying past its ``max_count`` passes."""
