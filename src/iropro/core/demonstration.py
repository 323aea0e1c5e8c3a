"""Recording a kinesthetic demonstration: keyframes relative to landmarks, and what was held.

Start captures the before-state; each saved pose stores the gripper's tool-frame pose in the
top-centre frame of a landmark (the nearest one unless the user names another; see geometry)
plus the arm's joints as an IK seed; gripper steps open or close the claw/suction; stop captures
the after-state. The result is a Demonstration with GROUNDED references (landmark names):
iropro.core.inference lifts them to the action's parameters.

Two rules make a demonstration generalise:
* the object in the gripper never becomes the reference of a pose (it moves with the hand, so a
  pose relative to it says nothing about where the hand is going);
* the recorder keeps its own copy of the landmarks and moves a released object to where it was
  let go, so a retreat pose after a place is taken relative to where things are now.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..domain import (GRIPPER_CLOSE, GRIPPER_OPEN, KEYFRAME_GRIPPER, KEYFRAME_POSE, KIND_OBJECT,
                      Keyframe, Landmark, WorldState)
from . import geometry
from .errors import CoreError

ARMS = ("left", "right")
BASE = "base"


@dataclass
class Demonstration:
    """One demonstration of one action, as recorded (references are landmark names)."""

    action: str
    arm: str
    before: Optional[WorldState] = None
    after: Optional[WorldState] = None
    keyframes: List[Keyframe] = field(default_factory=list)
    tool_poses: List[Optional[geometry.Pose]] = field(default_factory=list)  # absolute, per kf
    held: List[str] = field(default_factory=list)     # per keyframe: object in the hand, or ""
    notes: List[str] = field(default_factory=list)
    started: float = 0.0
    stopped: float = 0.0

    @property
    def complete(self) -> bool:
        return self.before is not None and self.after is not None


def point_to_box_distance(point: Sequence[float], lm: Landmark) -> float:
    """Distance from a point to an upright box (0 inside it)."""
    frame = geometry.matrix(lm.position, geometry.yaw_quaternion(geometry.yaw_of(lm.orientation)))
    local = np.linalg.inv(frame) @ np.array([point[0], point[1], point[2], 1.0])
    half = np.asarray(lm.size, float) / 2.0
    outside = np.maximum(np.abs(local[:3]) - half, 0.0)
    return float(np.linalg.norm(outside))


def nearest_landmark(landmarks: Sequence[Landmark], point: Sequence[float],
                     exclude: Sequence[str] = ()) -> Tuple[Optional[Landmark], float]:
    """The landmark whose top centre is nearest to a point (the gripper's tool point)."""
    best, best_d = None, float("inf")
    for lm in landmarks:
        if lm.name in exclude:
            continue
        d = geometry.distance(geometry.landmark_frame(lm)[:3, 3], point)
        if d < best_d:
            best, best_d = lm, d
    return best, best_d


class DemonstrationRecorder:
    """Turns start / save pose / gripper / stop into a Demonstration.

    grasp_distance: a closing gripper takes the object whose box is within this distance of the
    tool point (the claw's tool point sits between the fingertips, the suction cup's on the cup).
    """

    def __init__(self, grasp_distance: float = 0.03):
        self.grasp_distance = grasp_distance
        self.demo: Optional[Demonstration] = None
        self._landmarks: Dict[str, Landmark] = {}
        self._held: Dict[str, Tuple[str, np.ndarray]] = {}   # arm -> (object, tool^-1 * object)

    @property
    def active(self) -> bool:
        return self.demo is not None

    def _require(self) -> Demonstration:
        if self.demo is None:
            raise CoreError("no demonstration is running: start one first")
        return self.demo

    @staticmethod
    def _check_arm(arm: str) -> None:
        if arm not in ARMS:
            raise CoreError(f"arm must be left or right, got '{arm}'")

    def start(self, action: str, arm: str, before: WorldState) -> None:
        self._check_arm(arm)
        if self.demo is not None:
            raise CoreError(f"a demonstration of '{self.demo.action}' is already running: stop it "
                            f"first")
        self.demo = Demonstration(action, arm, before=before.copy(), started=time.time())
        self._landmarks = {n: lm for n, lm in before.copy().landmarks.items()}
        self._held = {}

    def estimates(self) -> List[Landmark]:
        """The landmarks as the demonstration left them: carried objects where the hand put
        them (their release point), the rest where they were detected at the start."""
        return list(self._landmarks.values())

    def object_names(self) -> List[str]:
        """The objects detected when the demonstration started."""
        return [n for n, lm in self._landmarks.items() if lm.kind == KIND_OBJECT]

    def holding(self, arm: str) -> str:
        return self._held.get(arm, ("", None))[0]

    def save_pose(self, arm: str, tool_pose: geometry.Pose, joints: Sequence[float] = (),
                  reference: str = "") -> Keyframe:
        """A pose keyframe relative to `reference`, or to the nearest landmark when empty."""
        demo = self._require()
        self._check_arm(arm)
        point = tool_pose[0]
        held = [name for name, _ in self._held.values()]
        if reference == BASE:
            rel, ref_name = tool_pose, BASE
        else:
            if reference:
                lm = self._landmarks.get(reference)
                if lm is None:
                    raise CoreError(f"no landmark named '{reference}' to save the pose relative "
                                    f"to (known: {', '.join(sorted(self._landmarks))}, or base)")
                if reference in held:
                    raise CoreError(f"'{reference}' is in the gripper: a pose relative to the "
                                    f"object being carried does not say where the hand goes")
            else:
                lm, _ = nearest_landmark(list(self._landmarks.values()), point, exclude=held)
                if lm is None:
                    raise CoreError("there is no landmark to save the pose relative to: detect "
                                    "the scene first")
            rel, ref_name = geometry.relative(geometry.landmark_frame(lm), tool_pose), lm.name
        kf = Keyframe(arm, KEYFRAME_POSE, ref_name, rel[0], rel[1], tuple(joints))
        demo.keyframes.append(kf)
        demo.tool_poses.append((tuple(tool_pose[0]), tuple(tool_pose[1])))
        demo.held.append(self.holding(arm))
        self._carry(arm, tool_pose)
        return kf

    def gripper(self, arm: str, command: str, position: float = 0.0,
                tool_pose: Optional[geometry.Pose] = None, held_hint: str = "") -> Keyframe:
        """A gripper keyframe; with the tool pose, closing picks up the object at the hand.

        held_hint: the name of the grasped object when another source knows it (the simulated
        gripper reports it); otherwise the object nearest the tool point is taken.
        """
        demo = self._require()
        self._check_arm(arm)
        if command not in (GRIPPER_OPEN, GRIPPER_CLOSE):
            raise CoreError(f"gripper command must be open or close, got '{command}'")
        kf = Keyframe(arm, KEYFRAME_GRIPPER, gripper_command=command,
                      gripper_position=float(position))
        demo.keyframes.append(kf)
        demo.tool_poses.append(None if tool_pose is None else
                               (tuple(tool_pose[0]), tuple(tool_pose[1])))
        if tool_pose is not None:
            self._carry(arm, tool_pose)
            if command == GRIPPER_CLOSE:
                self._grasp(arm, tool_pose, held_hint)
            elif arm in self._held:
                del self._held[arm]
        demo.held.append(self.holding(arm))
        return kf

    def _grasp(self, arm: str, tool_pose: geometry.Pose, hint: str) -> None:
        demo = self.demo
        taken = {name for name, _ in self._held.values()}
        objects = [lm for lm in self._landmarks.values()
                   if lm.kind == KIND_OBJECT and lm.name not in taken]
        chosen = None
        if hint and hint in self._landmarks:
            chosen = self._landmarks[hint]
        else:
            scored = sorted((point_to_box_distance(tool_pose[0], lm), lm.name, lm)
                            for lm in objects)
            if scored and scored[0][0] <= self.grasp_distance:
                chosen = scored[0][2]
        if chosen is None:
            demo.notes.append(f"the {arm} gripper closed with no object at the hand")
            return
        offset = np.linalg.inv(geometry.matrix(*tool_pose)) @ \
            geometry.matrix(chosen.position, chosen.orientation)
        self._held[arm] = (chosen.name, offset)

    def _carry(self, arm: str, tool_pose: geometry.Pose) -> None:
        """A held object moves with the hand (upright: only its yaw follows)."""
        if arm not in self._held:
            return
        name, offset = self._held[arm]
        lm = self._landmarks[name]
        pos, quat = geometry.pose_of(geometry.matrix(*tool_pose) @ offset)
        lm.position = pos
        lm.orientation = geometry.yaw_quaternion(geometry.yaw_of(quat))

    def stop(self, after: WorldState) -> Demonstration:
        demo = self._require()
        demo.after = after.copy()
        demo.stopped = time.time()
        if not any(k.kind == KEYFRAME_POSE for k in demo.keyframes):
            demo.notes.append("no pose was saved: the action has no motion to replay")
        self.demo = None
        self._held = {}
        return demo

    def abort(self) -> Optional[Demonstration]:
        demo, self.demo, self._held = self.demo, None, {}
        return demo
