"""The spec's expression language: parsing into a small AST.

    expr    := ternary
    ternary := coalesce ['?' ternary ':' ternary]
    coalesce:= or ['??' coalesce]            a ?? b: a, or b when a needs a lost signal
    or      := and {'or' and}
    and     := not {'and' not}
    not     := 'not' not | cmp
    cmp     := sum [('<'|'<='|'>'|'>='|'=='|'!=') sum]
    sum     := prod {('+'|'-') prod}
    prod    := unary {('*'|'/') unary}
    unary   := '-' unary | atom
    atom    := number | true | false | name | name '(' args ')' | '(' expr ')'
Names may contain dots (enum members: takeoff_state.flight).
"""
import re
import sys
from dataclasses import dataclass, field

# Nesting (parentheses, arguments, branches, `not`, unary minus) beyond any real rule; the
# parser recurses, so a limit keeps a pathological spec a clean error, not a stack overflow.
MAX_DEPTH = 64
FRAMES_PER_LEVEL = 20   # ternary() to the next ternary() inside parentheses: 16 calls
# Operations in one expression's tree, one inside the other: `a + b + c ...` is a loop in the
# parser but a chain as deep as it is long for everything that walks the tree after it (a
# 1 MB expression would overflow Python's stack); as deep as model.MAX_EXPANDED_DEPTH allows
# once lets are written out, so nothing that could be generated is refused here.
MAX_TREE_DEPTH = 150
# Numbers the C tables can hold: a float's range (FLT_MAX, FLT_MIN in <float.h>).
FLT_MAX = 3.4028234663852886e38
FLT_MIN = 1.1754943508222875e-38

FUNCTIONS = {"abs": 1, "min": 2, "max": 2, "norm": (2, 3), "radians": 1, "ok": 1, "prev": 1}


class ExprError(Exception):
    def __init__(self, offset, message):
        super().__init__(message)
        self.offset = offset


@dataclass
class Node:
    op: str                 # num, name, call, neg, not, bin, ternary
    offset: int
    value: object = None    # number, name, function name or operator
    args: list = field(default_factory=list)


_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)?)
  | (?P<op>\?\?|<=|>=|==|!=|[-+*/<>?:(),])
""", re.VERBOSE)

_KEYWORDS = {"and", "or", "not"}


def tokenize(text):
    pos, out = 0, []
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ExprError(pos, f"unexpected character {text[pos]!r}")
        kind = m.lastgroup
        if kind != "ws":
            tok = m.group(kind)
            if kind == "name" and tok in _KEYWORDS:
                kind = "op"
            out.append((kind, tok, pos))
        pos = m.end()
    out.append(("end", "", len(text)))
    return out


def float_problem(v):
    """Why v cannot be a C float constant, or None."""
    if v != v or v in (float("inf"), float("-inf")):
        return "not a finite number"
    if abs(v) > FLT_MAX:
        return f"{v:g} is beyond the float range (at most {FLT_MAX:.6g})"
    if 0 < abs(v) < FLT_MIN:
        return f"{v:g} is too small for a float (0, or at least {FLT_MIN:.6g})"
    return None


class _Parser:
    def __init__(self, text):
        self.toks = tokenize(text)
        self.i = 0
        self.depth = 0

    def deeper(self, pos):
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExprError(pos, f"nested deeper than {MAX_DEPTH} levels")

    def ternary(self):
        self.deeper(self.peek()[2])
        try:
            return self._ternary()
        finally:
            self.depth -= 1

    def peek(self):
        return self.toks[self.i]

    def take(self, value=None):
        kind, tok, pos = self.toks[self.i]
        if value is not None and tok != value:
            what = "end of expression" if kind == "end" else repr(tok)
            raise ExprError(pos, f"expected {value!r}, found {what}")
        self.i += 1
        return kind, tok, pos

    def at(self, *values):
        kind, tok, _ = self.peek()
        return kind == "op" and tok in values

    def parse(self):
        node = self.ternary()
        kind, tok, pos = self.peek()
        if kind != "end":
            raise ExprError(pos, f"unexpected {tok!r} after a complete expression")
        return node

    def _ternary(self):
        cond = self.coalesce()
        if self.at("?"):
            _, _, pos = self.take("?")
            a = self.ternary()
            self.take(":")
            b = self.ternary()
            return Node("ternary", pos, None, [cond, a, b])
        return cond

    def coalesce(self):
        left = self.or_()
        if self.at("??"):
            _, _, pos = self.take()
            self.deeper(pos)   # right-associative: the parser recurses once per "??"
            try:
                return Node("bin", pos, "??", [left, self.coalesce()])
            finally:
                self.depth -= 1
        return left

    def _left_assoc(self, sub, ops):
        left = sub()
        while self.at(*ops):
            _, op, pos = self.take()
            left = Node("bin", pos, op, [left, sub()])
        return left

    def or_(self):
        return self._left_assoc(self.and_, ("or",))

    def and_(self):
        return self._left_assoc(self.not_, ("and",))

    def not_(self):
        if self.at("not"):
            _, _, pos = self.take()
            self.deeper(pos)
            try:
                return Node("not", pos, None, [self.not_()])
            finally:
                self.depth -= 1
        return self.cmp()

    def cmp(self):
        left = self.sum()
        if self.at("<", "<=", ">", ">=", "==", "!="):
            _, op, pos = self.take()
            right = self.sum()
            if self.at("<", "<=", ">", ">=", "==", "!="):
                raise ExprError(self.peek()[2], "comparisons do not chain; use 'and'")
            return Node("bin", pos, op, [left, right])
        return left

    def sum(self):
        return self._left_assoc(self.prod, ("+", "-"))

    def prod(self):
        return self._left_assoc(self.unary, ("*", "/"))

    def unary(self):
        if self.at("-"):
            _, _, pos = self.take()
            self.deeper(pos)
            try:
                return Node("neg", pos, None, [self.unary()])
            finally:
                self.depth -= 1
        return self.atom()

    def atom(self):
        kind, tok, pos = self.take()
        if kind == "num":
            problem = float_problem(float(tok))
            if problem:
                raise ExprError(pos, problem)
            return Node("num", pos, float(tok))
        if kind == "name" and tok in ("true", "false"):
            return Node("bool", pos, tok == "true")
        if kind == "name":
            if self.at("("):
                self.take("(")
                args = [] if self.at(")") else [self.ternary()]
                while self.at(","):
                    self.take(",")
                    args.append(self.ternary())
                self.take(")")
                if tok not in FUNCTIONS:
                    raise ExprError(pos, f"unknown function {tok!r} (known: {', '.join(sorted(FUNCTIONS))})")
                arity = FUNCTIONS[tok]
                allowed = arity if isinstance(arity, tuple) else (arity,)
                if len(args) not in allowed:
                    raise ExprError(pos, f"{tok}() takes {' or '.join(map(str, allowed))} argument(s), got {len(args)}")
                return Node("call", pos, tok, args)
            return Node("name", pos, tok)
        if kind == "op" and tok == "(":
            node = self.ternary()
            self.take(")")
            return node
        what = "end of expression" if kind == "end" else repr(tok)
        raise ExprError(pos, f"expected a number, a name or '(', found {what}")


def parse(text):
    if isinstance(text, bool):          # YAML's own true/false
        return Node("bool", 0, text)
    if not isinstance(text, (str, int, float)):
        raise ExprError(0, f"expected an expression, got {describe(text)}")
    # The parser recurses about FRAMES_PER_LEVEL calls per level of nesting: room for
    # MAX_DEPTH levels above whatever called it (pytest, a deep caller), so that the limit,
    # not Python's, is what a deeply nested expression meets.
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(old + MAX_DEPTH * FRAMES_PER_LEVEL)
    try:
        node = _Parser(str(text)).parse()
    finally:
        sys.setrecursionlimit(old)
    stack = [(node, 1)]
    while stack:   # iterative: a recursive walk is what the limit protects
        n, d = stack.pop()
        if d > MAX_TREE_DEPTH:
            raise ExprError(n.offset, f"more than {MAX_TREE_DEPTH} operations one inside the other "
                            "(split the expression with lets)")
        stack.extend((a, d + 1) for a in n.args)
    return node


def names(node):
    """Every name the expression reads, with prev() marked: yields (name, offset, via_prev)."""
    if node.op == "name":
        yield node.value, node.offset, False
    elif node.op == "call" and node.value == "prev":
        arg = node.args[0]
        if arg.op != "name":
            raise ExprError(arg.offset, "prev() takes the name of a flag element")
        yield arg.value, arg.offset, True
    for a in node.args if not (node.op == "call" and node.value == "prev") else ():
        yield from names(a)


def describe(v):
    """A value as an error message names it: never its internal class, never a huge repr."""
    if isinstance(v, dict):
        return "a mapping"
    if isinstance(v, list):
        return "a list"
    if v is None:
        return "nothing (null)"
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."
