"""Behaviour files: the thresholds' values and the skills that play each role.

    # library/behaviours/drive_ball_to_goal.toml
    [params]
    approach_dist = 0.6
    [skills]
    stand = "Stand"
    walk_front = "WalkFront_S"
    ...

`load_behaviour(path_or_None, agent_skill_names)` -> (BehaviourSpec | None, diagnostics). None
reads the library's drive_ball_to_goal.toml. Every mistake is a located Diagnostic (codes B0xx,
docs/behaviours.md); nothing is raised at the user.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..diagnostics import Diagnostic, did_you_mean, error, has_errors, warning
from ..files import read_source
from ..params import ParamSpace
from ..span import Span
from .drive import ALIASES, MEANING, OPTIONAL_ROLES, REQUIRED_ROLES, ROLES, SPACE, DriveBallToGoal

TABLES = ("params", "skills")
META_KEYS = ("behaviour", "description")

# (rule, message) pairs checked on the final values: what makes the rule incoherent
CONSISTENCY = (
    (lambda v: v["approach_dist"] > v["behind_dist"],
     "approach_dist must exceed behind_dist (the approach's target must lie inside threshold_0)"),
    (lambda v: v["turn_off_deg"] < v["turn_on_deg"],
     "turn_off_deg must be below turn_on_deg (the turn's hysteresis)"),
    (lambda v: v["align_hyst_deg"] < v["align_deg"],
     "align_hyst_deg must be below align_deg (a turn to the kick direction must be able to end)"),
)


def default_path() -> Path:
    from ..resources import library_path
    return library_path("behaviours", "drive_ball_to_goal.toml")


@dataclass
class BehaviourSpec:
    """A checked behaviour file: threshold values (all of SPACE's, defaults filled in), the
    role -> skill map, and the ParamSpace with the file's values as its defaults."""
    path: str
    values: dict[str, float]
    skills: dict[str, str]
    space: ParamSpace = field(default_factory=lambda: SPACE)
    given: tuple[str, ...] = ()          # the thresholds the file gave

    @property
    def roles(self) -> dict[str, str]:
        """The role -> skill map (another name for `skills`)."""
        return self.skills

    def build(self, senses=None, values: Mapping[str, float] | None = None) -> DriveBallToGoal:
        """The behaviour on `senses`; `values` overrides thresholds (an optimiser's candidate)."""
        v = dict(self.values)
        if values:
            v.update({k.lstrip("$"): float(x) for k, x in values.items()})
        return DriveBallToGoal(v, self.skills, senses)


class _Where:
    """Lines of keys in a TOML text, per table: a best-effort locator for diagnostics."""
    _HEAD = re.compile(r"^\s*\[\s*([A-Za-z0-9_\-\"' .]+?)\s*\]\s*(#.*)?$")
    _KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+)\s*=")

    def __init__(self, text: str, file: str):
        self.file, self.lines = file, text.splitlines()
        self.keys: dict[tuple[str, str], tuple[int, int]] = {}
        self.heads: dict[str, int] = {}
        table = ""
        for n, ln in enumerate(self.lines, 1):
            m = self._HEAD.match(ln)
            if m:
                table = m.group(1).strip("\"'")
                self.heads.setdefault(table, n)
                continue
            m = self._KEY.match(ln)
            if m:
                self.keys.setdefault((table, m.group(1).strip("\"'")), (n, m.start(1) + 1))

    def span(self, table: str, key: str | None = None, value: bool = False) -> Span:
        if key is None:
            n = self.heads.get(table, 1)
            return Span(self.file, n, 1)
        n, col = self.keys.get((table, key), (self.heads.get(table, 1), 1))
        ln = self.lines[n - 1] if 0 < n <= len(self.lines) else ""
        if value and "=" in ln:
            i = ln.index("=", col - 1) + 1
            while i < len(ln) and ln[i] in " \t":
                i += 1
            end = len(ln.split("#")[0].rstrip()) + 1
            return Span(self.file, n, i + 1, n, max(end, i + 2))
        return Span(self.file, n, col, n, col + len(key))

    def src(self, span: Span) -> str | None:
        return self.lines[span.line - 1] if 0 < span.line <= len(self.lines) else None


def parse_behaviour(text: str, file: str = "<behaviour>", agent_skill_names: Iterable[str] | None = None
                    ) -> tuple[BehaviourSpec | None, list[Diagnostic]]:
    """Check a behaviour file's text; the spec is None when there is an error."""
    diags: list[Diagnostic] = []
    try:
        data = tomllib.loads(text)
    except RecursionError:
        return None, [error("B001", "not valid TOML: nested too deeply", Span(file, 1, 1))]
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"line (\d+), column (\d+)", str(exc))
        span = Span(file, int(m.group(1)), int(m.group(2))) if m else Span(file, 1, 1)
        lines = text.splitlines()
        src = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(exc))
        return None, [error("B001", f"not valid TOML: {msg}", span, None, src)]
    w = _Where(text, file)

    def err(code, msg, span, hint=None):
        diags.append(error(code, msg, span, hint, w.src(span)))

    for k, v in data.items():
        if k in TABLES or k in META_KEYS and isinstance(v, str):
            continue
        sp = w.span("", k) if not isinstance(v, dict) else w.span(k)
        if k in META_KEYS:
            err("B002", f"'{k}' must be a string, not {v!r}", w.span("", k, value=True))
            continue
        if not isinstance(v, dict) and (k in SPACE or k in ALIASES):
            hint = "thresholds go in the [params] table"
        else:
            hint = did_you_mean(k, TABLES) or "a behaviour file has a [params] and a [skills] table"
        err("B002", f"unknown {'table' if isinstance(v, dict) else 'key'} '{k}'", sp, hint)

    # -- thresholds ----------------------------------------------------------------------------
    params = data.get("params", {})
    values: dict[str, float] = {}
    given: list[str] = []
    if not isinstance(params, dict):
        err("B002", "'params' must be a table of name = number", w.span("", "params"))
        params = {}
    seen_as: dict[str, str] = {}
    for k, v in params.items():
        name = ALIASES.get(k, k)
        if name not in SPACE:
            err("B003", f"unknown threshold '{k}'", w.span("params", k),
                did_you_mean(k, list(SPACE.names) + list(ALIASES)) or f"thresholds: {', '.join(SPACE.names)}")
            continue
        if name in seen_as:
            err("B003", f"'{k}' is {name}, already given as '{seen_as[name]}'", w.span("params", k),
                "give each threshold once")
            continue
        seen_as[name] = k
        par = SPACE[name]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            err("B004", f"the value of {k} must be a number, not {type(v).__name__} {v!r}",
                w.span("params", k, value=True), f"{k} = {par.default:g}  # {par.unit}".rstrip())
            continue
        v = float(v)
        if not math.isfinite(v):
            err("B004", f"the value of {k} must be finite, not {v}", w.span("params", k, value=True))
            continue
        if not par.lo <= v <= par.hi:
            err("B005", f"{k} = {v:g} is outside its range {par.lo:g}..{par.hi:g} {par.unit}".rstrip(),
                w.span("params", k, value=True), MEANING[name])
            continue
        values[name] = v
        given.append(name)
    full = SPACE.mapping(SPACE.vector(values))
    if not any(d.code in ("B004", "B005") for d in diags):
        for ok, msg in CONSISTENCY:
            if not ok(full):
                err("B010", f"inconsistent thresholds: {msg}", w.span("params"))

    # -- roles ---------------------------------------------------------------------------------
    skills = data.get("skills")
    roles: dict[str, str] = {}
    names = list(agent_skill_names) if agent_skill_names is not None else None
    if skills is None:
        err("B007", f"no [skills] table: the roles {', '.join(REQUIRED_ROLES)} need a skill each",
            Span(file, max(1, len(w.lines)), 1), "add [skills] with stand = \"Stand\", walk_front = ..., ...")
        skills = {}
    elif not isinstance(skills, dict):
        err("B002", "'skills' must be a table of role = \"SkillName\"", w.span("", "skills"))
        skills = {}
    for role, sk in skills.items():
        if role not in ROLES:
            err("B006", f"unknown role '{role}'", w.span("skills", role),
                did_you_mean(role, ROLES) or f"roles: {', '.join(ROLES)}")
            continue
        if not isinstance(sk, str) or not sk:
            err("B009", f"the role {role} takes a skill name (a string), not {sk!r}",
                w.span("skills", role, value=True), f'{role} = "SkillName"')
            continue
        if names is not None and sk not in names:
            err("B008", f"the role {role} names the skill '{sk}', which the agent does not have",
                w.span("skills", role, value=True),
                did_you_mean(sk, names) or f"the agent's skills: {', '.join(names)}")
            continue
        roles[role] = sk
    if "skills" in data and isinstance(data["skills"], dict):
        missing = [r for r in REQUIRED_ROLES if r not in skills]
        if missing:
            err("B007", f"missing role(s) in [skills]: {', '.join(missing)}", w.span("skills"),
                f"every role but {' and '.join(OPTIONAL_ROLES)} needs a skill")
    if not has_errors(diags):
        kicks = [roles[r] for r in ("kick_left", "kick_right")]
        walks = [roles[r] for r in ROLES if r not in ("kick_left", "kick_right", "stand") and r in roles]
        clash = sorted(set(kicks) & set(walks))
        if clash:
            diags.append(warning("B011", f"the skill {clash[0]} plays a kick role and a moving role",
                                 w.span("skills"), "a kick is latched until it is done: give kicks their own skills"))
        for kind, what, skill in (("curve", "curving", "WalkCurve"), ("sidle", "sidling", "WalkSidle")):
            pair = [r for r in (f"walk_{kind}_left", f"walk_{kind}_right") if r in roles]
            if len(pair) == 1:
                other = f"walk_{kind}_right" if pair[0].endswith("left") else f"walk_{kind}_left"
                diags.append(warning("B012", f"the role {pair[0]} is given without {other}: the {what} walks are never played",
                                     w.span("skills", pair[0]),
                                     f'give both, e.g. {other} = "{skill}_{"R" if other.endswith("right") else "L"}"'))
    if has_errors(diags):
        return None, diags
    return BehaviourSpec(file, full, roles, SPACE.with_defaults(full), tuple(given)), diags


def load_behaviour(path: str | Path | None = None, agent_skill_names: Iterable[str] | None = None
                   ) -> tuple[BehaviourSpec | None, list[Diagnostic]]:
    """Read and check a behaviour file (None: the library's drive_ball_to_goal.toml). With
    `agent_skill_names` every role's skill must be one of them."""
    p = Path(path) if path is not None else default_path()
    try:
        text = read_source(p)
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        return None, [error("B000", f"cannot read behaviour file {p}: {why}", Span(str(p), 1, 1))]
    return parse_behaviour(text, str(p), agent_skill_names)


__all__ = ["BehaviourSpec", "load_behaviour", "parse_behaviour", "default_path", "TABLES"]
