"""Perception of the work cell's piles on the simulator's own camera (no ROS): scenes rendered by
the simulated Kinect at the demo's 320x240, segmented by segment_pcd with the cell's settings,
typed and named by the core. Every object of the scenarios' stacks is found once, of its type,
on what it stands on, where the simulator put it; the robot's expected stack is confirmed when
right and refuted (not copied) when wrong."""
import json
import math
import os
import subprocess

import pytest
from sim_helpers import CELL

from iropro.core.world import WorldStateBuilder
from iropro.sim import random_scenes
from iropro.sim import scene as scene_mod

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BENCH = os.path.join(ROOT, "bench")


def _bench():
    import importlib.util
    spec = importlib.util.spec_from_file_location("perception_sim",
                                                  os.path.join(BENCH, "perception_sim.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def bench():
    mod = _bench()
    if mod.find_segment_pcd() is None:
        pytest.skip("segment_pcd is not built")
    return mod


@pytest.fixture(scope="module")
def sim():
    from iropro.sim.simulator import Simulator
    s = Simulator(CELL, camera=True, camera_width=320, camera_height=240)
    yield s
    s.close()


def perceive(bench, sim, tmp_path, scene, prior=None):
    """Load, settle, render, segment: (truth by name, perception, segment_pcd's result)."""
    sim.load_scene(scene)
    sim.advance(0.5)
    assert random_scenes.settled(sim, scene) is None
    frame = sim.camera.capture()
    pcd = str(tmp_path / "frame.pcd")
    bench.write_pcd(pcd, frame.xyz, frame.rgb)
    extra = []
    if prior is not None:
        path = tmp_path / "prior.json"
        path.write_text(json.dumps(prior))
        extra = ["--prior", str(path)]
    result = bench.segment(bench.find_segment_pcd(), pcd, CELL.camera, 1, extra)
    truth = {}
    for lm in sim.ground_truth():
        placed = next(o for o in scene if o.name == lm.name)
        truth[lm.name] = {"type": lm.type, "center": lm.position, "size": lm.size,
                          "yaw": bench.yaw_of(lm.orientation), "support": placed.support}
    perception = WorldStateBuilder(CELL).build(bench.detections_of(result))
    return truth, perception, result


def check_exact(bench, truth, perception, result):
    s = bench.score_scene(truth, perception, 0.015)
    notes = "\n".join(f"  {o.get('type')} {o['center']} {o.get('note', '')}"
                      for o in result["objects"])
    assert s["stacks"], f"{s['found']} found of {s['objects']}:\n{notes}"
    for err, _ in s["errors"]:
        assert err < 0.012, notes
    return s


SCENES = {
    # the scenarios' stacks, as their files set them (scenarios/*.yaml)
    "house squarely on posB": """objects:
  - {name: b1, type: base, at: posB}
  - {name: k1, type: cube, on: b1}
  - {name: r1, type: roof, on: k1, yaw: 1.5708}
""",
    "house turned 2 deg, roof along the base": """objects:
  - {name: b1, type: base, at: posM, yaw: 0.035}
  - {name: k1, type: cube, on: b1}
  - {name: r1, type: roof, on: k1}
""",
    "tower of four flush cubes": """objects:
  - {name: c1, type: cube, at: posB}
  - {name: c2, type: cube, on: c1}
  - {name: c3, type: cube, on: c2}
  - {name: c4, type: cube, on: c3}
""",
    "cube on a base turned 1.5 deg, and a roof apart": """objects:
  - {name: b1, type: base, at: posA, yaw: -0.026}
  - {name: k1, type: cube, on: b1}
  - {name: r1, type: roof, at: posC, yaw: 1.5708}
""",
    "roof on a cube, roof on a base, a base alone": """objects:
  - {name: k1, type: cube, at: posM}
  - {name: r1, type: roof, on: k1}
  - {name: b2, type: base, at: posC}
  - {name: r2, type: roof, on: b2}
  - {name: b3, type: base, at: posA, yaw: 0.3}
""",
    "the demo's start: a cube, a base and a roof on the pads": """objects:
  - {name: c0, type: cube, at: posC}
  - {name: b0, type: base, at: posA}
  - {name: r0, type: roof, at: posM, yaw: 0.8}
""",
}


@pytest.mark.parametrize("name", list(SCENES))
def test_the_scenarios_stacks_come_apart_into_their_objects(bench, sim, tmp_path, name):
    scene = scene_mod.load_text(SCENES[name], CELL)
    truth, perception, result = perceive(bench, sim, tmp_path, scene)
    check_exact(bench, truth, perception, result)
    # every typed object says why, and the boxes are the types' own
    for o in result["objects"]:
        assert o["type"] in CELL.object_types and o["note"].startswith(o["type"] + ":")
        ref = sorted(CELL.object_types[o["type"]].size[:2])
        assert sorted(o["size"][:2]) == pytest.approx(ref, abs=1e-6)


@pytest.mark.parametrize("seed", [3, 17, 22, 101, 236])
def test_random_piles_turned_and_shifted(bench, sim, tmp_path, seed):
    scene, spec = random_scenes.random_scene(CELL, seed)
    assert any(len(p) >= 2 for p in spec.piles)
    truth, perception, result = perceive(bench, sim, tmp_path, scene)
    check_exact(bench, truth, perception, result)


def _expected(truth, change=None):
    out = []
    for name, t in truth.items():
        t = dict(t, **(change or {}).get(name, {}))
        out.append({"name": name, "type": t["type"], "center": list(t["center"]),
                    "size": list(t["size"]), "yaw": t["yaw"]})
    return out


def test_the_expected_stack_is_confirmed_when_right_and_refuted_when_wrong(bench, sim, tmp_path):
    scene = scene_mod.load_text(SCENES["tower of four flush cubes"], CELL)
    truth, perception, result = perceive(bench, sim, tmp_path, scene, prior=_expected(truth_of(
        sim, scene)))
    check_exact(bench, truth, perception, result)
    assert any("as the robot expected" in o["note"] for o in result["objects"])
    # the robot believes the second cube is a base: the points refute it, nothing is copied
    wrong = _expected(truth, {"c2": {"type": "base", "size": [0.04, 0.11, 0.04]}})
    truth, perception, result = perceive(bench, sim, tmp_path, scene, prior=wrong)
    check_exact(bench, truth, perception, result)
    assert any("which the" in o["note"] and "refute" in o["note"] for o in result["objects"])
    # the robot believes there is a fifth cube: there is none
    fifth = _expected(truth)
    top = max(truth.values(), key=lambda t: t["center"][2])
    fifth.append({"name": "c5", "type": "cube", "size": [0.066, 0.066, 0.05], "yaw": 0.0,
                  "center": [top["center"][0], top["center"][1], top["center"][2] + 0.05]})
    truth, perception, result = perceive(bench, sim, tmp_path, scene, prior=fifth)
    check_exact(bench, truth, perception, result)


def truth_of(sim, scene):
    sim.load_scene(scene)
    sim.advance(0.5)
    out = {}
    for lm in sim.ground_truth():
        out[lm.name] = {"type": lm.type, "center": lm.position, "size": lm.size,
                        "yaw": math.atan2(2 * (lm.orientation[3] * lm.orientation[2]),
                                          1 - 2 * lm.orientation[2] ** 2)}
    return out


def test_segment_pcd_refuses_a_bad_prior_and_what_is_no_pcd_naming_the_file(bench, tmp_path):
    cloud = os.path.join(ROOT, "test", "data", "clouds", "test6.pcd")
    bad = tmp_path / "prior.yaml"
    bad.write_text("- {name: c1, center: [0.6, 0.0]}\n")
    out = subprocess.run([bench.find_segment_pcd(), cloud, "--prior", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and str(bad) in out.stderr and "type" in out.stderr
    for text in ("", "# a README, not a cloud\n"):
        pcd = tmp_path / "not.pcd"
        pcd.write_text(text)
        out = subprocess.run([bench.find_segment_pcd(), str(pcd)], capture_output=True, text=True)
        assert out.returncode == 2 and str(pcd) in out.stderr, out.stderr
