"""Shelf completion without ROS: a demonstration read as pick + place, the plan of placements
(order, stacking heights, which demonstration), re-targeting, the run on the core's real
PlanExecutor (a gantry arm whose FK is exact) against a small stand-in world with a supply that
refills, the check against the grid, and every refusal."""
import math

import pytest
from core_helpers import (CELL, GantryKinematics, RecordingArms, RecordingGripper, tool_above)

from iropro.core import geometry
from iropro.core.demonstration import DemonstrationRecorder
from iropro.core.execution import PlanExecutor
from iropro.domain import KIND_OBJECT, KIND_POSITION, Landmark, WorldState
from iropro.yamlio import InputError
from iropro.shelf.completion import (PICK, PLACE, CompletionError, CompletionPlanner,
                                     ShelfCompleter, TargetCell, check_arrangement,
                                     drop_unreachable_rows, latest_demonstrations,
                                     place_demonstration, retarget,
                                     row_groups, supply_object)

CUBE = CELL.object_types["cube"].size
BOARD_TOP = -0.16
SUPPLY = (CELL.positions["posC"][0], CELL.positions["posC"][1],
          CELL.table.height + CUBE[2] / 2.0)


def cube(name, x, y, z):
    return Landmark(name, KIND_OBJECT, "cube", (x, y, z), (0, 0, 0, 1), CUBE)


def pads():
    return [Landmark(n, KIND_POSITION, "position", (x, y, CELL.table.height + 0.0025),
                     (0, 0, 0, 1), CELL.pad_size) for n, (x, y) in CELL.positions.items()]


BOARD_CENTRE = (0.68, 0.45)


def on_board(u, v, level=1):
    """A cube centre at (u, v) from the board's centre, on the board or stacked."""
    return (BOARD_CENTRE[0] + u, BOARD_CENTRE[1] + v, BOARD_TOP + (level - 0.5) * CUBE[2])


def demonstrate(place_xy, placed_name="obj2", lift=0.15, release_above=0.004, extra=()):
    """A user's pick from the supply (posC) and place on the board, keyframes relative to the
    nearest landmark, as the core records them; perception renames the placed cube."""
    before = WorldState(pads() + [cube("obj1", *SUPPLY)] + list(extra))
    rec = DemonstrationRecorder()
    rec.start("shelf_place", "left", before)
    obj = before.landmarks["obj1"]
    grasp = tool_above(obj, -CUBE[2] / 2.0)
    rec.save_pose("left", tool_above(obj, 0.10))
    rec.save_pose("left", grasp)
    rec.gripper("left", "close", 0, grasp)
    rec.save_pose("left", tool_above(obj, lift))
    dest = cube("dest", *on_board(*place_xy))
    rec.save_pose("left", tool_above(dest, 0.10))
    release = tool_above(dest, -CUBE[2] / 2.0 + release_above)
    rec.save_pose("left", release)
    rec.gripper("left", "open", 100, release)
    rec.save_pose("left", tool_above(dest, 0.10))
    after = WorldState(pads() + [cube(placed_name, *on_board(*place_xy)),
                                 cube("obj1", *SUPPLY)] + list(extra))
    return rec.stop(after)


class StandInWorld:
    """Where the cubes are: the executor's mental model says where the carried cube was let go;
    it falls onto the board or the cube under it; the supply refills (count permitting)."""

    def __init__(self, placed=(), supply_count=20):
        self.cubes = {lm.name: lm for lm in placed}
        self.n = 0
        self.left = supply_count
        self.feed()

    def feed(self):
        if self.left <= 0:
            return
        self.left -= 1
        self.n += 1
        self.cubes[f"s{self.n}"] = cube(f"s{self.n}", *SUPPLY)

    def perceive(self):
        return WorldState(pads() + list(self.cubes.values()))

    def settle(self, model: WorldState, moved: str):
        lm = model.landmarks[moved]
        x, y = lm.position[:2]
        floor = BOARD_TOP
        for other in self.cubes.values():
            if other.name != moved and geometry.xy_distance(other.position, (x, y)) < CUBE[0] / 2:
                floor = max(floor, other.position[2] + CUBE[2] / 2.0)
        self.cubes[moved] = cube(moved, x, y, floor + CUBE[2] / 2.0)
        self.feed()


class SettlingExecutor(PlanExecutor):
    def __init__(self, world, **kw):
        kin = GantryKinematics()
        super().__init__(None, CELL.vocabulary(), {"left": kin, "right": kin},
                         RecordingArms(), RecordingGripper(), 0.7, **kw)
        self.world = world

    def replay(self, keyframes, model, name="demonstration"):
        before = {n: lm.position for n, lm in model.state.landmarks.items()}
        result = super().replay(keyframes, model, name)
        if result.success:
            # the cube the hand carried: it was at the supply and is now elsewhere
            moved = [n for n, p in before.items() if
                     result.model.landmarks[n].kind == KIND_OBJECT and
                     geometry.xy_distance(p, SUPPLY) < 0.01 and
                     geometry.xy_distance(result.model.landmarks[n].position, SUPPLY) > 0.05]
            for n in moved:
                self.world.settle(result.model, n)
        return result


def grid(positions, occupied=()):
    return [TargetCell(i, p, occupied_by=occupied[i] if i < len(occupied) else "")
            for i, p in enumerate(positions)]


# ---- reading a demonstration -----------------------------------------------------------------
def test_a_demonstration_is_a_pick_half_and_a_place_half():
    d = place_demonstration(demonstrate((-0.1, -0.05)), "demo 1")
    assert d.picked == "obj1" and d.arm == "left"
    # the placed cube was renamed by perception: found where the hand let go
    assert d.placed.position == pytest.approx(on_board(-0.1, -0.05))
    assert d.pick_position == pytest.approx(SUPPLY)
    # above, at, close, lift (nearer the supply) | above the board, down, open, retreat
    assert d.phases == [PICK, PICK, PICK, PICK, PLACE, PLACE, PLACE, PLACE]


def test_retargeting_moves_the_place_half_by_the_cell_offset_and_swaps_the_supply_object():
    demo = demonstrate((-0.1, -0.05))
    d = place_demonstration(demo)
    cell = TargetCell(3, on_board(0.0, 0.02, level=2))
    kfs, target = retarget(d, cell, "s7", "T")
    assert target.kind == KIND_POSITION and target.position == cell.position
    state = WorldState(pads() + [cube("s7", *SUPPLY), target])
    ex = SettlingExecutor(None)
    offset = [c - p for c, p in zip(cell.position, d.placed.position)]
    for k, (kf, orig) in enumerate(zip(kfs, demo.keyframes)):
        if kf.kind != "pose":
            continue
        got = ex.target(kf, {}, state)[0]
        want = demo.tool_poses[k][0]
        if d.phases[k] == PLACE:
            assert kf.reference == "T"
            want = [w + o for w, o in zip(want, offset)]
        else:
            assert kf.reference == ("s7" if orig.reference == "obj1" else orig.reference)
        assert got == pytest.approx(want, abs=1e-9)


# ---- the plan ---------------------------------------------------------------------------------
def test_the_plan_builds_bottom_up_skips_occupied_cells_and_prefers_the_nearest_demo():
    d1 = place_demonstration(demonstrate((-0.1, -0.05)), "d1")
    d2 = place_demonstration(demonstrate((0.05, -0.05)), "d2")
    cells = grid([on_board(-0.1, -0.05), on_board(0.05, -0.05), on_board(0.05, -0.05, 2),
                  on_board(-0.1, -0.05, 2), on_board(-0.1, 0.02)], ["obj2", "obj3"])
    # a level-2 cell listed before a level-1 cell is moved after it
    plan = CompletionPlanner(BOARD_TOP, CUBE[2]).plan(cells, [d1, d2])
    assert [c.occupied_by for c in plan.occupied] == ["obj2", "obj3"]
    assert [(p.cell.index, p.level) for p in plan.placements] == [(4, 1), (2, 2), (3, 2)]
    assert [p.height for p in plan.placements] == pytest.approx([0.0, CUBE[2], CUBE[2]])
    assert plan.notes and "every level is built before" in plan.notes[0]
    assert [p.candidates for p in plan.placements] == [[0, 1], [1, 0], [0, 1]]
    assert plan.placements[1].offset == pytest.approx((0, 0, CUBE[2]))


def test_plan_refusals():
    d = place_demonstration(demonstrate((-0.1, -0.05)))
    planner = CompletionPlanner(BOARD_TOP, CUBE[2])
    with pytest.raises(CompletionError, match="no demonstration to re-run"):
        planner.plan(grid([on_board(0, 0)]), [])
    with pytest.raises(CompletionError, match="no cells"):
        planner.plan([], [d])
    with pytest.raises(CompletionError, match="below the board's top"):
        planner.plan(grid([(0.6, 0.4, BOARD_TOP - 0.05)]), [d])
    with pytest.raises(ValueError, match="positive"):
        CompletionPlanner(BOARD_TOP, 0.0)


def test_bad_demonstrations_are_refused_with_the_reason():
    before = WorldState(pads() + [cube("obj1", *SUPPLY)])
    rec = DemonstrationRecorder()
    rec.start("p", "left", before)
    rec.save_pose("left", tool_above(before.landmarks["obj1"], 0.1))
    with pytest.raises(CompletionError, match="never took an object"):
        place_demonstration(rec.stop(before))
    rec.start("p", "left", before)
    g = tool_above(before.landmarks["obj1"], -0.025)
    rec.save_pose("left", g)
    rec.gripper("left", "close", 0, g)
    rec.save_pose("left", tool_above(before.landmarks["obj1"], 0.1))
    with pytest.raises(CompletionError, match="never let go"):
        place_demonstration(rec.stop(before))
    # let go over the board, but perception sees nothing there
    demo = demonstrate((-0.1, -0.05))
    demo.after = WorldState(pads() + [cube("obj1", *SUPPLY)])
    with pytest.raises(CompletionError, match="no cube was seen where obj1 was let go"):
        place_demonstration(demo)
    demo.after = None
    with pytest.raises(CompletionError, match="not stopped"):
        place_demonstration(demo)


# ---- the run ---------------------------------------------------------------------------------
def run(cells, demos, world, **kw):
    ex = SettlingExecutor(world)
    completer = ShelfCompleter(ex, world.perceive, wait=lambda s: None, **kw)
    progress = []
    completer.feedback = progress.append
    plan = CompletionPlanner(BOARD_TOP, CUBE[2]).plan(cells, demos)
    return completer, plan, completer.run(plan, demos, cells), progress, ex


def test_a_2x2x2_grid_is_completed_from_one_demonstration_within_a_millimetre():
    demo = demonstrate((-0.12, -0.06))
    first = demo.after.landmarks["obj2"]
    d = place_demonstration(demo)
    x0, y0 = -0.12, -0.06
    cells = grid([on_board(x0 + dx, y0 + dy, lv) for lv in (1, 2)
                  for dx in (0.096, 0.0) for dy in (0.0, 0.096)], ["", "", "obj2"])
    cells = [TargetCell(c.index, c.position, occupied_by="obj2" if c.index == 2 else "")
             for c in cells]
    world = StandInWorld([first])
    _, plan, out, progress, ex = run(cells, [d], world)
    assert out.success, out.message
    assert len(out.placed) == 7 and out.check.max_error < 0.001
    assert "7/8" not in out.message and "8/8 cells within 1.0 cm" in out.message
    # stacks: each level-2 cube rests on the one below
    tops = sorted(round(lm.position[2], 4) for lm in world.cubes.values()
                  if lm.position[2] > BOARD_TOP)
    assert tops.count(round(BOARD_TOP + 1.5 * CUBE[2], 4)) == 4
    # feedback per keyframe of each placement, placement numbers in order
    assert sorted({p.placement for p in progress}) == list(range(7))
    assert progress[-1].text.startswith("placement 7/7")
    # the gripper closed and opened once per placement
    assert [c for _, c, _ in ex.gripper.commands] == ["close", "open"] * 7


def test_with_two_demonstrations_the_nearest_one_is_re_run():
    d1 = place_demonstration(demonstrate((-0.12, -0.06)), "near the front")
    d2 = place_demonstration(demonstrate((0.12, -0.06), placed_name="obj3", lift=0.2),
                             "at the back")
    # both demonstrations moved "obj1"; on the board they are two cubes
    world = StandInWorld([cube("obj2", *d1.placed.position), cube("obj3", *d2.placed.position)])
    cells = grid([on_board(0.12, -0.06), on_board(0.024, -0.06), on_board(-0.12, -0.06)],
                 ["obj3", "", "obj2"])
    _, plan, out, _, ex = run(cells, [d1, d2], world)
    assert out.success, out.message
    # cell 2 (x 0.024) is nearer d2's placement: its 0.2 m lift was re-run
    lifts = [p[2][-1].positions[2] for p in ex.arms.trajectories]
    assert any(z == pytest.approx(SUPPLY[2] + CUBE[2] / 2 + 0.2) for z in lifts)


def test_an_empty_supply_stops_with_a_message_and_cancel_stops_before_the_next_placement():
    d = place_demonstration(demonstrate((-0.12, -0.06)))
    cells = grid([on_board(-0.12, -0.06), on_board(-0.024, -0.06), on_board(0.072, -0.06)],
                 ["obj2"])
    world = StandInWorld([d.placed], supply_count=1)
    _, _, out, _, _ = run(cells, [d], world)
    assert not out.success and len(out.placed) == 1
    assert "placement 2/2" in out.message and "nothing at the supply spot" in out.message
    world = StandInWorld([d.placed])
    ex = SettlingExecutor(world)
    completer = ShelfCompleter(ex, world.perceive, wait=lambda s: None)
    calls = []
    completer.should_stop = lambda: len(calls) > 0
    completer.feedback = calls.append
    plan = CompletionPlanner(BOARD_TOP, CUBE[2]).plan(cells, [d])
    out = completer.run(plan, [d], cells)
    assert out.cancelled and not out.success and len(out.placed) == 0


def test_unreachable_cells_are_found_before_moving_and_far_rows_dropped():
    d = place_demonstration(demonstrate((-0.12, -0.06)))
    world = StandInWorld([d.placed])
    ex = SettlingExecutor(world)
    ex.kinematics["left"].upper[0] = 0.74      # the gantry cannot go past x = 0.74
    completer = ShelfCompleter(ex, world.perceive, wait=lambda s: None)
    xs = [-0.12 + k * 0.096 for k in range(4)]     # base x 0.56, 0.656, 0.752, 0.848
    cells = grid([on_board(x, -0.06) for x in xs], ["obj2"])
    plan = CompletionPlanner(BOARD_TOP, CUBE[2]).plan(cells, [d])
    bad = completer.unreachable(plan, [d], world.perceive())
    assert sorted(bad) == [2, 3] and "no arm configuration reaches" in bad[3]
    smaller = drop_unreachable_rows(plan, list(bad))
    assert [p.cell.index for p in smaller.placements] == [1]
    assert [c.index for c in smaller.dropped] == [2, 3]
    assert "building 2 row(s) instead of 4" in smaller.notes[-1]
    with pytest.raises(CompletionError, match="first row"):
        drop_unreachable_rows(plan, [0])
    occupied_far = CompletionPlanner(BOARD_TOP, CUBE[2]).plan(
        grid([on_board(x, -0.06) for x in xs], ["", "", "", "obj9"]), [d])
    with pytest.raises(CompletionError, match="obj9 already stands"):
        drop_unreachable_rows(occupied_far, [2])


def test_row_groups_and_supply_lookup():
    cells = grid([on_board(0.1, 0), on_board(-0.1, 0), on_board(0.105, 0.07)])
    assert [[c.index for c in r] for r in row_groups(cells)] == [[1], [0, 2]]
    d = place_demonstration(demonstrate((-0.12, -0.06)))
    state = WorldState(pads() + [cube("a", SUPPLY[0] + 0.01, SUPPLY[1], SUPPLY[2]),
                                 cube("b", *on_board(0, 0))])
    assert supply_object(d, state).name == "a"
    assert supply_object(d, WorldState(pads())) is None


def test_the_check_names_cells_that_are_off_empty_and_objects_on_no_cell():
    cells = grid([on_board(0, 0), on_board(0.07, 0), on_board(0.14, 0)])
    objs = [cube("a", *on_board(0.003, 0)), cube("b", *on_board(0.07, 0.02)),
            cube("x", *on_board(-0.1, 0.1))]
    chk = check_arrangement(cells[:2], objs, 0.01, on_board=lambda lm: True)
    assert not chk.ok and chk.max_error == pytest.approx(0.02)
    assert chk.cells[0].object == "a" and chk.cells[0].error == pytest.approx(0.003)
    assert "cell 2: b is 2.00 cm off" in chk.summary()
    assert chk.unmatched_objects == ["x"] and "on no cell: x" in chk.summary()
    chk = check_arrangement(cells, objs[:1], 0.01)
    assert "cell 2: empty" in chk.summary() and math.isinf(chk.max_error)
    assert check_arrangement(cells[:1], objs[:1], 0.01).ok


def test_latest_demonstrations_are_read_from_a_core_export_bundle(tmp_path):
    import json
    from iropro.core import serialize
    first, second = demonstrate((-0.12, -0.06)), demonstrate((0.05, -0.06))
    other = demonstrate((0.0, 0.0))
    other.action = "elsewhere"
    path = tmp_path / "bundle.json"
    path.write_text(json.dumps({"demonstrations": [serialize.demonstration_to(d, {})
                                                   for d in (first, other, second)]}, indent=1))
    (got,) = latest_demonstrations(str(path), ["SHELF_PLACE"])     # names ignore case
    assert got.tool_poses[4][0] == pytest.approx(second.tool_poses[4][0])
    with pytest.raises(CompletionError, match="action 'missing' has no demonstration"):
        latest_demonstrations(str(path), ["missing"])
    path.write_text('{"demonstrations": [{"action": "x"}]}')
    with pytest.raises(InputError, match="bundle.json:1: demonstrations"):
        latest_demonstrations(str(path), ["x"])
