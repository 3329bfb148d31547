import math

from skilldsl.runtime.falls import FallDetector, torso_angles
import numpy as np


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_pitch_sign_is_forward_lean():
    _, pitch, roll = torso_angles(rot_y(math.radians(20)))
    assert math.degrees(pitch) == pytest_approx(20)
    assert abs(roll) < 1e-9


def pytest_approx(v):
    import pytest
    return pytest.approx(v, abs=1e-6)


def test_fall_detected_once_with_time_and_direction_then_up_again():
    f = FallDetector(0.385)
    assert f.update(0.1, 0.38, 0.0, 0.0) == (False, False, None)
    fell, lying, d = f.update(0.12, 0.30, math.radians(70), 0.0, nose_down=True)
    assert fell and lying and d == "front"
    assert f.update(0.14, 0.10, math.radians(90), 0.0, nose_down=True)[0] is False
    assert f.times == [0.12]
    assert f.update(3.0, 0.37, 0.0, 0.0) == (False, False, None)
    assert f.update(3.1, 0.1, math.radians(-80), 0.0, nose_down=False)[2] == "back"
    assert f.times == [0.12, 3.1]


def test_low_torso_is_a_fall_even_upright():
    f = FallDetector(0.385)
    assert f.update(0.1, 0.15, 0.0, 0.0)[0]
