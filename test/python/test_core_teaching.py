"""Teaching: landmark frames, recording a demonstration, and inferring the thesis's move."""
import math

import numpy as np
import pytest
from core_helpers import CELL, PAD_TOP, at, tool_above

from iropro import pddl
from iropro.core import geometry
from iropro.core.demonstration import DemonstrationRecorder, Demonstration
from iropro.core.errors import CoreError
from iropro.core.inference import changed_facts, infer_action, role_names
from iropro.core.world import ObjectTracker, WorldStateBuilder
from iropro.domain import Predicate

P = Predicate
VOCAB = CELL.vocabulary()

# Chapter 3.3's move, in valid PDDL (the thesis prints not(...) without its own parentheses).
THESIS_MOVE = """(define (domain iRoPro)
  (:requirements :strips :typing)
  (:types element position object - element cube base roof - object)
  (:predicates (clear ?e - element) (thin ?o - object) (flat ?e - element)
               (on ?o - object ?e - element) (stackable ?o - object ?e - element))
  (:action move
    :parameters (?o - object ?A - position ?B - position)
    :precondition (and (on ?o ?A) (clear ?o) (clear ?B))
    :effect (and (on ?o ?B) (clear ?A) (not (on ?o ?A)) (not (clear ?B)))))"""


# ---- frames ---------------------------------------------------------------------------------
def test_canonical_yaw_names_one_frame_per_box():
    # the same 4 x 11 cm footprint reported two ways gives one frame
    a = geometry.canonical_yaw(0.3, 0.04, 0.11)
    b = geometry.canonical_yaw(0.3 + math.pi / 2, 0.11, 0.04)
    c = geometry.canonical_yaw(0.3 + math.pi, 0.04, 0.11)
    assert a == pytest.approx(0.3) and b == pytest.approx(0.3) and c == pytest.approx(0.3)
    # a square repeats every 90 degrees
    assert geometry.canonical_yaw(0.2 + math.pi / 2, 0.066, 0.066) == pytest.approx(0.2)
    for yaw in np.linspace(-4, 4, 17):
        y = geometry.canonical_yaw(yaw, 0.05, 0.1)
        assert -math.pi / 2 < y <= math.pi / 2 + 1e-12


def test_relative_then_absolute_is_the_identity():
    lm = at("posB", "base", yaw=0.8)
    frame = geometry.landmark_frame(lm)
    pose = ((0.7, 0.05, 0.1), tuple(geometry.yaw_quaternion(0.3)))
    back = geometry.absolute(frame, geometry.relative(frame, pose))
    assert np.allclose(back[0], pose[0]) and geometry.angle_between(back[1], pose[1]) < 1e-9


def test_a_pose_above_a_pad_transfers_to_the_top_of_an_object():
    pad = [lm for lm in CELL.position_landmarks() if lm.name == "posC"][0]
    cube = at("posA", "cube")
    rel = geometry.relative(geometry.landmark_frame(pad), tool_above(pad, 0.06))
    on_cube = geometry.absolute(geometry.landmark_frame(cube), rel)
    assert on_cube[0][2] == pytest.approx(PAD_TOP + 0.05 + 0.06)
    assert on_cube[0][:2] == pytest.approx(cube.position[:2])


# ---- a recorded demonstration ---------------------------------------------------------------
def _scene(builder, where):
    return builder.build([at(where, "base")]).state


def demonstrate_move(builder=None, start="posA", goal="posC"):
    """A move of a base from start to goal, as a user would show it with the suction arm."""
    builder = builder or WorldStateBuilder(CELL, ObjectTracker())
    before = _scene(builder, start)
    obj = before.landmarks["obj1"]
    dest = before.landmarks[goal]
    rec = DemonstrationRecorder()
    rec.start("move", "right", before)
    seed = [0.1 * i for i in range(7)]
    refs = [rec.save_pose("right", tool_above(obj, 0.10), seed).reference,
            rec.save_pose("right", tool_above(obj, 0.0), seed).reference]
    rec.gripper("right", "close", 0, tool_above(obj, 0.0))
    lifted = tool_above(obj, 0.15)
    refs.append(rec.save_pose("right", lifted, seed).reference)
    refs.append(rec.save_pose("right", tool_above(dest, 0.04 + 0.08), seed).reference)
    place = tool_above(dest, 0.04)
    refs.append(rec.save_pose("right", place, seed).reference)
    rec.gripper("right", "open", 100, place)
    refs.append(rec.save_pose("right", tool_above(dest, 0.04 + 0.10), seed).reference)
    after = _scene(builder, goal)
    return rec.stop(after), refs


def test_poses_are_relative_to_the_nearest_landmark_but_never_the_held_object():
    demo, refs = demonstrate_move()
    # approach and grasp at the object; lifting it: the object is in the hand, so posA;
    # carrying and placing: posC; the retreat: the object, now put down on posC
    assert refs == ["obj1", "obj1", "posA", "posC", "posC", "obj1"]
    assert demo.held == ["", "", "obj1", "obj1", "obj1", "obj1", "", ""]
    grasp = demo.keyframes[1]
    assert grasp.position == pytest.approx((0, 0, 0), abs=1e-9)
    assert grasp.joint_seed == tuple(0.1 * i for i in range(7))
    assert [k.kind for k in demo.keyframes].count("gripper") == 2


def test_recorder_refusals_say_why():
    b = WorldStateBuilder(CELL, ObjectTracker())
    before = _scene(b, "posA")
    rec = DemonstrationRecorder()
    with pytest.raises(CoreError, match="no demonstration is running: start one first"):
        rec.save_pose("left", tool_above(before.landmarks["posA"], 0.1))
    with pytest.raises(CoreError, match="arm must be left or right, got 'middle'"):
        rec.start("move", "middle", before)
    rec.start("move", "left", before)
    with pytest.raises(CoreError, match="a demonstration of 'move' is already running"):
        rec.start("move", "left", before)
    with pytest.raises(CoreError, match=r"no landmark named 'posZ' .*known: obj1, posA, posB"):
        rec.save_pose("left", tool_above(before.landmarks["posA"], 0.1), reference="posZ")
    with pytest.raises(CoreError, match="gripper command must be open or close, got 'squeeze'"):
        rec.gripper("left", "squeeze")
    grasp = tool_above(before.landmarks["obj1"], 0.0)
    rec.gripper("left", "close", 0, grasp)
    with pytest.raises(CoreError, match="'obj1' is in the gripper"):
        rec.save_pose("left", grasp, reference="obj1")
    # an explicit reference is taken as given, and base means absolute
    assert rec.save_pose("left", grasp, reference="posB").reference == "posB"
    assert rec.save_pose("left", grasp, reference="base").position == pytest.approx(grasp[0])
    rec.stop(before)
    with pytest.raises(CoreError, match="no demonstration is running"):
        rec.stop(before)


def test_closing_on_nothing_is_noted():
    b = WorldStateBuilder(CELL, ObjectTracker())
    before = _scene(b, "posA")
    rec = DemonstrationRecorder()
    rec.start("grab-air", "left", before)
    rec.gripper("left", "close", 0, tool_above(before.landmarks["posC"], 0.2))
    demo = rec.stop(before)
    assert "closed with no object at the hand" in demo.notes[0]
    assert "no pose was saved" in demo.notes[1]


# ---- inference ------------------------------------------------------------------------------
def test_inference_is_the_set_difference_of_the_thesis():
    demo, _ = demonstrate_move()
    pre, eff = changed_facts(demo.before, demo.after)
    assert set(pre) == {P("on", ("obj1", "posA")), P("clear", ("posC",))}
    assert set(eff) == {P("on", ("obj1", "posC")), P("clear", ("posA",)),
                        P("on", ("obj1", "posA"), True), P("clear", ("posC",), True)}
    assert role_names(pre, eff) == {"obj1": "?obj", "posA": "?from", "posC": "?to"}


def _rename(action, mapping):
    return ({p.substitute(mapping) for p in action.preconditions},
            {e.substitute(mapping) for e in action.effects})


def test_a_demonstrated_move_is_the_thesis_move_once_the_user_adds_obj_is_clear():
    demo, _ = demonstrate_move()
    inf = infer_action("move", demo, VOCAB)
    a = inf.action
    assert [(p.name, p.type) for p in a.parameters] == [
        ("?obj", "base"), ("?from", "position"), ("?to", "position")]
    assert inf.bindings == {"?obj": "obj1", "?from": "posA", "?to": "posC"}
    thesis = pddl.read_domain(THESIS_MOVE)[0].action("move")
    pre, eff = _rename(thesis, {"?o": "?obj", "?A": "?from", "?B": "?to"})
    assert set(a.effects) == eff
    # what is not inferred is exactly what the thesis's users added: obj is clear
    assert pre - set(a.preconditions) == {P("clear", ("?obj",))}
    assert set(a.preconditions) < pre
    # keyframes now refer to parameters, not to the demo's landmarks
    assert [k.reference for k in a.keyframes if k.kind == "pose"] == \
        ["?obj", "?obj", "?from", "?to", "?to", "?obj"]
    assert a.arm == "right"


def test_a_second_demonstration_elsewhere_gives_the_same_action():
    one = infer_action("move", demonstrate_move(start="posA", goal="posC")[0], VOCAB)
    two = infer_action("move", demonstrate_move(start="posB", goal="posM")[0], VOCAB)
    assert one.action.parameters == two.action.parameters
    assert set(one.action.preconditions) == set(two.action.preconditions)
    assert set(one.action.effects) == set(two.action.effects)
    assert two.bindings == {"?obj": "obj1", "?from": "posB", "?to": "posM"}


def test_inference_refuses_incomplete_or_unchanged_demonstrations():
    b = WorldStateBuilder(CELL, ObjectTracker())
    s = _scene(b, "posA")
    with pytest.raises(CoreError, match="has no before-state: start the demonstration"):
        infer_action("move", Demonstration("move", "left"), VOCAB)
    with pytest.raises(CoreError, match="has no after-state: stop the demonstration"):
        infer_action("move", Demonstration("move", "left", before=s), VOCAB)
    with pytest.raises(CoreError, match="changed nothing the robot can see"):
        infer_action("move", Demonstration("move", "left", before=s, after=s.copy()), VOCAB)


def test_a_pose_relative_to_an_unmentioned_object_becomes_absolute():
    b = WorldStateBuilder(CELL, ObjectTracker())
    before = b.build([at("posA", "base"), at("posM", "cube")]).state
    rec = DemonstrationRecorder()
    rec.start("move", "right", before)
    near_cube = tool_above(before.landmarks["obj2"], 0.05)
    rec.save_pose("right", near_cube)                          # the cube: not part of the move
    rec.save_pose("right", tool_above(before.landmarks["obj1"], 0.0))
    rec.gripper("right", "close", 0, tool_above(before.landmarks["obj1"], 0.0))
    rec.save_pose("right", tool_above(before.landmarks["posC"], 0.05))
    rec.gripper("right", "open", 100, tool_above(before.landmarks["posC"], 0.05))
    after = b.build([at("posC", "base"), at("posM", "cube")]).state
    inf = infer_action("move", rec.stop(after), VOCAB)
    first = inf.action.keyframes[0]
    assert first.reference == "base" and first.position == pytest.approx(near_cube[0])
    assert "obj2, which the action does not mention" in inf.notes[0]
