"""Baxter's own ROS interface, as facts: names, modes, gripper commands and what states mean.

Shared by the simulator (which offers this interface) and the clients in the core, the shelf
completion and the tools (which use it), so both sides agree on every name and argument. No
rospy here: the module is tested without a master.

Names are relative to the robot's namespace (`robot` by default, so /robot/... when the stack
runs in the root namespace, /<ns>/robot/... under a namespace), as on the robot:

    <robot>/joint_states                            sensor_msgs/JointState
    <robot>/state                                   baxter_core_msgs/AssemblyState
    <robot>/set_super_enable                        std_msgs/Bool (true: enable, false: disable)
    <robot>/set_super_stop, <robot>/set_super_reset std_msgs/Empty
    <robot>/limb/<side>/follow_joint_trajectory     control_msgs/FollowJointTrajectory (action)
    <robot>/limb/<side>/joint_command               baxter_core_msgs/JointCommand
    <robot>/limb/<side>/joint_command_timeout       std_msgs/Float64
    <robot>/limb/<side>/set_speed_ratio             std_msgs/Float64 (position mode, 0-1)
    <robot>/end_effector/<side>_gripper/command     baxter_core_msgs/EndEffectorCommand
    <robot>/end_effector/<side>_gripper/state       baxter_core_msgs/EndEffectorState
    <robot>/end_effector/<side>_gripper/properties  baxter_core_msgs/EndEffectorProperties

Zero-gravity (kinesthetic) teaching is what a Baxter does in torque mode: joint commands in
TORQUE_MODE with zero torques, repeated faster than the limb's command timeout, leave only the
robot's gravity compensation, so a person moves the arm freely. When the commands stop, the
limb goes back to holding its position; a POSITION_MODE command at the current angles ends the
mode at once (the SDK's exit_control_mode).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Dict, Optional, Tuple

SIDES = ("left", "right")
JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
DEFAULT_NAMESPACE = "robot"

# JointCommand.mode
POSITION_MODE, VELOCITY_MODE, TORQUE_MODE, RAW_POSITION_MODE = 1, 2, 3, 4
MODE_NAMES = {POSITION_MODE: "position", VELOCITY_MODE: "velocity", TORQUE_MODE: "torque",
              RAW_POSITION_MODE: "raw position"}
DEFAULT_COMMAND_TIMEOUT = 0.2       # s, the robot's default joint command timeout

# EndEffectorState tri-states and EndEffectorProperties.ui_type
STATE_FALSE, STATE_TRUE, STATE_UNKNOWN = 0, 1, 2
NO_GRIPPER, SUCTION_CUP_GRIPPER, ELECTRIC_GRIPPER, PASSIVE_GRIPPER = 0, 1, 2, 3
# hardware ids the simulator reports (a client takes the id from the state, never assumes it)
SIM_GRIPPER_IDS = {ELECTRIC_GRIPPER: 65538, SUCTION_CUP_GRIPPER: 65537}

# EndEffectorCommand.command
CMD_NO_OP, CMD_SET, CMD_CONFIGURE = "no_op", "set", "configure"
CMD_REBOOT, CMD_RESET, CMD_CALIBRATE, CMD_CLEAR_CALIBRATION = \
    "reboot", "reset", "calibrate", "clear_calibration"
CMD_PREPARE_TO_GRIP, CMD_GRIP, CMD_RELEASE, CMD_GO, CMD_STOP = \
    "prepare_to_grip", "grip", "release", "go", "stop"
COMMANDS = (CMD_NO_OP, CMD_SET, CMD_CONFIGURE, CMD_REBOOT, CMD_RESET, CMD_CALIBRATE,
            CMD_CLEAR_CALIBRATION, CMD_PREPARE_TO_GRIP, CMD_GRIP, CMD_RELEASE, CMD_GO, CMD_STOP)

SUCTION_GRIP_SECONDS = 1.5          # how long a suction grip tries to seal before "missed"


def joint_names(side: str):
    """The limb's joints in the robot's order (shoulder to wrist): left_s0 ... left_w2."""
    return [f"{side}_{j}" for j in JOINTS]


def _join(ns: str, name: str) -> str:
    ns = ns.rstrip("/")
    return f"{ns}/{name}" if ns else name


class Names:
    """Every topic and action name of the robot, under a namespace (relative by default)."""

    def __init__(self, namespace: str = DEFAULT_NAMESPACE):
        self.ns = namespace

    def joint_states(self):
        return _join(self.ns, "joint_states")

    def state(self):
        return _join(self.ns, "state")

    def enable(self):
        return _join(self.ns, "set_super_enable")

    def stop(self):
        return _join(self.ns, "set_super_stop")

    def reset(self):
        return _join(self.ns, "set_super_reset")

    def trajectory(self, side):
        return _join(self.ns, f"limb/{side}/follow_joint_trajectory")

    def joint_command(self, side):
        return _join(self.ns, f"limb/{side}/joint_command")

    def command_timeout(self, side):
        return _join(self.ns, f"limb/{side}/joint_command_timeout")

    def speed_ratio(self, side):
        return _join(self.ns, f"limb/{side}/set_speed_ratio")

    def gripper(self, side, topic):
        """topic: command | state | properties."""
        return _join(self.ns, f"end_effector/{side}_gripper/{topic}")


# -- gripper commands ------------------------------------------------------------------------------
class CommandError(ValueError):
    """An end effector command this gripper cannot carry out; the message says why."""


@dataclass
class GripperCommand:
    """What an EndEffectorCommand asks of a gripper, checked: `action` is one of
    open, close, position, calibrate, configure, stop, reset, none; `position` (claw, 0-100)
    and `attempt` (suction, s) as given."""
    action: str
    position: Optional[float] = None
    attempt: float = SUCTION_GRIP_SECONDS
    parameters: Optional[dict] = None


def parse_args(args: str) -> dict:
    if not args or not args.strip():
        return {}
    try:
        out = json.loads(args)
    except ValueError as exc:
        raise CommandError(f"args is not JSON ({exc}): {args!r}") from None
    if not isinstance(out, dict):
        raise CommandError(f"args must be a JSON object, got {args!r}")
    return out


def _number(args: dict, key: str, lo: float, hi: float) -> float:
    try:
        v = float(args[key])
    except (TypeError, ValueError):
        raise CommandError(f"'{key}' must be a number, got {args[key]!r}") from None
    if not lo <= v <= hi:            # also refuses NaN
        raise CommandError(f"'{key}' must be within {lo:g}..{hi:g}, got {v:g}")
    return v


def interpret(kind: int, command: str, args: str) -> GripperCommand:
    """What `command` with JSON `args` means for a gripper of `kind` (ui_type), as Baxter's
    grippers take them: the electric gripper moves to {"position": 0-100} on go, closes on
    grip and opens on release; the suction cup sucks on go/grip ({"grip_attempt_seconds": s})
    and lets go on release or stop. Raises CommandError naming what is wrong."""
    a = parse_args(args)
    if command not in COMMANDS:
        raise CommandError(f"unknown end effector command '{command}' "
                           f"(one of {', '.join(COMMANDS)})")
    if command == CMD_CONFIGURE:
        return GripperCommand("configure", parameters=a)
    if command in (CMD_NO_OP, CMD_SET, CMD_PREPARE_TO_GRIP):
        return GripperCommand("none")
    if command in (CMD_RESET, CMD_REBOOT, CMD_CLEAR_CALIBRATION):
        return GripperCommand("reset" if command != CMD_CLEAR_CALIBRATION else
                              "clear_calibration")
    if kind == ELECTRIC_GRIPPER:
        if command == CMD_CALIBRATE:
            return GripperCommand("calibrate")
        if command == CMD_GO:
            if "position" not in a:
                raise CommandError('go needs args {"position": 0-100} on an electric gripper')
            return GripperCommand("position", position=_number(a, "position", 0.0, 100.0))
        if command == CMD_GRIP:
            return GripperCommand("position", position=0.0)
        if command == CMD_RELEASE:
            return GripperCommand("position", position=100.0)
        return GripperCommand("stop")
    if kind == SUCTION_CUP_GRIPPER:
        if command in (CMD_GO, CMD_GRIP):
            attempt = SUCTION_GRIP_SECONDS
            if "grip_attempt_seconds" in a:
                attempt = _number(a, "grip_attempt_seconds", 0.0, 3600.0)
            return GripperCommand("close", attempt=attempt)
        if command in (CMD_RELEASE, CMD_STOP):
            return GripperCommand("open")
        raise CommandError(f"a suction cup cannot '{command}'")
    raise CommandError(f"no gripper to command (ui_type {kind})")


def command_args(kind: int, action: str, position: float = 0.0,
                 attempt: float = SUCTION_GRIP_SECONDS) -> Tuple[str, str]:
    """(command, JSON args) that make a gripper of `kind` open, close or go to a position."""
    if kind == ELECTRIC_GRIPPER:
        target = {"open": 100.0, "close": 0.0}.get(action, position)
        return CMD_GO, json.dumps({"position": float(min(max(target, 0.0), 100.0))})
    if kind == SUCTION_CUP_GRIPPER:
        if action == "position":
            raise CommandError("a suction cup has no position: open (off) or close (on)")
        if action == "close":
            return CMD_GO, json.dumps({"grip_attempt_seconds": float(attempt)})
        return CMD_RELEASE, ""
    raise CommandError(f"no gripper to command (ui_type {kind})")


def suction_state(vacuum: bool, sucking: bool, sensor: float = 0.0) -> str:
    """EndEffectorState.state of a suction cup (the keys baxter_interface reads)."""
    return json.dumps({"vacuum": bool(vacuum), "sucking": bool(sucking), "blowing": False,
                       "vacuum sensor": int(round(min(max(sensor, 0.0), 1.0) * 255))})


def state_json(state: str) -> Dict:
    try:
        out = json.loads(state) if state else {}
    except ValueError:
        return {}
    return out if isinstance(out, dict) else {}


def tri(value: bool) -> int:
    return STATE_TRUE if value else STATE_FALSE
