"""The MuJoCo model, generated from a robot profile (library/robots/<name>.toml) by a jinja2
template: our own MJCF, nobody else's model file.

Frames: x forward, y left, z up. Each body part of the profile becomes a MuJoCo body whose frame
is the part's centre (`pos` relative to the parent part's centre), with one geom of the
published shape and mass (inertia from the shape) and the part's hinge at `anchor`.

Collision: robot geoms collide with the world (floor, goals) and the ball, never with each other
(the server has no self-collision); the server's small connector spheres carry mass only.
    robot: contype 2, conaffinity 1   world: contype 1, conaffinity 2   ball: contype 1, conaffinity 3

Servos: one MuJoCo position actuator per hinge, force = kp (target - q) - kv qdot, clamped to
+-max_torque; joint armature and passive damping from the profile's [control] table. The
executor moves the commanded target at most max_speed per control cycle (the league's speed cap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jinja2

from ..robot import RobotProfile

# Physics defaults (docs/simulator.md says how they were chosen).
TIMESTEP = 0.005
FRICTION = (1.0, 0.005, 0.0001)        # sliding, torsional, rolling (robot and floor)
SOLREF = (0.02, 1.0)

# The 2010 field (RoboCup 3D, the paper's era).
FIELD_LENGTH = 18.0
FIELD_WIDTH = 12.0
GOAL_WIDTH = 2.1
GOAL_DEPTH = 0.6
GOAL_HEIGHT = 0.8
POST_RADIUS = 0.05
BALL_RADIUS = 0.042
BALL_MASS = 0.026
BALL_FRICTION = (0.8, 0.005, 0.003)    # rolling 3 mm: a 2 m/s ball rolls about 4-5 m
LINE_WIDTH = 0.05

_TEMPLATE = r"""<mujoco model="{{ robot.name }}_type{{ robot.type }}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{{ timestep }}" integrator="{{ integrator }}" cone="pyramidal">
    <flag warmstart="enable"/>
  </option>
  <size memory="8M"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>
  <default>
    <joint armature="{{ ctl.armature }}" damping="{{ ctl.damping }}"/>
    <geom condim="3" friction="{{ friction|join(' ') }}" solref="{{ solref|join(' ') }}" solimp="0.9 0.95 0.001"/>
    <default class="robot">
      <geom contype="2" conaffinity="1" rgba="0.85 0.85 0.9 1"/>
    </default>
    <default class="connector">
      <geom contype="0" conaffinity="0" rgba="0.3 0.3 0.35 1"/>
    </default>
    <default class="world">
      <geom contype="1" conaffinity="2"/>
    </default>
    <default class="line">
      <geom type="box" contype="0" conaffinity="0" rgba="1 1 1 1"/>
    </default>
  </default>
  <asset>
    <texture name="grass" type="2d" builtin="checker" rgb1="0.20 0.55 0.22" rgb2="0.18 0.50 0.20" width="256" height="256"/>
    <material name="grass" texture="grass" texrepeat="18 12" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.9" rgb2="0.1 0.1 0.2" width="256" height="256"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 8" dir="0 0 -1" directional="true" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" class="world" type="plane" size="{{ floor_half[0] }} {{ floor_half[1] }} 0.1" material="grass"/>
{%- if field %}
{%- for l in lines %}
    <geom name="{{ l.name }}" class="line" pos="{{ l.pos|join(' ') }}" size="{{ l.size|join(' ') }}"{% if l.get("yaw") %} euler="0 0 {{ l.yaw }}"{% endif %}/>
{%- endfor %}
{%- for g in goals %}
    <body name="{{ g.name }}" pos="{{ g.x }} 0 0">
{%- for p in g.parts %}
      <geom name="{{ g.name }}_{{ p.name }}" class="world" type="{{ p.type }}" pos="{{ p.pos|join(' ') }}" size="{{ p.size|join(' ') }}" rgba="{{ p.rgba }}"/>
{%- endfor %}
    </body>
{%- endfor %}
{%- endif %}
{{ robot_xml }}
{%- if ball %}
    <body name="ball" pos="0 0 {{ ball_r }}">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="{{ ball_r }}" mass="{{ ball_m }}" contype="1" conaffinity="3" condim="6" friction="{{ ball_friction|join(' ') }}" rgba="1 0.5 0 1"/>
    </body>
{%- endif %}
  </worldbody>
  <actuator>
{%- for a in actuators %}
    <position name="{{ a.name }}" joint="{{ a.name }}" kp="{{ ctl.kp }}" kv="{{ ctl.kv }}" forcerange="{{ -ctl.max_torque }} {{ ctl.max_torque }}" ctrlrange="{{ a.lo }} {{ a.hi }}"/>
{%- endfor %}
  </actuator>
  <sensor>
{%- for a in actuators %}
    <jointpos name="q_{{ a.name }}" joint="{{ a.name }}"/>
{%- endfor %}
    <gyro name="gyro" site="imu"/>
    <accelerometer name="accel" site="imu"/>
    <framepos name="torso_pos" objtype="site" objname="imu"/>
    <framequat name="torso_quat" objtype="site" objname="imu"/>
{%- for s in touch %}
    <touch name="{{ s }}" site="{{ s }}"/>
{%- endfor %}
{%- for a in actuators %}
    <actuatorfrc name="f_{{ a.name }}" actuator="{{ a.name }}"/>
{%- endfor %}
  </sensor>
</mujoco>
"""


@dataclass(frozen=True)
class ModelInfo:
    """Names and indices the simulator needs, read off the generated model."""
    joints: tuple[str, ...]            # hinge joints, actuator order = profile order
    foot_sensors: tuple[str, ...]      # touch sensor names (lfoot, rfoot, and toes on type 4)


def _f(x: float) -> str:
    return f"{x:.10g}"


def _vec(v) -> str:
    return " ".join(_f(float(a)) for a in v)


def _geom_attrs(part: dict) -> str:
    g = part.get("geom", "sphere")
    if g == "box":
        size = [s / 2 for s in part["size"]]
        shape = f'type="box" size="{_vec(size)}"'
    elif g == "sphere":
        shape = f'type="sphere" size="{_f(part["radius"])}"'
    elif g == "capsule":
        half = part.get("length", 0.0) / 2 - part["radius"]
        shape = f'type="capsule" size="{_f(part["radius"])} {_f(max(half, 1e-4))}"'
    else:
        raise ValueError(f"body part {part['name']}: unknown geom {g!r}")
    cls = "robot" if part.get("collide", True) else "connector"
    return f'name="{part["name"]}" class="{cls}" {shape} mass="{_f(part["mass"])}"'


def _robot_xml(robot: RobotProfile) -> tuple[str, list[str]]:
    parts = {p["name"]: p for p in robot.body}
    children: dict[str | None, list[dict]] = {}
    for p in robot.body:
        children.setdefault(p.get("parent"), []).append(p)
    roots = children.get(None, [])
    if len(roots) != 1:
        raise ValueError(f"robot body needs exactly one root part, found {[r['name'] for r in roots]}")
    joints = {j.name: j for j in robot.joints}
    touch: list[str] = []
    lines: list[str] = []

    def emit(part: dict, depth: int) -> None:
        ind = "    " * depth
        name = part["name"]
        z = robot.standing_torso_z + 0.02 if part.get("parent") is None else None
        pos = f"0 0 {_f(z)}" if z is not None else _vec(part.get("pos", (0, 0, 0)))
        lines.append(f'{ind}<body name="{name}" pos="{pos}" childclass="robot">')
        if part.get("parent") is None:
            lines.append(f'{ind}  <freejoint name="root"/>')
            lines.append(f'{ind}  <site name="imu" pos="0 0 0" size="0.01"/>')
        jn = part.get("joint")
        if jn:
            if jn not in joints:
                raise ValueError(f"body part {name}: joint {jn} is not a joint of this robot type")
            j = joints[jn]
            lines.append(f'{ind}  <joint name="{jn}" type="hinge" pos="{_vec(part.get("anchor", (0, 0, 0)))}" '
                         f'axis="{_vec(j.axis)}" range="{_f(math.radians(j.lo))} {_f(math.radians(j.hi))}"/>')
        lines.append(f'{ind}  <geom {_geom_attrs(part)}/>')
        if part.get("sensor") == "force":
            # the sole: a thin site under the part, touch sums the normal forces inside it
            sx, sy, sz = (s / 2 for s in part["size"])
            lines.append(f'{ind}  <site name="{name}_touch" type="box" pos="0 0 {_f(-sz)}" '
                         f'size="{_f(sx + 0.002)} {_f(sy + 0.002)} {_f(0.006)}" rgba="0 0 0 0"/>')
            touch.append(f"{name}_touch")
        for c in children.get(name, []):
            emit(c, depth + 1)
        lines.append(f"{ind}</body>")

    emit(roots[0], 1)
    used = {p.get("joint") for p in parts.values()}
    missing = [j for j in joints if j not in used]
    if missing:
        raise ValueError(f"joints with no body part: {', '.join(missing)}")
    return "\n".join(lines), touch


def _field_lines() -> list[dict]:
    L, W, w, h = FIELD_LENGTH / 2, FIELD_WIDTH / 2, LINE_WIDTH / 2, 0.0005
    out = [
        {"name": "line_side_l", "pos": (0, W, h), "size": (L, w, h)},
        {"name": "line_side_r", "pos": (0, -W, h), "size": (L, w, h)},
        {"name": "line_goal_o", "pos": (L, 0, h), "size": (w, W, h)},
        {"name": "line_goal_t", "pos": (-L, 0, h), "size": (w, W, h)},
        {"name": "line_centre", "pos": (0, 0, h), "size": (w, W, h)},
    ]
    # the centre circle (radius 1.8 m in 2010), as 24 short segments
    r, n = 1.8, 24
    seg = 2 * r * math.sin(math.pi / n) / 2 + 0.005
    for i in range(n):
        a = 2 * math.pi * (i + 0.5) / n
        out.append({"name": f"line_circle{i}", "pos": (r * math.cos(a), r * math.sin(a), h),
                    "size": (w, seg, h), "yaw": _f(a)})
    for side, x in (("o", L - 0.9), ("t", -L + 0.9)):       # goal boxes 1.8 deep x 3.9 wide
        out.append({"name": f"line_box_{side}", "pos": (x, 0, h), "size": (w, 1.95, h)})
        for s, y in (("l", 1.95), ("r", -1.95)):
            out.append({"name": f"line_box_{side}{s}", "pos": ((x + math.copysign(L, x)) / 2, y, h), "size": (0.45, w, h)})
    for l in out:
        l["pos"] = tuple(_f(v) for v in l["pos"])
        l["size"] = tuple(_f(v) for v in l["size"])
    return out


def _goals() -> list[dict]:
    gw, gd, gh, pr, t = GOAL_WIDTH / 2, GOAL_DEPTH, GOAL_HEIGHT, POST_RADIUS, 0.01
    out = []
    for name, x, s in (("goal_opp", FIELD_LENGTH / 2, 1.0), ("goal_own", -FIELD_LENGTH / 2, -1.0)):
        white, net = "1 1 0.2 1", "0.9 0.9 0.9 0.35"
        parts = [
            {"name": "post_l", "type": "cylinder", "pos": (0, gw + pr, gh / 2), "size": (pr, gh / 2), "rgba": white},
            {"name": "post_r", "type": "cylinder", "pos": (0, -gw - pr, gh / 2), "size": (pr, gh / 2), "rgba": white},
            {"name": "bar", "type": "box", "pos": (0, 0, gh + pr / 2), "size": (pr / 2, gw + 2 * pr, pr / 2), "rgba": white},
            {"name": "net_back", "type": "box", "pos": (s * (gd + t), 0, gh / 2), "size": (t, gw + pr, gh / 2), "rgba": net},
            {"name": "net_l", "type": "box", "pos": (s * gd / 2, gw + pr + t, gh / 2), "size": (gd / 2 + t, t, gh / 2), "rgba": net},
            {"name": "net_r", "type": "box", "pos": (s * gd / 2, -gw - pr - t, gh / 2), "size": (gd / 2 + t, t, gh / 2), "rgba": net},
            {"name": "net_top", "type": "box", "pos": (s * gd / 2, 0, gh + t), "size": (gd / 2 + t, gw + pr, t), "rgba": net},
        ]
        for p in parts:
            p["pos"] = tuple(_f(v) for v in p["pos"])
            p["size"] = tuple(_f(v) for v in p["size"])
        out.append({"name": name, "x": _f(x), "parts": parts})
    return out


def build_mjcf(robot: RobotProfile, *, timestep: float = TIMESTEP, integrator: str = "implicitfast",
               field: bool = True, ball: bool = True) -> str:
    """The MJCF text of one robot type on the 2010 field (with goals, lines and a ball)."""
    robot_xml, touch = _robot_xml(robot)
    actuators = [{"name": j.name, "lo": _f(math.radians(j.lo)), "hi": _f(math.radians(j.hi))} for j in robot.joints]
    half = (FIELD_LENGTH / 2 + 3.0, FIELD_WIDTH / 2 + 3.0)
    env = jinja2.Environment(undefined=jinja2.StrictUndefined, autoescape=False)
    return env.from_string(_TEMPLATE).render(
        robot=robot, ctl=robot.control, timestep=_f(timestep), integrator=integrator,
        friction=[_f(v) for v in FRICTION], solref=[_f(v) for v in SOLREF], floor_half=[_f(v) for v in half],
        field=field, lines=_field_lines(), goals=_goals(), robot_xml=robot_xml, ball=ball,
        ball_r=_f(BALL_RADIUS), ball_m=_f(BALL_MASS), ball_friction=[_f(v) for v in BALL_FRICTION],
        actuators=actuators, touch=touch,
    )


def build_model(robot: RobotProfile, **kw):
    """A compiled mujoco.MjModel (and its ModelInfo) for one robot type."""
    import mujoco
    xml = build_mjcf(robot, **kw)
    model = mujoco.MjModel.from_xml_string(xml)
    touch = tuple(model.sensor(i).name for i in range(model.nsensor)
                  if model.sensor_type[i] == mujoco.mjtSensor.mjSENS_TOUCH)
    return model, ModelInfo(joints=robot.joint_names, foot_sensors=touch)
