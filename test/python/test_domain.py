import pytest

from iropro import workcell
from iropro.domain import (ActionModel, Domain, DomainError, Landmark, Parameter, PlanStep,
                           Predicate, Problem, TypeHierarchy, WorldState, Keyframe,
                           simulate_plan)

P = Predicate


@pytest.fixture(scope="module")
def cell():
    return workcell.load()


def test_type_hierarchy_walks_up_and_down(cell):
    t = cell.types
    assert t.root == "element"
    assert t.ancestors("cube") == ["cube", "object", "element"]
    assert t.is_a("roof", "element") and t.is_a("base", "object")
    assert not t.is_a("position", "object") and not t.is_a("object", "cube")
    assert sorted(t.descendants("object")) == ["base", "cube", "roof"]
    assert sorted(t.leaves()) == ["base", "cube", "position", "roof"]


def test_type_hierarchy_refuses_cycles_unknown_parents_and_two_roots():
    with pytest.raises(DomainError, match="unknown parent type 'thing'"):
        TypeHierarchy({"a": None, "b": "thing"})
    with pytest.raises(DomainError, match="exactly one root"):
        TypeHierarchy({"a": None, "b": None})
    with pytest.raises(DomainError, match="exactly one root"):
        TypeHierarchy({"a": "b", "b": "a"})


def test_english_round_trip_for_every_predicate(cell):
    v = cell.vocabulary()
    cases = {P("on", ("obj1", "posA")): "obj1 is on posA",
             P("clear", ("posB",), True): "posB is not clear",
             P("stackable", ("obj1", "obj2")): "obj1 is stackable on obj2",
             P("thin", ("?obj",)): "obj is thin",
             P("flat", ("obj2",), True): "obj2 is not flat"}
    for fact, text in cases.items():
        assert v.english(fact) == text
    for fact, text in cases.items():
        back = v.parse_english(text)
        assert back.name == fact.name and back.negated == fact.negated
        assert back.args == tuple(a.lstrip("?") for a in fact.args)
    # "is not on" must never be read as "is on"
    assert v.parse_english("obj1 is not on posA") == P("on", ("obj1", "posA"), True)
    with pytest.raises(DomainError, match="cannot read 'obj1 floats'"):
        v.parse_english("obj1 floats")


def test_vocabulary_refuses_wrong_arity_and_wrong_type(cell):
    v = cell.vocabulary()
    types = {"?obj": "cube", "?to": "position", "?x": "element"}
    v.check(P("on", ("?obj", "?to")), types)
    with pytest.raises(DomainError, match="takes 2 arguments"):
        v.check(P("on", ("?obj",)), types)
    with pytest.raises(DomainError, match="'thin' needs an object as argument 1, but to is a "
                                          "position: to is thin"):
        v.check(P("thin", ("?to",)), types)
    with pytest.raises(DomainError, match="needs an object as argument 1, but x is an element"):
        v.check(P("on", ("?x", "?to")), types)
    with pytest.raises(DomainError, match="'ghost' is not a parameter or landmark"):
        v.check(P("clear", ("ghost",)), types)
    with pytest.raises(DomainError, match="unknown predicate 'under'"):
        v.check(P("under", ("?obj", "?to")), types)


def test_world_state_closed_world_and_delete_then_add():
    s = WorldState(facts=[P("on", ("a", "p")), P("clear", ("a",))])
    assert s.holds(P("on", ("a", "p"))) and s.holds(P("clear", ("q",), True))
    assert not s.holds(P("clear", ("a",), True))
    # one action deletes and adds the same fact: the add wins
    s.apply([P("clear", ("a",), True), P("clear", ("a",))])
    assert s.holds(P("clear", ("a",)))
    with pytest.raises(DomainError, match="only true facts"):
        s.add(P("clear", ("a",), True))


def test_landmark_and_keyframe_validate_their_fields():
    with pytest.raises(DomainError, match="kind must be position or object"):
        Landmark("x", "thing", "cube")
    with pytest.raises(DomainError, match="arm must be left or right"):
        Keyframe("middle", "pose")
    with pytest.raises(DomainError, match="needs command open or close"):
        Keyframe("left", "gripper", gripper_command="squeeze")
    lm = Landmark("obj1", "object", "cube", (1, 2, 3), color=(1, 0, 0))
    assert lm.color == (1.0, 0.0, 0.0, 1.0) and lm.position == (1.0, 2.0, 3.0)


def _move(cell):
    return ActionModel(
        "move", [Parameter("?obj", "cube"), Parameter("?from", "position"),
                 Parameter("?to", "position")],
        [P("on", ("?obj", "?from")), P("clear", ("?to",)), P("clear", ("?obj",))],
        [P("on", ("?obj", "?to")), P("clear", ("?from",)), P("on", ("?obj", "?from"), True),
         P("clear", ("?to",), True)])


def test_simulate_plan_applies_steps_and_names_the_failing_one(cell):
    dom = Domain("iropro", cell.types, list(cell.predicates.values()), [_move(cell)])
    prob = Problem("swap", objects={"obj1": "cube", "obj2": "cube", "posA": "position",
                                    "posB": "position", "posC": "position"},
                   init=[P("on", ("obj1", "posA")), P("on", ("obj2", "posB")),
                         P("clear", ("posC",)), P("clear", ("obj1",)), P("clear", ("obj2",))],
                   goal=[P("on", ("obj1", "posB")), P("on", ("obj2", "posA"))])
    plan = [PlanStep("move", ("obj2", "posB", "posC")), PlanStep("MOVE", ("OBJ1", "posa", "posb")),
            PlanStep("move", ("obj2", "posC", "posA"))]
    end = simulate_plan(dom, prob, plan)
    assert prob.goal_holds(end)
    with pytest.raises(DomainError, match=r"step 1 \(move obj1 posA posB\) does not apply: "
                                          r"\(clear posB\) not true"):
        simulate_plan(dom, prob, [PlanStep("move", ("obj1", "posA", "posB"))])


def test_static_facts_follow_the_type_rules(cell):
    lms = cell.position_landmarks() + [Landmark("b1", "object", "base"),
                                       Landmark("c1", "object", "cube"),
                                       Landmark("r1", "object", "roof")]
    facts = {f for f, _ in cell.static_facts(lms)}
    assert P("flat", ("b1",)) in facts and P("thin", ("b1",)) not in facts
    assert P("thin", ("r1",)) in facts and P("flat", ("r1",)) not in facts
    assert {P("flat", ("c1",)), P("thin", ("c1",)), P("flat", ("posA",))} <= facts
    assert P("stackable", ("c1", "b1")) in facts and P("stackable", ("b1", "c1")) not in facts
    assert P("stackable", ("r1", "c1")) in facts and P("stackable", ("c1", "r1")) not in facts
    # nothing goes on a roof
    assert not any(f.name == "stackable" and f.args[1] == "r1" for f in facts)
    reasons = dict(cell.static_facts(lms))
    assert "stacking rules" in reasons[P("stackable", ("c1", "b1"))]
