"""The two end effectors, with grasp rules that follow from geometry rather than from a list.

Claw (left): two position-controlled fingers. An object is taken only when both fingers press on
it from the inside (contact normals across the jaw) while the claw is still closing; it is then
fixed to the gripper until the claw opens again. With the cell's fingers (slot 4, extended
narrow, soft tips) the jaw spans 5.35 .. 9.52 cm, so a cube (6.6) or a roof across its 6.7 cm
is held, and a base (4 or 11 cm) never is: too narrow to touch both tips, too wide to get in.

Suction cup (right): while on, it seals on an object when rays cast from points of its rim all
meet one flat face of that object, close enough for the cup's lip to close the gap. A cube's or
a base's top seals; a roof's gable (two slopes) does not.

Holding uses a fixed constraint created at the moment the rule holds; releasing removes it and
the object falls or rests where it is.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
import pybullet

from ..kinematics import rotation_matrix
from . import model

CLAW_CLOSING_MARGIN = 0.0005     # m: the command must be this much tighter than the fingers
CLAW_RELEASE_MARGIN = 0.001      # m: ... or this much wider than the held opening to let go
NORMAL_ACROSS = 0.5              # cos 60 deg: contacts push across the jaw, not on a fingertip end

SETTLE_MIN_TIME = 0.05           # s after a command before the fingers count as stopped
SETTLE_SPEED = 0.002             # m/s

SEAL_RADIUS = 0.013              # m: rim points tested (the cup is 2.4 cm in radius)
SEAL_POINTS = 8
SEAL_TOUCH = 0.003               # m: the nearest rim point must touch ...
SEAL_REACH = 0.012               # m: ... and the farthest be within the lip's compliance
SEAL_FLATNESS_DEG = 8.0          # all rim hits on one plane (normals this close)
SEAL_TILT_DEG = 30.0             # the face may be tilted this much from the cup
SEAL_RAY_START = 0.004           # m: rays start this far inside the cup's lip


class _Holder:
    """Fixed-constraint bookkeeping shared by both grippers."""

    def __init__(self, world, attach_link, contact_links):
        self.world = world
        self.robot = world.robot
        self.attach_link = attach_link
        self.contact_links = contact_links
        self.held: Optional[str] = None
        self._constraint = None

    def _attach(self, obj):
        p = self.world.p
        link = self.robot.body_link(self.attach_link)
        lp, lq = self.robot.link_com_pose(self.attach_link)
        op, oq = p.getBasePositionAndOrientation(obj.body)
        inv_p, inv_q = p.invertTransform(lp, lq)
        rel_p, rel_q = p.multiplyTransforms(inv_p, inv_q, op, oq)
        self._constraint = p.createConstraint(self.robot.body, link, obj.body, -1,
                                              pybullet.JOINT_FIXED, (0, 0, 0), rel_p, (0, 0, 0),
                                              rel_q, (0, 0, 0, 1))
        p.changeConstraint(self._constraint, maxForce=200.0)
        for name in self.contact_links:
            p.setCollisionFilterPair(self.robot.body, obj.body, self.robot.body_link(name), -1, 0)
        self.held = obj.name

    def _detach(self):
        p = self.world.p
        if self._constraint is not None:
            p.removeConstraint(self._constraint)
        obj = self.world.objects.get(self.held)
        if obj is not None:
            for name in self.contact_links:
                p.setCollisionFilterPair(self.robot.body, obj.body, self.robot.body_link(name),
                                         -1, 1)
        self._constraint = None
        self.held = None

    def forget(self):
        """Let go at once (reset, or the scene is about to be replaced). Collisions with the
        object are restored too: pybullet reuses body ids, and a new object must not inherit
        the old one's pass-through fingers."""
        if self.held is not None:
            self._detach()

    @property
    def holding(self):
        return self.held is not None


class Claw(_Holder):
    kind = "claw"

    def __init__(self, world, arm="left"):
        g = arm[0]
        self.fingers = (f"{g}_gripper_l_finger", f"{g}_gripper_r_finger")
        super().__init__(world, f"{arm}_gripper_base", self.fingers)
        self.arm = arm
        self.target = 100.0              # percent open
        self._held_q = None
        self._commanded_at = -1.0

    # 0..100 % <-> finger travel 0 .. CLAW_TRAVEL (each finger)
    @staticmethod
    def percent_to_travel(percent):
        return model.CLAW_TRAVEL * min(max(percent, 0.0), 100.0) / 100.0

    @staticmethod
    def gap_at(percent):
        """Distance between the two soft tips at an opening (m)."""
        return model.CLAW_GAP_CLOSED + 2.0 * Claw.percent_to_travel(percent)

    def command(self, percent):
        if not math.isfinite(percent) or not 0.0 <= percent <= 100.0:
            raise ValueError(f"claw position must be 0 (closed) .. 100 (open), got {percent}")
        if float(percent) != self.target:
            self._commanded_at = self.world.time
        self.target = float(percent)

    def settled(self):
        """The fingers have stopped: at the target, or on an object."""
        if self.world.time - self._commanded_at < SETTLE_MIN_TIME:
            return False
        states = self.world.p.getJointStates(self.robot.body, self.robot.finger_index)
        return all(abs(s[1]) < SETTLE_SPEED for s in states)

    def opening(self):
        """Current opening in percent, from the finger joints."""
        q = self.robot.finger_state()
        travel = 0.5 * (q[0] - q[1])
        return 100.0 * travel / model.CLAW_TRAVEL

    def reset(self, percent=100.0):
        self.forget()
        self.target = percent
        self.robot.reset_fingers(self.percent_to_travel(percent))

    def step(self):
        want = self.percent_to_travel(self.target)
        q = self.robot.finger_state()
        now = 0.5 * (q[0] - q[1])
        if self.held is not None:
            if want > self._held_q + CLAW_RELEASE_MARGIN:
                self._detach()
                self._held_q = None
            else:
                self.robot.command_fingers(self._held_q)     # hold, do not keep squeezing
                return
        self.robot.command_fingers(want)
        if self.held is None and want < now - CLAW_CLOSING_MARGIN:
            obj = self._pinched_object()
            if obj is not None:
                self._held_q = now
                self._attach(obj)

    def _pinched_object(self):
        """The object both fingers press on from inside the jaw, if any."""
        p, robot = self.world.p, self.robot
        _, gq = robot.link_pose(self.attach_link)
        across = rotation_matrix(gq)[:, 1]      # the jaw closes along the gripper's y
        touched = []
        for finger, outward in zip(self.fingers, (across, -across)):
            bodies = set()
            for c in p.getContactPoints(bodyA=robot.body, linkIndexA=robot.link_index[finger]):
                normal_on_finger = np.array(c[7])    # from the object (B) towards the finger (A)
                if c[2] != robot.body and float(np.dot(normal_on_finger, outward)) > NORMAL_ACROSS:
                    bodies.add(c[2])
            touched.append(bodies)
        for body in touched[0] & touched[1]:
            obj = self.world.object_by_body(body)
            if obj is not None:
                return obj
        return None

    def state(self):
        return {"kind": self.kind, "position": self.opening(), "holding": self.holding,
                "held_object": self.held or ""}


class SuctionCup(_Holder):
    kind = "suction"

    def __init__(self, world, arm="right"):
        super().__init__(world, f"{arm}_gripper_base", (f"{arm}_gripper_base",))
        self.arm = arm
        self.tool = f"{arm}_gripper"
        self.on = False
        angles = np.linspace(0.0, 2 * math.pi, SEAL_POINTS, endpoint=False)
        self._rim = np.stack([SEAL_RADIUS * np.cos(angles), SEAL_RADIUS * np.sin(angles),
                              np.zeros(SEAL_POINTS)], axis=1)

    def command(self, on: bool):
        self.on = bool(on)

    def settled(self):
        """Off, or on and holding (a cup that finds nothing keeps trying, like the real one)."""
        return not self.on or self.holding

    def reset(self):
        self.forget()
        self.on = False

    def step(self):
        if not self.on:
            if self.held is not None:
                self._detach()
            return
        if self.held is None:
            obj = self.sealed_object()
            if obj is not None:
                self._attach(obj)

    def sealed_object(self):
        """The object whose flat face closes the cup now, or None."""
        p = self.world.p
        tp, tq = self.robot.link_pose(self.tool)
        R = rotation_matrix(tq)
        axis = R[:, 2]                              # the cup looks along the tool's z
        rim = tp + self._rim @ R.T
        starts = rim - SEAL_RAY_START * axis
        ends = rim + (SEAL_REACH + 0.01) * axis
        hits = p.rayTestBatch(starts.tolist(), ends.tolist())
        length = SEAL_RAY_START + SEAL_REACH + 0.01
        bodies = {h[0] for h in hits}
        if len(bodies) != 1:
            return None
        obj = self.world.object_by_body(bodies.pop())
        if obj is None:
            return None
        gaps = np.array([h[2] * length - SEAL_RAY_START for h in hits])
        normals = np.array([h[4] for h in hits])
        if gaps.min() > SEAL_TOUCH or gaps.max() > SEAL_REACH:
            return None
        mean = normals.mean(axis=0)
        mean /= np.linalg.norm(mean)
        if np.degrees(np.arccos(np.clip(normals @ mean, -1, 1))).max() > SEAL_FLATNESS_DEG:
            return None
        if np.degrees(np.arccos(np.clip(float(-mean @ axis), -1, 1))) > SEAL_TILT_DEG:
            return None
        return obj

    def state(self):
        return {"kind": self.kind, "position": 100.0 if self.on else 0.0, "holding": self.holding,
                "held_object": self.held or ""}
