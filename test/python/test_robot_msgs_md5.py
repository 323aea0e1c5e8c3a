"""The robot's message packages defined in interfaces/ carry the robot's MD5 sums.

A ROS 1 connection is refused when the two ends' MD5 sums differ, so these numbers decide
whether iropro talks to a real Baxter at all. The expected values are the published ones, not
computed here:

* baxter_core_msgs: the sums generated from Rethink Robotics' baxter_common (the definitions a
  Baxter runs), as found in rosserial's generated client headers for baxter_core_msgs, e.g. the
  ros_lib of OpenQuadruped/spot_mini_mini
  (spot_real/Control/Teensy/SpotMiniMini/lib/ros_lib/baxter_core_msgs/*.h, getMD5()).
* control_msgs: the sums of ros-controls' control_msgs 1.5 (ROS Melodic/Noetic, which a Baxter
  workstation runs its trajectory action with), as published in generated message libraries,
  e.g. rosserial's control_msgs/JointTolerance.h and FollowJointTrajectoryGoal.h,
  PhaROS's type-browser tests and ROS#'s action-file tests.
"""
import importlib

import pytest

PUBLISHED = {
    "baxter_core_msgs/AssemblyState": "356d9dd237ce73b2667da9235f541933",
    "baxter_core_msgs/JointCommand": "19bfec8434dd568ab3c633d187c36f2e",
    "baxter_core_msgs/EndEffectorCommand": "c003234e90416f2ca02ac7837c42cbb7",
    "baxter_core_msgs/EndEffectorState": "ade777f069d738595bc19e246b8ec7a0",
    "baxter_core_msgs/EndEffectorProperties": "21b83773ab9a35216d11e427573c76cc",
    "control_msgs/JointTolerance": "f544fe9c16cf04547e135dd6063ff5be",
    "control_msgs/FollowJointTrajectoryAction": "bc4f9b743838566551c0390c65f1a248",
    "control_msgs/FollowJointTrajectoryGoal": "69636787b6ecbde4d61d711979bc7ecb",
    "control_msgs/FollowJointTrajectoryActionGoal": "cff5c1d533bf2f82dd0138d57f4304bb",
    "control_msgs/FollowJointTrajectoryResult": "493383b18409bfb604b4e26c676401d2",
    "control_msgs/FollowJointTrajectoryActionResult": "c4fb3b000dc9da4fd99699380efcc5d9",
    "control_msgs/FollowJointTrajectoryFeedback": "10817c60c2486ef6b33e97dcd87f4474",
    "control_msgs/FollowJointTrajectoryActionFeedback": "d8920dc4eae9fc107e00999cce4be641",
}


def message_class(name):
    package, msg = name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), msg)


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_md5_sum_is_the_robots(name):
    cls = message_class(name)
    assert cls._type == name
    assert cls._md5sum == PUBLISHED[name], (
        f"{name}: {cls._md5sum} is not the robot's {PUBLISHED[name]}: a field, a type or a "
        f"constant in interfaces/ differs from the published definition")


def test_a_changed_definition_changes_the_sum():
    """The comparison above can fail: the same text with one constant changed gives another
    sum (genmsg computes it from the canonical text, constants included)."""
    from genmsg import gentools, msg_loader
    ctx = msg_loader.MsgContext.create_default()
    text = message_class("baxter_core_msgs/JointCommand")._full_text
    spec = msg_loader.load_msg_from_string(ctx, text, "baxter_core_msgs/JointCommand")
    assert gentools.compute_md5(ctx, spec) == PUBLISHED["baxter_core_msgs/JointCommand"]
    changed = text.replace("TORQUE_MODE = 3", "TORQUE_MODE = 5")
    assert changed != text
    spec2 = msg_loader.load_msg_from_string(ctx, changed, "baxter_core_msgs/JointCommand")
    assert gentools.compute_md5(ctx, spec2) != PUBLISHED["baxter_core_msgs/JointCommand"]
