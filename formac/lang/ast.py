"""The statements of a ``.formac`` script, as frozen dataclasses.

This module owns the shape of a parsed script; :mod:`formac.lang.parser`
builds it and :mod:`formac.lang.interp` runs it.  Every node has ``pos``, the
character offset of its first token in the script text, so run-time errors
can name ``FILE:LINE:COLUMN``.  Expressions inside statements are
:class:`~formac.lang.expr.Expr` programs (postfix code), not trees.

Two kinds of variable meet here.  *PL/I variables* are the DO-loop counters
and the names of plain assignments (``N = 4;``): integers in their own
namespace, used by DO bounds and ``PUT SKIP(n)`` and imported into FORMAC with
a string, ``LET(J="J")``.  *FORMAC variables* are names and subscripted names
that hold expressions (LET targets).

The model statements (COORDINATE, SPEED, DYNAMICS, ... and APPLY) say what a
script is a model of; :mod:`formac.lang.model` describes them.  An *effect
file* holds only :class:`Effect` parts, run where the script says
``APPLY(NAME);``.
"""

from __future__ import annotations

from dataclasses import dataclass

from formac.lang.expr import Expr

__all__ = [
    "Accumulation",
    "Apply",
    "Assign",
    "Atomize",
    "ChainDecl",
    "Do",
    "Dynamics",
    "Effect",
    "ExprStmt",
    "FFunction",
    "FProcedure",
    "FReturn",
    "FormacOptions",
    "Let",
    "MainProcedure",
    "ModelItem",
    "ModelList",
    "Null",
    "PliAssign",
    "PrintItem",
    "PrintOut",
    "Program",
    "PunchF",
    "PutSkip",
    "Quaternion",
    "Save",
    "Statement",
    "Target",
    "Time",
]


@dataclass(frozen=True, slots=True)
class Target:
    """A FORMAC variable named by a statement: ``E`` or ``X(J,K)``.

    ``subscripts`` are FORMAC expressions that must evaluate to integers.
    """

    name: str
    subscripts: tuple[Expr, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Accumulation:
    """What an assignment ``V = V + e1 - e2 ...`` adds to its target ``V``
    (``V`` one of the terms of the sum, with a plus sign): the other terms
    with their signs, in order; ``index``, where ``V`` stands among the
    terms; ``calls``, the names the terms apply to arguments (an
    F_PROCEDURE among them could assign ``V`` itself).  The interpreter adds
    the terms to ``V``'s sum in place instead of rebuilding it."""

    terms: tuple[tuple[Expr, int], ...]
    index: int
    calls: frozenset[str]


@dataclass(frozen=True, slots=True)
class Assign:
    """``target = expr`` inside a LET (``LET(J="J")`` is one too: the string
    names a PL/I variable); ``sums`` when the expression adds to the target
    (:class:`Accumulation`)."""

    target: Target
    expr: Expr
    pos: int
    sums: Accumulation | None = None


@dataclass(frozen=True, slots=True)
class ChainDecl:
    """``DIFF(target[, variable]) = CHAIN(expr)`` inside a LET."""

    target: Target
    variable: Expr | None
    expr: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class Let:
    """``LET(item; item; ...);``: the items run one after another."""

    items: tuple[Assign | ChainDecl, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Do:
    """``DO var = start TO stop [BY step]; body END;`` (PL/I integer bounds)."""

    var: str
    start: Expr
    stop: Expr
    step: Expr | None
    body: tuple[Statement, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class MainProcedure:
    """``NAME: PROCEDURE OPTIONS(MAIN); body END NAME;``."""

    name: str
    body: tuple[Statement, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class FFunction:
    """``F_FUNCTION(NAME, ...);``: declares FORMAC function procedures."""

    names: tuple[str, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class FProcedure:
    """``NAME: F_PROCEDURE(P, ...); body F_END NAME;``: a user procedure whose
    parameters are local FORMAC variables; ``F_RETURN(e)`` gives its value."""

    name: str
    params: tuple[str, ...]
    body: tuple[Statement, ...]
    pos: int
    end_pos: int


@dataclass(frozen=True, slots=True)
class FReturn:
    """``F_RETURN(expr);`` (only inside an F_PROCEDURE)."""

    expr: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class PrintItem:
    """One item of PRINT_OUT or PUNCH_F: an expression, and the target it
    names when it is a plain (subscripted) name, for the ``NAME =`` label."""

    expr: Expr
    target: Target | None
    pos: int


@dataclass(frozen=True, slots=True)
class PrintOut:
    """``PRINT_OUT(item; ...);``."""

    items: tuple[PrintItem, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class PunchF:
    """``PUNCH_F(item; ...);``: FORTRAN statements on cards."""

    items: tuple[PrintItem, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Save:
    """``SAVE(target; ...);``: move values to secondary storage."""

    targets: tuple[Target, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Atomize:
    """``ATOMIZE(target; ...);``: drop values; the names are atoms again."""

    targets: tuple[Target, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class PutSkip:
    """``PUT SKIP;`` or ``PUT SKIP(n);`` (``n`` a PL/I integer expression)."""

    count: Expr | None
    pos: int


@dataclass(frozen=True, slots=True)
class FormacOptions:
    """``FORMAC_OPTIONS;`` (accepted; there are no options to set)."""

    pos: int


@dataclass(frozen=True, slots=True)
class Null:
    """The empty statement ``;``."""

    pos: int


@dataclass(frozen=True, slots=True)
class ExprStmt:
    """A bare expression followed by ``;`` (the REPL prints its value)."""

    expr: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class PliAssign:
    """``NAME = expr;``: a plain numeric assignment of the PL/I (integer)
    variable ``NAME``."""

    name: str
    expr: Expr
    pos: int


@dataclass(frozen=True, slots=True)
class ModelItem:
    """One item of a model statement: ``target`` alone, or ``target = expr``."""

    target: Target
    expr: Expr | None
    pos: int


@dataclass(frozen=True, slots=True)
class ModelList:
    """``WORD(item; item; ...);`` for the model statements that list items:
    COORDINATE, SPEED, DEFINE, OUTPUT, INTEGRAL, PARAMETER, INITIAL,
    CONSERVED and LOCK (``word``)."""

    word: str
    items: tuple[ModelItem, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Dynamics:
    """``DYNAMICS(X, Y[, SPD]);``: the dynamical equations X*UDOT = Y over the
    declared speeds, X and Y the base names of arrays the script derives."""

    x: str
    y: str
    spd: bool
    pos: int


@dataclass(frozen=True, slots=True)
class Quaternion:
    """``QUATERNION(E(1), E(2), E(3), E(4));``: four coordinates that form a
    unit quaternion, scalar part last."""

    targets: tuple[Target, ...]
    pos: int


@dataclass(frozen=True, slots=True)
class Time:
    """``TIME(T[, end]);``: the time atom, and the standard end time."""

    target: Target
    end: Expr | None
    pos: int


@dataclass(frozen=True, slots=True)
class Apply:
    """``APPLY(NAME);``: run the part ``NAME`` of every effect file here."""

    name: str
    pos: int


@dataclass(frozen=True, slots=True)
class Effect:
    """``NAME: EFFECT; body END NAME;``, a part of an effect file."""

    name: str
    body: tuple[Statement, ...]
    pos: int


Statement = (
    Let | Do | MainProcedure | FFunction | FProcedure | FReturn | PrintOut | PunchF | Save
    | Atomize | PutSkip | FormacOptions | Null | ExprStmt | PliAssign | ModelList | Dynamics
    | Quaternion | Time | Apply | Effect
)


@dataclass(frozen=True, slots=True)
class Program:
    """A parsed script: its statements, the text and its name (for errors), and
    the names it uses with subscripts (see :func:`formac.lang.expr.subscripted_names`)."""

    body: tuple[Statement, ...]
    src: str
    source: str | None
    subscripted: frozenset[str]
