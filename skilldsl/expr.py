"""Arithmetic over numbers and $parameters, as trees. User text is never passed to eval."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

from .span import Span


class EvalError(Exception):
    """Raised while evaluating an expression (division by zero, unknown parameter)."""

    def __init__(self, message: str, span: Span | None):
        super().__init__(message)
        self.span = span

    def __reduce__(self):         # picklable (a worker process or a Dask worker hands it back)
        return (type(self), (str(self), self.span))


class UnboundParameter(EvalError):
    """A parameter with no value in the environment an expression is evaluated in."""

    def __init__(self, name: str, span: Span | None):
        super().__init__(f"parameter ${name} has no value", span)
        self.name = name

    def __reduce__(self):
        return (type(self), (self.name, self.span))


@dataclass(frozen=True)
class Expr:
    span: Span | None

    def children(self) -> tuple["Expr", ...]:
        """The operands (none for a number or a parameter)."""
        return ()

    def vars(self) -> Iterator["Var"]:
        """Every parameter occurrence, left to right: the one traversal of an expression."""
        stack: list[Expr] = [self]
        while stack:
            e = stack.pop()
            if isinstance(e, Var):
                yield e
            stack.extend(reversed(e.children()))

    def params(self) -> set[str]:
        return {v.name for v in self.vars()}

    def bounds(self, ranges: Mapping[str, tuple[float, float]]) -> tuple[float, float] | None:
        """Bounds of this expression when each parameter ranges over `ranges`; None if unknown.

        The part that is affine in the parameters gets exact bounds (each parameter's
        coefficients collected, so `2 * $a - $a` is `$a`); only the non-linear parts fall back to
        interval arithmetic, which may overestimate but never underestimates.
        """
        const, lin, rest = _linear_form(self)
        lo = hi = const
        for name, coef in lin.items():
            if coef == 0:
                continue
            r = ranges.get(name)
            if r is None:
                return None
            lo, hi = lo + min(coef * r[0], coef * r[1]), hi + max(coef * r[0], coef * r[1])
        for coef, part in rest:
            if coef == 0:
                continue
            r = _interval_arith(part, ranges)
            if r is None:
                return None
            lo, hi = lo + min(coef * r[0], coef * r[1]), hi + max(coef * r[0], coef * r[1])
        return (lo, hi)

    def eval(self, env: Mapping[str, float]) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def is_literal(self) -> bool:
        return not self.params()


@dataclass(frozen=True)
class Num(Expr):
    value: float

    def eval(self, env):
        return self.value

    def __str__(self) -> str:
        return fmt_number(self.value)


@dataclass(frozen=True)
class Var(Expr):
    name: str  # without "$"

    def eval(self, env):
        try:
            return float(env[self.name])
        except KeyError:
            raise UnboundParameter(self.name, self.span) from None

    def __str__(self) -> str:
        return f"${self.name}"


@dataclass(frozen=True)
class Neg(Expr):
    operand: Expr

    def children(self):
        return (self.operand,)

    def eval(self, env):
        return -self.operand.eval(env)

    def __str__(self) -> str:
        inner = str(self.operand)
        return f"-{inner}" if isinstance(self.operand, (Num, Var, Neg)) and not inner.startswith("-") else f"-({inner})"


_PREC = {"+": 1, "-": 1, "*": 2, "/": 2}


@dataclass(frozen=True)
class BinOp(Expr):
    op: str
    left: Expr
    right: Expr

    def children(self):
        return (self.left, self.right)

    def eval(self, env):
        a = self.left.eval(env)
        b = self.right.eval(env)
        if self.op == "+":
            return a + b
        if self.op == "-":
            return a - b
        if self.op == "*":
            return a * b
        if b == 0:
            raise EvalError("division by zero", self.right.span or self.span)
        return a / b

    def __str__(self) -> str:
        def side(e: Expr, right: bool) -> str:
            s = str(e)
            if isinstance(e, BinOp):
                p, q = _PREC[e.op], _PREC[self.op]
                if p < q or (right and p == q):
                    return f"({s})"
            return s
        return f"{side(self.left, False)} {self.op} {side(self.right, True)}"


def fmt_number(v: float) -> str:
    """Shortest text that reads back to the same float; integers without a decimal point."""
    if v == int(v) and abs(v) < 1e15:
        return str(int(v))
    return repr(float(v))


def _interval_arith(e: Expr, ranges: Mapping[str, tuple[float, float]]) -> tuple[float, float] | None:
    """Plain interval arithmetic (each occurrence of a parameter ranges on its own); None if unknown."""
    if isinstance(e, Num):
        return (e.value, e.value)
    if isinstance(e, Var):
        return ranges.get(e.name)
    if isinstance(e, Neg):
        r = _interval_arith(e.operand, ranges)
        return None if r is None else (-r[1], -r[0])
    if isinstance(e, BinOp):
        a, b = _interval_arith(e.left, ranges), _interval_arith(e.right, ranges)
        if a is None or b is None:
            return None
        if e.op == "+":
            return (a[0] + b[0], a[1] + b[1])
        if e.op == "-":
            return (a[0] - b[1], a[1] - b[0])
        if e.op == "/":
            if b[0] <= 0 <= b[1]:
                return None
            b = (1 / b[1], 1 / b[0])
        p = [a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]]
        return (min(p), max(p))
    return None


def _linear_form(e: Expr) -> tuple[float, dict[str, float], list[tuple[float, Expr]]]:
    """`e` as constant + sum(coef * $param) + sum(coef * non-linear part)."""
    if isinstance(e, Num):
        return e.value, {}, []
    if isinstance(e, Var):
        return 0.0, {e.name: 1.0}, []
    if isinstance(e, Neg):
        c, lin, rest = _linear_form(e.operand)
        return -c, {k: -v for k, v in lin.items()}, [(-k, x) for k, x in rest]
    if isinstance(e, BinOp):
        a, b = _linear_form(e.left), _linear_form(e.right)
        if e.op in "+-":
            s = 1.0 if e.op == "+" else -1.0
            lin = dict(a[1])
            for k, v in b[1].items():
                lin[k] = lin.get(k, 0.0) + s * v
            return a[0] + s * b[0], lin, a[2] + [(s * k, x) for k, x in b[2]]
        const_a, const_b = not a[1] and not a[2], not b[1] and not b[2]
        if e.op == "*" and (const_a or const_b):
            f, (c, lin, rest) = (a[0], b) if const_a else (b[0], a)
            return f * c, {k: f * v for k, v in lin.items()}, [(f * k, x) for k, x in rest]
        if e.op == "/" and const_b and b[0] != 0:
            f = 1.0 / b[0]
            return a[0] * f, {k: v * f for k, v in a[1].items()}, [(k * f, x) for k, x in a[2]]
    return 0.0, {}, [(1.0, e)]
