"""Scene files: placement, and refusals that name the entry, the field and the line."""
import pytest

from iropro import package_path, workcell
from iropro.sim import scene
from iropro.yamlio import InputError

CELL = workcell.load()
T = CELL.table.height


def load(text):
    return scene.load_text(text, CELL, "s.yaml")


def test_places_on_positions_coordinates_and_stacks():
    s = load("""
objects:
  - {name: a, type: base, at: posB}
  - {name: b, type: cube, on: a}
  - {name: c, type: roof, on: b, yaw: 0.5}
  - {name: d, type: cube, x: 0.9, y: 0.3}
""")
    got = {o.name: o for o in s}
    assert got["a"].position[:2] == CELL.positions["posB"]
    assert got["a"].bottom == pytest.approx(T + scene.DROP_GAP)
    assert got["b"].bottom == pytest.approx(got["a"].top + scene.DROP_GAP)
    assert got["c"].bottom == pytest.approx(got["b"].top + scene.DROP_GAP)
    assert got["c"].yaw == 0.5 and got["b"].yaw == 0.0
    assert got["d"].position[:2] == (0.9, 0.3) and got["d"].support == "table"
    assert [o.name for o in s] == ["a", "b", "c", "d"]


def test_stacked_entries_may_come_before_their_support():
    s = load("objects:\n  - {name: top, type: cube, on: low}\n"
             "  - {name: low, type: cube, at: posA}\n")
    assert {o.name: o.support for o in s} == {"top": "low", "low": "posA"}


def test_default_scene_loads():
    s = scene.load_file(package_path("config", "scenes", "default.yaml"), CELL)
    assert sorted(o.type for o in s) == ["base", "cube", "roof"]


def test_empty_scene():
    assert len(load("")) == 0 and len(load("objects: []")) == 0


@pytest.mark.parametrize("text, line, field, words", [
    ("objects:\n  - {name: a, type: pyramid, at: posA}\n", 2,
     "objects[0].type", ["'a'", "unknown type", "pyramid"]),
    ("objects:\n  - {name: a, type: cube, at: posA}\n  - {name: b, type: cube, on: ghost}\n", 3,
     "objects[1].on", ["'b'", "missing support", "ghost"]),
    ("objects:\n  - {name: a, type: cube, at: posA}\n"
     "  - {name: b, type: base, x: 0.66, y: -0.32}\n", 3,
     "objects[1]", ["'b'", "overlaps", "'a'"]),
    ("objects:\n  - {name: a, type: cube, x: 1.2, y: 0.0}\n", 2,
     "objects[0]", ["'a'", "off the table"]),
    ("objects:\n  - {name: a, type: cube, x: 1.0, y: 0.0}\n", 2,
     "objects[0]", ["'a'", "off the table"]),
    ("objects:\n  - {name: r, type: roof, at: posA}\n  - {name: c, type: cube, on: r}\n", 3,
     "objects[1].on", ["'c'", "no flat top"]),
    ("objects:\n  - {name: a, type: cube, at: posA}\n  - {name: a, type: cube, at: posC}\n", 3,
     "objects[1].name", ["'a'", "used twice"]),
    ("objects:\n  - {name: a, type: cube, at: posZ}\n", 2, "objects[0].at", ["'a'", "posZ"]),
    ("objects:\n  - {name: a, type: cube, at: posA, on: b}\n", 2,
     "objects[0]", ["'a'", "exactly one"]),
    ("objects:\n  - {name: a, type: cube, x: 0.7}\n", 2, "objects[0]", ["'a'", "'y' is missing"]),
    ("objects:\n  - {name: a, type: cube, at: posA, colour: red}\n", 2,
     "objects[0].colour", ["unknown field"]),
    ("objects:\n  - {name: a, type: cube, at: posA, yaw: left}\n", 2, "objects[0].yaw", ["number"]),
    ("objects:\n  - {name: a, type: cube, on: b}\n  - {name: b, type: cube, on: a}\n", 3,
     "objects[1].on", ["loops", "a -> b -> a"]),
    ("objects:\n  - {type: cube, at: posA}\n", 2, "objects[0].name", ["needs a name"]),
    ("things: []\n", 1, "things", ["unknown field"]),
    ("objects: {a: 1}\n", 1, "objects", ["list"]),
    ("objects:\n  - {name: a, type: cube, at: posA\n", None, "", ["YAML syntax"]),
])
def test_bad_scenes_say_what_and_where(text, line, field, words):
    with pytest.raises(InputError) as e:
        load(text)
    msg = str(e.value)
    assert msg.startswith("s.yaml:")
    if line is not None:
        assert e.value.line == line
    assert e.value.field == field
    for w in words:
        assert w in msg, msg


def test_touching_objects_do_not_overlap():
    # two bases side by side, 4 cm wide each, centres 4 cm apart: they touch, no overlap
    s = load("objects:\n  - {name: a, type: base, x: 0.7, y: 0.0}\n"
             "  - {name: b, type: base, x: 0.74, y: 0.0}\n")
    assert len(s) == 2


def test_rotated_footprints_are_checked():
    # a base turned 90 deg is 11 cm along x: it reaches a cube 7 cm away
    with pytest.raises(InputError, match="overlaps"):
        load("objects:\n  - {name: a, type: base, x: 0.7, y: 0.0, yaw: 1.5708}\n"
             "  - {name: b, type: cube, x: 0.77, y: 0.0}\n")
    load("objects:\n  - {name: a, type: base, x: 0.7, y: 0.0}\n"
         "  - {name: b, type: cube, x: 0.77, y: 0.0}\n")


# ---- shelf boards and the supply spot (issue 8) -------------------------------------------------
BOARD = "boards:\n  - {name: shelf, center: [0.68, 0.45], size: [0.38, 0.24], thickness: 0.02}\n"


def test_shelf_scene_has_a_board_and_a_supply_at_posC():
    s = scene.load_file(package_path("config", "scenes", "shelf.yaml"), CELL)
    (b,) = s.boards
    assert b.name == "shelf" and b.top == pytest.approx(T + 0.02)
    assert s.supply.type == "cube" and s.supply.position[:2] == CELL.positions["posC"]
    assert s.supply.position[2] == pytest.approx(T + scene.DROP_GAP + 0.025)
    assert s.supply.name(3) == "cube3" and list(s) == []


def test_objects_over_a_board_stand_on_it_and_across_its_edge_are_refused():
    s = load(BOARD + "objects:\n  - {name: a, type: cube, x: 0.6, y: 0.4}\n"
                     "  - {name: b, type: cube, on: a}\n"
                     "  - {name: c, type: cube, x: 0.6, y: 0.1}\n")
    got = {o.name: o for o in s}
    assert got["a"].support == "shelf"
    assert got["a"].bottom == pytest.approx(T + 0.02 + scene.DROP_GAP)
    assert got["b"].bottom == pytest.approx(got["a"].top + scene.DROP_GAP)
    assert got["c"].support == "table"
    with pytest.raises(InputError, match="across the edge of board 'shelf'"):
        load(BOARD + "objects:\n  - {name: a, type: cube, x: 0.6, y: 0.33}\n")


@pytest.mark.parametrize("text, message", [
    (BOARD.replace("thickness: 0.02", "thickness: -1"), "must be positive"),
    (BOARD.replace("name: shelf", "name: posA"), "the name is taken"),
    (BOARD.replace("center: [0.68, 0.45]", "center: [0.68, 0.55]"),
     "board 'shelf' is off the table"),
    (BOARD.replace("}", ", colour: red}"), "unknown field 'colour'"),
    ("supply: {type: brick, at: posC}", "unknown type"),
    ("supply: {type: cube, at: posC, count: 0}", "count must be a whole number"),
    ("supply: {type: cube, at: posC, x: 0.5, y: 0.1}", "exactly one of"),
    (BOARD + "supply: {type: cube, x: 0.6, y: 0.4}", "the spot is on board 'shelf'"),
    ("objects:\n  - {name: o, type: cube, at: posC}\nsupply: {type: cube, at: posC}",
     r"object 'o' \(line 2\) stands on the supply spot"),
    ("objects:\n  - {name: cube2, type: cube, at: posA}\nsupply: {type: cube, at: posC, count: 3}",
     "'cube2' .* is already an object"),
])
def test_bad_boards_and_supplies_are_refused_by_name(text, message):
    with pytest.raises(InputError, match=message):
        load(text)
