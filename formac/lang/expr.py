"""Expressions: parsed into a postfix program, evaluated with a value stack.

The parser is an operator-precedence loop with an explicit stack of open
parenthesis frames, and evaluation runs the postfix code with a value stack,
so neither recurses: ``parse(str(e))`` works for terms nested 10**5 deep.

Grammar (precedence low to high: ``+ -``, ``* /``, unary ``-``, ``**`` which
is right-associative)::

    expr    := term (("+" | "-") term)*
    term    := unary (("*" | "/") unary)*
    unary   := ("-" | "+") unary | power
    power   := primary ("**" unary)?
    primary := NUMBER | STRING | "(" expr ")" | ref
    ref     := NAME [group [group]] [".(" args ")"]
    group   := "(" expr ("," expr)* ")"

A ``ref`` is resolved when the program runs, not when it is parsed: ``SIN(X)``
is a function call, ``B(1)`` a subscripted name, ``Q.(T)`` an implicit
function, ``Q(1).(T)`` its derivative, ``U(3).(T)`` the implicit function
``U(3)``, ``U(3)(1).(T)`` its derivative.  A single group before ``.(`` is
read as derivative orders when it holds one non-negative integer literal per
argument and the name is not known to be subscripted; otherwise it is a list of
subscripts.  :func:`subscripted_names` finds the names a text uses with
subscripts (a non-literal subscript such as ``U(J)``, a second group, or a
subscripted plain name such as ``U(2)``), so ``U(4).(T)`` in Appendix A is the
implicit function ``U(4)``.

Instructions are tuples ``(op, pos, ...)``::

    ("num", pos, value)   ("str", pos, text)
    ("ref", pos, name, sizes, literal, nimpl)   sizes: entries per group;
                                                literal: per group, all entries
                                                are integer literals; nimpl: number
                                                of ".(" arguments or -1
    ("neg", pos)  ("+", pos)  ("-", pos)  ("*", pos)  ("/", pos)  ("**", pos)
"""

from __future__ import annotations

from dataclasses import dataclass, field

from formac.lang.lexer import Token, syntax_error

__all__ = ["Expr", "parse_expr", "subscripted_names", "sum_operands"]

_BINARY = {"+": (1, False), "-": (1, False), "*": (2, False), "/": (2, False), "**": (4, True)}
_NEG_PREC = 3


@dataclass(slots=True, unsafe_hash=True)
class Expr:
    """A parsed expression: postfix ``code`` and the offset where it starts.

    ``runs`` and ``fn`` belong to :func:`formac.lang.evaluate.run`: an
    expression run more than once (in a DO loop or a procedure) is compiled to
    closures, and ``fn`` keeps them.  The parser starts ``runs`` at 1 for an
    expression inside a loop or procedure, so it is compiled on its first
    run.  Nothing else changes an Expr; it is not a frozen dataclass only
    because those two fields change, and a frozen one is three times as slow
    to make (a parse makes hundreds).  Equality and hash are those of
    ``code`` and ``pos``."""

    code: tuple
    pos: int
    runs: int = field(default=0, compare=False, repr=False, hash=False)
    fn: object = field(default=None, compare=False, repr=False, hash=False)


class _Frame:
    __slots__ = ("groups", "item_start", "items", "kind", "literal", "name", "ops", "pos")

    def __init__(self, kind, pos, name=None, groups=()):
        self.kind = kind  # root, paren, group, group2, impl
        self.pos = pos
        self.name = name
        self.groups = list(groups) if groups else []  # [(size, literal)] of closed groups
        self.ops: list = []
        self.items = 0
        self.literal = True
        self.item_start = 0


def _is_op(tok: Token, text: str) -> bool:
    return tok.kind == "OP" and tok.text == text


def parse_expr(ts: list, i: int, src: str, source: str | None = None,
               hot: bool = False) -> tuple[int, Expr]:
    """Parse one expression starting at token ``i``; return the index after it.
    ``hot``: the expression will run many times (it is in a DO loop or a
    procedure), so it is compiled on its first run."""
    tok = ts[i]
    if tok.kind != "OP" and tok.kind != "END":  # a lone name, number or string: most
        nxt = ts[i + 1]  # expressions (J in X(J,K)); (the END token is the last)
        if nxt.kind != "OP" or (nxt.text not in _BINARY and nxt.text != "(" and nxt.text != "."):
            kind = tok.kind
            if kind == "NAME":
                ins = ("ref", tok.pos, tok.text, (), (), -1)
            elif kind == "INT" or kind == "REAL":
                ins = ("num", tok.pos, tok.value)
            elif kind == "STR":
                ins = ("str", tok.pos, tok.value)
            else:
                ins = None  # the end of the input: the walk below says what was expected
            if ins is not None:
                return i + 1, Expr((ins,), tok.pos, 1 if hot else 0)
    out: list = []
    start_pos = tok.pos
    frames = [_Frame("root", start_pos)]
    expect_operand = True

    def end_item(f: _Frame) -> None:
        while f.ops:
            out.append(f.ops.pop()[1])
        n = len(out) - f.item_start
        last = out[-1] if out else None
        if not (n == 1 and last[0] == "num" and type(last[2]) is int and last[2] >= 0):
            f.literal = False
        f.items += 1

    def open_frame(kind, pos, name=None, groups=()):
        f = _Frame(kind, pos, name, groups)
        f.item_start = len(out)
        frames.append(f)
        return f

    def emit_ref(f: _Frame, nimpl: int) -> None:
        groups = f.groups
        if len(groups) == 1:
            (size, lit), = groups
            sizes, literal = (size,), (lit,)
        else:
            sizes = tuple([g[0] for g in groups])
            literal = tuple([g[1] for g in groups])
        out.append(("ref", f.pos, f.name, sizes, literal, nimpl))

    while True:
        tok = ts[i]
        f = frames[-1]
        kind = tok.kind
        text = tok.text if kind == "OP" else None  # the operator, if tok is one
        if expect_operand:
            if kind == "NAME":
                nxt = ts[i + 1]
                nt = nxt.text if nxt.kind == "OP" else None
                if nt == "(":
                    open_frame("group", tok.pos, tok.text)
                    i += 2
                elif nt == "." and _is_op(ts[i + 2], "("):
                    open_frame("impl", tok.pos, tok.text)
                    i += 3
                else:
                    out.append(("ref", tok.pos, tok.text, (), (), -1))
                    i += 1
                    expect_operand = False
            elif kind == "INT" or kind == "REAL":
                out.append(("num", tok.pos, tok.value))
                i += 1
                expect_operand = False
            elif kind == "STR":
                out.append(("str", tok.pos, tok.value))
                i += 1
                expect_operand = False
            elif text == "-":
                f.ops.append((_NEG_PREC, ("neg", tok.pos)))
                i += 1
            elif text == "+":
                i += 1
            elif text == "(":
                open_frame("paren", tok.pos)
                i += 1
            elif (text == ")" and f.kind == "group" and f.items == 0
                  and len(out) == f.item_start and _is_op(ts[i + 1], "(")):
                # Q()(1).(T): an empty subscript list, then derivative orders
                frames.pop()
                f.groups.append((0, True))
                open_frame("group2", f.pos, f.name, f.groups)
                i += 2
            else:
                what = "the end of the input" if kind == "END" else repr(tok.text)
                raise syntax_error(src, tok.pos, f"expected an expression, found {what}", source)
            continue
        # expecting an operator, a separator or the end
        # (text is None for a token that is no operator: it matches none of these)
        binary = _BINARY.get(text)
        if binary is not None:
            prec, right = binary
            ops = f.ops
            while ops and (ops[-1][0] > prec or (ops[-1][0] == prec and not right)):
                out.append(ops.pop()[1])
            ops.append((prec, (text, tok.pos)))
            i += 1
            expect_operand = True
            continue
        if text == "," and f.kind != "root" and f.kind != "paren":
            end_item(f)
            f.item_start = len(out)
            i += 1
            expect_operand = True
            continue
        if text == ")" and f.kind != "root":
            end_item(f)
            frames.pop()
            i += 1
            if f.kind == "paren":
                if f.items != 1:  # pragma: no cover - commas never reach a paren frame
                    raise syntax_error(src, tok.pos, "expected ')'", source)
                expect_operand = False
                continue
            f.groups.append((f.items, f.literal))
            nxt = ts[i]
            nt = nxt.text if nxt.kind == "OP" else None  # (the operator after ')', if any)
            if f.kind == "group" and nt == "(":
                open_frame("group2", f.pos, f.name, f.groups)
                i += 1
                expect_operand = True
            elif f.kind != "impl" and nt == "." and _is_op(ts[i + 1], "("):
                open_frame("impl", f.pos, f.name, f.groups)
                i += 2
                expect_operand = True
            elif f.kind == "group2":
                raise syntax_error(
                    src, nxt.pos, f"expected '.(' after the derivative orders of {f.name}",
                    source
                )
            elif f.kind == "impl":
                f.groups.pop()
                emit_ref(f, f.items)
                expect_operand = False
            else:
                emit_ref(f, -1)
                expect_operand = False
            continue
        # the end of this expression
        if f.kind != "root":
            found = "the end of the input" if tok.kind == "END" else repr(tok.text)
            opener = {"paren": "'('", "group": f"'{f.name}('", "group2": f"'{f.name}(...)('",
                      "impl": f"'{f.name}.('"}[f.kind]
            raise syntax_error(
                src, tok.pos, f"expected ',' or ')' to close {opener}, found {found}", source
            )
        while f.ops:
            out.append(f.ops.pop()[1])
        return i, Expr(tuple(out), start_pos, 1 if hot else 0)


def subscripted_names(ts: list) -> set:
    """Names the token list uses with subscripts: ``NAME(x)`` where ``x`` is not
    an integer literal, ``NAME(..)(..)``, or ``NAME(..)`` not followed by ``.(``
    and not a known function.  See the module docstring for why."""
    from formac.lang.names import CALLABLE_NAMES

    # one pass over the parentheses: at each ')' the group it closes is known;
    # only a group followed by '.(' needs a look inside (Q(1).(T): derivative
    # orders, U(J).(T): a subscript)
    found: set = set()
    opened: list = []  # indices of the '(' still open
    n = len(ts)
    for j, tj in enumerate(ts):
        if tj.kind != "OP":
            continue
        text = tj.text
        if text == "(":
            opened.append(j)
            continue
        if text != ")" or not opened:
            continue
        k = opened.pop()
        if k == 0 or j + 1 >= n:
            continue
        name = ts[k - 1]
        if name.kind != "NAME" or name.text in found or name.text in CALLABLE_NAMES:
            continue
        if not (_is_op(ts[j + 1], ".") and j + 2 < n and _is_op(ts[j + 2], "(")):
            found.add(name.text)  # NAME(..) or NAME(..)(..)
        elif not _only_integers(ts, k, j):
            found.add(name.text)  # NAME(J).(T): a subscript, not derivative orders
    return found


def _only_integers(ts: list, k: int, j: int) -> bool:
    """Whether the group ``ts[k] .. ts[j]`` (its parentheses) holds only integer
    literals and commas at its own depth."""
    depth = 0
    for tok in ts[k + 1:j]:
        if tok.kind == "OP" and (tok.text == "(" or tok.text == ")"):
            depth += 1 if tok.text == "(" else -1
        elif depth == 0 and tok.kind != "INT" and not _is_op(tok, ","):
            return False
    return True


def _operands_taken(ins: tuple) -> int:
    """How many values the instruction ``ins`` takes off the stack."""
    op = ins[0]
    if op == "ref":
        return sum(ins[3]) + max(ins[5], 0)
    if op == "num" or op == "str":
        return 0
    return 1 if op == "neg" else 2


def _operand_start(code: tuple, end: int) -> int:
    """The index of the first instruction of the operand that ends at ``end``."""
    need = 1
    while True:
        need += _operands_taken(code[end]) - 1
        if need == 0:
            return end
        end -= 1


def sum_operands(code: tuple) -> list[tuple[tuple, int, int | None]] | None:
    """The terms of a sum, as running ``code`` collects them: ``A+B*C-D`` is
    ``[(A, 1, None), (B*C, 1, p), (D, -1, q)]``, each term a slice of the
    code, the sign it is added with and the offset of the operator that adds
    it (where an error in making the term is reported; None for the first);
    None if the expression is not a sum.  These are
    the operands of the one ``add_seq`` the evaluation makes (a run of ``+``
    and ``-`` is collected n-ary, parenthesised or not: ``(A+B)+C`` is
    ``A+B+C``; a sum on the right of ``+`` is one term, ``A+(B+C)`` has two)."""
    terms = []
    end = len(code) - 1
    while code[end][0] == "+" or code[end][0] == "-":
        start = _operand_start(code, end - 1)
        terms.append((code[start:end], 1 if code[end][0] == "+" else -1, code[end][1]))
        end = start - 1
    if not terms:
        return None
    terms.append((code[:end + 1], 1, None))
    terms.reverse()
    return terms
