"""Robot profiles: the data in library/robots/<name>.toml, loaded into plain objects.

The checker takes joint names, aliases, limits, groups, default poses and the mirror map from
here; the simulator builds its MuJoCo model from `RobotProfile.body`. No simulator import.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from .resources import library_path

GROUPS = ("HEAD", "ARM_LEFT", "ARM_RIGHT", "LEG_LEFT", "LEG_RIGHT")


class ProfileError(Exception):
    """A robot profile file that is missing or malformed (says which file and what)."""


@dataclass(frozen=True)
class Joint:
    name: str                      # lower-case perceptor name, e.g. "llj3"
    aliases: tuple[str, ...]       # effector names, UT names, readable names
    function: str
    axis: tuple[float, float, float]
    lo: float                      # degrees
    hi: float                      # degrees
    group: str
    mirror: str                    # the opposite joint
    flip: bool                     # sign flips under the left/right mirror
    ut_flip: bool                  # the same under UT Austin Villa's reflection convention
    max_speed: float               # rad/s

    def clamp(self, value: float) -> float:
        return min(max(value, self.lo), self.hi)


@dataclass(frozen=True)
class Control:
    cycle: float
    max_speed: float
    max_torque: float
    kp: float
    kv: float
    armature: float
    damping: float


@dataclass
class RobotProfile:
    """One robot type of one robot: everything the tool chain knows about the body."""

    name: str
    type: int
    description: str
    joints: tuple[Joint, ...]
    defaults: dict[str, float]
    control: Control
    body: list[dict]
    standing_torso_z: float
    total_mass: float
    source: str = ""
    _lookup: dict[str, str] = field(default_factory=dict, repr=False)
    _names: tuple[str, ...] = field(default=(), repr=False, compare=False)
    _indices: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.joints = tuple(self.joints)
        self._names = tuple(j.name for j in self.joints)       # joints is a tuple: fixed once built
        self._indices = {n: i for i, n in enumerate(self._names)}
        for j in self.joints:
            self._lookup[j.name.lower()] = j.name
            for a in j.aliases:
                self._lookup[a.lower()] = j.name

    # -- names ---------------------------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        return self._names

    def resolve(self, name: str) -> str | None:
        """The canonical joint name for a name or alias (case-insensitive), or None."""
        return self._lookup.get(name.lower())

    def joint(self, name: str) -> Joint:
        canonical = self.resolve(name)
        if canonical is None:
            raise KeyError(name)
        return self.joints[self.index(canonical)]

    def index(self, name: str) -> int:
        try:
            return self._indices[name]
        except KeyError:
            raise ValueError(f"{name!r} is not a joint of {self.name}") from None

    def all_names(self) -> list[str]:
        """Every accepted spelling, for "did you mean" suggestions."""
        out: list[str] = []
        for j in self.joints:
            out.append(j.name)
            out.extend(j.aliases)
        return out

    def group(self, group: str) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints if j.group == group)

    # -- poses ---------------------------------------------------------------------------------
    def default_pose(self) -> dict[str, float]:
        return {j.name: float(self.defaults.get(j.name, 0.0)) for j in self.joints}

    def mirror_pose(self, pose: dict[str, float], ut_convention: bool = False) -> dict[str, float]:
        """Left and right swapped, signs flipped per the mirror map."""
        out = {}
        for j in self.joints:
            src = self.joint(j.mirror)
            flip = src.ut_flip if ut_convention else src.flip
            v = pose[src.name]
            out[j.name] = -v if flip else v
        return out


def _load_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ProfileError(f"{path}: no such robot profile") from None
    except tomllib.TOMLDecodeError as exc:
        raise ProfileError(f"{path}: not valid TOML: {exc}") from None


def available_robots() -> list[str]:
    return sorted(p.stem for p in library_path("robots").glob("*.toml"))


@lru_cache(maxsize=32)
def load_robot(name: str = "nao", robot_type: int = 0, path: str | None = None) -> RobotProfile:
    """Load a robot profile by name from the library (or from `path`), for one robot type."""
    file = Path(path) if path else library_path("robots") / f"{name.lower()}.toml"
    if not path and not file.exists():
        known = ", ".join(available_robots()) or "none"
        raise ProfileError(f"unknown robot '{name}' (library robots: {known})")
    return _checked_build(_load_toml(file), robot_type, str(file))


@lru_cache(maxsize=32)
def robot_from_text(text: str, robot_type: int = 0, source: str = "<robot profile>") -> RobotProfile:
    """A robot profile from the text of its TOML file (`source` names it in errors). A task that
    runs on a profile of the user's own carries its text, as it carries its skill files' text."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProfileError(f"{source}: not valid TOML: {exc}") from None
    return _checked_build(raw, robot_type, source)


def _checked_build(raw: dict, robot_type: int, source: str) -> RobotProfile:
    try:
        return _build(raw, robot_type, source)
    except ProfileError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ProfileError(f"{source}: malformed robot profile: {exc!r}") from None


# [control]: what each value must be (a servo with a zero or negative gain, cap or cycle is not one)
_CONTROL_RULES = {"cycle": (1e-4, 0.1), "max_speed": (1e-3, 1e3), "max_torque": (1e-3, 1e4), "kp": (1e-3, 1e5),
                  "kv": (0.0, 1e4), "armature": (0.0, 10.0), "damping": (0.0, 1e4)}


def _check_control(control: "Control", joints: list) -> None:
    import math
    for k, (lo, hi) in _CONTROL_RULES.items():
        v = getattr(control, k)
        if not (math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"[control] {k} = {v:g} is outside {lo:g}..{hi:g}")
    for j in joints:
        if not (math.isfinite(j.max_speed) and 1e-3 <= j.max_speed <= 1e3):
            raise ValueError(f"joint {j.name}: max_speed {j.max_speed:g} rad/s is outside 0.001..1000")


def _build(raw: dict, robot_type: int, source: str) -> RobotProfile:
    types = raw.get("types", [0])
    if robot_type not in types:
        raise ProfileError(f"{source}: robot '{raw['name']}' has no type {robot_type} (types: {types})")
    variant = raw.get("variants", {}).get(str(robot_type), {})
    ctl = raw["control"]
    speed_over = variant.get("max_speed", {})
    joints = []
    for j in raw["joints"]:
        if "only_types" in j and robot_type not in j["only_types"]:
            continue
        lo, hi = (float(v) for v in j["range"])
        if lo > hi:
            raise ValueError(f"joint {j['name']}: range {lo}..{hi} is reversed")
        joints.append(Joint(
            name=j["name"].lower(), aliases=tuple(j.get("aliases", ())), function=j.get("function", ""),
            axis=tuple(float(a) for a in j["axis"]), lo=lo, hi=hi, group=j["group"], mirror=j["mirror"].lower(),
            flip=bool(j["flip"]), ut_flip=bool(j.get("ut_flip", j["flip"])),
            max_speed=float(speed_over.get(j["name"], ctl["max_speed"])),
        ))
    names = {j.name for j in joints}
    for j in joints:
        if j.mirror not in names:
            raise ValueError(f"joint {j.name}: mirror joint {j.mirror} is not a joint of type {robot_type}")
        if j.group not in GROUPS:
            raise ValueError(f"joint {j.name}: unknown group {j.group}")
    body = copy.deepcopy(raw["body"])
    parts = {p["name"]: p for p in body}
    for part, fields in variant.get("body", {}).items():
        if part not in parts:
            raise ValueError(f"variant {robot_type}: unknown body part {part}")
        parts[part].update(fields)
    body.extend(copy.deepcopy(variant.get("add_body", [])))
    control = Control(**{k: float(ctl[k]) for k in ("cycle", "max_speed", "max_torque", "kp", "kv", "armature", "damping")})
    _check_control(control, joints)
    defaults = {k.lower(): float(v) for k, v in raw.get("defaults", {}).items() if k.lower() in names}
    return RobotProfile(
        name=raw["name"], type=robot_type, description=variant.get("description", raw.get("description", "")),
        joints=tuple(joints), defaults=defaults, control=control, body=body,
        standing_torso_z=float(variant.get("standing_torso_z", 0.385)), total_mass=float(raw.get("total_mass", 0.0)),
        source=source,
    )
