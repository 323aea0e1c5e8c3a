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
from . import geometry
from .demonstration import Demonstration, DemonstrationRecorder
from .errors import CoreError
from .keyframe_extraction import OBJECT, PICK, PLACE, Extraction

SCENE = "scene"                 # refusal kind: the object is not where the recording grasps it
UNREACHABLE = "unreachable"     # refusal kind: the robot could not re-enact it here
REENACTMENT = "reenactment"     # refusal kind: it did, but the object did not end as recorded
SAME_PLACE = 0.02               # m: perception sees the object where the recording had it ...
SAME_YAW = math.radians(20.0)   # ... turned no more than this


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


def recorded_scene(ext: Extraction, cell, obj: Landmark,
                   same_place: float = SAME_PLACE) -> Tuple[List[Landmark], str]:
    """The landmarks of the recording's cell: the table positions on the fitted table, and the
    object where the recording grasped it, on the fitted table.

    When perception sees the object where the recording had it (within same_place and
    SAME_YAW), the object's frame is the perceived one, raised or lowered onto the fitted
    table: keyframes are then relative to the object as the robot sees it, as for a live
    demonstration, so a perception that places a box a few millimetres off places it off in the
    same way when the action runs and the grasp lands where the person's did. An object that
    stands elsewhere gets the recording's own frame."""
    scene = [lm for lm in ext.scene(cell, obj.name) if lm.kind == KIND_POSITION]
    reconstructed = [lm for lm in ext.scene(cell, obj.name) if lm.kind == KIND_OBJECT][0]
    x, y, _, yaw = ext.object_pose
    size = reconstructed.size
    off = math.hypot(obj.position[0] - x, obj.position[1] - y)
    turn = abs(geometry.wrap(
        geometry.canonical_yaw(geometry.yaw_of(obj.orientation), obj.size[0], obj.size[1]) -
        geometry.canonical_yaw(yaw, size[0], size[1])))
    turn = min(turn, math.pi - turn) if abs(size[0] - size[1]) > 1e-3 else turn
    if off <= same_place and turn <= SAME_YAW:
        dz = ext.table_z - (obj.position[2] - obj.size[2] / 2.0)
        scene.append(Landmark(obj.name, KIND_OBJECT, ext.object_type,
                              (obj.position[0], obj.position[1], obj.position[2] + dz),
                              obj.orientation, obj.size, obj.color, obj.frame))
        return scene, ""
    scene.append(reconstructed)
    return scene, (f"{obj.name} stands {off * 100:.1f} cm and {math.degrees(turn):.0f} deg from "
                   f"where the recording had it: the poses near it are taken relative to where "
                   f"the recording had it")


def after_object(seen: WorldState, expected: Landmark, within: float) -> Optional[Landmark]:
    """The detected object nearest (x-y) to where the robot believes it put `expected`."""
    objects = sorted((math.hypot(lm.position[0] - expected.position[0],
                                 lm.position[1] - expected.position[1]), lm.name, lm)
                     for lm in seen.landmarks.values() if lm.kind == KIND_OBJECT)
    return objects[0][2] if objects and objects[0][0] <= within else None


def renamed_objects(seen: WorldState, found: Landmark, name: str,
                    type_name: str) -> List[Landmark]:
    """The detected objects with `found` named `name` and typed `type_name` (an object that
    had that name gives it up for found's old one)."""
    out = []
    for lm in seen.landmarks.values():
        if lm.kind != KIND_OBJECT:
            continue
        if lm is found:
            out.append(Landmark(name, KIND_OBJECT, type_name, lm.position, lm.orientation,
                                lm.size, lm.color, lm.frame, lm.point_count))
        elif lm.name == name:
            out.append(Landmark(found.name, lm.kind, lm.type, lm.position, lm.orientation,
                                lm.size, lm.color, lm.frame, lm.point_count))
        else:
            out.append(lm)
    return out


def recorded_demonstration(ext: Extraction, action: str, cell, obj: Landmark,
                           grasp_distance: float) -> Tuple[Demonstration, List[str]]:
    """The recording as a Demonstration over the scene it was made on (keyframes relative to
    its landmarks by name; before/after are left for perception to fill).

    The pick and the place are centred: a person puts an object "on posM" a few centimetres
    off its centre (the study's participants by up to 5 cm, within the 7 cm that counts as on
    it), and replayed on another position that offset would carry over; so the poses relative
    to the place are shifted by where the object was let go from the place's centre, those
    relative to the pick by where it stood from the pick's centre (both said in the notes)."""
    notes: List[str] = []
    object_type = ext.object_type
    scene, note = recorded_scene(ext, cell, obj)
    if note:
        notes.append(note)
    by_name = {lm.name: lm for lm in scene}
    threshold = cell.perception["on_position_threshold"]
    here = by_name[obj.name].position
    pick = _nearest_position(scene, here, threshold)
    place = _nearest_position(scene, ext.release_point, threshold)
    if pick is None:
        notes.append(f"the {object_type} did not stand on a table position when it was grasped: "
                     f"the poses after the grasp are relative to the nearest landmark")
    if place is None:
        notes.append("the release is not over a table position: the poses around it are "
                     "relative to the nearest landmark")
    shift = {OBJECT: (0.0, 0.0), PICK: (0.0, 0.0), PLACE: (0.0, 0.0)}
    if pick is not None:
        d = (here[0] - by_name[pick].position[0], here[1] - by_name[pick].position[1])
        shift[PICK] = (-d[0], -d[1])
        if math.hypot(*d) > 0.005:
            notes.append(f"the {object_type} stood {math.hypot(*d) * 100:.1f} cm from {pick}'s "
                         f"centre: the poses relative to {pick} after the grasp are centred")
    if place is not None:
        let_go = _let_go_at(ext, scene, obj.name, grasp_distance)
        if let_go is not None:
            d = (let_go[0] - by_name[place].position[0], let_go[1] - by_name[place].position[1])
            shift[PLACE] = (-d[0], -d[1])
            if math.hypot(*d) > 0.005:
                notes.append(f"the {object_type} was let go {math.hypot(*d) * 100:.1f} cm from "
                             f"{place}'s centre: the poses relative to {place} are centred, so "
                             f"the action puts it on the centre of where it goes")
    reference = {OBJECT: obj.name, PICK: pick or "", PLACE: place or ""}
    demo = _record(ext, action, scene, obj.name, reference, shift, grasp_distance)
    return demo, notes


def _shifted(pose, d):
    (x, y, z), q = pose
    return (x + d[0], y + d[1], z), q


def _roles(ext: Extraction) -> List[str]:
    """Per step, the role its pose belongs to (a gripper step: the pose just before it)."""
    out, last = [], OBJECT
    for step in ext.steps:
        if step.candidate is not None:
            last = step.candidate.role
        out.append(last)
    return out


def _record(ext, action, scene, obj_name, reference, shift, grasp_distance):
    recorder = DemonstrationRecorder(max(grasp_distance, 0.05))
    recorder.start(action, ext.arm, WorldState(scene))
    for step, role in zip(ext.steps, _roles(ext)):
        d = shift.get(role, (0.0, 0.0))
        if step.candidate is not None:
            c = step.candidate
            recorder.save_pose(ext.arm, _shifted(c.tool, d), c.joints, reference.get(c.role, ""))
        else:
            recorder.gripper(ext.arm, step.gripper_command, step.gripper_position,
                             _shifted(step.tool, d) if step.tool is not None else None,
                             held_hint=obj_name if step.gripper_command == GRIPPER_CLOSE else "")
    demo = recorder.demo
    recorder.abort()
    return demo


def _let_go_at(ext, scene, obj_name, grasp_distance):
    """Where the object was when the gripper let go (x, y), carried with the hand."""
    recorder = DemonstrationRecorder(max(grasp_distance, 0.05))
    recorder.start("probe", ext.arm, WorldState(scene))
    for step in ext.steps:
        if step.candidate is not None:
            recorder.save_pose(ext.arm, step.candidate.tool, step.candidate.joints, "base")
        else:
            recorder.gripper(ext.arm, step.gripper_command, step.gripper_position, step.tool,
                             held_hint=obj_name if step.gripper_command == GRIPPER_CLOSE else "")
            if step.gripper_command != GRIPPER_CLOSE:
                lm = {lm.name: lm for lm in recorder.estimates()}[obj_name]
                recorder.abort()
                return lm.position[:2]
    recorder.abort()
    return None
