"""Names that stay: detections matched to the objects the core knows (core/tracking.py), and
what perception's own types, notes and supports become in the world state (core/world.py)."""
import itertools
import random

import pytest
from core_helpers import CELL, PAD_TOP, at

from iropro.core.tracking import INFEASIBLE, ObjectTracker, Observation, solve_assignment
from iropro.core.world import Detected, WorldStateBuilder
from iropro.domain import UNKNOWN_TYPE, Predicate

P = Predicate


def brute_force(cost):
    n, m = len(cost), len(cost[0])
    return min(sum(cost[i][c] for i, c in enumerate(cols))
               for cols in itertools.permutations(range(m), n))


@pytest.mark.parametrize("seed", range(30))
def test_the_assignment_is_the_cheapest_one(seed):
    rng = random.Random(seed)
    n = rng.randint(1, 5)
    m = rng.randint(n, 6)
    cost = [[rng.choice([rng.random(), rng.random(), INFEASIBLE]) for _ in range(m)]
            for _ in range(n)]
    cols = solve_assignment(cost)
    assert len(set(cols)) == n
    assert sum(cost[i][c] for i, c in enumerate(cols)) == pytest.approx(brute_force(cost))


def test_greedy_pairing_would_be_wrong_and_the_assignment_is_not():
    # two cubes moved by 3 cm to the right; the nearest-pair rule would give d1 the name of
    # the first cube's old place and leave the other far off
    t = ObjectTracker()
    t.match([Observation("cube", (0.60, 0.00, -0.155)), Observation("cube", (0.60, 0.05, -0.155))])
    names = t.assign([Observation("cube", (0.60, 0.03, -0.155)),
                      Observation("cube", (0.60, 0.08, -0.155))])
    assert names == ["obj1", "obj2"]


def b(*detections, among=None, tracker=None):
    builder = WorldStateBuilder(CELL, tracker or ObjectTracker())
    return builder, builder.build(list(detections), among=among)


def typed(pos, type_name, note="read by its model", supported_by=-1, **kw):
    lm = at(pos, type_name, **kw)
    lm.type = type_name
    return Detected(lm, note, supported_by)


def test_perceptions_types_and_supports_are_taken_with_its_notes():
    base = typed("posA", "base")
    cube = typed("posA", "cube", floor=PAD_TOP + 0.04, supported_by=0)
    roof = typed("posA", "roof", floor=PAD_TOP + 0.09, supported_by=1)
    _, p = b(base, cube, roof)
    s = p.state
    assert s.type_of()["obj1"] == "base" and s.type_of()["obj2"] == "cube"
    assert s.type_of()["obj3"] == "roof"
    assert s.holds(P("on", ("obj2", "obj1"))) and s.holds(P("on", ("obj3", "obj2")))
    assert s.holds(P("on", ("obj1", "posA"))) and s.holds(P("clear", ("obj3",)))
    assert "perception: read by its model" in p.notes["obj2"]
    assert "rests on the other's top" in s.reason(P("on", ("obj2", "obj1")))


def test_an_unknown_object_keeps_perceptions_reason():
    x, y = CELL.positions["posM"]
    lm = at("posM", "cube")
    lm.type, lm.size = UNKNOWN_TYPE, (0.04, 0.095, 0.04)
    _, p = b(Detected(lm, "4.0 x 9.5 x 4.0 cm: fits no type (nearest: base ...)"))
    assert p.state.type_of()["obj1"] == UNKNOWN_TYPE
    assert "fits no type" in p.notes["obj1"]
    assert any("obj1 is an unknown object" in w and "fits no type" in w for w in p.warnings)


def test_a_moved_object_keeps_its_name_where_the_model_put_it():
    builder, p = b(typed("posA", "base"), typed("posB", "cube"), typed("posC", "cube"))
    assert p.state.holds(P("on", ("obj2", "posB")))
    # the robot put obj3 (the cube on posC) onto obj1; its model says where
    model = dict(p.state.landmarks)
    moved = at("posA", "cube", floor=PAD_TOP + 0.04)
    model["obj3"].position = moved.position
    builder.tracker.follow([model[n] for n in ("obj1", "obj2", "obj3")])
    p = builder.build([typed("posA", "base"), typed("posB", "cube"),
                       typed("posA", "cube", floor=PAD_TOP + 0.04, supported_by=0)])
    assert p.state.holds(P("on", ("obj3", "obj1"))) and p.state.holds(P("on", ("obj2", "posB")))
    assert not p.new and not p.missing


def test_cubes_of_a_tower_keep_their_names_by_height():
    builder, p = b(typed("posB", "cube"),
                   typed("posB", "cube", floor=PAD_TOP + 0.05, supported_by=0))
    assert p.state.holds(P("on", ("obj2", "obj1")))
    # seen again, listed top first and a little off: the same names, by height and level
    p = builder.build([typed("posB", "cube", floor=PAD_TOP + 0.05, dx=0.004, supported_by=1),
                       typed("posB", "cube", dx=-0.003)])
    assert p.state.holds(P("on", ("obj2", "obj1")))


def test_new_and_missing_objects_are_reported_with_where():
    builder, p = b(typed("posA", "base"), typed("posB", "cube", floor=PAD_TOP + 0.0))
    p = builder.build([typed("posA", "base"), typed("posC", "roof")])
    assert set(p.new) == {"obj3"} and "on posC" in p.new["obj3"]
    assert "a new object" in p.notes["obj3"]
    assert set(p.missing) == {"obj2"} and "on posB" in p.missing["obj2"]
    assert any("obj2 (cube) is not seen any more: it was last at" in w for w in p.warnings)
    # once reported missing, it is not reported again; seen again, it has its name back
    p = builder.build([typed("posA", "base"), typed("posC", "roof")])
    assert not p.missing and not p.new
    p = builder.build([typed("posA", "base"), typed("posC", "roof"), typed("posB", "cube")])
    assert p.state.holds(P("on", ("obj2", "posB"))) and not p.new


def test_an_unknown_detection_takes_no_far_name_and_a_retype_only_a_close_one():
    builder, _ = b(typed("posA", "cube"))
    unk = at("posC", "cube")
    unk.type = UNKNOWN_TYPE
    p = builder.build([Detected(unk, "fits no type")])
    assert "obj2" in p.new and "obj1" in p.missing
    # a roof exactly where the cube was is the cube misread (a name); 5 cm off it is another
    builder, _ = b(typed("posA", "cube"))
    assert builder.tracker.assign([Observation("roof", at("posA", "cube").position)]) == ["obj1"]
    builder, _ = b(typed("posA", "cube"))
    assert builder.tracker.assign([Observation("roof", at("posA", "cube", dx=0.05).position)]) \
        == ["obj2"]


def test_an_object_carried_by_hand_across_the_table_keeps_its_name_but_is_noted():
    builder, _ = b(typed("posA", "cube"), typed("posB", "base"))
    p = builder.build([typed("posC", "cube"), typed("posB", "base")])
    assert p.state.holds(P("on", ("obj1", "posC"))) and not p.new
    assert "taken to be moved" in p.notes["obj1"]


def test_follow_reads_the_levels_from_the_model():
    t = ObjectTracker()
    t.match([Observation("base", (0.6, 0, -0.16)), Observation("cube", (0.7, 0, -0.155))])
    base = at("posA", "base")
    base.name = "obj1"
    cube = at("posA", "cube", floor=PAD_TOP + 0.04)
    cube.name = "obj2"
    t.follow([base, cube])
    assert t.known["obj2"].level == 1 and t.known["obj2"].support == "obj1"
    assert t.known["obj1"].level == 0
    t.follow([base, cube], supports={"obj2": "posB", "obj1": "posA"})
    assert t.known["obj2"].level == 0


def test_the_tracker_persists_what_it_knows():
    t = ObjectTracker()
    t.match([Observation("cube", (0.6, 0.1, -0.155), (0.066, 0.066, 0.05), 0)])
    t.override_type("obj1", "roof")
    again = ObjectTracker()
    again.load_dict(t.to_dict())
    k = again.known["obj1"]
    assert (k.perceived_type, k.type_override, k.size, k.level) == \
        ("cube", "roof", (0.066, 0.066, 0.05), 0)
    assert again.next_index == 2
    old = {"next_index": 3, "known": [{"name": "obj2", "perceived_type": "base",
                                       "position": [0.6, 0, -0.16]}]}     # an older database
    again.load_dict(old)
    assert again.known["obj2"].present and again.assign([("base", (0.6, 0, -0.16))]) == ["obj2"]
