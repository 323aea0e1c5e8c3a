"""A recording's keyframes as the core's demonstration, on the scene the recording was made on.

The extraction (keyframe_extraction) gives tool poses in `base` of the recording's cell and the
role of each (object, pick, place). Here they become a Demonstration exactly as if the person
had pressed "save pose" during a live demonstration (DemonstrationRecorder): each pose relative
to its landmark in the scene the recording was made on (the table where the gripper says it
was, the object where it was grasped), carrying the object between close and open.

The object of the recording is the one perception sees where the recording grasps it: it gives
the landmark its name (so the keyframes bind to it) and its type (a cup's table height depends on
the object's height). A scene without it is refused with what to put where.
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

from ..domain import GRIPPER_CLOSE, KIND_OBJECT, KIND_POSITION, Landmark, WorldState
from .demonstration import Demonstration, DemonstrationRecorder
from .errors import CoreError
from .keyframe_extraction import OBJECT, PICK, PLACE, Extraction

SCENE = "scene"                 # refusal kind: the object is not where the recording grasps it
UNREACHABLE = "unreachable"     # refusal kind: the robot could not re-enact it here


class RecordingRefused(CoreError):
    """Learning from a recording refused; kind says why (the refusal kinds of
    keyframe_extraction, or scene / unreachable)."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


def where_to_put(ext: Extraction) -> str:
    x, y, _, yaw = ext.object_pose
    return (f"a {ext.object_type} at ({x:.3f}, {y:.3f}) in base, its narrow side across the "
            f"jaw (yaw {math.degrees(yaw):.0f} deg)")


def match_object(ext: Extraction, seen: WorldState, tolerance: float) -> Landmark:
    """The detected object standing where the recording grasps; refused when there is none."""
    x, y = ext.object_pose[:2]
    objects = sorted((math.hypot(lm.position[0] - x, lm.position[1] - y), lm.name, lm)
                     for lm in seen.landmarks.values() if lm.kind == KIND_OBJECT)
    if not objects or objects[0][0] > tolerance:
        seen_text = ", ".join(f"{lm.name} ({lm.type}) at ({lm.position[0]:.3f}, "
                              f"{lm.position[1]:.3f})" for _, _, lm in objects) or "nothing"
        raise RecordingRefused(SCENE, f"the recording grasps {where_to_put(ext)}, but "
                                      f"perception sees no object within {tolerance * 100:.0f} "
                                      f"cm of it (it sees {seen_text}): put it there and learn "
                                      f"again")
    return objects[0][2]


def _nearest_position(scene: List[Landmark], point, within: float) -> Optional[str]:
    best = sorted((math.hypot(lm.position[0] - point[0], lm.position[1] - point[1]), lm.name)
                  for lm in scene if lm.kind == KIND_POSITION)
    return best[0][1] if best and best[0][0] <= within else None


def recorded_demonstration(ext: Extraction, action: str, cell, obj: Landmark,
                           grasp_distance: float) -> Tuple[Demonstration, List[str]]:
    """The recording as a Demonstration over the scene it was made on (keyframes relative to
    its landmarks by name; before/after are left for perception to fill)."""
    notes: List[str] = []
    object_type = ext.object_type
    scene = ext.scene(cell, obj.name)
    threshold = cell.perception["on_position_threshold"]
    x, y = ext.object_pose[:2]
    pick = _nearest_position(scene, (x, y), threshold)
    place = _nearest_position(scene, ext.release_point, threshold)
    if pick is None:
        notes.append(f"the {object_type} did not stand on a table position when it was grasped: "
                     f"the poses after the grasp are relative to the nearest landmark")
    if place is None:
        notes.append("the release is not over a table position: the poses around it are "
                     "relative to the nearest landmark")
    recorder = DemonstrationRecorder(max(grasp_distance, 0.05))
    recorder.start(action, ext.arm, WorldState(scene))
    reference = {OBJECT: obj.name, PICK: pick or "", PLACE: place or ""}
    for step in ext.steps:
        if step.candidate is not None:
            c = step.candidate
            recorder.save_pose(ext.arm, c.tool, c.joints, reference.get(c.role, ""))
        else:
            recorder.gripper(ext.arm, step.gripper_command, step.gripper_position, step.tool,
                             held_hint=obj.name if step.gripper_command == GRIPPER_CLOSE else "")
    demo = recorder.demo
    recorder.abort()
    return demo, notes
