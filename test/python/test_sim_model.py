"""The robot and cell models: the committed URDFs are the generator's; numbers from the docs."""
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from iropro import package_path
from iropro.sim import model

URDF = package_path("urdf", "baxter.urdf")


def joints():
    root = ET.parse(URDF).getroot()
    return {j.get("name"): j for j in root.findall("joint")}


def test_committed_urdfs_are_up_to_date():
    script = package_path("urdf", "generate.py")
    r = subprocess.run([sys.executable, script, "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_arm_joint_limits_match_the_kinematics_doc():
    js = joints()
    expect = {"s0": (-1.70168, 1.70168, 1.5), "s1": (-2.147, 1.047, 1.5),
              "e0": (-3.05418, 3.05418, 1.5), "e1": (-0.05, 2.618, 1.5),
              "w0": (-3.059, 3.059, 4.0), "w1": (-1.5708, 2.094, 4.0),
              "w2": (-3.059, 3.059, 4.0)}
    for side in ("left", "right"):
        for s, (lo, hi, v) in expect.items():
            lim = js[f"{side}_{s}"].find("limit")
            assert js[f"{side}_{s}"].get("type") == "revolute"
            assert float(lim.get("lower")) == pytest.approx(lo)
            assert float(lim.get("upper")) == pytest.approx(hi)
            assert float(lim.get("velocity")) == pytest.approx(v)


def test_tree_has_head_pan_tool_frames_and_claw_fingers():
    js = joints()
    assert js["head_pan"].get("type") == "revolute"
    assert js["torso_t0"].get("type") == "fixed"
    for name, parent in (("left_endpoint", "left_gripper_base"),
                         ("right_endpoint", "right_gripper_base")):
        assert js[name].find("parent").get("link") == parent
    assert js["left_endpoint"].find("child").get("link") == "left_gripper"
    assert js["right_endpoint"].find("child").get("link") == "right_gripper"
    for f in ("l_gripper_l_finger_joint", "l_gripper_r_finger_joint"):
        assert js[f].get("type") == "prismatic"
    assert not any(n.startswith("r_gripper") for n in js)   # the right arm carries the cup


def test_claw_jaw_range_follows_from_the_finger_geometry():
    # slot 3, extended narrow fingers, soft tips: 2 x (0.008 + 0.01725 - 0.0045 - 0.0035)
    assert model.CLAW_GAP_CLOSED == pytest.approx(0.0345, abs=1e-6)
    assert model.CLAW_GAP_OPEN == pytest.approx(0.0345 + 2 * 0.020833, abs=1e-6)


def test_roof_has_a_gabled_top():
    v = model.roof_vertices((0.04, 0.067, 0.05))
    top = max(z for _, _, z in v)
    assert [x for x, _, z in v if z == top] == [0.0, 0.0]         # the ridge is a line, not a face
    assert max(abs(x) for x, _, _ in v) == pytest.approx(0.02)
    assert max(abs(y) for _, y, _ in v) == pytest.approx(0.0335)
