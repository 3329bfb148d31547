"""ParamSpace: the explicit parameter vector of one skill, a set of skills or an agent.

Optimisers see arrays only. A ParamSpace knows each parameter's name, default, bounds, step
size (sigma) and unit, and maps vectors to and from the unit box [0, 1]^n (lo -> 0, hi -> 1).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class Param:
    name: str            # without the leading "$"
    default: float
    lo: float
    hi: float
    sigma: float
    unit: str = "deg"    # "deg" | "s" | "m" | ""
    declared: bool = True  # False: inferred (used but given only by a parameter file)

    def to_dict(self) -> dict:
        return {"name": self.name, "default": self.default, "lo": self.lo, "hi": self.hi,
                "sigma": self.sigma, "unit": self.unit}


class ParamSpace:
    """An ordered set of parameters; vectors follow `names`."""

    def __init__(self, params: Iterable[Param] = ()):
        self.params: tuple[Param, ...] = tuple(params)
        self.names: tuple[str, ...] = tuple(p.name for p in self.params)
        if len(set(self.names)) != len(self.names):
            dup = sorted({n for n in self.names if self.names.count(n) > 1})
            raise ValueError(f"parameter names repeated in one space: {', '.join(dup)}")
        self._index = {n: i for i, n in enumerate(self.names)}
        self.defaults = np.array([p.default for p in self.params], dtype=float)
        self.lower = np.array([p.lo for p in self.params], dtype=float)
        self.upper = np.array([p.hi for p in self.params], dtype=float)
        self.sigma = np.array([p.sigma for p in self.params], dtype=float)
        self.units = tuple(p.unit for p in self.params)

    # -- basics --------------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.params)

    def __iter__(self):
        return iter(self.params)

    def __contains__(self, name: str) -> bool:
        return name.lstrip("$") in self._index

    def __getitem__(self, name: str) -> Param:
        return self.params[self._index[name.lstrip("$")]]

    def __repr__(self) -> str:
        return f"ParamSpace({', '.join(self.names)})"

    def index(self, name: str) -> int:
        return self._index[name.lstrip("$")]

    # -- vectors -------------------------------------------------------------------------------
    def vector(self, values: Mapping[str, float] | None = None, *, strict: bool = False) -> np.ndarray:
        """Defaults overridden by `values` (names with or without "$")."""
        x = self.defaults.copy()
        for k, v in (values or {}).items():
            key = k.lstrip("$")
            if key in self._index:
                x[self._index[key]] = float(v)
            elif strict:
                raise KeyError(k)
        return x

    def mapping(self, x: np.ndarray | Iterable[float]) -> dict[str, float]:
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self),):
            raise ValueError(f"expected a vector of {len(self)} values for {self.names}, got shape {x.shape}")
        return {n: float(v) for n, v in zip(self.names, x)}

    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(x, dtype=float), self.lower, self.upper)

    def to_unit(self, x: np.ndarray) -> np.ndarray:
        span = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        return (np.asarray(x, dtype=float) - self.lower) / span

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        span = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        return self.lower + np.asarray(u, dtype=float) * span

    @property
    def unit_sigma(self) -> np.ndarray:
        """Per-parameter step sizes in the unit box."""
        span = np.where(self.upper > self.lower, self.upper - self.lower, 1.0)
        return self.sigma / span

    # -- combining -----------------------------------------------------------------------------
    def merge(self, *others: "ParamSpace") -> "ParamSpace":
        """This space followed by the parameters of `others` not already in it."""
        seen = dict(zip(self.names, self.params))
        for o in others:
            for p in o.params:
                seen.setdefault(p.name, p)
        return ParamSpace(seen.values())

    def with_defaults(self, values: Mapping[str, float]) -> "ParamSpace":
        """The same space with new defaults (e.g. read from a parameter file)."""
        out = []
        for p in self.params:
            if p.name in {k.lstrip("$") for k in values}:
                v = float(next(val for k, val in values.items() if k.lstrip("$") == p.name))
                out.append(replace(p, default=v))
            else:
                out.append(p)
        return ParamSpace(out)

    def to_list(self) -> list[dict]:
        return [p.to_dict() for p in self.params]
