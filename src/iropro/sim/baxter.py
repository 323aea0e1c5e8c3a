"""The simulated Baxter's controller: what the robot does with its interface's commands.

The ROS node (node.py) turns messages into calls here and the returned states into messages;
this module holds the rules, without ROS, so they are tested directly: the robot's enable and
stop state, each limb's control mode with its command timeout (zero-gravity teaching), and each
end effector's command handling and state, as Baxter's grippers report them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from ..baxter import interface as bx

# AssemblyState constants
ESTOP_BUTTON_UNPRESSED, ESTOP_BUTTON_PRESSED, ESTOP_BUTTON_UNKNOWN, ESTOP_BUTTON_RELEASED = \
    0, 1, 2, 3
ESTOP_SOURCE_NONE, ESTOP_SOURCE_USER, ESTOP_SOURCE_UNKNOWN = 0, 1, 2

CLAW_MISSED_BELOW = 2.0     # % open: a claw closed this far on nothing has missed


class RobotState:
    """Enabled / stopped, as /robot/state reports them. The robot starts disabled, like a
    Baxter after power-up; set_super_enable turns the motors on; a stop (the e-stop button,
    or set_super_stop) disables it until a reset."""

    def __init__(self, enabled: bool = False):
        self.enabled = bool(enabled)
        self.stopped = False
        self.estop_button = ESTOP_BUTTON_UNPRESSED
        self.estop_source = ESTOP_SOURCE_NONE

    @property
    def ready(self) -> bool:
        return self.enabled and not self.stopped

    def enable(self, on: bool) -> str:
        """set_super_enable; returns what happened, in words."""
        if on and self.stopped:
            return "enable refused: the robot is stopped (reset it first)"
        self.enabled = bool(on)
        return "enabled" if on else "disabled"

    def stop(self, button: bool = False) -> str:
        self.stopped, self.enabled = True, False
        self.estop_button = ESTOP_BUTTON_PRESSED if button else ESTOP_BUTTON_UNKNOWN
        self.estop_source = ESTOP_SOURCE_USER if button else ESTOP_SOURCE_UNKNOWN
        return "stopped"

    def release_button(self) -> None:
        if self.estop_button == ESTOP_BUTTON_PRESSED:
            self.estop_button = ESTOP_BUTTON_RELEASED

    def reset(self) -> str:
        if self.estop_button == ESTOP_BUTTON_PRESSED:
            return "reset refused: the e-stop button is still pressed"
        self.stopped = False
        self.estop_button, self.estop_source = ESTOP_BUTTON_UNPRESSED, ESTOP_SOURCE_NONE
        return "reset (still disabled: enable it)"

    def fields(self) -> Dict:
        return dict(ready=self.ready, enabled=self.enabled, stopped=self.stopped, error=False,
                    estop_button=self.estop_button, estop_source=self.estop_source)


@dataclass
class LimbDecision:
    """What the controller does with one joint command: `action` is relax, hold or ignore;
    `joints` (hold) the full 7-vector to hold; `why` for ignore."""
    action: str
    joints: Optional[np.ndarray] = None
    why: str = ""


class LimbControl:
    """One limb's control mode. Position commands hold the arm at the given angles (joints not
    named keep their current value); torque commands put it in torque mode (only zero torques
    are simulated: the arm is free under gravity compensation, i.e. zero-g); torque mode lasts
    while commands keep coming within `timeout` wall-clock seconds (the client's stream is paced
    by the wall clock whatever the simulation's speed), then the limb holds where it is."""

    def __init__(self, side: str, timeout: float = bx.DEFAULT_COMMAND_TIMEOUT):
        self.side = side
        self.names = bx.joint_names(side)
        self.timeout = timeout
        self.torque_mode = False
        self.last_torque = -math.inf

    def set_timeout(self, seconds: float) -> str:
        if not math.isfinite(seconds) or seconds <= 0.0:
            return f"joint command timeout must be a positive number of seconds, got {seconds}"
        self.timeout = float(seconds)
        return ""

    def command(self, mode: int, names: List[str], values: List[float], current,
                now: float, enabled: bool) -> LimbDecision:
        if not enabled:
            return LimbDecision("ignore", why="the robot is not enabled")
        if len(names) != len(values):
            return LimbDecision("ignore", why=f"{len(names)} names but {len(values)} values")
        unknown = [n for n in names if n not in self.names]
        if unknown:
            return LimbDecision("ignore", why=f"not joints of the {self.side} limb: "
                                              f"{', '.join(unknown)}")
        if not all(math.isfinite(v) for v in values):
            return LimbDecision("ignore", why="a command value is not a finite number")
        if mode == bx.TORQUE_MODE:
            if any(abs(v) > 1e-9 for v in values):
                return LimbDecision("ignore", why="only zero torques (zero-g) are simulated")
            self.torque_mode, self.last_torque = True, now
            return LimbDecision("relax")
        if mode in (bx.POSITION_MODE, bx.RAW_POSITION_MODE):
            q = np.asarray(current, float).copy()
            for n, v in zip(names, values):
                q[self.names.index(n)] = v
            self.torque_mode = False
            return LimbDecision("hold", joints=q)
        return LimbDecision("ignore", why=f"{bx.MODE_NAMES.get(mode, f'mode {mode}')} control "
                                          f"is not simulated (position or torque)")

    def expired(self, now: float) -> bool:
        """True once, when torque mode lapses for want of commands."""
        if self.torque_mode and now - self.last_torque > self.timeout:
            self.torque_mode = False
            return True
        return False

    def leave(self) -> None:
        """Torque mode ends for another reason (disabled, a trajectory, a reset)."""
        self.torque_mode = False


@dataclass
class EndEffector:
    """One gripper as the robot reports it. `kind` is the ui_type (ELECTRIC_GRIPPER for the
    claw, SUCTION_CUP_GRIPPER for the cup). The electric gripper must be calibrated before it
    moves, like the real one."""
    side: str
    kind: int
    calibrated: bool = False
    command: str = ""
    sender: str = ""
    sequence: int = 0
    error: str = ""
    attempt_end: float = math.inf        # suction: when the grip attempt times out (sim s)
    closing: bool = False                # claw: the last motion was a close
    parameters: Dict = field(default_factory=dict)

    def __post_init__(self):
        if self.kind == bx.SUCTION_CUP_GRIPPER:
            self.calibrated = True       # nothing to calibrate

    @property
    def hardware_id(self) -> int:
        return bx.SIM_GRIPPER_IDS[self.kind]

    def handle(self, sim, command: str, args: str, sender: str, sequence: int,
               enabled: bool) -> str:
        """Carry out a command on the Simulator's gripper; returns '' or why it was not done.
        Handled or not, the command is echoed in the state (command, sender, sequence)."""
        self.command, self.sender, self.sequence = command, sender, int(sequence)
        if not enabled:
            self.error = "the robot is not enabled"
            return self.error
        try:
            c = bx.interpret(self.kind, command, args)
        except bx.CommandError as exc:
            self.error = str(exc)
            return self.error
        self.error = ""
        if c.action == "configure":
            self.parameters.update(c.parameters or {})
        elif c.action == "calibrate":
            sim.set_gripper(self.side, "position", 100.0)
            self.calibrated = True
        elif c.action == "clear_calibration":
            self.calibrated = self.kind == bx.SUCTION_CUP_GRIPPER
        elif c.action == "position":
            if not self.calibrated:
                self.error = "the gripper is not calibrated (send calibrate first)"
                return self.error
            sim.set_gripper(self.side, "position", c.position)
            self.closing = c.position < sim.gripper_state(self.side)["position"]
        elif c.action == "stop":
            sim.set_gripper(self.side, "position", sim.gripper_state(self.side)["position"])
        elif c.action == "close":
            sim.set_gripper(self.side, "close")
            self.attempt_end = sim.time + c.attempt
        elif c.action == "open":
            sim.set_gripper(self.side, "open")
            self.attempt_end = math.inf
        return ""

    def reset(self) -> None:
        """The simulator's reset: fingers open, cup off (calibration is kept)."""
        self.attempt_end, self.closing, self.error = math.inf, False, ""

    def fields(self, sim, enabled: bool) -> Dict:
        """EndEffectorState fields (timestamp left to the caller)."""
        s = sim.gripper_state(self.side)
        holding = bool(s["holding"])
        settled = sim.gripper_settled(self.side)
        if self.kind == bx.ELECTRIC_GRIPPER:
            moving = not settled
            missed = settled and self.closing and not holding and \
                s["position"] < CLAW_MISSED_BELOW
            position, state = float(s["position"]), "{}"
        else:
            on = s["position"] > 50.0
            moving = False
            missed = on and not holding and sim.time >= self.attempt_end
            position = 0.0
            state = bx.suction_state(vacuum=holding, sucking=on, sensor=1.0 if holding else 0.0)
        return dict(id=self.hardware_id, enabled=bx.tri(enabled),
                    calibrated=bx.tri(self.calibrated),
                    ready=bx.tri(enabled and self.calibrated and not moving),
                    moving=bx.tri(moving), gripping=bx.tri(holding), missed=bx.tri(missed),
                    error=bx.tri(bool(self.error)), reverse=bx.STATE_FALSE, position=position,
                    force=30.0 if holding else 0.0, state=state, command=self.command,
                    command_sender=self.sender, command_sequence=self.sequence)

    def properties(self) -> Dict:
        electric = self.kind == bx.ELECTRIC_GRIPPER
        return dict(id=self.hardware_id, ui_type=self.kind, manufacturer="iropro simulator",
                    product="electric gripper" if electric else "suction cup",
                    has_calibration=electric, controls_grip=True, senses_grip=True,
                    reverses_grip=False, controls_force=False, senses_force=False,
                    controls_position=electric, senses_position=electric, properties="{}")


def gripper_kind(name: str) -> int:
    """The workcell's gripper name (claw, suction) as Baxter's ui_type."""
    return {"claw": bx.ELECTRIC_GRIPPER, "suction": bx.SUCTION_CUP_GRIPPER}[name]
