"""Arithmetic over numbers and $parameters, as trees. User text is never passed to eval."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from .span import Span


class EvalError(Exception):
    """Raised while evaluating an expression (division by zero, unknown parameter)."""

    def __init__(self, message: str, span: Span | None):
        super().__init__(message)
        self.span = span


@dataclass(frozen=True)
class Expr:
    span: Span | None

    def params(self) -> set[str]:
        return set()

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

    def params(self):
        return {self.name}

    def eval(self, env):
        try:
            return float(env[self.name])
        except KeyError:
            raise EvalError(f"parameter ${self.name} has no value", self.span) from None

    def __str__(self) -> str:
        return f"${self.name}"


@dataclass(frozen=True)
class Neg(Expr):
    operand: Expr

    def params(self):
        return self.operand.params()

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

    def params(self):
        return self.left.params() | self.right.params()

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
