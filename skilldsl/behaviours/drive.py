"""DriveBallToGoal (the paper's Section 4): walk the ball into the opponent goal at x = +9.

    function DriveBallToGoal()                     # the paper
      if robotDistanceFromBall > threshold_0       # approach_dist (+ approach_hyst once close)
        getRoughlyBehindBall()                     # to the point behind_dist behind the ball on the
                                                   # goal-ball line, around the ball when ahead of it
      else
        chooseKickDirectionAndType()               # towards the goal centre; foot by side; dribble
        computeThresholdsForPositioning()          #   when ball, robot and goal are lined up
        if distanceToPosition > threshold_1        # pos_dist: walk front (back) to the position
          walkFront()
        elseif robotOffsetFromKickDirection > threshold_2   # align_deg (hysteresis align_hyst_deg)
          turn()
        elseif lateralLegAlignmentWithBall > threshold_3    # lateral_m
          sideWalk()
        else
          kickOrDribble()

Every number is a threshold in SPACE (a ParamSpace an optimiser can tune). `decide(view)` takes
the machine's view (.time, .skill, .skill_time, .done, .lying), perceives, and names a skill;
the machine routes to it along legal transitions. docs/behaviours.md has the rule and the table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..params import Param, ParamSpace
from ..sim.model import FIELD_LENGTH, GOAL_DEPTH, GOAL_WIDTH

GOAL = (FIELD_LENGTH / 2, 0.0)      # the opponent goal's centre on its line (m)
GOAL_ZONE_Y = GOAL_WIDTH / 2 + 0.5  # |y| within this: in front of, in or beside the goal (its posts and net)
AIM = (FIELD_LENGTH / 2 + GOAL_DEPTH / 2, 0.0)   # the point kicked at: half-way into the goal, so the
                                                 # kick direction stays forward with the ball on the line


def _p(name, default, lo, hi, unit, meaning):
    return Param(name, float(default), float(lo), float(hi), (hi - lo) / 10.0, unit), meaning


_TABLE = [
    _p("approach_dist", 0.6, 0.3, 1.5, "m", "threshold_0: farther than this from the ball, get roughly behind it"),
    _p("approach_hyst", 0.2, 0.0, 0.6, "m", "once positioning, go back to the approach only beyond approach_dist + this"),
    _p("behind_dist", 0.35, 0.15, 1.0, "m", "the approach's target: this far behind the ball on the goal-ball line"),
    _p("clear_dist", 0.45, 0.2, 1.2, "m", "going around a ball the robot is level with or ahead of: pass it this far to the side"),
    _p("pos_dist", 0.08, 0.03, 0.3, "m", "threshold_1: farther than this from the kicking position, walk to it"),
    _p("pos_cone_deg", 35.0, 10.0, 80.0, "deg", "walk front (back) to the kicking position only when it lies within this of straight ahead (behind)"),
    _p("align_deg", 24.0, 2.0, 30.0, "deg", "threshold_2: heading off the kick direction by more than this, turn"),
    _p("align_hyst_deg", 0.0, 0.0, 15.0, "deg", "a turn to the kick direction goes on until the heading is within align_deg - this of it, or past it"),
    _p("lateral_m", 0.05, 0.01, 0.15, "m", "threshold_3: the kicking foot this far to the side of the ball or more, side-walk"),
    _p("turn_on_deg", 30.0, 5.0, 90.0, "deg", "walking to a target: start turning when its bearing is off by more than this"),
    _p("turn_off_deg", 20.0, 0.0, 45.0, "deg", "walking to a target: a turn goes on until its bearing is within this, or past it"),
    _p("line_margin", 0.3, 0.0, 1.0, "m", "a point the robot walks to (approach, going round the ball) in front of the goal lies at least this far inside the goal line, and a robot in or beside the goal (past the line by a third of this) walks back out (0: neither)"),
    _p("mouth_dist", 1.0, 0.0, 3.0, "m", "a ball this close to the goal line is pushed straight in when in front of the mouth, not towards the goal's centre (0: always the centre)"),
    _p("mouth_margin", 0.3, 0.05, 1.0, "m", "... the aim's distance inside the posts then"),
    _p("fast_dist", 1.5, 0.5, 9.0, "m", "the fast walk (walk_front_fast) only for targets farther than this"),
    _p("fast_heading_deg", 12.0, 2.0, 45.0, "deg", "the fast walk only with the target's bearing within this"),
    _p("back_dist", 0.6, 0.1, 2.0, "m", "walk back (walk_back) to a target closer than this ..."),
    _p("back_bearing_deg", 140.0, 90.0, 180.0, "deg", "... whose bearing is off by more than this (it is behind)"),
    _p("back_fast_dist", 0.4, 0.1, 2.0, "m", "walking back, the fast walk back (walk_back_fast, agent A4) to a target farther than this"),
    _p("dribble_lateral", 0.1, 0.0, 0.3, "m", "dribble (walk into the ball) when the ball is within this of the robot's centre line (0: never dribble)"),
    _p("dribble_heading_deg", 20.0, 0.0, 45.0, "deg", "... and heading and robot-ball line both within this of the kick direction"),
    _p("dribble_dist", 0.6, 0.15, 1.0, "m", "... and the ball at most this far ahead"),
    _p("dribble_fast_dist", 0.0, 0.0, 9.0, "m", "dribble with the fast walk (walk_front_fast) while the ball is farther than this from the goal and the heading within fast_heading_deg of the kick direction (0: always the slow walk)"),
    _p("curve_deg", 0.0, 0.0, 45.0, "deg", "walking to a target with its bearing off by more than this (and no turn under way), walk a curve towards it (walk_curve_left/right; 0: never)"),
    _p("dribble_curve_deg", 0.0, 0.0, 45.0, "deg", "dribbling with the heading off the kick direction by more than this, walk a curve back to it (walk_curve_left/right; 0: never)"),
    _p("pos_curve_deg", 0.0, 0.0, 45.0, "deg", "walking to the kicking position with the heading off the kicking stance by more than this, walk a curve towards the stance's heading (walk_curve_left/right; 0: never)"),
    _p("dribble_sidle_m", 0.0, 0.0, 0.2, "m", "dribbling with the ball more than this to the side of the robot's centre line, sidle towards it, before any curve or fast walk (walk_sidle_left/right; 0: never)"),
    _p("pos_sidle_m", 0.0, 0.0, 0.3, "m", "walking to the kicking position with it more than this to the side, sidle towards it, before any curve (walk_sidle_left/right; 0: never)"),
    _p("close_ball_x", 0.05, -0.1, 0.2, "m", "too close for the kick but the ball still this far ahead of the centre: walk into it, not back (A0 falls leaving WalkBack_S)"),
    _p("lost_s", 4.0, 0.5, 30.0, "s", "ball not seen for longer than this: search (turn)"),
    _p("unseen_s", 1.0, 0.2, 10.0, "s", "the remembered ball should be in view but was not seen for this long: stale, search"),
    _p("stall_s", 4.0, 0.0, 30.0, "s", "walking this long in all without getting stall_dist from where it started: blocked (a post, the net), back off 1 m towards the centre (0: never)"),
    _p("stall_dist", 0.25, 0.05, 1.0, "m", "... the distance that counts as getting somewhere"),
    _p("settle_s", 1.0, 0.0, 2.0, "s", "between a turn and a walk (either way) stand this long first (0: switch directly)"),
    _p("step_settle_s", 0.6, 0.0, 2.0, "s", "before a side step or a kick, stand at least this long (0: at the first moment Stand allows)"),
    _p("kick_ball_x", 0.19, 0.1, 0.3, "m", "the kick's ball position: this far ahead of the robot's centre (tasks.skills.Kick.BALL_X)"),
    _p("kick_ball_y", 0.077, 0.0, 0.15, "m", "... and this far to the kicking foot's side (tasks.skills.Kick.FOOT_Y)"),
    _p("foot_bias_m", 0.15, -0.3, 0.3, "m", "the kicking foot: the right one only when the robot is more than this to the left of the goal-ball line, else the left (0: the nearer foot; > 0 favours the left foot)"),
    _p("kick_angle_deg", 0.0, -45.0, 45.0, "deg", "the kick sends the ball this far to the kicking foot's side of the robot's heading: the robot stands turned this much the other way (0: square to the kick direction)"),
]

SPACE = ParamSpace(p for p, _ in _TABLE)
MEANING: dict[str, str] = {p.name: m for p, m in _TABLE}
ALIASES = {"threshold_0": "approach_dist", "threshold_1": "pos_dist", "threshold_2": "align_deg",
           "threshold_3": "lateral_m"}

ROLES = ("stand", "walk_front", "walk_front_fast", "walk_back", "walk_back_fast", "walk_curve_left",
         "walk_curve_right", "walk_sidle_left", "walk_sidle_right", "turn_left", "turn_right", "side_left",
         "side_right", "kick_left", "kick_right")
OPTIONAL_ROLES = ("walk_front_fast", "walk_back", "walk_back_fast", "walk_curve_left", "walk_curve_right",
                  "walk_sidle_left", "walk_sidle_right")
FORWARD_ROLES = ("walk_front", "walk_front_fast", "walk_curve_left", "walk_curve_right", "walk_sidle_left",
                 "walk_sidle_right")
WALK_ROLES = FORWARD_ROLES + ("walk_back", "walk_back_fast")
REQUIRED_ROLES = tuple(r for r in ROLES if r not in OPTIONAL_ROLES)
# The thresholds that act only through optional roles: decide reads each only when the behaviour
# file gives every role named here (the back and fast walks' tests, _curve, _sidle). Without
# them a threshold's value changes nothing (tests/behaviours/test_inert.py plays a trial to check).
NEEDS_ROLES: dict[str, tuple[str, ...]] = {
    "back_dist": ("walk_back",), "back_bearing_deg": ("walk_back",),
    "back_fast_dist": ("walk_back", "walk_back_fast"),
    "fast_dist": ("walk_front_fast",), "fast_heading_deg": ("walk_front_fast",),
    "dribble_fast_dist": ("walk_front_fast",),
    "curve_deg": ("walk_curve_left", "walk_curve_right"),
    "dribble_curve_deg": ("walk_curve_left", "walk_curve_right"),
    "pos_curve_deg": ("walk_curve_left", "walk_curve_right"),
    "dribble_sidle_m": ("walk_sidle_left", "walk_sidle_right"),
    "pos_sidle_m": ("walk_sidle_left", "walk_sidle_right"),
}


def inert_thresholds(roles) -> dict[str, tuple[str, ...]]:
    """The thresholds that do nothing for a behaviour with these roles (role -> skill, or role
    names), each with the roles it lacks, in the threshold table's order."""
    have = set(roles)
    lacking = ((t, tuple(r for r in NEEDS_ROLES.get(t, ()) if r not in have)) for t in SPACE.names)
    return {t: lacks for t, lacks in lacking if lacks}
STATES = ("approach", "position", "turn", "align", "kick", "dribble", "search", "unblock", "fallen")


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


class DriveBallToGoal:
    """The behaviour: `decide(view) -> skill name`; `state` labels the branch it took."""

    def __init__(self, params: Mapping[str, float], skills: Mapping[str, str], senses=None):
        vals = SPACE.mapping(SPACE.vector(params))
        self.p = vals
        missing = [r for r in REQUIRED_ROLES if not skills.get(r)]
        if missing:
            raise ValueError(f"DriveBallToGoal needs skills for the roles {', '.join(missing)}")
        self.skills = {r: skills[r] for r in ROLES if skills.get(r)}
        self.senses = senses
        self.state = "search"
        self.percept = None
        self._clear()

    def _clear(self) -> None:
        self._close = False
        self._turn_dir = 0          # a target turn under way: +1 left, -1 right
        self._align_dir = 0         # a turn to the kick direction under way
        self._side = 0              # going around the ball on this side (+1 left of the line)
        self._foot = None           # "left" | "right"
        self._kick = False          # a kick was chosen (latched through Stand)
        self._dribble = False
        self._search_dir = 0
        self._anchor = None         # (x, y) where the walking-without-progress count started
        self._walked = 0.0          # s walked since, without getting stall_dist from it
        self._last_t = None
        self._escape = None         # (x, y) a blocked robot walks to first ...
        self._escape_end = 0.0      # ... until this time at the latest

    def reset(self, seed: int = 0) -> None:
        self._clear()
        self.state = "search"
        self.percept = None
        if self.senses is not None and hasattr(self.senses, "reset"):
            self.senses.reset(seed)

    # -- the rule ------------------------------------------------------------------------------
    def decide(self, view) -> str:
        if self.senses is None:
            raise ValueError("DriveBallToGoal has no senses: build it with spec.build(senses)")
        return self.decide_on(view, self.senses.perceive())

    def decide_on(self, view, p) -> str:
        """The decision on a given percept (pure logic: the tests construct percepts)."""
        self.percept = p
        return self._settle(view, self._rule(view, p))

    def _settle(self, view, want: str) -> str:
        """A turn followed at once by a walk (or a walk by a turn) is where the robot falls:
        stand settle_s in between."""
        S, wait = self.skills, self.p["settle_s"]
        turns = {S["turn_left"], S["turn_right"]}
        walks = {S[r] for r in WALK_ROLES if r in S}
        if wait > 0.0 and ((view.skill in turns and want in walks) or (view.skill in walks and want in turns)):
            return S["stand"]
        if view.skill == S["stand"] and view.skill_time + 1e-9 < wait and (want in walks or want in turns):
            return S["stand"]
        if (view.skill == S["stand"] and view.skill_time + 1e-9 < self.p["step_settle_s"]
                and want in (S["kick_left"], S["kick_right"], S["side_left"], S["side_right"])):
            return S["stand"]
        return want

    def _rule(self, view, p) -> str:
        S, P = self.skills, self.p
        kicks = (S["kick_left"], S["kick_right"])
        if view.lying:
            self._clear()
            return self._say("fallen", S["stand"])
        if view.skill in kicks and not view.done:
            return self._say("kick", view.skill)
        if view.skill in kicks:
            self._kick = False
        esc = self._blocked(view, p)
        if esc is not None:
            return esc
        if (P["line_margin"] > 0.0 and p.x > FIELD_LENGTH / 2 + P["line_margin"] / 3
                and abs(p.y) < GOAL_ZONE_Y):
            # past the goal line (beside the goal, or in it with no goal scored): a robot there
            # pushes into the posts and net, and one that falls there cannot get up: back to the field
            self._clear_motion()
            return self._go_to(p, FIELD_LENGTH / 2 - 1.0, max(-2.0, min(2.0, p.y)), "unblock")
        if p.ball is None or p.ball_age_s > P["lost_s"] or self._stale(p):
            return self._search(p)
        self._search_dir = 0

        x, y, yaw = p.x, p.y, p.yaw_deg
        bx, by = p.ball
        gx, gy = AIM
        if P["mouth_dist"] > 0.0 and bx > FIELD_LENGTH / 2 - P["mouth_dist"]:
            # near the goal line, in front of the mouth: push it straight in (aiming at the
            # centre would push a ball beside a post along the line, the robot into the post)
            w = GOAL_WIDTH / 2 - P["mouth_margin"]
            gy = max(-w, min(w, by))
        ux, uy = gx - bx, gy - by
        norm = math.hypot(ux, uy)
        ux, uy = (ux / norm, uy / norm) if ux > 0.05 else (1.0, 0.0)     # past the aim: straight on
        nx, ny = -uy, ux                         # the line's left normal
        rx, ry = x - bx, y - by
        s, lat = rx * ux + ry * uy, rx * nx + ry * ny     # robot along / beside the goal-ball line
        dist = math.hypot(rx, ry)

        limit = P["approach_dist"] + (P["approach_hyst"] if self._close else 0.0)
        behind = s < -0.1 * P["behind_dist"]
        self._close = dist <= limit and (behind or self._close and s < 0.0)
        if not self._close:
            self._kick = self._dribble = False
            self._foot = None
            self._align_dir = 0
            return self._approach(p, (bx, by), (ux, uy), (nx, ny), s, lat)
        self._side = 0
        return self._position(view, p, (bx, by), (ux, uy), lat)

    def _blocked(self, view, p) -> str | None:
        """A robot that walks stall_s without getting stall_dist anywhere is pushing against
        something (a goal post, the net, the ball held by its feet): walk to a point 1 m back
        towards the centre circle, then carry on. None when not blocked."""
        S, P = self.skills, self.p
        walks = {S[r] for r in FORWARD_ROLES if r in S}
        dt = 0.0 if self._last_t is None else max(0.0, view.time - self._last_t)
        self._last_t = view.time
        if self._escape is not None:
            ex, ey = self._escape
            if math.hypot(ex - p.x, ey - p.y) < 0.3 or view.time > self._escape_end:
                self._escape = None
                self._anchor, self._walked = (p.x, p.y), 0.0
            else:
                return self._go_to(p, ex, ey, "unblock")
        if P["stall_s"] <= 0.0:
            return None
        if self._anchor is None or math.hypot(p.x - self._anchor[0], p.y - self._anchor[1]) > P["stall_dist"]:
            self._anchor, self._walked = (p.x, p.y), 0.0
        elif view.skill in walks:
            self._walked += dt
        if self._walked < P["stall_s"]:
            return None
        d = math.hypot(p.x, p.y)
        ux, uy = (-p.x / d, -p.y / d) if d > 1e-6 else (-1.0, 0.0)
        self._escape, self._escape_end = (p.x + ux, p.y + uy), view.time + 10.0
        self._clear_motion()
        return self._go_to(p, p.x + ux, p.y + uy, "unblock")

    # -- branches ------------------------------------------------------------------------------
    def _say(self, state: str, skill: str) -> str:
        self.state = state
        return skill

    def _rel(self, p, wx: float, wy: float) -> tuple[float, float]:
        """A world point in the robot's frame (x ahead, y left), by the estimated pose."""
        c, s = math.cos(math.radians(p.yaw_deg)), math.sin(math.radians(p.yaw_deg))
        dx, dy = wx - p.x, wy - p.y
        return c * dx + s * dy, -s * dx + c * dy

    def _stale(self, p) -> bool:
        """The remembered ball lies well inside the view yet has not been seen for unseen_s."""
        if p.ball_seen or p.ball_age_s <= self.p["unseen_s"]:
            return False
        fx, fy = self._rel(p, *p.ball)
        d = math.hypot(fx, fy)
        return 0.3 < d < 6.0 and abs(math.degrees(math.atan2(fy, fx))) < 40.0

    def _search(self, p) -> str:
        self._clear_motion()
        if not self._search_dir:
            side = 1
            if p.ball is not None:
                side = 1 if self._rel(p, *p.ball)[1] >= 0 else -1
            self._search_dir = side
        return self._say("search", self.skills["turn_left" if self._search_dir > 0 else "turn_right"])

    def _clear_motion(self) -> None:
        self._close = self._kick = self._dribble = False
        self._turn_dir = self._align_dir = self._side = 0
        self._foot = None

    def _go_to(self, p, tx: float, ty: float, state: str) -> str:
        """Walk to a point: turn (with hysteresis) when its bearing is off, fast when far and on
        course, back when close and behind."""
        S, P = self.skills, self.p
        # a waypoint beyond the goal line (going round a ball that lies on it) would walk the
        # robot into the goal's posts and net: keep every target line_margin inside the field
        m = P["line_margin"]
        if m > 0.0 and abs(ty) < GOAL_ZONE_Y:       # in front of, in or beside the goal
            tx = min(tx, FIELD_LENGTH / 2 - m)
        fx, fy = self._rel(p, tx, ty)
        d = math.hypot(fx, fy)
        bearing = math.degrees(math.atan2(fy, fx)) if d > 1e-9 else 0.0
        if "walk_back" in S and d < P["back_dist"] and abs(bearing) > P["back_bearing_deg"]:
            self._turn_dir = 0
            if "walk_back_fast" in S and d > P["back_fast_dist"]:
                return self._say(state, S["walk_back_fast"])
            return self._say(state, S["walk_back"])
        if self._turn_dir and self._turn_dir * bearing <= P["turn_off_deg"]:
            self._turn_dir = 0          # within turn_off of the target, or past it: the turn's
                                        # coast into the Stand after it does the rest
        elif not self._turn_dir and abs(bearing) > P["turn_on_deg"]:
            self._turn_dir = 1 if bearing > 0 else -1
        if self._turn_dir:
            return self._say(state, S["turn_left" if self._turn_dir > 0 else "turn_right"])
        if "walk_front_fast" in S and d > P["fast_dist"] and abs(bearing) <= P["fast_heading_deg"]:
            return self._say(state, S["walk_front_fast"])
        return self._say(state, self._curve(bearing, P["curve_deg"]))

    def _curve(self, off: float, limit: float) -> str:
        """The forward walk for a target off by `off` degrees (+ left): a curve towards it when
        the agent has both curving walks and `off` is beyond `limit` (> 0), else straight."""
        S = self.skills
        if limit > 0.0 and abs(off) > limit and "walk_curve_left" in S and "walk_curve_right" in S:
            return S["walk_curve_left" if off > 0 else "walk_curve_right"]
        return S["walk_front"]

    def _sidle(self, walk: str, side: float, limit: float) -> str:
        """A sidle towards `side` (m, + left) when the agent has both sidling walks and |side| is
        beyond `limit` (> 0): the target's offset comes first, its heading after; else `walk`."""
        S = self.skills
        if limit > 0.0 and abs(side) > limit and "walk_sidle_left" in S and "walk_sidle_right" in S:
            return S["walk_sidle_left" if side > 0 else "walk_sidle_right"]
        return walk

    def _approach(self, p, b, u, n, s, lat) -> str:
        """getRoughlyBehindBall: the point behind the ball, around the ball when not behind it."""
        P = self.p
        bx, by = b
        (ux, uy), (nx, ny) = u, n
        if s > -0.5 * P["behind_dist"] and abs(lat) < P["clear_dist"] + (0.1 if self._side else 0.0):
            if not self._side:
                self._side = 1 if lat >= 0 else -1
            k, back = self._side * P["clear_dist"], 0.7 * P["behind_dist"]
            return self._go_to(p, bx + k * nx - back * ux, by + k * ny - back * uy, "approach")
        self._side = 0
        return self._go_to(p, bx - P["behind_dist"] * ux, by - P["behind_dist"] * uy, "approach")

    def _position(self, view, p, b, u, lat) -> str:
        S, P = self.skills, self.p
        bx, by = b
        ux, uy = u
        e_u = _wrap(math.degrees(math.atan2(uy, ux)) - p.yaw_deg)    # heading off the kick direction
        fbx, fby = self._rel(p, bx, by)                               # the ball in the robot's frame
        line = math.degrees(math.atan2(by - p.y, bx - p.x)) - math.degrees(math.atan2(uy, ux))

        # chooseKickDirectionAndType: dribble when lined up, else a kick with the nearer foot
        dl, dh = P["dribble_lateral"], P["dribble_heading_deg"]
        k = 1.5 if self._dribble else 1.0
        self._dribble = (dl > 0 and 0.0 < fbx <= P["dribble_dist"] * k and abs(fby) <= dl * k
                         and abs(e_u) <= dh * k and abs(_wrap(line)) <= dh * k)
        if self._dribble:
            self._kick = False
            self._align_dir = 0
            walk = self._curve(e_u, P["dribble_curve_deg"])
            side = self._sidle(walk, fby, P["dribble_sidle_m"])
            if side != walk:            # the ball off the centre line: sidle to it, the fast walk or not
                return self._say("dribble", side)
            far = math.hypot(AIM[0] - bx, AIM[1] - by) > P["dribble_fast_dist"]    # the ball from the goal
            if "walk_front_fast" in S and P["dribble_fast_dist"] > 0.0 and far and abs(e_u) <= P["fast_heading_deg"]:
                return self._say("dribble", S["walk_front_fast"])
            return self._say("dribble", walk)
        c = P["foot_bias_m"]                                 # the line's side, shifted by the bias
        if self._foot is None or (self._foot == "left" and lat > c + 0.05) or (self._foot == "right" and lat < c - 0.05):
            self._foot = "right" if lat > c else "left"      # robot left of the line: the ball to its right
        fy = P["kick_ball_y"] if self._foot == "left" else -P["kick_ball_y"]
        # the kick sends the ball kick_angle_deg to the kicking foot's side of the heading: stand
        # turned that much the other way, so the ball leaves along the kick direction u
        a = math.radians(-P["kick_angle_deg"] if self._foot == "left" else P["kick_angle_deg"])
        hx, hy = ux * math.cos(a) - uy * math.sin(a), ux * math.sin(a) + uy * math.cos(a)
        mx, my = -hy, hx                                     # the stance's left normal
        e_u = _wrap(math.degrees(math.atan2(hy, hx)) - p.yaw_deg)    # heading off the kicking stance
        kx_w = bx - P["kick_ball_x"] * hx - fy * mx          # computeThresholdsForPositioning:
        ky_w = by - P["kick_ball_x"] * hy - fy * my          # the kicking position (robot's centre)
        kx, ky = self._rel(p, kx_w, ky_w)
        dk = math.hypot(kx, ky)
        lateral = fby - fy                                   # the kicking foot beside the ball

        kick = S["kick_left"] if self._foot == "left" else S["kick_right"]
        if self._kick:                                       # chosen: hold it through Stand
            if (dk <= 1.5 * P["pos_dist"]
                    and abs(e_u) <= P["align_deg"] + P["align_hyst_deg"] and abs(lateral) <= 1.5 * P["lateral_m"]):
                return self._say("kick", kick)
            self._kick = False

        bearing = math.degrees(math.atan2(ky, kx)) if dk > 1e-9 else 0.0
        if dk > P["pos_dist"]:
            if kx > 0 and abs(bearing) <= P["pos_cone_deg"]:
                self._align_dir = 0
                return self._say("position", self._sidle(self._curve(e_u, P["pos_curve_deg"]), ky, P["pos_sidle_m"]))
            if ("walk_back" in S and kx < 0 and abs(bearing) >= 180.0 - P["pos_cone_deg"]
                    and fbx <= P["close_ball_x"]):
                self._align_dir = 0
                return self._say("position", S["walk_back"])
        if self._align_dir and self._align_dir * e_u <= P["align_deg"] - P["align_hyst_deg"]:
            self._align_dir = 0         # within the lead of the kick direction, or past it
        elif not self._align_dir and abs(e_u) > P["align_deg"]:
            self._align_dir = 1 if e_u > 0 else -1
        if self._align_dir:
            return self._say("turn", S["turn_left" if self._align_dir > 0 else "turn_right"])
        if abs(lateral) > P["lateral_m"]:
            return self._say("align", S["side_left" if lateral > 0 else "side_right"])
        if dk > P["pos_dist"]:
            if kx > 0:
                return self._say("position", S["walk_front"])
            if fbx > P["close_ball_x"]:     # too close for the kick, lined up: walk into the ball
                return self._say("dribble", S["walk_front"])
            return self._say("position", S["walk_back"]) if "walk_back" in S else \
                self._go_to(p, bx - (P["behind_dist"] + 0.2) * ux, by - (P["behind_dist"] + 0.2) * uy, "position")
        self._kick = True
        return self._say("kick", kick)


__all__ = ["DriveBallToGoal", "SPACE", "MEANING", "ROLES", "REQUIRED_ROLES", "OPTIONAL_ROLES", "STATES", "GOAL", "AIM"]
