"""The execution paths agree exactly: per-cycle stepping, open-loop segments rolled out in C,
and batches of seeds in one rollout call give the same RunResult, bit for bit, including runs
that fall and get up, skills with gain scales, kicks and starts lying down."""

import numpy as np
import pytest

from skilldsl.robot import load_robot
from skilldsl.runtime import Servo, run_many, run_plan
from skilldsl.runtime.build import skill_from_frames
from skilldsl.runtime.player import KeyframePlayer


def _same(a, b):
    ja, jb = a.to_json(), b.to_json()
    ja.pop("wall_seconds"), jb.pop("wall_seconds")
    assert ja == jb


def _topple(robot):
    """A walk-like skill that throws the robot forward: it falls within a second or two."""
    return skill_from_frames(robot, "Topple", [
        {"set": {"llj3": 60, "rlj3": 60, "llj5": -40, "rlj5": -40, "laj1": 60, "raj1": 60}, "wait": 0.3},
        {"set": {"llj3": 20, "rlj3": 20}, "wait": 0.3}], loop=True)


@pytest.mark.parametrize("plan,kw", [
    ([("Stand", 0.5), ("WalkFront_S", 3.0)], {}),
    ([("Stand", 1.0), ("Kick_L", 4.0)], {"ball": (0.18, 0.055), "recover": False}),
    ([("GetUp_Back", 0.0), ("Stand", 1.0)], {"start": "back", "recover": False}),
])
def test_segments_equal_per_cycle(world, skills, plan, kw):
    for seed in (0, 1):
        _same(run_plan(world, skills, plan, seed, segments=False, **kw), run_plan(world, skills, plan, seed, **kw))


def test_a_fall_and_its_get_up_are_the_same_on_every_path(world, skills):
    sk = dict(skills, Topple=_topple(world.robot))
    plan = [("Stand", 0.5), ("Topple", 6.0)]
    a = run_plan(world, sk, plan, 3, segments=False)
    b = run_plan(world, sk, plan, 3)
    assert a.falls, "the test skill must make the robot fall"
    _same(a, b)
    _same(b, run_many(world, sk, plan, [3, 4])[0])
    no = run_plan(world, sk, plan, 3, recover=False)
    assert no.stopped_early and no.falls == a.falls[:1] and no.sim_seconds < a.sim_seconds


def test_gain_scales_run_per_cycle_and_agree(world, skills):
    sk = skill_from_frames(world.robot, "Soft", [{"set": {"llj3": 30}, "scale": {"llj3": 0.5}, "wait": 0.2},
                                                 {"set": {"llj3": 20}, "wait": 0.2}], loop=True)
    s = dict(skills, Soft=sk)
    plan = [("Stand", 0.3), ("Soft", 1.0)]
    _same(run_plan(world, s, plan, 2, segments=False), run_plan(world, s, plan, 2))


def test_run_many_equals_run_plan_per_seed(world, skills):
    plan = [("Stand", 0.5), ("Turn_L", 2.0), ("WalkBack_S", 2.0)]
    many = run_many(world, skills, plan, [5, 6, 7])
    for seed, m in zip((5, 6, 7), many):
        _same(m, run_plan(world, skills, plan, seed))
    assert len({round(m.turn_deg, 9) for m in many}) == 3          # the seeds' noise differs


def test_every_run_has_a_hard_time_limit(world, skills):
    long = skill_from_frames(world.robot, "Long", [{"set": {"llj3": 25}, "wait": 500.0}])
    r = run_plan(world, dict(skills, Long=long), [("Long", 1.0)], 0, limit_s=2.0)
    assert r.time_limited and r.stopped_early and r.sim_seconds == pytest.approx(2.0)
    r = run_plan(world, dict(skills, Long=long), [("Long", 1.0)], 0)     # default: plan + 60 s
    assert r.time_limited and r.sim_seconds == pytest.approx(61.0)


def test_player_segment_equals_step_by_step(skills):
    robot = load_robot("nao", 0)
    start = np.array(list(robot.default_pose().values())) + 3.0
    for name, sk in skills.items():
        a, b = KeyframePlayer(robot.joint_names), KeyframePlayer(robot.joint_names)
        a.start(sk, start), b.start(sk, start)
        steps = [a.step() for _ in range(120)]
        parts = [b.segment(n) for n in (1, 13, 50, 56)]
        assert np.array_equal(np.array([s[0] for s in steps]), np.concatenate([p[0] for p in parts])), name
        assert np.array_equal(np.array([s[1] for s in steps]), np.concatenate([p[1] for p in parts])), name


def test_servo_rate_limit_and_clamp_batch_equals_single():
    robot = load_robot("nao", 0)
    sv = Servo(robot, noise_deg=0.5)
    rng = np.random.default_rng(0)
    desired = rng.uniform(-200, 200, (2, 30, len(robot.joints)))
    prev = np.zeros((2, len(robot.joints)))
    noise = np.array([sv.noise(s).block(0, 30) for s in (1, 2)])
    batch = sv.commands(desired, prev, noise)
    for b in range(2):
        assert np.array_equal(batch[b], sv.commands(desired[b], prev[b], noise[b]))
    step = np.abs(np.diff(np.concatenate([prev[:, None], batch], axis=1), axis=1))
    assert np.all(step <= sv.max_step + 1e-12) and np.all(batch >= sv.lo) and np.all(batch <= sv.hi)
    # the noise of cycle k depends only on (seed, k): any split of the run sees the same draws
    n = sv.noise(9)
    assert np.array_equal(np.concatenate([n.block(0, 300), n.block(300, 17)]), sv.noise(9).block(0, 317))


def test_run_many_resumes_seeds_that_fall_exactly_where_run_plan_is(world, skills):
    """run_many continues a fallen seed from its fall (no second run from the start): every
    seed's result equals run_plan's, whatever entry it fell in."""
    sk = dict(skills, Topple=_topple(world.robot))
    for plan in ([("Stand", 0.5), ("Topple", 4.0), ("WalkFront_S", 2.0)],
                 [("Stand", 0.3), ("WalkFront_S", 1.0), ("Topple", 3.0)]):
        many = run_many(world, sk, plan, [0, 1, 2, 3], measure_from=1)
        assert sum(bool(m.falls) for m in many) >= 2
        for seed, m in zip((0, 1, 2, 3), many):
            _same(m, run_plan(world, sk, plan, seed, measure_from=1))


def test_a_fall_on_the_last_cycle_of_a_chunk_stops_there(world, skills, monkeypatch):
    """The chunked rollout stops at a fall that lands exactly on a chunk's last cycle, as the
    per-cycle path does (it used to play on into the next chunk)."""
    import skilldsl.runtime.episode as E
    sk = dict(skills, Topple=_topple(world.robot))
    plan = [("Stand", 0.5), ("Topple", 6.0)]
    ref = run_plan(world, sk, plan, 3, segments=False, recover=False)
    fall_cycle = round(ref.falls[0] / world.cycle) - 1          # index of the falling cycle
    monkeypatch.setattr(E, "CHUNK", fall_cycle - E.cycles_for(0.5, world.cycle) + 1)
    _same(ref, run_plan(world, sk, plan, 3, recover=False))
    _same(run_plan(world, sk, plan, 3, segments=False), run_plan(world, sk, plan, 3))


def test_chunks_grow_and_a_fall_on_a_grown_chunks_last_cycle_stops_there(world, skills, monkeypatch):
    """Chunks double after each call without a fall, up to CHUNK_MAX: a fall on the last cycle
    of the second (grown) chunk stops there, a walk longer than several capped chunks equals the
    per-cycle path, and the growth takes fewer rollout calls than fixed chunks."""
    import skilldsl.runtime.episode as E
    sk = dict(skills, Topple=_topple(world.robot))
    plan = [("Stand", 0.5), ("Topple", 6.0)]
    ref = run_plan(world, sk, plan, 3, segments=False, recover=False)
    n = round(ref.falls[0] / world.cycle) - E.cycles_for(0.5, world.cycle)   # cycles up to the fall
    first = -(-n // 3)
    monkeypatch.setattr(E, "CHUNK", first)
    monkeypatch.setattr(E, "CHUNK_MAX", n - first)          # the second chunk ends on the fall
    assert first < n - first <= 2 * first
    _same(ref, run_plan(world, sk, plan, 3, recover=False))
    _same(run_plan(world, sk, plan, 3, segments=False), run_plan(world, sk, plan, 3))

    calls = []
    orig = world.rollout
    monkeypatch.setattr(world, "rollout", lambda *a, **k: calls.append(a[0].shape[1]) or orig(*a, **k))
    monkeypatch.setattr(E, "CHUNK", 10)
    monkeypatch.setattr(E, "CHUNK_MAX", 40)
    walk = [("Stand", 0.2), ("WalkFront_S", 4.0)]          # 200 cycles of walk: 10, 20, 40, 40, ...
    got = run_plan(world, skills, walk, 1)
    assert [c for c in calls if c > 10][:3] == [20, 40, 40]
    _same(run_plan(world, skills, walk, 1, segments=False), got)


def test_measure_to_ends_the_measured_stretch_at_an_entry_on_every_path(world, skills):
    """measure_to: statistics from the start of entry measure_from to the end of entry
    measure_to; run_many equals run_plan per seed, falls included (they count over the run)."""
    sk = dict(skills, Topple=_topple(world.robot))
    plan = [("Stand", 0.5), ("Turn_L", 2.0), ("Stand", 1.0), ("Topple", 2.0)]
    whole = run_plan(world, sk, plan, 0, measure_from=1)
    turn = run_plan(world, sk, plan, 0, measure_from=1, measure_to=1)
    assert turn.measured_seconds == pytest.approx(2.0) and whole.measured_seconds > 2.5
    assert turn.falls == whole.falls and whole.falls           # the topple falls after the turn
    many = run_many(world, sk, plan, [0, 1, 2], measure_from=1, measure_to=1)
    for seed, m in zip((0, 1, 2), many):
        _same(m, run_plan(world, sk, plan, seed, measure_from=1, measure_to=1))
    with pytest.raises(Exception, match="measure_to"):
        run_plan(world, sk, plan, 0, measure_from=2, measure_to=1)
