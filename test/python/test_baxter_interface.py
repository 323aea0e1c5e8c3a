"""Baxter's interface facts (iropro.baxter.interface) and the simulated robot's controller
(iropro.sim.baxter): names, gripper commands, enable/stop, limb modes and the command timeout,
end effector states; the controller on a real Simulator, without ROS."""
import json
import math

import numpy as np
import pytest

from iropro.baxter import interface as bx
from iropro.sim import baxter as robot

from sim_helpers import load, make_sim


# ---- names and commands --------------------------------------------------------------------------
def test_names_are_relative_to_the_robot_namespace_as_on_a_baxter():
    n = bx.Names()
    assert n.joint_states() == "robot/joint_states"
    assert n.trajectory("left") == "robot/limb/left/follow_joint_trajectory"
    assert n.joint_command("right") == "robot/limb/right/joint_command"
    assert n.gripper("left", "command") == "robot/end_effector/left_gripper/command"
    assert n.state() == "robot/state" and n.enable() == "robot/set_super_enable"
    assert bx.Names("/robot/").gripper("right", "state") == \
        "/robot/end_effector/right_gripper/state"
    assert bx.joint_names("right") == ["right_s0", "right_s1", "right_e0", "right_e1",
                                       "right_w0", "right_w1", "right_w2"]


def test_gripper_commands_as_baxter_takes_them():
    e, s = bx.ELECTRIC_GRIPPER, bx.SUCTION_CUP_GRIPPER
    assert bx.interpret(e, "go", '{"position": 40}').position == 40.0
    assert bx.interpret(e, "grip", "").position == 0.0
    assert bx.interpret(e, "release", "").position == 100.0
    assert bx.interpret(e, "calibrate", "").action == "calibrate"
    assert bx.interpret(s, "go", '{"grip_attempt_seconds": 2.5}').attempt == 2.5
    assert bx.interpret(s, "grip", "").action == "close"
    assert bx.interpret(s, "release", "").action == "open"
    assert bx.interpret(e, "configure", '{"velocity": 50}').parameters == {"velocity": 50}
    cmd, args = bx.command_args(e, "close")
    assert (cmd, json.loads(args)) == ("go", {"position": 0.0})
    assert bx.command_args(s, "open") == ("release", "")
    assert json.loads(bx.command_args(s, "close")[1]) == {
        "grip_attempt_seconds": bx.SUCTION_GRIP_SECONDS}


@pytest.mark.parametrize("kind, command, args, says", [
    (bx.ELECTRIC_GRIPPER, "go", '{"position": 140}', "0..100"),
    (bx.ELECTRIC_GRIPPER, "go", '{"position": "half"}', "number"),
    (bx.ELECTRIC_GRIPPER, "go", "{}", "position"),
    (bx.ELECTRIC_GRIPPER, "go", "not json", "JSON"),
    (bx.ELECTRIC_GRIPPER, "go", "[1, 2]", "JSON object"),
    (bx.ELECTRIC_GRIPPER, "squeeze", "", "unknown end effector command"),
    (bx.SUCTION_CUP_GRIPPER, "calibrate", "", "suction cup cannot"),
    (bx.SUCTION_CUP_GRIPPER, "go", '{"grip_attempt_seconds": -1}', "grip_attempt_seconds"),
    (bx.NO_GRIPPER, "go", "", "no gripper"),
])
def test_bad_gripper_commands_say_what_is_wrong(kind, command, args, says):
    with pytest.raises(bx.CommandError, match=says):
        bx.interpret(kind, command, args)


def test_a_suction_cup_has_no_position():
    with pytest.raises(bx.CommandError, match="no position"):
        bx.command_args(bx.SUCTION_CUP_GRIPPER, "position", 50.0)


# ---- the robot's state and limb modes -----------------------------------------------------------
def test_enable_stop_and_reset():
    r = robot.RobotState()
    assert not r.enabled and not r.ready
    assert r.enable(True) == "enabled" and r.ready
    r.stop(button=True)
    assert r.stopped and not r.enabled and r.fields()["estop_source"] == robot.ESTOP_SOURCE_USER
    assert "refused" in r.enable(True) and not r.enabled
    assert "still pressed" in r.reset()
    r.release_button()
    r.reset()
    assert not r.stopped and not r.enabled
    assert r.enable(True) == "enabled"


def test_zero_torques_relax_until_the_stream_stops_for_longer_than_the_timeout():
    limb = robot.LimbControl("left", timeout=0.2)
    q = np.zeros(7)
    names = bx.joint_names("left")
    assert limb.command(bx.TORQUE_MODE, names, [0.0] * 7, q, 10.0, True).action == "relax"
    assert not limb.expired(10.15)
    assert limb.command(bx.TORQUE_MODE, names, [0.0] * 7, q, 10.15, True).action == "relax"
    assert not limb.expired(10.3)
    assert limb.expired(10.4)            # 0.25 s without a command
    assert not limb.expired(10.5)        # once
    assert limb.set_timeout(1.0) == "" and limb.timeout == 1.0
    assert "positive" in limb.set_timeout(-1.0)
    assert "positive" in limb.set_timeout(math.nan)


def test_position_commands_hold_named_joints_and_refuse_what_a_limb_does_not_have():
    limb = robot.LimbControl("left")
    q = np.arange(7, dtype=float)
    d = limb.command(bx.POSITION_MODE, ["left_e1"], [0.5], q, 0.0, True)
    assert d.action == "hold" and d.joints[3] == 0.5 and d.joints[0] == 0.0
    for mode, names, values, why in (
            (bx.POSITION_MODE, ["right_e1"], [0.5], "not joints of the left limb"),
            (bx.POSITION_MODE, ["left_e1"], [0.5, 0.1], "2 values"),
            (bx.POSITION_MODE, ["left_e1"], [math.inf], "finite"),
            (bx.VELOCITY_MODE, ["left_e1"], [0.5], "velocity control is not simulated"),
            (bx.TORQUE_MODE, ["left_e1"], [2.0], "only zero torques")):
        d = limb.command(mode, names, values, q, 0.0, True)
        assert d.action == "ignore" and why in d.why, (d, why)
    assert limb.command(bx.POSITION_MODE, ["left_e1"], [0.5], q, 0.0, False).why == \
        "the robot is not enabled"


# ---- end effectors on the simulator -------------------------------------------------------------
@pytest.fixture(scope="module")
def sim():
    s = make_sim()
    yield s
    s.close()


def settle(sim, seconds=1.0):
    sim.advance(seconds)


def test_the_claw_must_be_calibrated_then_goes_and_reports_a_miss(sim):
    sim.reset()
    load(sim, "objects: []\n")
    claw = robot.EndEffector("left", bx.ELECTRIC_GRIPPER)
    assert "not calibrated" in claw.handle(sim, "go", '{"position": 30}', "t", 1, True)
    f = claw.fields(sim, True)
    assert (f["calibrated"], f["error"], f["command_sequence"]) == \
        (bx.STATE_FALSE, bx.STATE_TRUE, 1)
    assert claw.handle(sim, "calibrate", "", "t", 2, True) == ""
    assert claw.handle(sim, "go", '{"position": 30}', "t", 3, True) == ""
    settle(sim)
    f = claw.fields(sim, True)
    assert abs(f["position"] - 30.0) < 2.0 and f["moving"] == bx.STATE_FALSE
    assert f["missed"] == bx.STATE_FALSE and f["ready"] == bx.STATE_TRUE
    claw.handle(sim, "grip", "", "t", 4, True)
    settle(sim)
    f = claw.fields(sim, True)
    assert f["position"] < 2.0 and f["missed"] == bx.STATE_TRUE and f["gripping"] == bx.STATE_FALSE
    assert claw.handle(sim, "go", '{"position": 80}', "t", 5, False) == "the robot is not enabled"
    assert claw.fields(sim, False)["enabled"] == bx.STATE_FALSE
    props = claw.properties()
    assert props["ui_type"] == bx.ELECTRIC_GRIPPER and props["id"] == claw.hardware_id


def test_the_cup_seals_on_a_flat_top_and_misses_after_its_attempt(sim):
    from sim_helpers import move, pose
    sim.reset()
    load(sim, "objects:\n  - {name: b1, type: base, at: posA}\n")
    cup = robot.EndEffector("right", bx.SUCTION_CUP_GRIPPER)
    assert cup.fields(sim, True)["calibrated"] == bx.STATE_TRUE
    assert cup.handle(sim, "go", '{"grip_attempt_seconds": 0.5}', "t", 1, True) == ""
    settle(sim, 0.2)
    f = cup.fields(sim, True)
    assert json.loads(f["state"])["sucking"] and f["missed"] == bx.STATE_FALSE
    settle(sim, 0.5)
    assert cup.fields(sim, True)["missed"] == bx.STATE_TRUE
    cup.handle(sim, "release", "", "t", 2, True)
    top = pose(sim, "b1")
    assert move(sim, "right", (top[0], top[1], top[2] + 0.02 - 0.002 + 0.0)) == "succeeded"
    cup.handle(sim, "go", "", "t", 3, True)
    settle(sim, 0.5)
    f = cup.fields(sim, True)
    assert f["gripping"] == bx.STATE_TRUE and json.loads(f["state"])["vacuum"]
    cup.handle(sim, "release", "", "t", 4, True)
    settle(sim, 0.3)
    assert cup.fields(sim, True)["gripping"] == bx.STATE_FALSE


def test_position_mode_moves_the_arm_and_ends_zero_g(sim):
    sim.reset()
    q0 = sim.arm_joints("left")
    sim.set_relaxed("left", True)
    q1 = q0.copy()
    q1[0] += 0.2
    sim.move_joints("left", q1, speed_ratio=0.3)
    assert not sim.is_relaxed("left")
    sim.run_until_idle("left", timeout=10.0)
    assert np.max(np.abs(sim.arm_joints("left") - q1)) < 0.01


# ---- the ground-truth stand-in for tabletop perception ------------------------------------------
def test_ground_truth_answers_like_segmentation_with_objects_only():
    perception = pytest.importorskip("iropro.sim.perception")    # needs the generated messages
    from iropro import msg as M
    obj = M.Landmark(name="b1", kind=M.Landmark.KIND_OBJECT, type="base")
    pad = M.Landmark(name="posA", kind=M.Landmark.KIND_POSITION, type="position")
    res = perception.result_from_truth([pad, obj], 0.01)
    assert res.status == M.SegmentationResult.OK
    assert [o.name for o in res.objects] == ["b1"] and list(res.supported_by) == [-1]
    assert perception.result_from_truth([pad]).status == M.SegmentationResult.NO_OBJECTS
