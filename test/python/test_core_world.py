"""Landmarks -> symbols: types from boxes, stacks, on/clear with reasons, stable names."""
import math

import pytest
from core_helpers import CELL, PAD_TOP, at, perceived

from iropro.core.world import ObjectTracker, StackClassifier, TypeClassifier, WorldStateBuilder
from iropro.domain import UNKNOWN_TYPE, Predicate

P = Predicate
TOL = CELL.perception["type_match_tolerance"]


@pytest.fixture
def classifier():
    return TypeClassifier(CELL.object_types, TOL)


@pytest.mark.parametrize("size,expected", [
    ((0.066, 0.066, 0.05), "cube"), ((0.05, 0.066, 0.066), "cube"),
    ((0.04, 0.11, 0.04), "base"), ((0.11, 0.04, 0.04), "base"), ((0.04, 0.04, 0.11), "base"),
    ((0.04, 0.067, 0.05), "roof"), ((0.067, 0.05, 0.04), "roof"),
    # perception noise inside the tolerance
    ((0.071, 0.062, 0.046), "cube"), ((0.045, 0.10, 0.035), "base"),
])
def test_types_come_from_sorted_dimensions(classifier, size, expected):
    m = classifier.match(size)
    assert m.type == expected
    assert f"a {expected}" in m.reason and "tolerance 0.015" in m.reason


def test_the_originals_mistake_is_not_made(classifier):
    # The original compared the sorted box with the references as written (unsorted): a base
    # then is nearest to the roof.
    box = sorted((0.11, 0.04, 0.04))
    unsorted = min(CELL.object_types.values(),
                   key=lambda t: sum(abs(a - b) for a, b in zip(box, t.size)))
    assert unsorted.name == "roof"          # what the original did
    assert classifier.match(box).type == "base"


def test_a_box_far_from_every_type_is_refused_as_unknown(classifier):
    m = classifier.match((0.2, 0.15, 0.3))
    assert m.type == UNKNOWN_TYPE
    assert "unknown object" in m.reason and "nearest type" in m.reason
    # just outside the tolerance on one side is still refused, not guessed
    m = classifier.match((0.066 + TOL + 0.002, 0.066, 0.05))
    assert m.type == UNKNOWN_TYPE and m.error > TOL
    assert "0.016 m from the nearest type, roof" in m.reason and "tolerance 0.015 m" in m.reason


def test_stacks_of_two_are_recognised_bottom_first():
    s = StackClassifier(CELL.object_types, TOL, CELL.may_stack)
    m = s.match((0.066, 0.11, 0.09))      # a cube on a base
    assert (m.bottom, m.top) == ("base", "cube")
    # a roof on a cube looks like a cube on a cube, which the stacking rules forbid
    m = s.match((0.066, 0.067, 0.10))
    assert (m.bottom, m.top) == ("cube", "roof")
    assert "also fit" in m.reason and "cube on cube" in m.reason
    assert s.match((0.066, 0.066, 0.2)) is None
    # seen from the torso camera the cube hides the base's ends: the cluster is the cube's
    # footprint, as tall as both (measured in the simulator)
    m = s.match((0.066, 0.064, 0.09))
    assert (m.bottom, m.top) == ("base", "cube") and m.error == pytest.approx(0.002)


def _builder():
    return WorldStateBuilder(CELL, ObjectTracker())


def test_on_and_clear_from_proximity_with_reasons():
    b = _builder()
    p = b.build([at("posA", "base", dx=0.02), at("posB", "cube", yaw=0.4)])
    s = p.state
    assert s.type_of()["obj1"] == "base" and s.type_of()["obj2"] == "cube"
    fluents = {f for f in s.facts if f.name in ("on", "clear")}
    assert fluents == {P("on", ("obj1", "posA")), P("on", ("obj2", "posB")),
                       P("clear", ("obj1",)), P("clear", ("obj2",)),
                       P("clear", ("posC",)), P("clear", ("posM",))}
    assert "0.020 m from posA's centre (threshold 0.070 m)" in s.reason(P("on", ("obj1", "posA")))
    assert "nothing stands on position posC" in s.reason(P("clear", ("posC",)))
    # static facts from the type rules
    assert s.holds(P("flat", ("obj1",))) and not s.holds(P("thin", ("obj1",)))
    assert s.holds(P("thin", ("obj2",))) and s.holds(P("stackable", ("obj2", "obj1")))
    assert "workcell" in s.reason(P("flat", ("posA",)))
    assert "within" in p.notes["obj1"]


def test_an_object_beyond_the_threshold_is_on_no_position():
    p = _builder().build([at("posA", "cube", dx=0.09)])
    assert not any(f.name == "on" for f in p.state.facts)
    assert p.state.holds(P("clear", ("posA",)))
    assert any("not on a position" in w and "posA, is 0.090 m away" in w for w in p.warnings)


def test_a_tall_cluster_is_split_into_a_stack():
    x, y = CELL.positions["posC"]
    cluster = perceived(x, y, (0.11, 0.066, 0.09), yaw=0.3)      # cube on base, seen as one
    p = _builder().build([cluster])
    s = p.state
    types = s.type_of()
    bottom = [n for n in types if types[n] == "base"][0]
    top = [n for n in types if types[n] == "cube"][0]
    assert s.holds(P("on", (top, bottom))) and s.holds(P("on", (bottom, "posC")))
    assert s.holds(P("clear", (top,))) and not s.holds(P("clear", (bottom,)))
    assert not s.holds(P("clear", ("posC",)))
    assert "stack of two" in s.reason(P("on", (top, bottom)))
    lt, lb = s.landmarks[top], s.landmarks[bottom]
    assert abs((lb.position[2] - 0.02) - PAD_TOP) < 1e-9
    assert abs(lt.position[2] - (PAD_TOP + 0.04 + 0.025)) < 1e-9


def test_separately_seen_objects_stack_by_height():
    base = at("posA", "base")
    cube = at("posA", "cube", dx=0.01, floor=PAD_TOP + 0.04)
    s = _builder().build([base, cube]).state
    assert s.holds(P("on", ("obj2", "obj1"))) and s.holds(P("on", ("obj1", "posA")))
    assert not s.holds(P("clear", ("obj1",))) and "rests on obj1's top" in \
        s.reason(P("on", ("obj2", "obj1")))


def test_an_unknown_object_gets_no_facts_but_occupies_its_position():
    x, y = CELL.positions["posM"]
    p = _builder().build([perceived(x, y, (0.2, 0.2, 0.1)), at("posA", "cube")])
    s = p.state
    assert s.type_of()["obj1"] == UNKNOWN_TYPE
    assert not any("obj1" in f.args for f in s.facts)
    assert not s.holds(P("clear", ("posM",)))        # something is there
    assert p.unknown_objects() == ["obj1"]
    assert any("obj1 is an unknown object" in w for w in p.warnings)


def test_a_floating_object_is_flagged_as_held():
    p = _builder().build([at("posA", "cube", floor=PAD_TOP + 0.2)])
    assert any("is it held" in w for w in p.warnings)
    assert not any(f.name == "on" for f in p.state.facts)


def test_names_are_stable_across_detections():
    b = _builder()
    first = b.build([at("posA", "base"), at("posB", "cube")]).state
    assert first.type_of() == {**{p: "position" for p in CELL.positions}, "obj1": "base",
                               "obj2": "cube"}
    # listed in the other order, the cube moved to posC: same names
    second = b.build([at("posC", "cube"), at("posA", "base")]).state
    assert second.holds(P("on", ("obj2", "posC"))) and second.holds(P("on", ("obj1", "posA")))
    # a new object gets the next number
    third = b.build([at("posA", "base"), at("posC", "cube"), at("posB", "roof")]).state
    assert third.holds(P("on", ("obj3", "posB")))
    # take the roof away and bring it back elsewhere: still obj3; never a reused number
    b.build([at("posA", "base")])
    fifth = b.build([at("posA", "base"), at("posM", "roof"), at("posB", "cube", dx=0.01),
                     at("posC", "cube")]).state
    assert fifth.holds(P("on", ("obj3", "posM")))
    assert {n for n in fifth.type_of() if n.startswith("obj")} == {"obj1", "obj2", "obj3", "obj4"}


def test_two_objects_of_one_type_keep_their_names_through_a_swap_the_model_followed():
    b = _builder()
    s = b.build([at("posA", "base"), at("posB", "base")]).state
    assert s.holds(P("on", ("obj1", "posA")))
    # the mental model says obj1 went to posB and obj2 to posA
    moved = {n: s.landmarks[n] for n in ("obj1", "obj2")}
    moved["obj1"].position, moved["obj2"].position = \
        at("posB", "base").position, at("posA", "base").position
    b.tracker.follow(moved.values())
    after = b.build([at("posA", "base"), at("posB", "base")]).state
    assert after.holds(P("on", ("obj1", "posB"))) and after.holds(P("on", ("obj2", "posA")))


def test_a_users_type_correction_is_remembered_and_the_tracker_persists():
    b = _builder()
    b.build([at("posA", "roof")])
    b.tracker.override_type("obj1", "cube")
    p = b.build([at("posA", "roof", dx=0.005)])
    assert p.state.type_of()["obj1"] == "cube" and "set by the user" in p.notes["obj1"]
    assert p.state.holds(P("flat", ("obj1",)))       # the cube's rules now apply
    again = ObjectTracker()
    again.load_dict(b.tracker.to_dict())
    assert again.assign([("roof", at("posA", "roof").position), ("base", (0.7, 0, 0))]) == \
        ["obj1", "obj2"]
    assert again.known["obj1"].type_override == "cube"


def test_ground_truth_types_and_given_names_can_be_kept():
    lm = at("posA", "cube")
    lm.type, lm.name = "roof", "thing7"          # a source that knows better
    p = _builder().build([lm], trust_types=True, keep_names=True)
    assert p.state.type_of()["thing7"] == "roof" and p.state.holds(P("on", ("thing7", "posA")))


def test_yaw_does_not_change_the_type_or_the_facts():
    for yaw in (0.0, 0.7, math.pi / 2, -2.5):
        s = _builder().build([at("posB", "base", yaw=yaw)]).state
        assert s.type_of()["obj1"] == "base" and s.holds(P("on", ("obj1", "posB")))
