"""The trajectory follower on its own: refusals that name the joint, limits, timing, cancel."""
import numpy as np
import pytest

from iropro.sim import trajectory as tr

NAMES = [f"left_{s}" for s in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
LOWER = np.array([-1.70168, -2.147, -3.05418, -0.05, -3.059, -1.5708, -3.059])
UPPER = np.array([1.70168, 1.047, 3.05418, 2.618, 3.059, 2.094, 3.059])
VMAX = np.array([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])
HOME = np.array([0.0, -0.5, 0.0, 1.0, 0.0, 1.0, 0.0])


def follower():
    return tr.TrajectoryFollower(NAMES, LOWER, UPPER, VMAX)


def goal(points, names=NAMES, **kw):
    return tr.Goal(list(names), [tr.TrajectoryPoint(t, np.array(q, float),
                                                    None if v is None else np.array(v, float))
                                 for t, q, v in points], **kw)


def refused(g, current=HOME, now=0.0):
    with pytest.raises(tr.GoalRejected) as e:
        follower().check(g, current, now)
    return e.value


def test_a_point_past_a_position_limit_is_refused_naming_the_joint():
    q = HOME.copy()
    q[3] = 2.7                            # e1 upper limit 2.618
    e = refused(goal([(2.0, HOME, None), (4.0, q, None)]))
    assert e.code == tr.INVALID_GOAL and "left_e1" in str(e) and "point 1" in str(e)


def test_a_given_velocity_past_the_limit_is_refused():
    v = np.zeros(7)
    v[5] = 4.5                            # w1 limit 4.0
    e = refused(goal([(2.0, HOME + 0.1, v)]))
    assert e.code == tr.INVALID_GOAL and "left_w1" in str(e) and "velocity" in str(e)


def test_an_implied_velocity_past_the_limit_is_refused():
    q = HOME.copy()
    q[0] += 0.5                           # 0.5 rad in 0.2 s = 2.5 rad/s > 1.5
    e = refused(goal([(0.2, q, None)]))
    assert "left_s0" in str(e) and "velocity limit" in str(e)


def test_a_jump_at_time_zero_is_refused_but_restating_the_start_is_not():
    q = HOME.copy()
    q[1] += 0.3
    assert "instant jump" in str(refused(goal([(0.0, q, None), (1.0, q, None)])))
    follower().check(goal([(0.0, HOME, None), (1.0, q, None)]), HOME, 0.0)


def test_unknown_and_repeated_joints_are_invalid_joints():
    e = refused(goal([(1.0, [0.0], None)], names=["right_s0"]))
    assert e.code == tr.INVALID_JOINTS and "right_s0" in str(e)
    e = refused(goal([(1.0, [0.0, 0.0], None)], names=["left_s0", "left_s0"]))
    assert e.code == tr.INVALID_JOINTS


def test_malformed_goals():
    assert "no points" in str(refused(goal([])))
    assert "later than" in str(refused(goal([(1.0, HOME, None), (1.0, HOME, None)])))
    assert "positions" in str(refused(goal([(1.0, HOME[:3], None)])))
    e = refused(goal([(1.0, HOME, None)], start_time=1.0), now=5.0)
    assert e.code == tr.OLD_HEADER_TIMESTAMP


def run(f, actual, dt=1.0 / 240, until=20.0, track=True):
    """Drive the follower with a perfect servo; returns the setpoints seen."""
    now, seen = 0.0, []
    while f.active and now < until:
        now += dt
        q, v = f.step(now, dt, actual)
        seen.append(q.copy())
        if track:
            actual = q.copy()
    return actual, np.array(seen)


def test_follows_a_subset_of_joints_to_the_goal_without_exceeding_the_limits():
    f = follower()
    g = goal([(1.0, [0.3], None), (2.0, [0.6], None)], names=["left_s0"])
    f.start(g, HOME, 0.0)
    final, seen = run(f, HOME)
    assert f.state == f.SUCCEEDED
    assert final[0] == pytest.approx(0.6) and np.allclose(final[1:], HOME[1:])
    speed = np.abs(np.diff(seen, axis=0)).max(axis=0) * 240
    assert np.all(speed <= VMAX + 1e-9)


def test_cubic_segments_pass_through_the_points():
    f = follower()
    q1, q2 = HOME + 0.2, HOME + 0.4
    f.start(goal([(1.0, q1, np.full(7, 0.2)), (2.0, q2, np.zeros(7))]), HOME, 0.0)
    f._t0_q = HOME.copy()
    q, dq = f._desired_at(1.0)
    assert np.allclose(q, q1) and np.allclose(dq, 0.2)


def test_cancel_holds_where_the_arm_is():
    f = follower()
    f.start(goal([(4.0, HOME + 0.5, None)]), HOME, 0.0)
    actual = HOME.copy()
    for k in range(120):                              # half a second
        q, _ = f.step((k + 1) / 240, 1 / 240, actual)
        actual = q.copy()
    f.cancel(actual)
    assert f.state == f.CANCELLED
    q, v = f.step(1.0, 1 / 240, actual)
    assert np.allclose(q, actual) and np.allclose(v, 0.0)
    assert not np.allclose(actual, HOME + 0.5)


def test_path_tolerance_aborts_when_the_arm_lags():
    f = follower()
    f.start(goal([(1.0, HOME + 0.3, None)], path_tolerance={"left_s0": 0.05}), HOME, 0.0)
    _, _ = run(f, HOME, track=False)                  # the "arm" never moves
    assert f.state == f.ABORTED and f.error_code == tr.PATH_TOLERANCE_VIOLATED
    assert "left_s0" in f.message


def test_goal_tolerance_aborts_when_the_arm_never_arrives():
    f = follower()
    f.start(goal([(0.5, HOME + 0.2, None)]), HOME, 0.0)
    run(f, HOME, track=False, until=5.0)
    assert f.state == f.ABORTED and f.error_code == tr.GOAL_TOLERANCE_VIOLATED
