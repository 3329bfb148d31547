"""Check a parsed skill file and build its SkillTemplates (the compiled form's front half).

Every finding is a Diagnostic value; nothing is raised. Codes are listed in docs/diagnostics.md.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field

from ..diagnostics import Diagnostic, did_you_mean, error, warning
from ..expr import EvalError, Expr, UnboundParameter, Var
from ..params import Param, ParamSpace
from ..robot import GROUPS, ProfileError, RobotProfile, load_robot
from ..skill import KeyframeTemplate, Op, SkillTemplate
from ..span import Span
from . import ast

UNITS = ("deg", "s", "m", "")
WAIT_LONG_S = 10.0     # a keyframe wait longer than this is a warning (W144)
WAIT_MAX_S = 60.0      # ... longer than this an error (E143): no trial waits for ever
CONVENTIONS = ("standard", "ut")


@dataclass
class CheckResult:
    robot: RobotProfile
    skills: dict[str, SkillTemplate] = field(default_factory=dict)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    params: ParamSpace = field(default_factory=ParamSpace)


def _strict(e: Expr | None) -> float | None:
    """The value of a constant expression (None if it has parameters); raises EvalError for a
    division by zero or a result too large for a float."""
    if e is None or e.params():
        return None
    v = e.eval({})
    if not math.isfinite(v):
        raise EvalError("the value is too large (not a finite number)", e.span)
    return v


def _const(e: Expr | None) -> float | None:
    if e is None or e.params():
        return None
    try:
        return e.eval({})
    except EvalError:
        return None


class _Checker:
    def __init__(self, tree: ast.SkillFile, values: Mapping[str, float], robot: RobotProfile | None,
                 reported: Collection[str] = ()):
        self.tree = tree
        self.reported = frozenset(reported)
        self.values = {k.lstrip("$"): float(v) for k, v in (values or {}).items()}
        self.diags: list[Diagnostic] = []
        self.robot = robot or self._robot()
        self.used: set[str] = set()

    # -- helpers -------------------------------------------------------------------------------
    def err(self, code, msg, span: Span | None, hint=None):
        self.diags.append(error(code, msg, span, hint, self.tree.source_line(span.line) if span else None))

    def warn(self, code, msg, span: Span | None, hint=None):
        self.diags.append(warning(code, msg, span, hint, self.tree.source_line(span.line) if span else None))

    def _robot(self) -> RobotProfile:
        decl = self.tree.robot
        if decl is None:
            return load_robot("nao", 0)
        try:
            return load_robot(decl.name.text, decl.type)
        except ProfileError as exc:
            msg = str(exc)
            if "unknown robot" in msg:
                from ..robot import available_robots
                self.err("E101", msg, decl.name.span, did_you_mean(decl.name.text, available_robots()))
            else:
                self.err("E102", msg, decl.span, "robot types are 0-4")
            return load_robot("nao", 0)

    # -- parameters ----------------------------------------------------------------------------
    def declare(self, decls: list[ast.ParamDecl], scope: dict[str, ast.ParamDecl], outer: dict[str, ast.ParamDecl]):
        for d in decls:
            name = d.name.text
            if name in scope:
                self.err("E112", f"parameter ${name} is declared twice (first at line {scope[name].span.line})",
                         d.name.span, "give each parameter one PARAM line")
                continue
            if name in outer:
                self.err("E112", f"parameter ${name} is already declared at file level (line {outer[name].span.line})",
                         d.name.span, "drop one of the two declarations")
                continue
            scope[name] = d
            for what, e in (("default", d.default), ("sigma", d.sigma)) + (
                    (("RANGE", d.range[0]), ("RANGE", d.range[1])) if d.range else ()):
                if e is not None and e.params():
                    self.err("E154", f"the {what} of ${name} must be a constant", e.span,
                             "PARAM values are numbers or arithmetic over numbers")
            self._check_param_values(d)

    def _check_param_values(self, d: ast.ParamDecl):
        name = d.name.text
        bad = False

        def value(what: str, e: Expr | None) -> float | None:
            nonlocal bad
            try:
                return _strict(e)
            except EvalError as exc:
                self.err("E160", f"{exc} in the {what} of ${name}", exc.span or d.span)
                bad = True
                return None
        default = value("default", d.default)
        lo, hi = (value("RANGE", d.range[0]), value("RANGE", d.range[1])) if d.range else (None, None)
        sigma = value("SIGMA", d.sigma)
        if bad:
            return
        if d.range and lo is not None and hi is not None:
            if lo >= hi:
                self.err("E153", f"RANGE of ${name} is empty: {lo:g} >= {hi:g}", d.range[0].span,
                         "write RANGE <low> <high>")
            elif default is not None and not lo <= default <= hi:
                self.err("E152", f"default of ${name} ({default:g}) is outside its RANGE {lo:g}..{hi:g}",
                         d.default.span, "move the default inside the range, or widen the range")
        if sigma is not None and sigma <= 0:
            self.err("E155", f"SIGMA of ${name} must be positive, got {sigma:g}", d.sigma.span)
        if d.unit is not None and d.unit.text not in UNITS:
            self.err("E156", f"unknown unit '{d.unit.text}'", d.unit.span,
                     did_you_mean(d.unit.text, UNITS[:-1]) or "units: deg, s, m")

    # -- one skill -----------------------------------------------------------------------------
    def skill(self, decl: ast.SkillDecl, file_params: dict[str, ast.ParamDecl]) -> SkillTemplate | None:
        robot = self.robot
        local: dict[str, ast.ParamDecl] = {}
        self.declare(decl.params, local, file_params)
        scope = {**file_params, **local}
        frames: list[KeyframeTemplate] = []
        numbers: dict[int, int] = {}
        usage: dict[str, tuple[str, str | None]] = {}  # param -> (unit guess, joint if bare)
        ranges = {}
        for name, d in scope.items():
            if d.range:
                lo, hi = _const(d.range[0]), _const(d.range[1])
                if lo is not None and hi is not None:
                    ranges[name] = (lo, hi)
        if not decl.keyframes:
            self.err("E127", f"skill {decl.name.text} has no keyframes", decl.name.span,
                     "add KEYFRAME 1 with its statements, or write SKILL <name> MIRROR <other>")
        all_numbers = [k.number for k in decl.keyframes]
        for kf in decl.keyframes:
            if kf.number in numbers:
                self.err("E111", f"keyframe {kf.number} appears twice in {decl.name.text}", kf.span,
                         "number keyframes 1, 2, 3, ... once each")
            mirror_pos = None
            if kf.mirror is not None:
                m, mspan = kf.mirror
                if m in numbers:
                    mirror_pos = numbers[m]
                elif m == kf.number:
                    self.err("E123", f"keyframe {m} cannot mirror itself", mspan, "MIRROR names an earlier keyframe")
                elif m in all_numbers:
                    self.err("E123", f"keyframe {kf.number} mirrors keyframe {m}, which comes later", mspan,
                             "MIRROR names an earlier keyframe")
                else:
                    have = ", ".join(str(n) for n in numbers) or "none"
                    self.err("E122", f"no keyframe {m} to mirror in {decl.name.text}", mspan,
                             f"earlier keyframes: {have}")
            numbers.setdefault(kf.number, len(frames))
            ops: list[Op] = []
            wait = None
            for st in kf.statements:
                if st.kind == "reset":
                    for g in st.groups:
                        if g.text.upper() not in GROUPS:
                            self.err("E121", f"unknown group '{g.text}'", g.span,
                                     did_you_mean(g.text, GROUPS) or f"groups: {', '.join(GROUPS)}")
                            continue
                        ops.extend(Op("reset", j, None, st.span) for j in robot.group(g.text.upper()))
                    continue
                if st.kind == "wait":
                    if wait is not None:
                        self.warn("W142", "a second wait in this keyframe: the last one counts", st.span)
                    wait = st.value
                    self._use(st.value, scope, usage, "s", None)
                    w = _const(st.value)
                    if w is not None and w <= 0:
                        self.err("E140", f"wait must be positive, got {w:g}", st.value.span,
                                 "a keyframe lasts wait seconds; use a small positive number such as 0.02")
                    elif w is not None:
                        self._check_wait_length(w, st.value.span)
                    elif (r := st.value.bounds(ranges)) is not None and r[1] > WAIT_MAX_S:
                        self.warn("W144", f"over the parameters' RANGE this wait reaches {r[1]:g} s, more "
                                          f"than the {WAIT_MAX_S:g} s a keyframe may last", st.value.span,
                                  "narrow the RANGE")
                    continue
                seen: set[str] = set()
                for jname, value in st.pairs:
                    joint = robot.resolve(jname.text)
                    if joint is None:
                        self.err("E120", f"unknown joint '{jname.text}' for {robot.name} type {robot.type}",
                                 jname.span, did_you_mean(jname.text, robot.all_names()))
                        continue
                    if joint in seen:
                        self.warn("W170", f"{jname.text} appears twice in one statement: the last value counts",
                                  jname.span)
                    seen.add(joint)
                    kind = {"setTarget": "set", "increaseTarget": "inc", "setScale": "scale"}[st.kind]
                    self._use(value, scope, usage, "" if kind == "scale" else "deg",
                              joint if (kind == "set" and isinstance(value, Var)) else None)
                    ops.append(Op(kind, joint, value, jname.span))
                    self._check_value(kind, joint, value, ranges)
            if wait is None and kf.mirror is None:
                self.warn("W141", f"keyframe {kf.number} has no wait: it lasts 0 s", kf.span,
                          "add 'wait <seconds>' (the paper's walk uses 0.08)")
            frames.append(KeyframeTemplate(kf.number, tuple(ops), wait, mirror_pos, kf.interp))
        for name, d in local.items():
            if name not in usage:
                self.warn("W151", f"parameter ${name} is declared but never used", d.name.span,
                          "use it in a statement, or delete the PARAM line")
        space = self._space(scope, usage)
        tpl = SkillTemplate(decl.name.text, decl.loop is not None, robot, tuple(frames), space,
                            source=self.tree.path, span=decl.span)
        self._check_defaults(tpl)
        return tpl

    def _check_wait_length(self, w: float, span: Span | None, where: str = ""):
        if not math.isfinite(w) or w > WAIT_MAX_S:
            self.err("E143", f"wait{where} is {w:g} s: a keyframe lasts at most {WAIT_MAX_S:g} s", span,
                     "a keyframe's wait is seconds; split a long pause into a LOOP skill")
        elif w > WAIT_LONG_S:
            self.warn("W144", f"wait{where} is {w:g} s, a long keyframe (more than {WAIT_LONG_S:g} s)", span,
                      "keyframe waits are usually fractions of a second")

    def _use(self, e: Expr, scope, usage, unit: str, joint: str | None):
        for v in e.vars():
            self.used.add(v.name)
            if v.name not in scope and v.name not in self.values:
                if v.name in self.reported:      # the caller has said it is missing
                    continue
                self.err("E150", f"parameter ${v.name} is not declared", v.span,
                         did_you_mean(v.name, list(scope)) and f"{did_you_mean(v.name, list(scope))} "
                         f"(or declare: PARAM ${v.name} = <default>)" or
                         f"declare it: PARAM ${v.name} = <default> [RANGE lo hi], or give it in a parameter file")
                continue
            prev = usage.get(v.name)
            usage[v.name] = (prev[0] if prev else unit, (prev[1] if prev else None) or joint)

    def _check_value(self, kind: str, joint: str, value: Expr, ranges):
        j = self.robot.joint(joint)
        if kind == "scale":
            c = _const(value)
            if c is not None and (c <= 0 or not math.isfinite(c)):
                self.err("E180", f"setScale factor must be positive and finite, got {c:g}", value.span)
            return
        if kind != "set":
            return
        c = _const(value)
        if c is not None:
            if not j.lo <= c <= j.hi:
                self.err("E130", f"target {c:g} deg for {joint} ({j.function}) is outside its limits "
                                 f"{j.lo:g}..{j.hi:g}", value.span,
                         f"the robot clamps it to {j.clamp(c):g}; write a value inside the limits")
            return
        r = value.bounds(ranges)
        if r is not None and (r[0] < j.lo or r[1] > j.hi):
            self.warn("W131", f"over the parameters' RANGE this target spans {r[0]:g}..{r[1]:g} deg, "
                              f"beyond {joint}'s limits {j.lo:g}..{j.hi:g}", value.span,
                      "narrow the RANGE: the robot clamps targets to the limits")

    def _space(self, scope: dict[str, ast.ParamDecl], usage) -> ParamSpace:
        out = []
        order = [n for n in scope if n in usage] + [n for n in usage if n not in scope]
        for name in order:
            unit_guess, joint = usage[name]
            d = scope.get(name)
            if d is not None:
                default = _const(d.default)
                if default is None:
                    continue
                unit = d.unit.text if d.unit is not None else unit_guess
                lo, hi = (_const(d.range[0]), _const(d.range[1])) if d.range else (None, None)
                sigma = _const(d.sigma)
            else:
                default, unit, lo, hi, sigma = self.values[name], unit_guess, None, None, None
            if name in self.values:
                default = self.values[name]
            if lo is None or hi is None or lo >= hi:
                lo, hi = self._infer_bounds(default, unit, joint)
            if sigma is None or sigma <= 0:
                sigma = (hi - lo) / 6.0
            out.append(Param(name, float(default), float(lo), float(hi), float(sigma), unit, d is not None))
        return ParamSpace(out)

    def _infer_bounds(self, default: float, unit: str, joint: str | None) -> tuple[float, float]:
        if unit == "s":
            return max(0.005, default / 2), max(default * 2, 0.01)
        if unit == "m":
            return default - 0.05, default + 0.05
        if unit == "":
            return max(0.0, default / 4), max(default * 4, 0.1)
        lo, hi = default - 30.0, default + 30.0
        if joint is not None:
            j = self.robot.joint(joint)
            lo, hi = max(lo, j.lo), min(hi, j.hi)
            if lo >= hi:
                lo, hi = j.lo, j.hi
        return lo, hi

    def _check_defaults(self, tpl: SkillTemplate):
        reported: set[int] = set()

        def on_clamp(op: Op, wanted: float, got: float):
            if id(op) in reported or op.value is None:
                return
            reported.add(id(op))
            j = self.robot.joint(op.joint)
            if op.kind == "inc":
                self.warn("W132", f"increaseTarget takes {op.joint} to {wanted:g} deg at the defaults, beyond its "
                                  f"limits {j.lo:g}..{j.hi:g}: clamped to {got:g}", op.value.span,
                          "the next increaseTarget starts from the clamped value")
            elif not op.value.is_literal:
                self.warn("W133", f"at the defaults this target is {wanted:g} deg, outside {op.joint}'s limits "
                                  f"{j.lo:g}..{j.hi:g}: clamped to {got:g}", op.value.span)

        try:
            compiled = tpl.compile(clamp=True, on_clamp=on_clamp)
        except UnboundParameter:    # an undeclared parameter: reported already (E150)
            return
        except EvalError as exc:
            self.err("E160", f"{exc} at the parameters' defaults", exc.span)
            return
        except (IndexError, KeyError):
            return  # an unresolved name already reported
        for kt, k in zip(tpl.keyframes, compiled.keyframes):
            if kt.wait is not None and not kt.wait.is_literal and k.wait <= 0:
                self.err("E140", f"wait is {k.wait:g} s at the parameters' defaults; it must be positive",
                         kt.wait.span)
            elif kt.wait is not None and not kt.wait.is_literal:
                self._check_wait_length(k.wait, kt.wait.span, " at the parameters' defaults")

    # -- the file ------------------------------------------------------------------------------
    def run(self) -> CheckResult:
        file_params: dict[str, ast.ParamDecl] = {}
        self.declare(self.tree.params, file_params, {})
        result = CheckResult(self.robot)
        decls: dict[str, ast.SkillDecl] = {}
        for s in self.tree.skills:
            if s.name.text in decls:
                self.err("E110", f"skill {s.name.text} is defined twice (first at line {decls[s.name.text].span.line})",
                         s.name.span, "rename one of them")
                continue
            decls[s.name.text] = s
        for name, s in decls.items():
            if s.mirror is None:
                if s.convention is not None:
                    self.err("E128", "CONVENTION applies to a mirrored skill", s.convention.span)
                tpl = self.skill(s, file_params)
                if tpl is not None:
                    result.skills[name] = tpl
        for name, s in decls.items():
            if s.mirror is not None:
                tpl = self._mirror_skill(s, decls, result.skills, file_params, [])
                if tpl is not None:
                    result.skills[name] = tpl
        for name, d in file_params.items():
            if name not in self.used:
                self.warn("W151", f"parameter ${name} is declared but never used", d.name.span,
                          "use it in a statement, or delete the PARAM line")
        spaces = [result.skills[n].params for n in decls if n in result.skills]
        result.params = spaces[0].merge(*spaces[1:]) if spaces else ParamSpace()
        result.diagnostics = self.diags
        return result

    def _mirror_skill(self, s: ast.SkillDecl, decls, built, file_params, chain: list[str]) -> SkillTemplate | None:
        name = s.name.text
        if name in built:
            return built[name]
        if name in chain:
            cycle = " -> ".join(chain[chain.index(name):] + [name])
            self.err("E125", f"mirror cycle: {cycle}", s.mirror.span, "one skill of the cycle must have keyframes")
            return None
        src_name = s.mirror.text
        if src_name not in decls:
            self.err("E124", f"no skill {src_name} to mirror", s.mirror.span,
                     did_you_mean(src_name, list(decls)) or "the mirrored skill must be in the same file")
            return None
        if s.keyframes or s.params:
            self.err("E126", f"{name} mirrors {src_name} and cannot have keyframes or parameters of its own",
                     (s.keyframes[0].span if s.keyframes else s.params[0].span),
                     "write the keyframes in the source skill")
        src_decl = decls[src_name]
        src = built.get(src_name)
        if src is None and src_decl.mirror is not None:
            src = self._mirror_skill(src_decl, decls, built, file_params, chain + [name])
        if src is None:
            return None
        conv = "standard"
        if s.convention is not None:
            conv = s.convention.text.lower()
            if conv not in CONVENTIONS:
                self.err("E128", f"unknown mirror convention '{s.convention.text}'", s.convention.span,
                         "CONVENTION ut (UT Austin Villa: neck yaw kept) or CONVENTION standard")
                conv = "standard"
        tpl = SkillTemplate(name, src.loop if s.loop is None else True, self.robot, (), src.params,
                            mirror_of=src, ut_mirror=(conv == "ut"), source=self.tree.path, span=s.span)
        built[name] = tpl
        return tpl


def check_tree(tree: ast.SkillFile, values: Mapping[str, float] | None = None,
               robot: RobotProfile | None = None, *, reported: Collection[str] = ()) -> CheckResult:
    """Check `tree`; `values` are parameter values from parameter files (override defaults).
    `reported`: parameter names the caller reports as missing itself (no E150 for them)."""
    return _Checker(tree, values or {}, robot, reported).run()
