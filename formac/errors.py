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
]


class FormacError(Exception):
    """Root of every error formac raises on purpose.

    ``msg`` is the message without a position; ``source``, ``line`` and
    ``column`` say where (1-based), when known.
    """

    def __init__(self, msg: str, *, source: str | None = None, line: int | None = None,
                 column: int | None = None) -> None:
        self.msg = msg
        self.source = source
        self.line = line
        self.column = column
        super().__init__(self._render())

    def _render(self) -> str:
        if self.line is None:
            return self.msg
        where = f"{self.source or '<input>'}:{self.line}:{self.column}"
        return f"{where}: {self.msg}"

    def located(self, source: str | None, line: int, column: int) -> FormacError:
        """Return a copy of this error that points at ``source:line:column``."""
        err = type(self).__new__(type(self))
        FormacError.__init__(err, self.msg, source=source, line=line, column=column)
        return err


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
