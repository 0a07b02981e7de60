"""The status table of a run, and the exceptions that end one with a status.

A run never raises because the integration failed: its result carries one of
the codes of :data:`STATUS` and a message.  Inside the numeric layer a
failure travels as a :class:`Stop` (raised by the right-hand side, the solve
or a solver's step) up to the driver, which turns it into the status.
"""

from __future__ import annotations

__all__ = ["DONE", "INVARIANT_DRIFT", "NON_FINITE", "SINGULAR", "SOLVER_FAILED", "STATUS",
           "SUCCESS", "UNSTABLE_STEP", "NonFinite", "Singular", "Stop", "Unstable",
           "status_name"]

SUCCESS = 0
SOLVER_FAILED = -1
NON_FINITE = -2
SINGULAR = -3
UNSTABLE_STEP = -4
INVARIANT_DRIFT = -5

#: Every status of a run, with its name.
STATUS = {
    SUCCESS: "success",
    SOLVER_FAILED: "solver failed",
    NON_FINITE: "non-finite state",
    SINGULAR: "X singular or ill-conditioned",
    UNSTABLE_STEP: "step beyond the stability limit",
    INVARIANT_DRIFT: "invariant drift",
}

DONE = "The solver successfully reached the end of the integration interval."


def status_name(code: int) -> str:
    """The name of a status code (``"success"``, ``"invariant drift"``, ...)."""
    return STATUS[code]


class Stop(Exception):
    """Ends an integration with :attr:`status` and a message."""

    status = SOLVER_FAILED

    def __init__(self, message: str, t: float | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.t = t


class NonFinite(Stop):
    """The state or its derivative is not finite."""

    status = NON_FINITE

    def __init__(self, t: float, what: str = "The state or its derivative",
                 message: str | None = None) -> None:
        super().__init__(message or f"{what} became non-finite at t = {float(t):.6g}.", t)


class Singular(Stop):
    """X is singular or too ill-conditioned to solve X*UDOT = Y."""

    status = SINGULAR


class Unstable(Stop):
    """A fixed step beyond the stability limit."""

    status = UNSTABLE_STEP
