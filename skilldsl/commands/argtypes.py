"""argparse types for numbers with a range: a bad value is a located usage error (the option
named, exit 2), never a traceback from deep inside a run."""

from __future__ import annotations

import argparse
import math


def whole(lo: int, hi: int | None = None, what: str = "a whole number"):
    """An int type accepting lo <= value (<= hi)."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} is needed, not '{text}'") from None
        if v < lo or (hi is not None and v > hi):
            bound = f"from {lo} to {hi}" if hi is not None else f">= {lo}"
            raise argparse.ArgumentTypeError(f"must be {bound}, not {v}")
        return v
    parse.__name__ = "whole number"
    return parse


def positive(allow_zero: bool = False):
    """A finite float > 0 (or >= 0)."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"a number is needed, not '{text}'") from None
        if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
            raise argparse.ArgumentTypeError(f"must be a finite number {'>=' if allow_zero else '>'} 0, not {text}")
        return v
    parse.__name__ = "number"
    return parse


def finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a number is needed, not '{text}'") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number, not {text}")
    return v


SEED = whole(0)
