"""Expressions of the skill language (re-exported; they live in skilldsl.expr so that the IR,
skilldsl.skill, imports them without the whole front end)."""

from ..expr import BinOp, EvalError, Expr, Neg, Num, Var, fmt_number

__all__ = ["BinOp", "EvalError", "Expr", "Neg", "Num", "Var", "fmt_number"]
