"""The sweep check (iropro.core.clearance) and the executor's way over what a motion would hit."""
import numpy as np
import pytest

from core_helpers import (CELL, DOWN, GantryKinematics, RecordingArms, RecordingGripper,
                          tool_above)
from iropro.core import geometry
from iropro.core.clearance import CLAW, SweepCheck, points_in_boxes
from iropro.core.execution import MentalModel, PlanExecutor
from iropro.domain import (GRIPPER_CLOSE, KEYFRAME_GRIPPER, KEYFRAME_POSE, KIND_OBJECT,
                           KIND_POSITION, ActionModel, Keyframe, Landmark, WorldState)

CUBE = CELL.object_types["cube"].size
FLOOR = 0.0


def cube(name, x, y, level=0):
    return Landmark(name, KIND_OBJECT, "cube", (x, y, FLOOR + CUBE[2] * (level + 0.5)),
                    size=CUBE)


def gantry_q(pos, yaw=0.0):
    return [pos[0], pos[1], pos[2], yaw, 0.0, 0.0, 0.0]


def test_a_box_grown_by_the_margin_holds_the_points_next_to_it():
    box = cube("k", 0.7, 0.0)
    pts = np.array([[0.7 + CUBE[0] / 2 + 0.004, 0.0, 0.02]])
    assert points_in_boxes(pts, [box], 0.005) == [True]
    assert points_in_boxes(pts, [box], 0.003) == [False]
    turned = Landmark("t", KIND_OBJECT, "cube", box.position, geometry.yaw_quaternion(0.785),
                      size=CUBE)
    # a corner of the turned box reaches further along x than the side of the square one
    far = np.array([[0.7 + CUBE[0] / 2 * 1.35, 0.0, 0.02]])
    assert points_in_boxes(far, [turned], 0.0) == [True]
    assert points_in_boxes(far, [box], 0.0) == [False]


def test_a_sweep_through_a_tower_hits_it_and_a_sweep_over_it_does_not():
    kin = GantryKinematics()
    tower = [cube(f"t{i}", 0.76, 0.0, i) for i in range(3)]
    top = FLOOR + 3 * CUBE[2]
    check = SweepCheck()
    hand = check.hand_points("left")
    low = gantry_q((0.76, 0.25, top - 0.02))            # beside the tower, below its top
    other = gantry_q((0.76, -0.25, top - 0.02))
    assert "t2" in [b.name for b in check.hits(kin.fk, low, other, hand, tower)]
    high = gantry_q((0.76, 0.25, top + 0.03))
    high2 = gantry_q((0.76, -0.25, top + 0.03))
    assert check.hits(kin.fk, high, high2, hand, tower) == []
    # nothing in the way: nothing hit
    assert check.hits(kin.fk, gantry_q((0.5, 0.25, 0.1)), gantry_q((0.5, -0.25, 0.1)), hand,
                      tower) == []


def test_the_box_a_motion_ends_in_is_no_obstacle():
    kin = GantryKinematics()
    k = cube("k", 0.656, -0.02)
    check = SweepCheck()
    hand = check.hand_points("left")
    above = gantry_q((0.656, -0.02, FLOOR + CUBE[2] + 0.10))
    around = gantry_q((0.656, -0.02, FLOOR + CUBE[2] - 0.035))   # fingers around the cube
    assert check.hits(kin.fk, above, around, hand, [k]) == []
    assert check.hits(kin.fk, around, above, hand, [k]) == []


def test_how_far_the_hand_reaches_below_the_tool_point():
    down = tuple(DOWN)
    assert SweepCheck.height_above(CLAW, down) == pytest.approx(0.005, abs=1e-6)
    carried = np.array([[0.0, 0.0, 0.04]])              # a held object's corner 4 cm out
    assert SweepCheck.height_above(np.vstack([CLAW, carried]), down) == \
        pytest.approx(0.04, abs=1e-6)


def _executor(kin, arms):
    return PlanExecutor(None, CELL.vocabulary(), {"left": kin, "right": kin}, arms,
                        RecordingGripper())


def test_a_motion_that_would_sweep_through_a_tower_goes_over_it():
    """Tower-of-four's failure in miniature: the hand comes from beside a tower to a cube next
    to it, at the tower's height; the straight motion passes through the tower."""
    kin = GantryKinematics()
    tower = [cube(f"t{i}", 0.76, -0.01, i) for i in range(3)]
    k = cube("k", 0.656, -0.02)
    state = WorldState(tower + [k])
    top = FLOOR + 3 * CUBE[2]
    arms = RecordingArms(start=[0.85, 0.25, top - 0.03, 0, 0, 0, 0])
    ex = _executor(kin, arms)
    approach = tool_above(k, 0.10)
    rel = geometry.relative(geometry.landmark_frame(k), approach)
    kf = Keyframe("left", KEYFRAME_POSE, "k", *rel)
    action = ActionModel("reach", keyframes=[kf], arm="left")
    model = MentalModel(state)
    motions = ex.plan_step(action, {}, model.copy(), {}, [])
    assert len(motions) == 3, motions            # up, across above the tower, down
    (up, _, _), (over, _, _) = [(m.target[0], m.joints, m) for m in motions[:2]]
    assert up[2] > top and over[2] > top
    assert over[:2] == pytest.approx(approach[0][:2])
    assert motions[-1].target[0] == pytest.approx(approach[0])
    # the legs it runs are clear
    check = SweepCheck()
    hand = check.hand_points("left")
    legs = [arms.joints("left")] + [m.joints for m in motions]
    assert all(check.hits(kin.fk, a, b, hand, tower) == [] for a, b in zip(legs, legs[1:]))
    # without the tower in the way (a cube far off) the motion is as demonstrated
    clear = MentalModel(WorldState([k, cube("far", 0.4, 0.6)]))
    assert len(ex.plan_step(action, {}, clear, {}, [])) == 1


def test_what_the_hand_carries_is_checked_too():
    """A held cube hangs below the fingers: carried across at a height where the hand itself
    passes over a cube on the table, the held one would hit it."""
    kin = GantryKinematics()
    k = cube("k", 0.656, 0.25)
    held = cube("h", 0.656, -0.3)
    obstacle = cube("o", 0.656, -0.02)
    state = WorldState([k, held, obstacle])
    height = FLOOR + CUBE[2] + 0.02            # the fingertips 1.5 cm above the obstacle
    arms = RecordingArms(start=gantry_q((0.656, -0.3, FLOOR + CUBE[2] / 2)))
    ex = _executor(kin, arms)
    grasp = Keyframe("left", KEYFRAME_GRIPPER, gripper_command=GRIPPER_CLOSE)
    lift = Keyframe("left", KEYFRAME_POSE, "base", (0.656, -0.3, height), DOWN)
    across = Keyframe("left", KEYFRAME_POSE, "base", (0.656, 0.25, height), DOWN)
    hold = [Keyframe("left", KEYFRAME_POSE, "base", (0.656, -0.3, FLOOR + CUBE[2] / 2), DOWN),
            grasp, lift, across]
    model = MentalModel(state)
    motions = ex.plan_step(ActionModel("carry", keyframes=hold, arm="left"), {}, model.copy(),
                           {}, ["h"])
    poses = [m.target[0] for m in motions if m.target is not None]
    assert len(poses) > 3, poses                # the carry went over the obstacle
    # the held cube (its centre at the tool point) clears the obstacle's top by 2 cm
    assert max(p[2] for p in poses) - CUBE[2] / 2 == pytest.approx(FLOOR + CUBE[2] + 0.02)
    # the empty hand at that height passes: no way round is added
    empty = [Keyframe("left", KEYFRAME_POSE, "base", (0.656, -0.3, height), DOWN), across]
    arms2 = RecordingArms(start=gantry_q((0.656, -0.3, height)))
    ex2 = _executor(kin, arms2)
    motions2 = ex2.plan_step(ActionModel("pass", keyframes=empty, arm="left"), {},
                             MentalModel(WorldState([k, obstacle])), {}, [])
    assert len(motions2) == 2


def test_no_way_over_within_reach_goes_straight_with_a_note():
    kin = GantryKinematics(upper=(1.0, 0.9, 0.16, 3.0, 1, 1, 1))    # cannot rise over it
    tower = [cube(f"t{i}", 0.76, -0.01, i) for i in range(3)]
    k = cube("k", 0.656, -0.02)
    top = FLOOR + 3 * CUBE[2]
    arms = RecordingArms(start=[0.85, 0.25, top - 0.03, 0, 0, 0, 0])
    ex = _executor(kin, arms)
    approach = tool_above(k, 0.10)
    rel = geometry.relative(geometry.landmark_frame(k), approach)
    kf = Keyframe("left", KEYFRAME_POSE, "k", *rel)
    motions = ex.plan_step(ActionModel("reach", keyframes=[kf], arm="left"), {},
                           MentalModel(WorldState(tower + [k])), {}, [])
    assert len(motions) == 1
    assert any("passes close to" in n for n in ex.notes), ex.notes


def test_positions_are_no_obstacles():
    kin = GantryKinematics()
    pad = Landmark("posM", KIND_POSITION, "position", (0.656, -0.02, FLOOR - 0.0025),
                   size=(0.1, 0.1, 0.005))
    arms = RecordingArms(start=gantry_q((0.656, 0.3, FLOOR + 0.002)))
    ex = _executor(kin, arms)
    kf = Keyframe("left", KEYFRAME_POSE, "base", (0.656, -0.3, FLOOR + 0.002), DOWN)
    motions = ex.plan_step(ActionModel("slide", keyframes=[kf], arm="left"), {},
                           MentalModel(WorldState([pad])), {}, [])
    assert len(motions) == 1
