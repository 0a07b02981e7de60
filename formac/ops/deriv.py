"""DERIV: analytical differentiation, with FORMAC's DIFF/CHAIN dependency rules.

``deriv(t, x)`` applies the sum, product, power and elementary-function rules
(the table :data:`DERIVATIVES`, one row per function) in one pass over the
term DAG, each distinct subterm once.  ``x`` must be a kernel: an atom, a
subscripted name, a function reference or an implicit function.

Implicit functions: ``d/dT Q.(T)`` is the derivative kernel ``Q(1).(T)``;
``d/dX F.(A,B)`` is ``F(1,0).(A,B)*dA/dX + F(0,1).(A,B)*dB/dX`` (chain rule
through the arguments).

DIFF/CHAIN rules (:class:`ChainRules`) say what a derivative *is*:

* ``DIFF(Q) = CHAIN(U(4).(T))`` for an implicit function ``Q.(T)`` of one
  argument: ``dQ/dT`` is ``U(4).(T)`` instead of ``Q(1).(T)``, so
  ``DERIV(COS(Q.(T)), T)`` is ``-SIN(Q.(T))*U(4).(T)``.  The rule applies to
  ``Q.(a)`` (order 0) through the chain rule, ``dQ.(a)/dX = rule * da/dX``;
  ``Q(1).(T)`` itself, if present, still differentiates to ``Q(2).(T)``.
* ``DIFF(S) = CHAIN(C*Q(1).(T))`` for an atom or subscripted name ``S``:
  ``S`` depends on the variable ``T`` (the rule's variable, ``T`` unless given
  as ``DIFF(S, V)``) with ``dS/dT`` the rule's expression; ``dS/dX`` is 0 for
  every other ``X``.
"""

from __future__ import annotations

from fractions import Fraction

from formac.core import canon
from formac.core.canon import (
    ONE,
    ZERO,
    add_seq,
    build_mul,
    fn,
    impl,
    linear_combination,
    mul_into,
    mul_seq,
    num,
    power,
)
from formac.core.graph import postorder
from formac.core.term import ADD, FN, IMPL, MUL, NUM, SYM, Term
from formac.errors import FormacEvalError, NoRuleError, NotAKernelError

__all__ = ["DERIVATIVES", "PARTIALS", "ChainRules", "deriv"]

HALF = Fraction(1, 2)

# d/da NAME(a), as a function of the argument term a.  One row per function
# of one argument (PARTIALS has the functions of several).
DERIVATIVES = {
    "SIN": lambda a: fn("COS", a),
    "COS": lambda a: canon.neg(fn("SIN", a)),
    "TAN": lambda a: canon.add(ONE, power(fn("TAN", a), num(2))),
    "EXP": lambda a: fn("EXP", a),
    "LOG": lambda a: power(a, num(-1)),
    "ATAN": lambda a: power(canon.add(ONE, power(a, num(2))), num(-1)),
    "ASIN": lambda a: power(canon.sub(ONE, power(a, num(2))), num(-HALF)),
    "ACOS": lambda a: canon.neg(power(canon.sub(ONE, power(a, num(2))), num(-HALF))),
    "SINH": lambda a: fn("COSH", a),
    "COSH": lambda a: fn("SINH", a),
    "TANH": lambda a: canon.sub(ONE, power(fn("TANH", a), num(2))),
    "ABS": lambda a: mul_seq([fn("ABS", a), power(a, num(-1))]),
}

# The partial derivatives of NAME(a1, ..., an), one per argument, as a function
# of the argument terms.  One row per function of several arguments.
PARTIALS = {
    # d ATAN2(y, x) = (x dy - y dx) / (x**2 + y**2)
    "ATAN2": lambda y, x: tuple(mul_seq([d, power(canon.add(power(x, num(2)), power(y, num(2))),
                                                  num(-1))]) for d in (x, canon.neg(y))),
}

DEFAULT_VARIABLE = canon.sym("T")


class ChainRules:
    """The DIFF/CHAIN declarations of a session: ``base name -> (variable, expr)``."""

    def __init__(self) -> None:
        self._rules: dict[Term, tuple[Term | None, Term]] = {}

    def declare(self, name: Term, expr: Term, variable: Term | None = None) -> None:
        """``DIFF(name[, variable]) = CHAIN(expr)``."""
        if name.head is not SYM:
            raise FormacEvalError(f"DIFF needs a name, got {name}")
        if variable is not None and variable.head is not SYM:
            raise FormacEvalError(f"DIFF: the variable must be a name, got {variable}")
        self._rules[name] = (variable, expr)

    def get(self, name: Term):
        return self._rules.get(name)

    def atom_mask(self, x: Term) -> int:
        """OR of the masks of the names (not implicit functions) that depend on
        ``x`` through a rule."""
        m = 0
        for name, (var, _) in self._rules.items():
            if (var if var is not None else DEFAULT_VARIABLE) is x:
                m |= name.mask
        return m

    def __len__(self) -> int:
        return len(self._rules)

    def __contains__(self, name: Term) -> bool:
        return name in self._rules


def _check_variable(x: Term) -> None:
    if x.head not in (SYM, FN, IMPL):
        raise NotAKernelError(f"DERIV: cannot differentiate with respect to {x} "
                              "(the variable must be a name, a function or an implicit function)")


def _d_once(root: Term, x: Term, rules: ChainRules | None) -> Term:
    # Subterms that contain neither x nor a name with a DIFF/CHAIN rule in x
    # have derivative 0: their masks say so, and the walk skips them.
    bits = x.mask | (rules.atom_mask(x) if rules is not None else 0)
    if not root.mask & bits:
        return ZERO
    memo: dict[Term, Term | list] = {}
    for node in postorder(root, mask=bits):
        memo[node] = _d_node(node, x, memo, rules) if node.mask & bits else ZERO
    return _built(memo, root)


class _Factors(tuple):
    """A derivative kept as a pending product ``(factor, rest)``, ``rest`` a
    term or another ``_Factors``: the chain rule through a nest of functions,
    ``d SIN(SIN(A)) = COS(SIN(A)) * (COS(A) * 1)``, multiplies once at the end,
    not once per level (which copied the growing product: quadratic)."""

    __slots__ = ()


def _built(memo: dict, node: Term) -> Term:
    """The derivative of ``node`` as a term.  The derivative of a sum or a
    product is kept as a list of ``(term, coefficient)`` summands until a
    parent needs it as a term: a sum of such summands is collected once, not
    once per level (``d(A*B*C + D*E)`` makes one sum of three products).
    Likewise a chain of function derivatives (:class:`_Factors`)."""
    v = memo[node]
    if type(v) is list:
        v = memo[node] = linear_combination(v)
    elif type(v) is _Factors:
        factors = []
        while type(v) is _Factors:
            factors.append(v[0])
            v = v[1]
        factors.append(v)
        v = memo[node] = mul_seq(factors)
    return v


def _d_node(node: Term, x: Term, memo: dict, rules) -> Term:
    if node is x:
        return ONE
    h = node.head
    a = node.args
    if h is NUM:
        return ZERO
    if h is SYM:
        if rules is not None:
            r = rules.get(node)
            if r is not None:
                var = r[0] if r[0] is not None else DEFAULT_VARIABLE
                return r[1] if var is x else ZERO
        return ZERO
    if h is ADD:
        parts = []
        for t, c in a[1]:
            v = memo[t]
            if type(v) is _Factors:
                v = _built(memo, t)
            if type(v) is list:
                parts += v if c == 1 and type(c) is int else [(y, k * c) for y, k in v]
            elif v is not ZERO:
                parts.append((v, c))
        return parts or ZERO
    if h is MUL:
        # product rule: for each factor b**e, coeff * e * b**(e-1) * db * (the rest)
        c0, pairs = a
        parts = []
        for b, e in pairs:
            db = memo[b]
            if db is ZERO:
                continue
            if type(db) is not Term:
                db = _built(memo, b)
            d = dict(pairs)
            d[b] = e - 1
            parts.append((build_mul(mul_into(c0 * e, d, db), d), 1))
        return parts or ZERO
    if h is FN:
        rule = DERIVATIVES.get(a[0])
        if rule is None:
            return _d_function(node, memo)
        da = memo[a[1]]
        if type(da) is list:
            da = _built(memo, a[1])
        if da is ZERO:
            return ZERO
        outer = rule(a[1])
        return outer if da is ONE else _Factors((outer, da))
    if h is IMPL:
        base, orders, args = a[0], a[1], a[2:]
        rule = rules.get(base) if rules is not None else None
        parts = []
        for i, arg in enumerate(args):
            da = _built(memo, arg)
            if da is ZERO:
                continue
            if rule is not None and len(args) == 1 and orders[0] == 0:
                partial = rule[1]
            else:
                o = list(orders)
                o[i] += 1
                partial = impl(base, args, o)
            parts.append(partial if da is ONE else mul_seq([partial, da]))
        if len(parts) == 1:
            return parts[0]
        return add_seq(parts) if parts else ZERO
    # POW(b, e): d(b**e) = b**e * (de*LOG(b) + e*db/b)
    b, e = a
    db, de = _built(memo, b), _built(memo, e)
    if db is ZERO and de is ZERO:
        return ZERO
    inner = []
    if de is not ZERO:
        inner.append(mul_seq([de, fn("LOG", b)]))
    if db is not ZERO:
        inner.append(mul_seq([e, db, power(b, num(-1))]))
    return mul_seq([node, add_seq(inner)])


def _d_function(node: Term, memo: dict):
    """The chain rule through a function of several arguments: the sum of
    each partial derivative times the derivative of its argument."""
    name, args = node.args[0], node.args[1:]
    rule = PARTIALS.get(name)
    if rule is None:
        raise NoRuleError(f"DERIV: no derivative rule for function {name}")
    parts = []
    for partial, arg in zip(rule(*args), args, strict=True):
        da = _built(memo, arg)
        if da is not ZERO:
            parts.append(partial if da is ONE else mul_seq([partial, da]))
    return add_seq(parts) if parts else ZERO


def deriv(t: Term, *spec, rules: ChainRules | None = None) -> Term:
    """DERIV(t, x[, n][, y[, m]...]): the (mixed) derivative of ``t``.

    ``deriv(t, x)``, ``deriv(t, x, 2)``, ``deriv(t, x, 1, y, 2)``.
    """
    if not spec:
        raise FormacEvalError("DERIV needs a variable")
    items = list(spec)
    k = 0
    while k < len(items):
        x = canon.as_term(items[k])
        n = 1
        if k + 1 < len(items) and not (type(items[k + 1]) is Term and items[k + 1].head is not NUM):
            nv = items[k + 1]
            nv = nv.args[0] if type(nv) is Term else nv
            if type(nv) is not int or nv < 0:
                raise FormacEvalError(f"DERIV: the order must be a non-negative integer, got {nv}")
            n = nv
            k += 1
        _check_variable(x)
        for _ in range(n):
            t = _d_once(t, x, rules)
        k += 1
    return t
