"""Keyframes from continuous recordings: the study's real recordings, and edited copies of them
that must be refused (no grasp, two arms, cut off, several moves) or that change one thing."""
import glob
import math
import os

import numpy as np
import pytest
from core_helpers import CELL

from iropro import recording
from iropro.core import keyframe_extraction as kx
from iropro.kinematics import ArmKinematics
from iropro.recording import RecordingError

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
ROOF = [d for d in DEMOS if "Participant16" in d and "roof" in d][0]
BASE = [d for d in DEMOS if "Participant11" in d and "vacuum" in d][0]
REDONE = [d for d in DEMOS if "103800" in d][0]      # re-did the grasp, put the roof by posC
NEAR = CELL.perception["on_position_threshold"]


@pytest.fixture(scope="module")
def extractor():
    kin = {a: ArmKinematics(a) for a in ("left", "right")}
    yield kx.KeyframeExtractor(CELL, kin)
    for k in kin.values():
        k.close()


@pytest.fixture(scope="module")
def extracted(extractor):
    return {p: extractor.extract(recording.read_csv(p)) for p in (ROOF, BASE, REDONE)}


def dist_xy(point, position):
    x, y = CELL.positions[position]
    return math.hypot(point[0] - x, point[1] - y)


def kinds(ext):
    return [s.kind for s in ext.steps]


# ---- the real recordings ------------------------------------------------------------------
def test_a_claw_recording_gives_approach_grasp_close_lift_place_release_open_retreat(extracted):
    ext = extracted[ROOF]
    assert ext.arm == "left" and ext.gripper == "claw" and ext.object_type == "roof"
    k = kinds(ext)
    assert k[:3] == [kx.APPROACH, kx.GRASP, kx.CLOSE]
    assert k[-3:] == [kx.RELEASE, kx.OPEN, kx.RETREAT]
    assert kx.LIFT in k and kx.PLACE_APPROACH in k
    assert k.index(kx.LIFT) < k.index(kx.PLACE_APPROACH)
    # the study task: taken at posB, let go at posM
    assert dist_xy(ext.object_pose, "posB") < NEAR
    assert dist_xy(ext.release_point, "posM") < NEAR
    # the approach is above the grasp, the retreat above the release
    poses = {s.kind: s.candidate for s in ext.steps if s.candidate is not None}
    assert poses[kx.APPROACH].tool[0][2] > poses[kx.GRASP].tool[0][2] + 0.03
    assert poses[kx.RETREAT].tool[0][2] > poses[kx.RELEASE].tool[0][2] + 0.03


def test_keyframes_are_relative_to_the_landmark_a_person_would_choose(extracted):
    ext = extracted[ROOF]
    roles = {s.kind: s.candidate.role for s in ext.steps if s.candidate is not None}
    assert roles[kx.APPROACH] == roles[kx.GRASP] == kx.OBJECT
    assert roles[kx.LIFT] == kx.PICK
    assert roles[kx.PLACE_APPROACH] == roles[kx.RELEASE] == roles[kx.RETREAT] == kx.PLACE


def test_the_claw_closes_fully_and_opens_as_wide_as_it_was(extracted):
    ext = extracted[ROOF]
    close = [s for s in ext.steps if s.kind == kx.CLOSE][0]
    opened = [s for s in ext.steps if s.kind == kx.OPEN][0]
    assert close.gripper_command == "close" and close.gripper_position == 0.0
    assert opened.gripper_command == "open" and 90 <= opened.gripper_position <= 100


def test_the_suction_grasp_is_where_the_cup_pressed_lowest(extracted, extractor):
    ext = extracted[BASE]
    assert ext.arm == "right" and ext.gripper == "suction" and ext.object_type == "base"
    grasp = [s.candidate for s in ext.steps if s.kind == kx.GRASP][0]
    # the cup's lowest rim point touched the base's top: 4 cm above the fitted table, less the
    # 2 mm press (the tool point itself is higher: the cup is tilted)
    low = extractor._cup_low(np.array(grasp.tool[0]), grasp.tool[1])
    assert low == pytest.approx(ext.table_z + 0.04 - 0.002, abs=0.002)
    assert grasp.time >= ext.grasp.time          # after the vacuum came on


def test_jitter_and_the_way_to_and_from_rest_are_dropped_with_reasons(extracted):
    ext = extracted[ROOF]
    whys = [c.why for c in ext.dropped]
    assert any("jitter" in w for w in whys)
    assert any("rested" in w for w in whys) and any("back to rest" in w for w in whys)
    # kept poses are never closer than min_separation unless the gripper turned
    s = kx.Settings()
    poses = ext.poses
    for a, b in zip(poses, poses[1:]):
        d = math.dist(a.tool[0], b.tool[0])
        assert d >= s.min_separation or a.kind in (kx.GRASP, kx.RELEASE) or \
            b.kind in (kx.GRASP, kx.RELEASE, kx.RETREAT, kx.APPROACH), (a.kind, b.kind, d)
    report = "\n".join(ext.report())
    assert "keyframe 1: approach" in report and "dropped:" in report


def test_a_redone_grasp_is_dropped_and_the_move_that_counts_is_learned(extracted):
    ext = extracted[REDONE]
    assert sum(1 for c in ext.dropped if "re-done" in c.why) == 2
    assert dist_xy(ext.release_point, "posC") < NEAR
    assert ext.grasp.time > 20.0                  # the second grasp, not the first
    # this one ends at the object: the retreat is made up straight above the release
    retreat = [s.candidate for s in ext.steps if s.kind == kx.RETREAT][0]
    release = [s.candidate for s in ext.steps if s.kind == kx.RELEASE][0]
    assert retreat.tool[0][:2] == pytest.approx(release.tool[0][:2])
    assert retreat.tool[0][2] == pytest.approx(release.tool[0][2] + kx.Settings().approach_height)
    assert any("made up" in n for n in ext.notes)


def test_the_table_is_fitted_under_the_grippers(extracted):
    # the real cell's table, as the replay fits it: the claw's at -0.19 .. -0.21, the cup's
    # at -0.17 .. -0.18 (config/workcell.yaml)
    assert -0.215 < extracted[ROOF].table_z < -0.185
    assert -0.185 < extracted[BASE].table_z < -0.165


def test_scene_of_the_recording(extracted):
    ext = extracted[ROOF]
    scene = {lm.name: lm for lm in ext.scene(CELL, "obj1")}
    assert set(scene) == set(CELL.positions) | {"obj1"}
    assert scene["obj1"].type == "roof"
    assert scene["obj1"].position[2] == pytest.approx(ext.table_z + 0.025)
    assert scene["posM"].position[2] == pytest.approx(ext.table_z + CELL.pad_size[2] / 2)


def test_action_names_from_file_names():
    assert kx.action_name_for(ROOF) == "move-electric-roof"
    assert kx.action_name_for("/tmp/my demo (2).csv") == "my-demo-2"
    assert kx.action_name_for("/tmp/2019.csv") == "learned-2019"
    assert kx.action_name_for("/r/move-base-20250102-101112.csv") == "move-base"


# ---- refusals: edited copies of a real recording ----------------------------------------
def _rec(path=ROOF):
    return recording.read_csv(path)


def _refused(extractor, rec):
    with pytest.raises(RecordingError) as e:
        extractor.extract(rec)
    return e.value


def test_no_grasp_is_refused(extractor):
    rec = _rec()
    rec.gripper["left"][:] = 96.0
    e = _refused(extractor, rec)
    assert e.kind == kx.NO_GRASP and "no grasp" in str(e) and "stays open" in str(e)


def test_two_arms_acting_is_refused(extractor):
    rec = _rec()
    k = len(rec) // 3
    rec.gripper["right"][k:k + 300] = 0.0          # the right cup on for 3 s as well
    e = _refused(extractor, rec)
    assert e.kind == kx.TWO_ARMS and "two arms" in str(e) and "right" in str(e)
    assert e.line == rec.line(k)


def test_cut_off_while_holding_is_refused(extractor):
    rec = _rec()
    release = [ev for ev in recording.gripper_events(rec, "left", "claw")
               if ev.kind == "release"][0]
    cut = release.index - 50
    short = recording.Recording(rec.source, rec.times[:cut],
                                {a: v[:cut] for a, v in rec.joints.items()},
                                {a: v[:cut] for a, v in rec.gripper.items()}, rec.lines[:cut])
    e = _refused(extractor, short)
    assert e.kind == recording.TRUNCATED and "still holding" in str(e) and "cut off" in str(e)


def test_cut_off_at_the_start_while_holding_is_refused(extractor):
    rec = _rec()
    grasp = recording.gripper_events(rec, "left", "claw")[0]
    cut = grasp.index + 100
    tail = recording.Recording(rec.source, rec.times[cut:] - rec.times[cut],
                               {a: v[cut:] for a, v in rec.joints.items()},
                               {a: v[cut:] for a, v in rec.gripper.items()}, rec.lines[cut:])
    e = _refused(extractor, tail)
    assert e.kind == recording.TRUNCATED and "already holding" in str(e)


def test_two_moves_are_refused(extractor):
    rec = _rec(REDONE)
    # make the first (re-done) grasp carry the roof far away: two real moves
    ev = recording.gripper_events(rec, "left", "claw")
    first_release = ev[1].index
    rec.joints["left"][first_release - 50:first_release + 50] = rec.joints["left"][
        [e.index for e in ev][3]]
    e = _refused(extractor, rec)
    assert e.kind == kx.SEVERAL_MOVES and "moved 2 times" in str(e)


def test_joints_that_are_not_radians_are_refused(extractor):
    rec = _rec()
    rec.joints["left"][100:, 1] = np.degrees(rec.joints["left"][100:, 1])
    e = _refused(extractor, rec)
    assert e.kind == recording.MALFORMED and "left_s1" in str(e) and e.line == rec.line(100)


# ---- the helpers ----------------------------------------------------------------------------
def test_simplify_keeps_the_corner_of_an_l_and_drops_a_wiggle():
    t = np.linspace(0, 1, 51)
    leg1 = np.stack([t, np.zeros_like(t), np.zeros_like(t)], axis=1)
    leg2 = np.stack([np.ones_like(t), t, np.zeros_like(t)], axis=1)
    path = np.concatenate([leg1, leg2[1:]])
    path[:, 2] += 0.005 * np.sin(np.arange(len(path)))       # 5 mm tremor
    keep = kx.simplify(path, 0.02)
    assert keep[0] == 0 and keep[-1] == len(path) - 1
    assert len(keep) == 3 and abs(keep[1] - 50) <= 1


def test_pauses_need_the_hand_still_long_enough():
    t = np.arange(0, 5, 0.02)
    speed = np.full_like(t, 0.2)
    speed[50:90] = 0.001          # 0.8 s still
    speed[150:160] = 0.001        # 0.2 s: a hesitation, not a pause
    assert kx.pauses(speed, t, 0, len(t) - 1, 0.015, 0.6) == [(50, 89)]


def test_smooth_keeps_the_length_and_a_constant():
    v = np.ones((10, 2))
    assert kx.smooth(v, 5).shape == (10, 2) and np.allclose(kx.smooth(v, 5), 1.0)
