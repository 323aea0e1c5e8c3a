"""Grasp physics: what each gripper can take, holding, releasing, stacking."""
import numpy as np
import pytest

from iropro import package_path, workcell
from iropro.sim import scene as scene_mod
from iropro.sim.simulator import Simulator

from sim_helpers import CELL, TABLE, load, move, pick, pose

CLAW_Z = TABLE + 0.012          # claw endpoint: fingertips 8 mm above the table
X, Y = 0.70, 0.0


@pytest.fixture(scope="module")
def sim():
    s = Simulator(CELL, camera=False)
    yield s
    s.close()


@pytest.fixture
def fresh(sim):
    sim.reset_robot()
    return sim


def cup_z(kind):
    return TABLE + CELL.object_types[kind].size[2] - 0.001     # lip 1 mm into the top


@pytest.mark.parametrize("kind, yaw, holds", [
    ("cube", 0.0, True),
    ("roof", 0.0, True),          # across its 6.7 cm (the gable ends)
    ("roof", 1.5708, True),       # across its 4 cm (the sloped sides), as in the recorded demos
    ("base", 0.0, False),         # the standard grasp closes along base y, where a base is 11 cm
])
def test_claw_holds_what_fits_between_its_fingers(fresh, kind, yaw, holds):
    load(fresh, f"objects: [{{name: o, type: {kind}, x: {X}, y: {Y}, yaw: {yaw}}}]")
    before = pose(fresh, "o")
    state = pick(fresh, "left", X, Y, CLAW_Z)
    lifted = pose(fresh, "o")[2] - before[2]
    assert state["holding"] is holds
    if holds:
        assert state["held_object"] == "o"
        assert lifted > 0.15                      # it came up with the gripper
        assert 0.0 < state["position"] < 100.0    # the fingers stopped on it
    else:
        assert lifted < 0.01 and state["held_object"] == ""


@pytest.mark.parametrize("kind, holds", [("cube", True), ("base", True), ("roof", False)])
def test_suction_holds_only_flat_tops(fresh, kind, holds):
    load(fresh, f"objects: [{{name: o, type: {kind}, x: {X}, y: {Y}}}]")
    before = pose(fresh, "o")
    state = pick(fresh, "right", X, Y, cup_z(kind))
    lifted = pose(fresh, "o")[2] - before[2]
    assert state["holding"] is holds
    assert bool(lifted > 0.15) == holds


def test_claw_closing_beside_an_object_or_in_the_air_holds_nothing(fresh):
    load(fresh, f"objects: [{{name: o, type: cube, x: {X}, y: {Y}}}]")
    assert not pick(fresh, "left", X, Y + 0.12, CLAW_Z)["holding"]      # beside it
    assert not pick(fresh, "left", X, Y, TABLE + 0.12)["holding"]       # above it
    assert np.linalg.norm(pose(fresh, "o")[:2] - (X, Y)) < 0.005


def test_claw_does_not_hold_what_is_narrower_than_its_closed_jaw():
    text = open(workcell.DEFAULT_PATH).read().replace(
        "  roof:\n    size: [0.04, 0.067, 0.05]", "  roof:\n    size: [0.02, 0.02, 0.05]")
    cell = workcell.load_text(text, "thin-peg-cell")
    s = Simulator(cell, camera=False)
    try:
        s.load_scene(scene_mod.load_text(f"objects: [{{name: peg, type: roof, x: {X}, y: {Y}}}]",
                                         cell))
        state = pick(s, "left", X, Y, CLAW_Z)
        assert not state["holding"]
        assert state["position"] < 3.0            # the fingers closed all the way past it
    finally:
        s.close()


def test_held_object_moves_with_the_gripper_and_stays_where_released(fresh):
    load(fresh, f"objects: [{{name: o, type: cube, x: {X}, y: {Y}}}]")
    assert pick(fresh, "left", X, Y, CLAW_Z)["holding"]
    offset = pose(fresh, "o") - fresh.tool_pose("left")[0]
    for target in ((0.62, 0.15, TABLE + 0.2), (0.80, 0.25, TABLE + 0.15)):
        move(fresh, "left", target)
        assert np.linalg.norm(pose(fresh, "o") - fresh.tool_pose("left")[0] - offset) < 0.005
    move(fresh, "left", (0.80, 0.25, CLAW_Z + 0.002))
    fresh.set_gripper("left", "open")
    fresh.advance(0.6)
    assert not fresh.gripper_state("left")["holding"]
    move(fresh, "left", (0.80, 0.25, TABLE + 0.25))
    placed = pose(fresh, "o")
    assert np.linalg.norm(placed[:2] - (0.80, 0.25)) < 0.01
    assert placed[2] == pytest.approx(TABLE + 0.025, abs=0.002)       # resting on the table
    fresh.advance(3.0)
    assert np.linalg.norm(pose(fresh, "o") - placed) < 0.001          # and stays put


def test_released_in_the_air_it_falls_to_the_table(fresh):
    load(fresh, f"objects: [{{name: o, type: base, x: {X}, y: {Y}}}]")
    assert pick(fresh, "right", X, Y, cup_z("base"))["holding"]
    move(fresh, "right", (0.66, -0.1, TABLE + 0.12))
    fresh.set_gripper("right", "open")
    fresh.advance(1.5)
    p = pose(fresh, "o")
    assert p[2] == pytest.approx(TABLE + 0.02, abs=0.003)
    assert np.linalg.norm(p[:2] - (0.66, -0.1)) < 0.03


def test_a_stack_of_four_cubes_stands_still(fresh):
    load(fresh, """objects:
  - {name: c1, type: cube, at: posM}
  - {name: c2, type: cube, on: c1}
  - {name: c3, type: cube, on: c2}
  - {name: c4, type: cube, on: c3}
  - {name: b1, type: base, at: posA}
  - {name: c5, type: cube, on: b1}
  - {name: r1, type: roof, on: c5}""")
    start = {lm.name: np.array(lm.position) for lm in fresh.ground_truth()}
    fresh.advance(5.0)
    for lm in fresh.ground_truth():
        assert np.linalg.norm(np.array(lm.position) - start[lm.name]) < 0.001, lm.name
        lin, ang = fresh.world.p.getBaseVelocity(fresh.world.objects[lm.name].body)
        assert np.linalg.norm(lin) < 1e-3 and np.linalg.norm(ang) < 1e-2, lm.name   # no jitter
    assert pose(fresh, "c4")[2] == pytest.approx(TABLE + 0.175, abs=0.004)


def test_stacking_by_hand_with_the_suction_cup(fresh):
    load(fresh, """objects:
  - {name: a, type: cube, x: 0.66, y: -0.10}
  - {name: b, type: cube, x: 0.66, y: -0.25}""")
    assert pick(fresh, "right", 0.66, -0.25, cup_z("cube"))["holding"]
    move(fresh, "right", (0.66, -0.10, TABLE + 0.2))
    move(fresh, "right", (0.66, -0.10, TABLE + 0.1 + 0.004))
    fresh.set_gripper("right", "open")
    fresh.advance(0.5)
    move(fresh, "right", (0.66, -0.10, TABLE + 0.25))
    fresh.advance(2.0)
    top = pose(fresh, "b")
    assert top[2] == pytest.approx(TABLE + 0.075, abs=0.003)
    assert np.linalg.norm(top[:2] - (0.66, -0.10)) < 0.01


def test_gripper_commands_are_checked(fresh):
    with pytest.raises(ValueError, match="0 \\(closed\\) .. 100"):
        fresh.set_gripper("left", "position", 140.0)
    with pytest.raises(ValueError, match="suction"):
        fresh.set_gripper("right", "position", 50.0)
    with pytest.raises(ValueError, match="unknown gripper command"):
        fresh.set_gripper("left", "squeeze")
    with pytest.raises(ValueError, match="unknown arm"):
        fresh.set_gripper("middle", "open")
    s = fresh.set_gripper("left", "position", 40.0)
    fresh.advance(0.6)
    assert fresh.gripper_state("left")["position"] == pytest.approx(40.0, abs=1.0)
    assert s["kind"] == "claw" and fresh.gripper_state("right")["kind"] == "suction"


def test_supply_refills_once_taken_and_cubes_rest_on_the_shelf_board(fresh):
    """The shelf scene: the next cube appears at posC only once the last one is lifted away; a
    cube let go over the board rests on the board's top, a second touching it and a third on it
    stay where they were put."""
    fresh.load_scene(scene_mod.load_file(package_path("config", "scenes", "shelf.yaml"), CELL))
    spot = CELL.positions["posC"]
    assert [lm.name for lm in fresh.ground_truth()] == ["cube1"]
    top = fresh.scene.boards[0].top
    turned = (0.7071068, -0.7071068, 0.0, 0.0)        # down, jaw closing along base x
    targets = [(0.53, 0.375, top), (0.53, 0.441, top), (0.53, 0.375, top + 0.05)]
    for k, (x, y, z) in enumerate(targets, start=1):
        fresh.set_gripper("left", "open")
        move(fresh, "left", (spot[0], spot[1], TABLE + 0.15), turned)
        move(fresh, "left", (spot[0], spot[1], CLAW_Z), turned)
        fresh.set_gripper("left", "close")
        fresh.advance(0.8)
        assert len(fresh.ground_truth()) == k             # nothing new while it stands there
        move(fresh, "left", (spot[0], spot[1], TABLE + 0.2), turned)
        fresh.advance(0.3)
        assert len(fresh.ground_truth()) == k + 1         # lifted away: the next one is fed
        move(fresh, "left", (x, y, z + 0.15), turned)
        move(fresh, "left", (x, y, z + 0.015), turned)
        fresh.set_gripper("left", "open")
        fresh.advance(0.6)
        move(fresh, "left", (x, y, z + 0.15), turned)
    fresh.advance(1.0)
    for k, (x, y, z) in enumerate(targets, start=1):
        assert np.linalg.norm(pose(fresh, f"cube{k}") - (x, y, z + 0.025)) < 0.003
    assert np.linalg.norm(pose(fresh, "cube4")[:2] - spot) < 0.001


def test_a_person_moves_one_object_and_the_rest_stays(fresh):
    load(fresh, """objects:
  - {name: c1, type: cube, at: posA}
  - {name: c2, type: cube, at: posB}
  - {name: b1, type: base, at: posM}""")
    before = pose(fresh, "c2")
    x, y = CELL.positions["posC"]
    lm = fresh.move_object("c1", x, y)
    assert np.allclose(lm.position[:2], (x, y), atol=0.005)
    assert lm.position[2] == pytest.approx(TABLE + 0.025, abs=0.004)       # on the table
    assert np.allclose(pose(fresh, "c2"), before, atol=1e-4)
    bx, by = CELL.positions["posM"]
    on_base = fresh.move_object("c1", bx, by)                               # onto the base
    assert on_base.position[2] == pytest.approx(TABLE + 0.04 + 0.025, abs=0.005)
    with pytest.raises(ValueError, match="no object 'c9'"):
        fresh.move_object("c9", x, y)
    with pytest.raises(ValueError, match="not on the table"):
        fresh.move_object("c1", 2.0, 0.0)
    load(fresh, f"objects: [{{name: k1, type: cube, x: {X}, y: {Y}}}]")
    assert pick(fresh, "left", X, Y, CLAW_Z)["holding"]
    with pytest.raises(ValueError, match="held by the left gripper"):
        fresh.move_object("k1", x, y)
