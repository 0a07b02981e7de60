"""The statement parser: ``.formac`` script text -> :class:`~formac.lang.ast.Program`.

Written in the style of CPython's ``tomllib``: one small ``parse_<rule>``
function per grammar rule, each taking the token index and returning
``(next index, node)``, and every error raised through the one factory
:func:`formac.lang.lexer.syntax_error`, so it names ``FILE:LINE:COLUMN``.
Expressions inside statements are parsed by :func:`formac.lang.expr.parse_expr`.

Grammar (the subset of PL/I-FORMAC that Appendix A of Levinson (1977) uses)::

    program   := statement* END-OF-INPUT
    statement := ";"
               | NAME ":" "PROCEDURE" ["OPTIONS" "(" "MAIN" ")"] ";" statement* "END" [NAME] ";"
               | NAME ":" "F_PROCEDURE" "(" NAME ("," NAME)* ")" ";" statement*
                 "F_END" [NAME] ";"
               | "DO" NAME "=" expr ("TO" expr | "BY" expr)+ ";" statement* "END" ";"
               | "LET" "(" item (";" item)* [";"] ")" ";"
               | "F_FUNCTION" "(" NAME ("," NAME)* ")" ";"
               | "F_RETURN" "(" expr ")" ";"
               | ("PRINT_OUT" | "PUNCH_F") "(" expr (";" expr)* ")" ";"
               | ("SAVE" | "ATOMIZE") "(" target (";" target)* ")" ";"
               | "PUT" "SKIP" ["(" expr ")"] ";"
               | "FORMAC_OPTIONS" ";"
               | NAME "=" expr ";"                                    (a PL/I variable)
               | LISTWORD "(" mitem (";" mitem)* ")" ";"
               | "DYNAMICS" "(" NAME "," NAME ["," "SPD"] ")" ";"
               | "QUATERNION" "(" target "," target "," target "," target ")" ";"
               | "TIME" "(" target ["," expr] ")" ";"
               | "APPLY" "(" NAME ")" ";"
    item      := "DIFF" "(" target ["," expr] ")" "=" "CHAIN" "(" expr ")"
               | target "=" expr
    mitem     := target ["=" expr]     (see MODEL_LISTS: which words need "= expr")
    target    := NAME ["(" expr ("," expr)* ")"]
    LISTWORD  := "COORDINATE" | "SPEED" | "DEFINE" | "OUTPUT" | "INTEGRAL" | "PARAMETER"
               | "INITIAL" | "CONSERVED" | "LOCK"

    effects   := (NAME ":" "EFFECT" ";" statement* "END" [NAME] ";")* END-OF-INPUT

Keywords are upper case, as in the paper.  DO loops, procedures and the
main procedure nest at most :data:`MAX_DEPTH` deep.  An F_PROCEDURE may only
appear at the top level or directly inside the main procedure.  An effect
file (:func:`parse_effects`) holds only EFFECT parts.
"""

from __future__ import annotations

import difflib

from formac.core.term import acyclic
from formac.errors import FormacSyntaxError
from formac.lang import ast
from formac.lang.expr import Expr, parse_expr, subscripted_names, sum_operands
from formac.lang.lexer import Token, line_col, syntax_error, tokenize

__all__ = ["MAX_DEPTH", "MODEL_LISTS", "parse_effects", "parse_program"]

MAX_DEPTH = 32  # nesting of DO / procedures; keeps the interpreter's recursion bounded

#: The model statements that list items, and what an item is: ``"="`` a
#: target with a value (``NAME = expr``), ``"name"`` a target alone, ``"either"``.
MODEL_LISTS = {
    "COORDINATE": "=", "SPEED": "name", "DEFINE": "=", "OUTPUT": "either", "INTEGRAL": "=",
    "PARAMETER": "=", "INITIAL": "=", "CONSERVED": "either", "LOCK": "name",
}

#: Every word a statement starts with (what an unknown statement is compared with)
STATEMENT_KEYWORDS = (
    "LET", "DO", "END", "F_END", "F_FUNCTION", "F_RETURN", "PRINT_OUT", "PUNCH_F", "SAVE",
    "ATOMIZE", "PUT", "FORMAC_OPTIONS", "DYNAMICS", "QUATERNION", "TIME", "APPLY",
    *MODEL_LISTS,
)


class _Ctx:
    """What every parse function needs: the tokens, the text, and the options."""

    __slots__ = ("allow_expr", "effects", "loops", "source", "src", "ts")

    def __init__(self, ts: list, src: str, source: str | None, allow_expr: bool,
                 effects: bool = False) -> None:
        self.ts = ts
        self.src = src
        self.source = source
        self.allow_expr = allow_expr
        self.effects = effects  # an effect file: only EFFECT parts at the top level
        self.loops = 0  # DO loops and procedures around the statement being parsed

    def error(self, pos: int, msg: str) -> FormacSyntaxError:
        return syntax_error(self.src, pos, msg, self.source)


class _Block:
    """The block being parsed: its kind (top, main, do, proc), the name and
    position of its opener, and how deep it is."""

    __slots__ = ("depth", "in_proc", "kind", "name", "pos")

    def __init__(self, kind: str, name: str | None, pos: int, depth: int, in_proc: bool) -> None:
        self.kind = kind
        self.name = name
        self.pos = pos
        self.depth = depth
        self.in_proc = in_proc


def found(tok: Token) -> str:
    """How an error message names the token it found."""
    if tok.kind == "END":
        return "the end of the input"
    if tok.kind == "STR":
        return f'"{tok.text}"'
    return repr(tok.text)


def is_op(tok: Token, text: str) -> bool:
    return tok.kind == "OP" and tok.text == text


def is_word(tok: Token, text: str) -> bool:
    return tok.kind == "NAME" and tok.text == text


def expect(ctx: _Ctx, i: int, text: str, after: str) -> int:
    """Skip the operator ``text`` at token ``i`` or fail saying what it follows."""
    tok = ctx.ts[i]
    if tok.kind != "OP" or tok.text != text:  # (is_op without a call: the commonest check)
        if is_op(tok, ")"):
            raise ctx.error(tok.pos, f"unbalanced ')': expected '{text}' {after}")
        raise ctx.error(tok.pos, f"expected '{text}' {after}, found {found(tok)}")
    return i + 1


def expect_word(ctx: _Ctx, i: int, word: str, after: str) -> int:
    tok = ctx.ts[i]
    if not is_word(tok, word):
        raise ctx.error(tok.pos, f"expected {word} {after}, found {found(tok)}")
    return i + 1


def parse_name(ctx: _Ctx, i: int, what: str) -> tuple[int, str]:
    tok = ctx.ts[i]
    if tok.kind != "NAME":
        raise ctx.error(tok.pos, f"expected {what}, found {found(tok)}")
    return i + 1, tok.text


def parse_expression(ctx: _Ctx, i: int) -> tuple[int, Expr]:
    return parse_expr(ctx.ts, i, ctx.src, ctx.source, ctx.loops > 0)


def parse_target(ctx: _Ctx, i: int) -> tuple[int, ast.Target]:
    """``NAME`` or ``NAME(expr, ...)``."""
    pos = ctx.ts[i].pos
    i, name = parse_name(ctx, i, "a variable name")
    subs: list[Expr] = []
    if is_op(ctx.ts[i], "("):
        i += 1
        while True:
            i, e = parse_expression(ctx, i)
            subs.append(e)
            tok = ctx.ts[i]
            if is_op(tok, ","):
                i += 1
                continue
            if is_op(tok, ")"):
                i += 1
                break
            raise ctx.error(tok.pos, f"expected ',' or ')' in the subscripts of {name}, "
                                     f"found {found(tok)}")
    return i, ast.Target(name, tuple(subs), pos)


def parse_let_item(ctx: _Ctx, i: int) -> tuple[int, ast.Assign | ast.ChainDecl]:
    ts = ctx.ts
    pos = ts[i].pos
    if is_word(ts[i], "DIFF") and is_op(ts[i + 1], "("):
        i, target = parse_target(ctx, i + 2)
        variable = None
        if is_op(ts[i], ","):
            i, variable = parse_expression(ctx, i + 1)
        i = expect(ctx, i, ")", "to close DIFF(")
        i = expect(ctx, i, "=", "after DIFF(...)")
        i = expect_word(ctx, i, "CHAIN", "after DIFF(...) =")
        i = expect(ctx, i, "(", "after CHAIN")
        i, e = parse_expression(ctx, i)
        i = expect(ctx, i, ")", "to close CHAIN(")
        return i, ast.ChainDecl(target, variable, e, pos)
    i, target = parse_target(ctx, i)
    i = expect(ctx, i, "=", f"after the LET target {target.name}")
    i, e = parse_expression(ctx, i)
    return i, ast.Assign(target, e, pos, accumulation(target, e))


_PLAIN = frozenset(("num", "neg", "+", "-", "*", "/", "**"))


def _bare(code) -> tuple:
    """``code`` without the offsets (what it computes, wherever it stands)."""
    return tuple((ins[0], *ins[2:]) for ins in code)


def accumulation(target: ast.Target, e: Expr) -> ast.Accumulation | None:
    """The :class:`~formac.lang.ast.Accumulation` of ``target = e`` when ``e``
    is a sum with the target itself among its terms, added (``V = V + W``,
    ``X(J) = A - B + X(J)``); None otherwise.  The target's subscripts must
    be plain arithmetic of numbers and names (nothing that calls anything),
    so that naming the target again gives the same variable."""
    code = e.code
    name = target.name
    if code[-1][0] != "+" and code[-1][0] != "-":
        return None  # (most are not sums: no more to look at)
    for ins in code:
        if ins[0] == "ref" and ins[2] == name:
            break
    else:
        return None
    terms = sum_operands(code)
    ref: tuple = ()
    for sub in target.subscripts:
        for ins in sub.code:
            if ins[0] not in _PLAIN and not (ins[0] == "ref" and not ins[3] and ins[5] < 0):
                return None
        ref += _bare(sub.code)
    n = len(target.subscripts)
    sizes = (n,) if n else ()

    def names_target(code) -> bool:  # the reference: ("ref", pos, name, sizes, literal, nimpl)
        last = code[-1]
        return (last[0] == "ref" and last[2] == name and last[3] == sizes
                and last[5] < 0 and _bare(code[:-1]) == ref)

    index = next((k for k, (code, sign, _) in enumerate(terms)
                  if sign == 1 and names_target(code)), None)
    if index is None:
        return None
    others = tuple((Expr(code, e.pos if pos is None else pos, e.runs), sign)
                   for k, (code, sign, pos) in enumerate(terms) if k != index)
    calls = frozenset(ins[2] for code, _, _ in terms for ins in code
                      if ins[0] == "ref" and (ins[3] or ins[5] >= 0))
    return ast.Accumulation(others, index, calls)


def parse_let(ctx: _Ctx, i: int) -> tuple[int, ast.Let]:
    pos = ctx.ts[i].pos
    i = expect(ctx, i + 1, "(", "after LET")
    items = []
    while True:
        i, item = parse_let_item(ctx, i)
        items.append(item)
        tok = ctx.ts[i]
        if is_op(tok, ";"):
            i += 1
            if is_op(ctx.ts[i], ")"):
                i += 1
                break
            continue
        if is_op(tok, ")"):
            i += 1
            break
        raise ctx.error(tok.pos, f"expected ';' or ')' in LET(...), found {found(tok)}")
    i = expect(ctx, i, ";", "after LET(...)")
    return i, ast.Let(tuple(items), pos)


def parse_do_head(ctx: _Ctx, i: int) -> tuple[int, tuple]:
    """``DO var = start TO stop [BY step];`` -> (var, start, stop, step)."""
    ts = ctx.ts
    i, var = parse_name(ctx, i + 1, "the loop variable after DO")
    i = expect(ctx, i, "=", f"after DO {var}")
    i, start = parse_expression(ctx, i)
    stop = step = None
    while ts[i].kind == "NAME" and ts[i].text in ("TO", "BY"):
        word = ts[i].text
        if (stop if word == "TO" else step) is not None:
            raise ctx.error(ts[i].pos, f"{word} given twice in DO {var}")
        i, e = parse_expression(ctx, i + 1)
        if word == "TO":
            stop = e
        else:
            step = e
    if stop is None:
        raise ctx.error(ts[i].pos, f"expected TO in DO {var} = ..., found {found(ts[i])}")
    i = expect(ctx, i, ";", f"after the DO {var} loop header")
    return i, (var, start, stop, step)


def parse_list(ctx: _Ctx, i: int, word: str, parse_item, seps=(";",)) -> tuple[int, list]:
    """``(item; item; ...)`` after ``word``: the items, and the index after ``)``."""
    i = expect(ctx, i, "(", f"after {word}")
    items = []
    while True:
        i, item = parse_item(ctx, i)
        items.append(item)
        tok = ctx.ts[i]
        if tok.kind == "OP" and tok.text in seps:
            i += 1
            continue
        if is_op(tok, ")"):
            return i + 1, items
        expected = " or ".join(f"'{sep}'" for sep in seps)
        raise ctx.error(tok.pos, f"expected {expected} or ')' in {word}(...), found {found(tok)}")


def parse_print_item(ctx: _Ctx, i: int) -> tuple[int, ast.PrintItem]:
    """An item of PRINT_OUT / PUNCH_F; one that is a plain (subscripted) name
    also keeps its target, for the ``NAME =`` label."""
    start = i
    i, e = parse_expression(ctx, i)
    target = None
    if ctx.ts[start].kind == "NAME":
        try:
            k, t = parse_target(ctx, start)
        except FormacSyntaxError:
            k, t = -1, None
        if k == i:
            target = t
    return i, ast.PrintItem(e, target, ctx.ts[start].pos)


def parse_print_items(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(expr; expr; ...);`` of PRINT_OUT / PUNCH_F."""
    i, items = parse_list(ctx, i, word, parse_print_item)
    i = expect(ctx, i, ";", f"after {word}(...)")
    return i, tuple(items)


def parse_targets(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(name; name(sub); ...);`` of SAVE / ATOMIZE."""
    i, targets = parse_list(ctx, i, word, parse_target)
    i = expect(ctx, i, ";", f"after {word}(...)")
    return i, tuple(targets)


def parse_names(ctx: _Ctx, i: int, word: str) -> tuple[int, tuple]:
    """``(NAME, NAME, ...)`` (``;`` also separates)."""
    i, names = parse_list(ctx, i, word, lambda c, k: parse_name(c, k, f"a name in {word}(...)"),
                          seps=(",", ";"))
    return i, tuple(names)


def parse_model_item(ctx: _Ctx, i: int, word: str) -> tuple[int, ast.ModelItem]:
    """``target`` or ``target = expr``, as :data:`MODEL_LISTS` says ``word`` takes."""
    form = MODEL_LISTS[word]
    pos = ctx.ts[i].pos
    i, target = parse_target(ctx, i)
    tok = ctx.ts[i]
    expr = None
    if is_op(tok, "="):
        if form == "name":
            raise ctx.error(tok.pos, f"{word} takes names only ({word}(NAME; ...)), found '='")
        i, expr = parse_expression(ctx, i + 1)
    elif form == "=":
        raise ctx.error(tok.pos, f"expected '=' after {target.name} in {word}(NAME = expr; ...), "
                                 f"found {found(tok)}")
    return i, ast.ModelItem(target, expr, pos)


def parse_model_list(ctx: _Ctx, i: int, word: str) -> tuple[int, ast.ModelList]:
    """``WORD(item; item; ...);`` of the model statements that list items."""
    pos = ctx.ts[i].pos
    i, items = parse_list(ctx, i + 1, word, lambda c, k: parse_model_item(c, k, word))
    i = expect(ctx, i, ";", f"after {word}(...)")
    return i, ast.ModelList(word, tuple(items), pos)


def parse_dynamics(ctx: _Ctx, i: int) -> tuple[int, ast.Dynamics]:
    """``DYNAMICS(X, Y[, SPD]);``."""
    pos = ctx.ts[i].pos
    i = expect(ctx, i + 1, "(", "after DYNAMICS")
    i, x = parse_name(ctx, i, "the name of the array X in DYNAMICS(X, Y)")
    i = expect(ctx, i, ",", f"after {x} in DYNAMICS(X, Y)")
    i, y = parse_name(ctx, i, "the name of the array Y in DYNAMICS(X, Y)")
    spd = is_op(ctx.ts[i], ",")
    if spd:
        i = expect_word(ctx, i + 1, "SPD", "as the third item of DYNAMICS(X, Y, SPD)")
    i = expect(ctx, i, ")", "to close DYNAMICS(")
    i = expect(ctx, i, ";", "after DYNAMICS(...)")
    return i, ast.Dynamics(x, y, spd, pos)


def parse_quaternion(ctx: _Ctx, i: int) -> tuple[int, ast.Quaternion]:
    """``QUATERNION(E(1), E(2), E(3), E(4));``."""
    pos = ctx.ts[i].pos
    i, targets = parse_list(ctx, i + 1, "QUATERNION", parse_target, seps=(",",))
    if len(targets) != 4:
        raise ctx.error(pos, f"QUATERNION takes four coordinates (the scalar part last), "
                             f"got {len(targets)}")
    i = expect(ctx, i, ";", "after QUATERNION(...)")
    return i, ast.Quaternion(tuple(targets), pos)


def parse_time(ctx: _Ctx, i: int) -> tuple[int, ast.Time]:
    """``TIME(T);`` or ``TIME(T, end);``."""
    pos = ctx.ts[i].pos
    i = expect(ctx, i + 1, "(", "after TIME")
    i, target = parse_target(ctx, i)
    end = None
    if is_op(ctx.ts[i], ","):
        i, end = parse_expression(ctx, i + 1)
    i = expect(ctx, i, ")", "to close TIME(")
    i = expect(ctx, i, ";", "after TIME(...)")
    return i, ast.Time(target, end, pos)


def parse_apply(ctx: _Ctx, i: int) -> tuple[int, ast.Apply]:
    """``APPLY(NAME);``."""
    pos = ctx.ts[i].pos
    i = expect(ctx, i + 1, "(", "after APPLY")
    i, name = parse_name(ctx, i, "the name of an effect part in APPLY(...)")
    i = expect(ctx, i, ")", "to close APPLY(")
    i = expect(ctx, i, ";", "after APPLY(...)")
    return i, ast.Apply(name, pos)


def parse_pli_assign(ctx: _Ctx, i: int) -> tuple[int, ast.PliAssign]:
    """``NAME = expr;``: a plain numeric assignment (a PL/I variable)."""
    tok = ctx.ts[i]
    i, e = parse_expression(ctx, i + 2)
    i = expect(ctx, i, ";", f"after the assignment {tok.text} = ...")
    return i, ast.PliAssign(tok.text, e, tok.pos)


MODEL_PARSERS = {"DYNAMICS": parse_dynamics, "QUATERNION": parse_quaternion, "TIME": parse_time,
                 "APPLY": parse_apply}


def parse_put(ctx: _Ctx, i: int) -> tuple[int, ast.PutSkip]:
    pos = ctx.ts[i].pos
    i = expect_word(ctx, i + 1, "SKIP", "after PUT (only PUT SKIP is supported)")
    count = None
    if is_op(ctx.ts[i], "("):
        i, count = parse_expression(ctx, i + 1)
        i = expect(ctx, i, ")", "to close PUT SKIP(")
    i = expect(ctx, i, ";", "after PUT SKIP")
    return i, ast.PutSkip(count, pos)


def parse_labelled(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, ast.Statement]:
    """``NAME: PROCEDURE ...`` or ``NAME: F_PROCEDURE(...)`` with its body."""
    ts = ctx.ts
    tok = ts[i]
    label = tok.text
    word = ts[i + 2]
    if is_word(word, "PROCEDURE") or is_word(word, "PROC"):
        i += 3
        if is_word(ts[i], "OPTIONS"):
            i = expect(ctx, i + 1, "(", "after OPTIONS")
            i = expect_word(ctx, i, "MAIN", "in OPTIONS(")
            i = expect(ctx, i, ")", "to close OPTIONS(MAIN")
        i = expect(ctx, i, ";", f"after {label}: PROCEDURE")
        i, body, _ = parse_block(ctx, i,
                                 _Block("main", label, tok.pos, blk.depth + 1, blk.in_proc))
        return i, ast.MainProcedure(label, body, tok.pos)
    if is_word(word, "EFFECT"):
        if not (ctx.effects and blk.kind == "top"):
            raise ctx.error(tok.pos, f"the EFFECT part {label} belongs at the top level of an "
                                     "effect file given to the run, not in a script")
        i = expect(ctx, i + 3, ";", f"after {label}: EFFECT")
        i, body, _ = parse_block(ctx, i,
                                 _Block("effect", label, tok.pos, blk.depth + 1, blk.in_proc))
        return i, ast.Effect(label, body, tok.pos)
    if is_word(word, "F_PROCEDURE"):
        if blk.kind == "effect":
            raise ctx.error(tok.pos, f"the F_PROCEDURE {label} must not be inside an EFFECT "
                                     "part (define it in the script)")
        if blk.kind not in ("top", "main"):
            raise ctx.error(tok.pos, f"the F_PROCEDURE {label} must not be inside a DO loop "
                                     "or another procedure")
        i, params = parse_names(ctx, i + 3, "F_PROCEDURE")
        i = expect(ctx, i, ";", f"after {label}: F_PROCEDURE(...)")
        inner = _Block("proc", label, tok.pos, blk.depth + 1, True)
        i, body, end_pos = parse_block(ctx, i, inner)
        return i, ast.FProcedure(label, params, body, tok.pos, end_pos)
    raise ctx.error(word.pos, f"expected PROCEDURE, F_PROCEDURE or EFFECT after the label "
                              f"{label}:, found {found(word)}")


def parse_statement(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, ast.Statement]:
    """One statement (not END or F_END, which :func:`parse_block` handles)."""
    ts = ctx.ts
    tok = ts[i]
    if ctx.effects and blk.kind == "top" and not (
            tok.kind == "NAME" and is_op(ts[i + 1], ":") and is_word(ts[i + 2], "EFFECT")):
        raise ctx.error(tok.pos, "expected an effect part NAME: EFFECT; ... END NAME; (an "
                                 f"effect file holds only those), found {found(tok)}")
    if is_op(tok, ";"):
        return i + 1, ast.Null(tok.pos)
    if tok.kind == "NAME":
        w = tok.text
        nxt = ts[i + 1]
        if nxt.kind == "OP":  # NAME:, LET(, NAME(, NAME =
            op = nxt.text
            if op == ":":
                return parse_labelled(ctx, i, blk)
            if op == "(":
                if w == "LET":
                    return parse_let(ctx, i)
                if w in MODEL_LISTS:
                    return parse_model_list(ctx, i, w)
                if w in MODEL_PARSERS:
                    return MODEL_PARSERS[w](ctx, i)
            elif op == "=":
                return parse_pli_assign(ctx, i)
        if w == "LET" or w in MODEL_LISTS or w in MODEL_PARSERS:
            expect(ctx, i + 1, "(", f"after {w}")
        if w == "DO" and ts[i + 1].kind == "NAME":
            i, (var, start, stop, step) = parse_do_head(ctx, i)
            i, body, _ = parse_block(ctx, i,
                                     _Block("do", var, tok.pos, blk.depth + 1, blk.in_proc))
            return i, ast.Do(var, start, stop, step, body, tok.pos)
        if w == "F_FUNCTION":
            i, names = parse_names(ctx, i + 1, "F_FUNCTION")
            i = expect(ctx, i, ";", "after F_FUNCTION(...)")
            return i, ast.FFunction(names, tok.pos)
        if w == "F_RETURN":
            if not blk.in_proc:
                raise ctx.error(tok.pos, "F_RETURN outside an F_PROCEDURE")
            i = expect(ctx, i + 1, "(", "after F_RETURN")
            i, e = parse_expression(ctx, i)
            i = expect(ctx, i, ")", "to close F_RETURN(")
            i = expect(ctx, i, ";", "after F_RETURN(...)")
            return i, ast.FReturn(e, tok.pos)
        if w == "PRINT_OUT":
            i, items = parse_print_items(ctx, i + 1, w)
            return i, ast.PrintOut(items, tok.pos)
        if w == "PUNCH_F":
            i, items = parse_print_items(ctx, i + 1, w)
            return i, ast.PunchF(items, tok.pos)
        if w == "SAVE":
            i, targets = parse_targets(ctx, i + 1, w)
            return i, ast.Save(targets, tok.pos)
        if w == "ATOMIZE":
            i, targets = parse_targets(ctx, i + 1, w)
            return i, ast.Atomize(targets, tok.pos)
        if w == "PUT":
            return parse_put(ctx, i)
        if w == "FORMAC_OPTIONS":
            i = expect(ctx, i + 1, ";", "after FORMAC_OPTIONS")
            return i, ast.FormacOptions(tok.pos)
    if ctx.allow_expr and tok.kind != "END":
        i, e = parse_expression(ctx, i)
        i = expect(ctx, i, ";", "after the expression")
        return i, ast.ExprStmt(e, tok.pos)
    if tok.kind == "END":
        raise ctx.error(tok.pos, "expected a statement, found the end of the input")
    hint = ""
    if tok.kind == "NAME":
        close = difflib.get_close_matches(tok.text.upper(), STATEMENT_KEYWORDS, n=1, cutoff=0.7)
        if close:
            hint = f"; did you mean {close[0]}?" + (
                " (keywords are upper case)" if close[0] == tok.text.upper() else "")
    raise ctx.error(tok.pos, f"expected a statement (LET, DO, PRINT_OUT, ...), found "
                             f"{found(tok)}{hint}")


def _unclosed(ctx: _Ctx, blk: _Block) -> FormacSyntaxError:
    if blk.kind == "do":
        return ctx.error(blk.pos, f"DO {blk.name} has no matching END;")
    if blk.kind == "proc":
        return ctx.error(blk.pos, f"F_PROCEDURE {blk.name} has no matching F_END {blk.name};")
    return ctx.error(blk.pos, f"{_title(blk)} has no matching END {blk.name};")


def _title(blk: _Block) -> str:
    """How messages name a block closed by END: ``DO J``, ``PROCEDURE MAIN``,
    ``EFFECT FRICTION``."""
    word = {"do": "DO", "effect": "EFFECT"}.get(blk.kind, "PROCEDURE")
    return f"{word} {blk.name}"


def parse_end(ctx: _Ctx, i: int, blk: _Block) -> int:
    """``END [NAME];`` or ``F_END [NAME];`` closing ``blk``; the index after it."""
    ts = ctx.ts
    tok = ts[i]
    closer = "F_END" if blk.kind == "proc" else "END"
    if blk.kind == "top":
        opener = "F_PROCEDURE" if tok.text == "F_END" else "DO or PROCEDURE"
        raise ctx.error(tok.pos, f"{tok.text} without a matching {opener}")
    if tok.text != closer:
        if blk.kind == "proc":
            raise ctx.error(tok.pos, f"expected F_END {blk.name}; to close the F_PROCEDURE, "
                                     "found END")
        raise ctx.error(tok.pos, f"F_END inside {_title(blk)} (F_END closes an F_PROCEDURE)")
    i += 1
    last = tok
    if ts[i].kind == "NAME" and (is_op(ts[i + 1], ";") or (
            ts[i].text == blk.name and blk.kind != "do")):  # END NAME;
        name = ts[i].text
        if name != blk.name or blk.kind == "do":
            if blk.kind == "do":
                raise _unclosed(ctx, blk)
            raise ctx.error(ts[i].pos, f"{closer} {name} does not match {blk.name}")
        last = ts[i]
        i += 1
    if not is_op(ts[i], ";"):
        # the ';' that ends the END is missing: say so where it belongs, right
        # after the END (not at the DO, nor at the statement that follows)
        what = closer if last is tok else f"{closer} {last.text}"
        raise ctx.error(last.pos + len(last.text), f"expected ';' after {what}, found "
                                                   f"{found(ts[i])}")
    return i + 1


def parse_block(ctx: _Ctx, i: int, blk: _Block) -> tuple[int, tuple, int]:
    """Statements up to and including the END that closes ``blk``: the index
    after it, the statements, and the position of the END (or F_END)."""
    if blk.depth > MAX_DEPTH:
        raise ctx.error(blk.pos, f"blocks nested more than {MAX_DEPTH} deep")
    ts = ctx.ts
    body = []
    loop = blk.kind == "do" or blk.kind == "proc"
    ctx.loops += loop
    try:
        while True:
            tok = ts[i]
            if tok.kind == "END":
                if blk.kind == "top":
                    return i, tuple(body), tok.pos
                raise _unclosed(ctx, blk)
            if tok.kind == "NAME" and tok.text in ("END", "F_END") and not is_op(ts[i + 1], ":"):
                return parse_end(ctx, i, blk), tuple(body), tok.pos
            i, st = parse_statement(ctx, i, blk)
            body.append(st)
    finally:
        ctx.loops -= loop


def parse_program(src: str, source: str | None = None, *,
                  allow_expr: bool = False) -> ast.Program:
    """Parse a whole script.

    Parameters
    ----------
    src : str
        The script text.
    source : str, optional
        Its name in error messages (a file name, ``<repl>``).
    allow_expr : bool
        Accept a bare expression as a statement (the REPL does).

    Returns
    -------
    Program

    Raises
    ------
    FormacSyntaxError
        With the line and column of the first error.

    Examples
    --------
    >>> p = parse_program("LET(X1 = C*(A+B)**3); PRINT_OUT(X1);")
    >>> [type(s).__name__ for s in p.body]
    ['Let', 'PrintOut']
    """
    return _parse_program(src, source, allow_expr)


def parse_effects(src: str, source: str | None = None) -> ast.Program:
    """Parse an effect file: its body holds only :class:`~formac.lang.ast.Effect`
    parts, each named once.

    >>> p = parse_effects("DRAG: EFFECT; LET(F = F - C*V); END DRAG;", "drag.formac")
    >>> [(type(s).__name__, s.name) for s in p.body]
    [('Effect', 'DRAG')]
    """
    program = _parse_program(src, source, False, True)
    seen: dict[str, int] = {}
    for part in program.body:
        if part.name in seen:
            line, _ = line_col(src, seen[part.name])
            raise syntax_error(src, part.pos, f"the effect part {part.name} is already "
                                              f"defined (line {line})", source)
        seen[part.name] = part.pos
    return program


@acyclic  # a parse makes thousands of objects that form no cycles: no collection
def _parse_program(src: str, source: str | None, allow_expr: bool,
                   effects: bool = False) -> ast.Program:
    ts = tokenize(src, source)
    ctx = _Ctx(ts, src, source, allow_expr, effects)
    _, body, _ = parse_block(ctx, 0, _Block("top", None, 0, 0, False))
    return ast.Program(body, src, source, frozenset(subscripted_names(ts)))
