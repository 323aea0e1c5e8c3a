"""Arm motion in the physics: never faster than the URDF limits, goals reached, limits kept."""
import numpy as np
import pytest

from iropro.sim.trajectory import Goal, TrajectoryPoint

from sim_helpers import TABLE, make_sim


@pytest.fixture(scope="module")
def sim():
    s = make_sim()
    yield s
    s.close()


def test_a_trajectory_at_full_speed_never_exceeds_the_velocity_limits(sim):
    sim.reset_robot()
    lower, upper, vmax, _ = sim.robot.limits["left"]
    q0 = sim.arm_joints("left")
    q1 = np.clip(q0 + np.array([0.6, 0.4, -0.5, 0.5, 1.0, -0.6, 1.2]), lower, upper)
    duration = float(np.max(np.abs(q1 - q0) / vmax))          # exactly at the limit
    sim.follow("left", Goal(list(sim.robot.arm_joints["left"]), [TrajectoryPoint(duration, q1)]))
    peak = np.zeros(7)
    while sim.followers["left"].active:
        sim.step()
        peak = np.maximum(peak, np.abs(sim.arm_velocities("left")))
    assert sim.followers["left"].state == "succeeded"
    assert np.all(peak <= vmax * 1.02), (peak, vmax)
    assert np.max(peak / vmax) > 0.8                          # and it did go fast
    assert np.max(np.abs(sim.arm_joints("left") - q1)) < 0.02


def test_joint_states_list_both_arms_head_and_fingers(sim):
    names, pos, vel, eff = sim.joint_state()
    assert names[0] == "head_pan" and names[1:8] == sorted(names[1:8])
    assert len(names) == len(set(names)) == 17
    assert {"l_gripper_l_finger_joint", "l_gripper_r_finger_joint"} <= set(names)
    assert len(pos) == len(vel) == len(eff) == 17


def test_reset_puts_the_arms_back_at_the_start_pose(sim):
    sim.follow("right", sim.goal_to_pose("right", (0.7, -0.3, TABLE + 0.15)))
    sim.run_until_idle("right")
    sim.reset()
    for arm in ("left", "right"):
        assert np.linalg.norm(sim.tool_pose(arm)[0] - sim.cell.arms[arm].start_position) < 0.002
