"""Kinesthetic teaching, simulated: a relaxed arm goes where a person's hand pushes its gripper.

The "hand" is a target pose (the GUI's drag marker). Each target is turned into joints by IK
seeded with where the arm is, so the arm moves the short way and never past a joint limit; the
arm then travels there no faster than a person would push it. A pose the arm cannot take is
refused with the reason, and the arm stays where it is, as a real arm would resist.
"""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from ..kinematics import ArmKinematics, IKError

TEACH_SPEED_FRACTION = 0.5       # of the joint velocity limits


class TeachHandle:
    """One arm's relaxed mode: on/off, the latest reachable target, and the motion towards it."""

    def __init__(self, kinematics: ArmKinematics, speed_fraction: float = TEACH_SPEED_FRACTION):
        self.kin = kinematics
        self.speed = kinematics.max_velocity * speed_fraction
        self.relaxed = False
        self.target: Optional[np.ndarray] = None

    def set_relaxed(self, relaxed: bool):
        self.relaxed = bool(relaxed)
        self.target = None

    def solve(self, position, orientation, seed) -> Tuple[Optional[np.ndarray], str]:
        """Joints for a pushed pose (None and why when the arm cannot take it). Pure: safe to
        call outside the simulation lock."""
        try:
            return self.kin.ik(position, orientation, seed=seed), ""
        except (IKError, ValueError) as exc:
            return None, str(exc)

    def accept(self, joints):
        if self.relaxed and joints is not None:
            self.target = np.clip(np.asarray(joints, float), self.kin.lower, self.kin.upper)

    def step(self, setpoint, dt):
        """Next setpoint on the way to the target (the setpoint itself when there is none)."""
        if not self.relaxed or self.target is None:
            return setpoint
        move = np.clip(self.target - setpoint, -self.speed * dt, self.speed * dt)
        return setpoint + move
