"""Typing, lost-signal analysis and C emission for parsed expressions.

A scope maps a name to (kind, entity). Kinds: param, signal, enum, const, let, flag, hold.
"needs" is the set of signals whose loss makes the expression lost. Signals read only under
an ok(...) guard (`ok(x) and ...`, `ok(x) ? ... : ...`) or on the left of `??` are not needed.
"""
from .expr import FLT_MAX, ExprError

BOOL, NUM = "flag", "number"


def c_float(v):
    text = repr(float(v))
    if "inf" in text or "nan" in text:
        raise ValueError(f"not a finite number: {v}")
    if "." not in text and "e" not in text:
        text += ".0"
    return text + "f"


class Compiler:
    """Compiles expressions against one scope. `prefix` names the vehicle's C identifiers."""

    def __init__(self, scope, prefix):
        self.scope = scope
        self.prefix = prefix

    def lookup(self, node):
        hit = self.scope.get(node.value)
        if hit is None:
            raise ExprError(node.offset, f"undefined name {node.value!r}")
        return hit

    # -- types ---------------------------------------------------------------
    def type_of(self, n):
        op = n.op
        if op == "num":
            return NUM
        if op == "bool":
            return BOOL
        if op == "name":
            kind, ent = self.lookup(n)
            if kind == "signal":
                return BOOL if ent.type == "bool" else NUM
            if kind in ("flag",):
                return BOOL
            if kind == "let":
                return ent.type
            return NUM
        if op == "neg":
            self.want(n.args[0], NUM, "'-'")
            return NUM
        if op == "not":
            self.want(n.args[0], BOOL, "'not'")
            return BOOL
        if op == "ternary":
            self.want(n.args[0], BOOL, "the condition of '?'")
            a, b = self.type_of(n.args[1]), self.type_of(n.args[2])
            if a != b:
                raise ExprError(n.offset, f"the branches of '?' differ: {a} and {b}")
            return a
        if op == "call":
            f = n.value
            if f == "ok":
                self.type_of(n.args[0])
                return BOOL
            if f == "prev":
                arg = n.args[0]
                if arg.op != "name":
                    raise ExprError(arg.offset, "prev() takes the name of a flag element")
                kind, _ = self.lookup(arg)
                if kind != "flag":
                    raise ExprError(arg.offset, f"prev() needs a condition, timer or state; {arg.value!r} is a {kind}")
                return BOOL
            for a in n.args:
                self.want(a, NUM, f"{f}()")
            return NUM
        # binary
        o = n.value
        if o in ("and", "or"):
            self.want(n.args[0], BOOL, f"'{o}'")
            self.want(n.args[1], BOOL, f"'{o}'")
            return BOOL
        if o == "??":
            a, b = self.type_of(n.args[0]), self.type_of(n.args[1])
            if a != b:
                raise ExprError(n.offset, f"the sides of '??' differ: {a} and {b}")
            return a
        if o in ("==", "!="):
            a, b = self.type_of(n.args[0]), self.type_of(n.args[1])
            if a != b:
                raise ExprError(n.offset, f"'{o}' compares a {a} with a {b}")
            return BOOL
        if o in ("<", "<=", ">", ">="):
            self.want(n.args[0], NUM, f"'{o}'")
            self.want(n.args[1], NUM, f"'{o}'")
            return BOOL
        self.want(n.args[0], NUM, f"'{o}'")
        self.want(n.args[1], NUM, f"'{o}'")
        return NUM

    def want(self, n, t, what):
        got = self.type_of(n)
        if got != t:
            raise ExprError(n.offset, f"{what} needs a {t}, got a {got}")

    # -- lost-signal analysis -----------------------------------------------
    def guards(self, n):
        """Signals known to be available where n is true."""
        if n.op == "call" and n.value == "ok":
            return self.needs(n.args[0])
        if n.op == "bin" and n.value == "and":
            return self.guards(n.args[0]) | self.guards(n.args[1])
        return set()

    def guards_if_false(self, n):
        """Signals known to be available where n is false (`not ok(x) ? a : b` guards b)."""
        if n.op == "not":
            return self.guards(n.args[0])
        if n.op == "bin" and n.value == "or":
            return self.guards_if_false(n.args[0]) | self.guards_if_false(n.args[1])
        return set()

    def needs(self, n):
        op = n.op
        if op in ("num", "bool"):
            return set()
        if op == "name":
            kind, ent = self.lookup(n)
            if kind == "signal":
                return {ent.name}
            if kind == "let":
                return self.needs(ent.fields["expr"])
            return set()
        if op == "call" and n.value in ("ok", "prev"):
            return set()
        if op == "bin" and n.value == "and":
            a, b = n.args
            return self.needs(a) | (self.needs(b) - self.guards(a))
        if op == "bin" and n.value == "??":
            return self.needs(n.args[1])
        if op == "ternary":
            c, a, b = n.args
            return self.needs(c) | (self.needs(a) - self.guards(c)) | (self.needs(b) - self.guards_if_false(c))
        out = set()
        for a in n.args:
            out |= self.needs(a)
        return out

    # -- C -------------------------------------------------------------------
    def mask(self, signals):
        if not signals:
            return "0u"
        ordered = sorted(signals, key=lambda s: self.scope[s][1].index)
        return "(" + " | ".join(f"LANDD_BIT(LANDD_SIG_{s.upper()})" for s in ordered) + ")"

    def c(self, n):
        op = n.op
        if op == "num":
            return c_float(n.value)
        if op == "bool":
            return "true" if n.value else "false"
        if op == "name":
            kind, ent = self.lookup(n)
            if kind == "param":
                return f"P(LANDD_PARAM_{ent.name})"
            if kind == "signal":
                s = f"S(LANDD_SIG_{ent.name.upper()})"
                return f"({s} != 0.0f)" if ent.type == "bool" else s
            if kind == "enum":
                return c_float(ent)
            if kind == "const":
                return f"{self.prefix}_K_{ent.name}"
            if kind == "let":
                return f"({self.c(ent.fields['expr'])})"
            if kind == "flag":
                return f"F({self.prefix}_F_{ent.name.upper()})"
            if kind == "hold":
                init = ent.fields.get("initial")
                return f"H({self.prefix}_H_{ent.name.upper()}, {self.c(init)})"
        if op == "neg":
            return f"(-{self.c(n.args[0])})"
        if op == "not":
            return f"(!{self.c(n.args[0])})"
        if op == "ternary":
            c, a, b = (self.c(x) for x in n.args)
            return f"({c} ? {a} : {b})"
        if op == "call":
            f, args = n.value, n.args
            if f == "ok":
                return f"OK({self.mask(self.needs(args[0]))})"
            if f == "prev":
                return self.c(args[0])
            if f == "abs":
                return f"fabsf({self.c(args[0])})"
            if f in ("min", "max"):
                return f"f{f}f({self.c(args[0])}, {self.c(args[1])})"
            if f == "norm":
                return f"landd_norm{len(args)}({', '.join(self.c(a) for a in args)})"
            if f == "radians":
                return f"({self.c(args[0])} * LANDD_DEG_TO_RAD)"
        o = n.value
        a, b = n.args
        if o == "??":
            return f"(OK({self.mask(self.needs(a))}) ? {self.c(a)} : {self.c(b)})"
        cop = {"and": "&&", "or": "||"}.get(o, o)
        return f"({self.c(a)} {cop} {self.c(b)})"


def constant_problems(n, constants):
    """Raises ExprError at the first division by a constant zero, or the first constant
    subexpression that is not a finite float. constants: name -> value (spec constants,
    enum members): what cannot change at run time."""
    stack = [n]
    while stack:
        node = stack.pop()
        stack.extend(node.args)
        if node.op == "bin" and node.value == "/":
            d = try_evaluate(node.args[1], constants)
            if d == 0:
                raise ExprError(node.args[1].offset, "divides by zero (the divisor is always 0)")
        if node.op in ("bin", "neg", "call") and node.value not in ("??",):
            v = try_evaluate(node, constants)
            if isinstance(v, float) and (v != v or abs(v) > FLT_MAX):
                raise ExprError(node.offset, f"always {v:g}: beyond the float range")


def try_evaluate(n, values):
    """evaluate(), or None where n reads something values does not hold."""
    try:
        return evaluate(n, values)
    except (KeyError, ExprError, TypeError, OverflowError, ValueError):
        return None


def evaluate(n, values):
    """Evaluates a parameter-only expression in Python (rules on the defaults)."""
    op = n.op
    if op in ("num", "bool"):
        return n.value
    if op == "name":
        return values[n.value]
    args = [evaluate(a, values) for a in n.args] if op != "ternary" else None
    if op == "neg":
        return -args[0]
    if op == "not":
        return not args[0]
    if op == "ternary":
        return evaluate(n.args[1], values) if evaluate(n.args[0], values) else evaluate(n.args[2], values)
    if op == "call":
        import math
        f = n.value
        if f == "abs":
            return abs(args[0])
        if f == "min":
            return min(args)
        if f == "max":
            return max(args)
        if f == "norm":
            return math.sqrt(sum(a * a for a in args))
        if f == "radians":
            return math.radians(args[0])
        raise ExprError(n.offset, f"{f}() is not allowed here")
    a, b = args
    return {
        "and": lambda: a and b, "or": lambda: a or b, "+": lambda: a + b, "-": lambda: a - b,
        "*": lambda: a * b, "/": lambda: a / b if b != 0 else _divide_by_zero(n),
        "<": lambda: a < b, "<=": lambda: a <= b, ">": lambda: a > b, ">=": lambda: a >= b,
        "==": lambda: a == b, "!=": lambda: a != b, "??": lambda: a,
    }[n.value]()


def _divide_by_zero(n):
    raise ExprError(n.args[1].offset, "divides by zero")
