"""Get-ups per side (issue 9: "from the front, the back and either side"): the fall test's
sideways falls split by the side they lean to (Fall.side, summary's by_side), and clean starts
lying on the left and on the right side (falls.lie_on_side / side_start), with the get-up the
fall detector and A0's ON FALL rules choose."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)
from skilldsl.tasks import falls as F

HELD_OUT = range(100, 130)


def _fall(seed, bearing, direction="back", case="Stand"):
    return F.Fall(seed=seed, case=case, skill="Stand", direction=direction, t=1.0, natural=False, pushes=1,
                  bearing_deg=bearing, k=50, command=np.zeros(1), desired=np.zeros(1), snapshot=None)


def _result(fall, up, getup="GetUp_Back"):
    return F.GetUpResult(fall, getup, up, 1 if up else 2, 5.0 if up else None, up, None if up else "back",
                         0.0, 0.0)


def test_side_of_a_fall_is_the_sign_of_its_bearing_when_sideways():
    assert _fall(0, 90.0).side == "left" and _fall(0, 134.0).side == "left" and _fall(0, 46.0).side == "left"
    assert _fall(0, -90.0).side == "right" and _fall(0, -50.0).side == "right" and _fall(0, -120.0).side == "right"
    for b in (0.0, 45.0, -45.0, 135.0, -135.0, 180.0, 10.0):
        assert _fall(0, b).side is None and not _fall(0, b).sideways


def test_summary_splits_sideways_falls_by_side():
    rs = [_result(_fall(1, 80.0), True), _result(_fall(2, 100.0, "front"), False, "GetUp_Front"),
          _result(_fall(3, 95.0, "front"), True, "GetUp_Front"),
          _result(_fall(4, -70.0), True), _result(_fall(5, -110.0), False),
          _result(_fall(6, 10.0), False), _result(_fall(7, 170.0), True)]       # neither side
    s = F.summary(rs)
    left, right = s["by_side"]["left (sideways)"], s["by_side"]["right (sideways)"]
    assert (left["falls"], left["up_one_try"], left["failed_seeds"]) == (3, 2, [2])
    assert left["by_getup"] == {"GetUp_Front": [1, 2], "GetUp_Back": [1, 1]}
    assert (right["falls"], right["up_one_try"], right["failed_seeds"]) == (2, 1, [5])
    assert right["by_getup"] == {"GetUp_Back": [1, 2]}
    assert left["failed"] == [[2, "Stand"]]
    assert left["rate"] == round(2 / 3, 3) and right["stays_up"] == 1
    # the sides together are the sideways falls of both directions
    assert left["falls"] + right["falls"] == sum(s["by_direction"][d + " (sideways)"]["falls"] for d in ("front", "back"))
    clean = F.side_summary([_result(_fall(9, 90.0, case="lying left"), True),
                            _result(_fall(8, -90.0, "front", case="lying right"), False, "GetUp_Front")])
    assert clean["left"]["up_one_try"] == 1 and clean["right"]["failed_seeds"] == [8]
    assert "failed" not in clean["right"]                        # a clean start's case says only its side
    assert F._getups(left) == "; GetUp_Front 1/2, GetUp_Back 1/1; not up in one try: seeds 2 (Stand)"
    assert F._getups(clean["right"]) == "; GetUp_Front 0/1; not up in one try: seeds 8"


@pytest.mark.parametrize("side, sign", [("left", 1.0), ("right", -1.0)])
def test_lying_on_a_side_start(world, skills, side, sign):
    F.lie_on_side(world, 3, side)
    R = world.data.xmat[world.torso_id].reshape(3, 3)
    yaw = math.atan2(R[1, 0], R[0, 0])
    up = R[:, 2]
    left = -math.sin(yaw) * up[0] + math.cos(yaw) * up[1]
    assert left == pytest.approx(sign, abs=1e-6)                   # the torso's up axis points to that side
    assert abs(R[2, 0]) < 1e-6                                     # nose neither down nor up
    assert world.data.qvel[:6] == pytest.approx(np.zeros(6))
    assert world._lowest_point() == pytest.approx(0.001, abs=1e-6)  # resting on the ground
    f = F.side_start(world, skills, 3, side)
    assert f.k == 1 and f.side == side and f.case == "lying " + side and f.direction in ("front", "back")
    assert f.bearing_deg == pytest.approx(90.0 * sign, abs=1.0)
    with pytest.raises(ValueError):
        F.lie_on_side(world, 3, "up")


def test_side_start_picks_the_machines_getup(world):
    """A0's skill machine started lying on a side switches, on the first cycle, to the get-up
    side_start's fall names: lying squarely on a side, the detector says so and A0's ON FALL
    LEFT/RIGHT rule (GetUp_Back) applies, whatever front/back it also says (after GetUp_Settle,
    A0's ON FALL FIRST rule, when the robot still lies on that side)."""
    from skilldsl.graph.load import load_agent_text
    from skilldsl.runtime.machine import SkillMachine
    ag = load_agent_text(Path("library/agents/A0.agent").read_text(), "library/agents/A0.agent",
                         base_dir="library/agents")
    for seed, side in ((100, "left"), (100, "right"), (103, "left")):
        F.lie_on_side(world, seed, side)
        m = SkillMachine(ag, world, seed=seed)
        tr = m.run(lambda v: "Stand", until_s=2.0)
        f = F.side_start(world, m.skills, seed, side)
        assert f.lies_on == side and ag.getup_for(f.direction, side=f.lies_on) == "GetUp_Back"
        assert tr.transitions[0] == (pytest.approx(f.t), "Stand", F.FIRST, "fall")      # ON FALL FIRST
        assert tr.transitions[1][1:] == (F.FIRST, "GetUp_Back", "fall, at rest")       # still on that side


@pytest.mark.slow
def test_each_side_gets_up_from_clean_starts(world, skills):
    """What holds from a clean side start (seeds 100-129): GetUp_Back gets the robot up in one
    try from either side, and with the machine's retries every start gets up. (GetUp_Front does
    not: it ends on the back, then GetUp_Back's retry gets it up.)"""
    starts = F.side_starts(world, skills, HELD_OUT)
    s = F.side_summary(F.measure(world, skills, (), falls=starts))
    back = F.side_summary([F.get_up(world, skills, dataclasses.replace(f, direction="back"), retries=False,
                                     first=None) for f in starts])       # GetUp_Back at once
    for side in F.SIDES:
        assert s[side]["falls"] == 30
        assert s[side]["up_within_retries"] >= 29, (side, s[side])
        assert back[side]["up_one_try"] >= 29 and back[side]["stays_up"] >= 29, (side, back[side])


@pytest.mark.slow
def test_each_side_gets_up_in_29_of_30_clean_tries_in_one_try(world, skills):
    s = F.side_summary(F.measure(world, skills, (), falls=F.side_starts(world, skills, HELD_OUT), retries=False))
    for side in F.SIDES:
        assert s[side]["up_one_try"] >= 29, (side, s[side])
