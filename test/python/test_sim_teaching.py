"""Kinesthetic teaching: a relaxed arm follows the pushed gripper within its limits."""
import numpy as np
import pytest

from iropro.kinematics import quat_angle
from iropro.sim.simulator import DOWN
from iropro.sim.trajectory import GoalRejected
from iropro.sim.teaching import TEACH_SPEED_FRACTION

from sim_helpers import TABLE, make_sim, move


@pytest.fixture(scope="module")
def sim():
    s = make_sim()
    yield s
    s.close()


@pytest.fixture
def fresh(sim):
    sim.reset_robot()
    return sim


def test_relaxed_arm_follows_the_hand_within_its_limits(fresh):
    fresh.set_relaxed("left", True)
    start = fresh.arm_joints("left")
    target = fresh.tool_pose("left")[0] + np.array([0.05, -0.25, -0.15])
    ok, why = fresh.teach_target("left", target, DOWN)
    assert ok, why
    lower, upper, vmax, _ = fresh.robot.limits["left"]
    prev = start
    for _ in range(int(3.0 / fresh.dt)):
        fresh.step()
        q = fresh.arm_joints("left")
        assert np.all(q >= lower - 1e-3) and np.all(q <= upper + 1e-3)
        assert np.all(np.abs(q - prev) / fresh.dt <= vmax * TEACH_SPEED_FRACTION * 1.1 + 0.05)
        prev = q
    p, quat = fresh.tool_pose("left")
    assert np.linalg.norm(p - target) < 0.005 and quat_angle(quat, DOWN) < 0.03


def test_a_held_arm_ignores_the_hand(fresh):
    before = fresh.tool_pose("left")[0]
    ok, why = fresh.teach_target("left", before + (0.1, 0, 0), DOWN)
    assert not ok and "not relaxed" in why
    fresh.advance(1.0)
    assert np.linalg.norm(fresh.tool_pose("left")[0] - before) < 0.002


def test_an_unreachable_push_is_refused_and_the_arm_stays(fresh):
    fresh.set_relaxed("right", True)
    before = fresh.tool_pose("right")[0]
    ok, why = fresh.teach_target("right", (2.0, -1.5, 0.5), DOWN)
    assert not ok and "unreachable" in why
    fresh.advance(1.0)
    assert np.linalg.norm(fresh.tool_pose("right")[0] - before) < 0.002


def test_relaxing_stops_a_trajectory_and_a_relaxed_arm_takes_none(fresh):
    fresh.follow("left", fresh.goal_to_pose("left", (0.75, 0.3, TABLE + 0.1), speed_fraction=0.3))
    fresh.advance(0.3)
    fresh.set_relaxed("left", True)
    assert not fresh.followers["left"].active
    here = fresh.arm_joints("left")
    fresh.advance(1.0)
    assert np.allclose(fresh.arm_joints("left"), here, atol=2e-3)
    with pytest.raises(GoalRejected, match="relaxed"):
        fresh.follow("left", fresh.goal_to_pose("left", (0.75, 0.3, TABLE + 0.1)))
    fresh.set_relaxed("left", False)
    assert move(fresh, "left", (0.75, 0.3, TABLE + 0.1)) == "succeeded"
