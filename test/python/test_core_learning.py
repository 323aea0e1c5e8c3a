"""Learning an action from a recording through the teaching core, without ROS.

The robot is a small table world whose arms are Baxter's (real forward and inverse kinematics):
a trajectory puts the arm at its last point, the hand is where forward kinematics says, closing
the gripper takes the box at the tool point. Perception reports boxes like segmentation does.
So learn_recording really detects, re-enacts the recording's keyframes through IK, detects the
result and infers the action; the simulator tests (test/ros/test_learn_demo.py) do the same on
physics."""
import glob
import math
import os

import pytest
from core_helpers import CELL, PAD_TOP, BaxterTable, baxter_core

from iropro import recording
from iropro.core import keyframe_extraction as kx
from iropro.core.errors import CoreError
from iropro.core.from_recording import SCENE, RecordingRefused
from iropro.domain import Predicate
from iropro.kinematics import ArmKinematics

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
ROOF = [d for d in DEMOS if "Participant16" in d and "roof" in d][0]
BASE = [d for d in DEMOS if "Participant11" in d and "vacuum" in d][0]
P = Predicate


@pytest.fixture(scope="module")
def kin():
    k = {a: ArmKinematics(a) for a in ("left", "right")}
    yield k
    for m in k.values():
        m.close()


def recorded_spot(kin, path):
    ext = kx.KeyframeExtractor(CELL, kin).extract(recording.read_csv(path))
    x, y, _, yaw = ext.object_pose
    return ext, x, y, yaw


def nearest_position(x, y):
    return min(CELL.positions,
               key=lambda n: math.hypot(CELL.positions[n][0] - x, CELL.positions[n][1] - y))


@pytest.mark.parametrize("path, obj_type", [(ROOF, "roof"), (BASE, "base")])
def test_a_recording_becomes_the_thesis_move(tmp_path, kin, path, obj_type):
    ext, x, y, yaw = recorded_spot(kin, path)
    world = BaxterTable(kin, [(obj_type, x, y, yaw)])
    core = baxter_core(tmp_path / 'core.db', kin, world)
    r = core.learn_recording(path)
    a = r.action
    name = "move-electric-roof" if obj_type == "roof" else "move-vacuum-base"
    assert a.name == name and a.arm == ext.arm
    assert [(p.name, p.type) for p in a.parameters] == [
        ("?obj", obj_type), ("?from", "position"), ("?to", "position")]
    assert set(a.preconditions) == {P("on", ("?obj", "?from")), P("clear", ("?to",))}
    assert P("on", ("?obj", "?to")) in a.effects and P("clear", ("?from",)) in a.effects
    # keyframes bound to the parameters, gripper steps where the recording had them
    refs = [k.reference for k in a.keyframes if k.kind == "pose"]
    assert refs[0] == "?obj" and refs[-1] == "?to" and "?from" in refs
    assert [k.gripper_command for k in a.keyframes if k.kind == "gripper"] == ["close", "open"]
    assert len(a.keyframes) == len(ext.steps) and r.keyframes == len(ext.steps)
    # the re-enactment really moved the box from posB to posM, onto its centre (the person let
    # go a few centimetres off it: the place poses are centred)
    (t, bx, by, floor, _), = world.boxes.values()
    assert nearest_position(bx, by) == "posM" and floor == pytest.approx(PAD_TOP)
    mx, my = CELL.positions["posM"]
    assert math.hypot(bx - mx, by - my) < 0.012
    assert math.dist(ext.release_point[:2], (mx, my)) > 0.015    # the recording was not
    assert any(line.startswith("keyframe 1: approach") for line in r.report)
    assert "demonstrated with: obj = obj1, from = posB, to = posM" in r.lines
    # stored: the action and its demonstration (with the two detected states)
    again = core.open_action(name)
    assert again.action.keyframes == a.keyframes


def test_the_learned_action_moves_the_object_to_another_place(tmp_path, kin):
    """The problem it was not recorded on: the base from posA to posB (recorded posB -> posM)."""
    ext, x, y, yaw = recorded_spot(kin, BASE)
    world = BaxterTable(kin, [("base", x, y, yaw)])
    core = baxter_core(tmp_path / 'core.db', kin, world)
    core.learn_recording(BASE, name="move-base")
    ax, ay = CELL.positions["posA"]
    world.boxes["b0"] = ["base", ax, ay, PAD_TOP, 0.0]
    core.add_problem("elsewhere")
    core.detect_initial_state("elsewhere")
    obj = [n for n, t in core._problem("elsewhere").objects.items() if t == "base"][0]
    core.edit_goal("elsewhere", P("on", (obj, "posB")))
    sol = core.solve("elsewhere").solution
    assert [(s.action, s.args) for s in sol.steps] == [("move-base", (obj, "posA", "posB"))]
    result = core.execute("elsewhere", check_perception=True)
    assert result.success, result.message
    (_, bx, by, floor, _), = world.boxes.values()
    assert nearest_position(bx, by) == "posB" and floor == pytest.approx(PAD_TOP)
    assert math.hypot(bx - CELL.positions["posB"][0], by - CELL.positions["posB"][1]) < 0.012


def test_a_second_learning_of_the_same_file_gets_a_new_name(tmp_path, kin):
    ext, x, y, yaw = recorded_spot(kin, ROOF)
    world = BaxterTable(kin, [("roof", x, y, yaw)])
    core = baxter_core(tmp_path / 'core.db', kin, world)
    core.learn_recording(ROOF)
    world.boxes["b0"] = ["roof", x, y, PAD_TOP, yaw]
    assert core.learn_recording(ROOF).action.name == "move-electric-roof-2"
    with pytest.raises(CoreError, match="already"):
        core.learn_recording(ROOF, name="move-electric-roof")


def test_no_object_where_the_recording_grasps_is_refused_with_where_to_put_it(tmp_path, kin):
    world = BaxterTable(kin, [("roof", *CELL.positions["posC"], 0.0)])
    core = baxter_core(tmp_path / 'core.db', kin, world)
    with pytest.raises(RecordingRefused) as e:
        core.learn_recording(ROOF)
    assert e.value.kind == SCENE and "put it there" in str(e.value) and "a roof at (0.7" in \
        str(e.value)
    assert core.list_actions().names == []          # nothing half-learned is left


def test_bad_recordings_are_refused_before_anything_moves(tmp_path, kin):
    world = BaxterTable(kin, [])
    core = baxter_core(tmp_path / 'core.db', kin, world)
    f = tmp_path / "no-grasp.csv"
    rec = recording.read_csv(ROOF)
    rec.gripper["left"][:] = 96.0
    recording.write_csv(str(f), rec)
    with pytest.raises(RecordingRefused) as e:
        core.learn_recording(str(f))
    assert e.value.kind == kx.NO_GRASP
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(RecordingRefused) as e:
        core.learn_recording(str(tmp_path / "empty.csv"))
    assert e.value.kind == recording.MALFORMED and "empty.csv:1:" in str(e.value)
    assert world.detections == 0 and core.list_actions().names == []


def test_an_object_a_little_elsewhere_is_learned_relative_to_where_it_was_recorded(
        tmp_path, kin):
    """4 cm off the recorded spot (within the 7 cm that counts as the same place): the poses
    are relative to where the recording had it, so the re-enactment takes it where it is."""
    ext, x, y, yaw = recorded_spot(kin, BASE)
    world = BaxterTable(kin, [("base", x + 0.04, y, yaw)])
    core = baxter_core(tmp_path / "core.db", kin, world)
    r = core.learn_recording(BASE)
    assert any("4.0 cm" in w and "where the recording had it" in w for w in r.warnings)
    (_, bx, by, _, _), = world.boxes.values()
    assert nearest_position(bx, by) == "posM"
    grasp = [k for k in r.action.keyframes if k.kind == "pose"][1]
    assert grasp.reference == "?obj"
    assert math.hypot(grasp.position[0], grasp.position[1]) < 0.01   # centred on the base
