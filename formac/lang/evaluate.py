"""Running a parsed expression: the value stack, and the built-in calls.

:class:`Resolver` decides what a name means.  The base class knows the
elementary functions and the FORMAC operations and treats every other name
as an atom; the interpreter's subclass adds LET bindings, SAVEd values and
F_FUNCTION procedures.
"""

from __future__ import annotations

import weakref

from formac.core import canon
from formac.core.canon import impl, num, sym
from formac.core.functions import FUNCTIONS
from formac.core.term import NUM, SYM, Term
from formac.errors import FormacError, FormacEvalError
from formac.lang.closures import compile_expr
from formac.lang.expr import Expr
from formac.lang.lexer import line_at, line_col
from formac.ops import (
    ChainRules,
    coeff,
    denominator,
    deriv,
    evaluate,
    expand,
    highpow,
    lowpow,
    numerator,
)
from formac.ops.coeff import coeff_list_entry
from formac.ops.replace import replace_all_args, replace_args

__all__ = ["OPERATION_TABLE", "Resolver", "run"]


def _as_int(t: Term, what: str) -> int:
    if t.head is NUM and type(t.args[0]) is int:
        return t.args[0]
    hint = ""
    if t.head is SYM and not t.args[1]:
        hint = f' (a loop variable must be imported first: LET({t.args[0]}="{t.args[0]}"))'
    raise FormacEvalError(f"{what} must be an integer, got {t}{hint}")


def _nargs(name, args, lo, hi=None):
    hi = lo if hi is None else hi
    if not lo <= len(args) <= hi:
        want = str(lo) if lo == hi else f"{lo} to {hi}" if hi < 99 else f"at least {lo}"
        raise FormacEvalError(f"{name} takes {want} argument(s), got {len(args)}")


def _eval_call(args):
    e, rest = args[0], args[1:]
    if len(rest) % 2:
        raise FormacEvalError("EVAL takes the expression, then pairs of name and value")
    values = {}
    for k in range(0, len(rest), 2):
        v = rest[k + 1]
        if v.head is not NUM:
            raise FormacEvalError(f"EVAL: the value for {rest[k]} must be a number, got {v}")
        values[rest[k]] = v.args[0]
    return num(evaluate(e, values))


# The FORMAC operations as functions: one entry per name, each checks its
# own arguments.
def _op_expand(res, name, args):
    if len(args) != 1:  # (the check without a call, on the hot path)
        _nargs(name, args, 1)
    return expand(args[0])


def _op_coeff(res, name, args):
    if len(args) != 2:
        _nargs(name, args, 2, 3)
    n = _as_int(args[2], "the power in COEFF") if len(args) == 3 else None
    return coeff(args[0], args[1], n)


def _op_deriv(res, name, args):
    if len(args) != 2:
        _nargs(name, args, 2, 99)
    return deriv(args[0], *args[1:], rules=res.rules)


def _op_replace(res, name, args):
    if len(args) > 999 or not args:
        _nargs(name, args, 1, 999)
    return replace_args(args)


def _op_coeff_list(res, name, args):
    if len(args) < 3:
        _nargs(name, args, 3, 999)
    return coeff_list_entry(args[0], _as_int(args[1], "the position in COEFF_LIST"), args[2:])


def _op_replace_all(res, name, args):
    if len(args) > 999 or not args:
        _nargs(name, args, 1, 999)
    return replace_all_args(args)


def _op_highpow(res, name, args):
    _nargs(name, args, 2)
    return num(highpow(args[0], args[1]))


def _op_lowpow(res, name, args):
    _nargs(name, args, 2)
    return num(lowpow(args[0], args[1]))


def _op_num(res, name, args):
    _nargs(name, args, 1)
    return numerator(args[0])


def _op_den(res, name, args):
    _nargs(name, args, 1)
    return denominator(args[0])


def _op_eval(res, name, args):
    _nargs(name, args, 1, 999)
    return _eval_call(args)


OPERATION_TABLE = {
    "EXPAND": _op_expand, "COEFF": _op_coeff, "COEFF_LIST": _op_coeff_list, "DERIV": _op_deriv,
    "REPLACE": _op_replace, "REPLACE_ALL": _op_replace_all, "HIGHPOW": _op_highpow,
    "LOWPOW": _op_lowpow, "NUM": _op_num, "DEN": _op_den,
    "EVAL": _op_eval,
}


class _LookedUp(dict):
    """``values_of[name]`` of a resolver: ``lookup(name)``, asked every time
    (a subclass that can keep the answers, like the interpreter, has its own
    mapping).  Compiled expressions read names through it: a dict lookup
    when the answer is kept, no method call."""

    __slots__ = ("owner",)

    def __missing__(self, name: Term) -> Term:
        return self.owner().lookup(name)


class Resolver:
    """Meaning of names for expressions with no bindings (``formac.parse``)."""

    values_type = _LookedUp  # the mapping behind values_of (a subclass may keep answers)

    def __init__(self, src: str = "", source: str | None = None, subscripted=frozenset(),
                 rules: ChainRules | None = None) -> None:
        self.src = src
        self.source = source
        self.subscripted = set(subscripted)
        self.rules = rules
        self.values_of = self.values_type()  # ``values_of[name]`` is ``lookup(name)``
        self.values_of.owner = weakref.ref(self)
        # (name, *subscript terms) -> the term of that subscripted name, for
        # names known not to be functions (an interpreter fills it): compiled
        # references look here first, then call ref1
        self.subscripted_terms: dict = {}
        # an implicit function's reference (its key in Interpreter.ref) -> its
        # term, likewise (compiled references to NAME.(a) look here first)
        self.implicit_terms: dict = {}
        # the built-in operations a compiled call may run directly (what call()
        # would do); a resolver that forbids or redefines one leaves it out
        self.operations: dict = OPERATION_TABLE

    # -- hooks for subclasses ------------------------------------------------------
    def lookup(self, name: Term) -> Term:
        """The value of a (possibly subscripted) name: itself unless bound."""
        return name

    def name_value(self, name: str) -> Term:
        """The value of a plain name (no subscripts, no ``.(``): the common case."""
        return self.lookup(sym(name))

    def user_call(self, name: str, args: list, pos: int):
        """A call to a user procedure; None if ``name`` is not one."""
        return None

    def string(self, text: str, pos: int) -> Term:
        raise FormacEvalError(f'a string ("{text}") is only allowed as LET(NAME="NAME")')

    # -- calls ---------------------------------------------------------------------
    def call(self, name: str, args: list, pos: int) -> Term:
        r = self.user_call(name, args, pos)
        if r is not None:
            return r
        if name in FUNCTIONS:
            return canon.fn(name, *args)
        op = OPERATION_TABLE.get(name)
        if op is not None:
            return op(self, name, args)
        if name in ("CHAIN", "DIFF"):
            raise FormacEvalError(f"{name} is only allowed in LET(DIFF(name)=CHAIN(expr))")
        raise FormacEvalError(f"unknown function {name}")  # pragma: no cover

    def is_callable(self, name: str) -> bool:
        from formac.lang.names import CALLABLE_NAMES

        return name in CALLABLE_NAMES

    def ref(self, name: str, sizes: tuple, literal: tuple, groups: list, iargs, pos: int):
        if iargs is not None:
            base_idx = ()
            orders = None
            if len(sizes) == 1:
                g = groups[0]
                if literal[0] and len(g) == len(iargs) and name not in self.subscripted:
                    orders = tuple(_as_int(x, "a derivative order") for x in g)
                else:
                    base_idx = tuple(_as_int(x, f"a subscript of {name}") for x in g)
            elif len(sizes) == 2:
                base_idx = tuple(_as_int(x, f"a subscript of {name}") for x in groups[0])
                orders = tuple(_as_int(x, "a derivative order") for x in groups[1])
            return impl(sym(name, base_idx), iargs, orders)
        if sizes and self.is_callable(name):
            return self.call(name, groups[0], pos)
        if not sizes and self.is_callable(name) and name not in FUNCTIONS:
            pass  # a bare NUM, EXPAND, ... is an atom like any other name
        idx = tuple(_as_int(x, f"a subscript of {name}") for x in groups[0]) if sizes else ()
        return self.lookup(sym(name, idx))

    def ref1(self, name: str, sizes: tuple, literal: tuple, args: list, pos: int):
        """``ref`` of ``NAME(a, ...)``: one group of arguments, no ``.(``."""
        return self.ref(name, sizes, literal, [args], None, pos)

    def impl1(self, name: str, sizes: tuple, literal: tuple, args: list, arg: Term, pos: int):
        """``ref`` of ``NAME.(arg)`` or ``NAME(a).(arg)``: at most one group
        (``args``, empty for none), one argument after ``.(``."""
        return self.ref(name, sizes, literal, [args] if sizes else [], [arg], pos)

    def locate(self, err: FormacError, pos: int) -> FormacError:
        if err.line is not None:
            return err
        line, col = line_col(self.src, pos)
        return err.located(self.source, line, col, line_at(self.src, pos))


class _Chain(list):
    """Operands of a run of ``+``/``-`` (or of ``*``) still being collected, so a
    long sum is canonicalised once (``add_seq``), not once per ``+``."""

    __slots__ = ("op",)


def _value(x) -> Term:
    if type(x) is _Chain:
        return canon.add_seq(x) if x.op == "+" else canon.mul_seq(x)
    return x


def run(expr: Expr, res: Resolver) -> Term:
    """The value of ``expr`` (a :class:`~formac.lang.expr.Expr`) under ``res``."""
    f = expr.fn
    if f is not None:
        return f(res)
    if expr.runs == 1:  # the second run: compile (None if too deep; then never again)
        f = compile_expr(expr)
        expr.fn = f
        expr.runs = 2
        if f is not None:
            return f(res)
    elif expr.runs == 0:
        expr.runs = 1
    code = expr.code
    st: list = []
    push = st.append
    pop = st.pop
    for ins in code:
        op = ins[0]
        try:
            if op == "ref":
                if ins[5] < 0 and not ins[3]:
                    push(res.name_value(ins[2]))
                    continue
                _, pos, name, sizes, literal, nimpl = ins
                iargs = None
                if nimpl >= 0:
                    iargs = [_value(x) for x in st[len(st) - nimpl:]]
                    del st[len(st) - nimpl:]
                groups: list = []
                for size in reversed(sizes):
                    groups.append([_value(x) for x in st[len(st) - size:]])
                    del st[len(st) - size:]
                groups.reverse()
                push(res.ref(name, sizes, literal, groups, iargs, pos))
            elif op == "num":
                push(num(ins[2]))
            elif op == "neg":
                st[-1] = canon.neg(_value(st[-1]))
            elif op == "str":
                push(res.string(ins[2], ins[1]))
            else:
                b = _value(pop())
                a = pop()
                if op == "+" or op == "-" or op == "*":
                    kind = "*" if op == "*" else "+"
                    if type(a) is not _Chain or a.op != kind:
                        chain = _Chain([_value(a)])
                        chain.op = kind
                        a = chain
                    a.append(canon.neg(b) if op == "-" else b)
                    push(a)
                    continue
                a = _value(a)
                if op == "/":
                    push(canon.div(a, b))
                else:
                    push(canon.power(a, b))
        except FormacError as e:
            raise res.locate(e, ins[1]) from None
        except RecursionError:  # pragma: no cover - defensive
            raise res.locate(FormacEvalError("expression too deep"), ins[1]) from None
    try:
        return _value(st[0])
    except FormacError as e:
        raise res.locate(e, expr.pos) from None
