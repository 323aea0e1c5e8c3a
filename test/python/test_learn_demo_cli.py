"""learn_demo refuses bad recordings at once, before any robot or simulator: exit 2, the reason
with file:line on stderr, and with --json a last line that says the kind. (Learning itself is
tested on the simulator: test/ros/test_learn_demo.py, bench/learn_demos.py.)"""
import glob
import json
import os
import subprocess
import sys

import pytest

from iropro import package_path, recording

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
ROOF = [d for d in DEMOS if "Participant16" in d and "roof" in d][0]
SCRIPT = package_path("scripts", "learn_demo")


def run(*args):
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:9")   # nothing may be contacted
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          timeout=120, env=env)


def edited(tmp_path, name, change):
    rec = recording.read_csv(ROOF)
    rec = change(rec) or rec
    return recording.write_csv(str(tmp_path / name), rec)


def no_grasp(rec):
    rec.gripper["left"][:] = 96.0


def cut_holding(rec):
    k = len(rec) // 2 + 200
    return recording.Recording(rec.source, rec.times[:k], {a: v[:k] for a, v in rec.joints.items()},
                               {a: v[:k] for a, v in rec.gripper.items()})


def two_arms(rec):
    k = len(rec) // 3
    rec.gripper["right"][k:k + 300] = 0.0          # the right cup on for 3 s as well


@pytest.mark.parametrize("name, change, kind, words", [
    ("nograsp.csv", no_grasp, "no_grasp", ["no grasp", "stays open"]),
    ("cut.csv", cut_holding, "truncated", ["still holding", "cut off"]),
    ("two.csv", two_arms, "two_arms", ["two arms act", "one arm"]),
])
def test_bad_recordings_are_refused_with_the_kind(tmp_path, name, change, kind, words):
    path = edited(tmp_path, name, change)
    r = run(path, "--json")
    assert r.returncode == 2, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["refusal"] == kind and out["action"] is None and out["verified"] is None
    assert set(out) >= {"action", "arm", "keyframes", "preconditions", "effects", "verified"}
    for w in words:
        assert w in r.stderr, r.stderr
    assert name in r.stderr


@pytest.mark.parametrize("data, words", [
    (b"", ["empty.csv:1:", "empty"]),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ["empty.csv:3:", "binary"]),
    (b"time,left_s0,left_s1\n0,1,2\n", ["empty.csv:1:", "missing column"]),
])
def test_malformed_files_say_file_and_line(tmp_path, data, words):
    f = tmp_path / "empty.csv"
    f.write_bytes(data)
    r = run(str(f), "--json")
    assert r.returncode == 2
    assert json.loads(r.stdout.strip().splitlines()[-1])["refusal"] == "malformed"
    for w in words:
        assert w in r.stderr, r.stderr


def test_a_cut_off_last_row_is_truncated(tmp_path):
    text = open(ROOF).read()
    f = tmp_path / "half.csv"
    f.write_text(text[: len(text) // 2].rsplit(",", 3)[0])        # ends inside a row
    r = run(str(f))
    assert r.returncode == 2 and "cut off" in r.stderr and r.stdout == ""


def test_an_unknown_position_is_refused(tmp_path):
    r = run(ROOF, "--verify", "--from", "posZ", "--json")
    assert r.returncode == 2 and "unknown position" in r.stderr, r.stderr
