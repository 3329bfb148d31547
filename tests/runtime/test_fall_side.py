"""Lying squarely on a side: the detector says which side, and the agent's ON FALL LEFT/RIGHT rule
(when it has one) picks the get-up before the front/back one."""

import math
from pathlib import Path

import numpy as np
import pytest

from skilldsl.graph.load import load_agent_text
from skilldsl.runtime.episode import getup_key
from skilldsl.runtime.falls import SIDE_DEG, FallDetector, side_from_quat


def _about_x(deg):
    a = math.radians(deg) / 2
    return np.array([math.cos(a), math.sin(a), 0.0, 0.0])


@pytest.mark.parametrize("roll, want", [(0, 0), (90, 1), (-90, -1), (90 - SIDE_DEG + 1, 1),
                                        (90 - SIDE_DEG - 1, 0), (180, 0), (60, 0)])
def test_side_from_quat(roll, want):
    # a positive rotation about the body's forward axis turns its left axis up: lying on the right
    assert int(side_from_quat(_about_x(roll))) == want


def test_scan_reports_the_side_while_lying_and_forgets_it_once_up():
    d = FallDetector(standing_z=0.35)
    n = 6
    z = np.array([0.35, 0.1, 0.1, 0.1, 0.35, 0.35])
    zero = np.zeros(n)
    pitch = np.array([0, 1.4, 1.4, 1.4, 0, 0])
    side = np.array([0, 0, -1, -1, 0, 0])
    first, lying = d.scan(np.arange(n) * 0.02, z[:4], pitch[:4], zero[:4], np.ones(4, bool), side=side[:4])
    assert first == 1 and d.lying and d.side == "left" and d.direction == "front"
    d.scan(np.arange(4, 6) * 0.02, z[4:], pitch[4:], zero[4:], np.zeros(2, bool), side=side[4:])
    assert not d.lying and d.side is None and d.direction is None


def test_update_reports_the_side_too():
    d = FallDetector(standing_z=0.35)
    assert d.update(0.0, 0.1, 0.0, 1.5, nose_down=False, side=1)[0]
    assert d.side == "right" and d.direction == "back"
    d.update(0.02, 0.1, 0.0, 1.0, nose_down=False, side=0)
    assert d.side is None and d.lying


def test_a_side_rule_wins_only_where_the_agent_has_one():
    path = Path("library/agents/A0.agent")
    text = path.read_text()
    assert "ON FALL LEFT -> GetUp_Back" in text and "ON FALL RIGHT -> GetUp_Back" in text
    sided = load_agent_text(text, str(path), base_dir=str(path.parent))
    plain = load_agent_text("\n".join(ln for ln in text.splitlines() if not ln.startswith(("ON FALL LEFT", "ON FALL RIGHT"))),
                            str(path), base_dir=str(path.parent))
    left_only = load_agent_text("\n".join(ln for ln in text.splitlines() if not ln.startswith("ON FALL RIGHT")),
                                str(path), base_dir=str(path.parent))
    assert plain.getup_for("front", side="left") == "GetUp_Front"      # no LEFT rule: front/back decides
    assert sided.getup_for("front", side="left") == sided.getup_for("front", side="right") == "GetUp_Back"
    assert left_only.getup_for("front", side="right") == "GetUp_Front"
    assert sided.getup_for("front") == "GetUp_Front" and sided.getup_for("back", side=None) == "GetUp_Back"


def test_getup_key():
    class F:
        side, direction = None, "back"
    assert getup_key(F) == "back"
    F.side = "left"
    assert getup_key(F) == "left"
    F.side = F.direction = None
    assert getup_key(F) == "front"
