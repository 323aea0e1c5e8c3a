"""Every recorded real demonstration replays into the simulator and does what it did for real."""
import glob
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from iropro import package_path, workcell
from iropro.sim.replay import DemoReplay, gripper_events, load_demo
from iropro.yamlio import InputError

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
CELL = workcell.load()
NEAR = CELL.perception["on_position_threshold"]     # 7 cm: "on a position" for perception
# Where each recording's object was finally put (the study task: posB -> posM; one participant
# re-did the grasp and put the roof by posC).
FINAL = {
    "Participant14-interop-traj-move-electric-roof-5c10d0126fbe3c0c0872736a-20181212-103800.csv":
        "posC",
}


def dist_xy(a, name):
    x, y = CELL.positions[name]
    return float(np.hypot(a[0] - x, a[1] - y))


def test_all_shared_recordings_are_here():
    assert len(DEMOS) == 15


@pytest.fixture(scope="module", params=DEMOS, ids=[os.path.basename(d)[:40] for d in DEMOS])
def replayed(request):
    demo = load_demo(request.param)
    r = DemoReplay(demo, CELL)
    try:
        yield os.path.basename(request.param), demo, r.run()
    finally:
        r.close()


def test_replay_moves_the_object_to_where_it_was_released(replayed):
    name, demo, out = replayed
    assert demo.object_type == ("roof" if "electric" in name else "base")
    assert out["sim_grasps"] >= 1
    final, release = out["object_final_xyz"], out["releases"][-1]["gripper_xyz"]
    assert float(np.hypot(final[0] - release[0], final[1] - release[1])) < 0.03
    # resting upright on the (fitted) table
    half_height = CELL.object_types[demo.object_type].size[2] / 2
    assert final[2] - out["table_z"] == pytest.approx(half_height, abs=0.004)


def test_grasps_and_releases_are_at_the_task_positions(replayed):
    name, _, out = replayed
    for g in out["grasps"]:
        assert dist_xy(g["gripper_xyz"], "posB") < NEAR, g
    assert dist_xy(out["releases"][-1]["gripper_xyz"], FINAL.get(name, "posM")) < NEAR
    assert dist_xy(out["object_final_xyz"], FINAL.get(name, "posM")) < NEAR
    for r in out["releases"][:-1]:                   # a re-done grasp lets go where it started
        assert dist_xy(r["gripper_xyz"], "posB") < 0.1


def test_claw_recordings_show_one_hold_per_grasp():
    for path in DEMOS:
        demo = load_demo(path)
        kinds = [e.kind for e in gripper_events(demo)]
        assert kinds[0] == "grasp" and kinds[-1] == "release"
        assert kinds == ["grasp", "release"] * (len(kinds) // 2), path


def test_the_command_prints_one_json_line():
    path = [d for d in DEMOS if "Participant16" in d and "vacuum" in d][0]
    script = package_path("scripts", "replay_demo")
    r = subprocess.run([sys.executable, script, path, "--json", "--speed", "0"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1
    out = json.loads(lines[0])
    assert set(out) >= {"grasps", "releases", "object_final_xyz"}
    assert len(out["grasps"]) == 1 and len(out["grasps"][0]["gripper_xyz"]) == 3
    assert isinstance(out["grasps"][0]["t"], float)


@pytest.mark.parametrize("text, words", [
    ("time,left_s0\n0,1\n", [":1:", "missing column"]),
    (None, ["not a number", ":3:", "left_e1"]),
    ("", ["empty"]),
])
def test_bad_recordings_say_where(tmp_path, text, words):
    header = open(DEMOS[0]).readline()
    if text is None:
        good = open(DEMOS[0]).readlines()[1]
        cols = header.strip().split(",")
        bad = good.strip().split(",")
        bad[cols.index("left_e1")] = "oops"
        text = header + good + ",".join(bad) + "\n"
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        load_demo(str(f))
    for w in words:
        assert w in str(e.value), str(e.value)


def test_bad_recording_through_the_command(tmp_path):
    f = tmp_path / "x-move-vacuum-base.csv"
    f.write_text("time\n")
    r = subprocess.run([sys.executable, package_path("scripts", "replay_demo"), str(f), "--json"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "missing column" in r.stderr and r.stdout == ""
