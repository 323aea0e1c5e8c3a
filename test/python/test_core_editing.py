"""Editing an action model: every accepted edit, and every refusal with its message."""
import pytest
from core_helpers import CELL
from test_core_teaching import THESIS_MOVE, demonstrate_move

from iropro import pddl
from iropro.core.editing import ActionEditor, contradictions
from iropro.core.errors import CoreError
from iropro.core.inference import infer_action
from iropro.domain import ActionModel, Parameter, Predicate

P = Predicate
VOCAB = CELL.vocabulary()


@pytest.fixture
def inferred():
    inf = infer_action("move", demonstrate_move()[0], VOCAB)
    return inf.action, inf.bindings


@pytest.fixture
def editor():
    return ActionEditor(VOCAB)


def test_the_thesis_edit_gives_the_thesis_move(inferred, editor):
    move, bindings = inferred
    e = editor.add(move, "precondition", "obj is clear", bindings)
    assert e.message == "added precondition 'obj is clear' to move"
    e = editor.set_type(e.action, "obj", "object")
    assert "generalised from base to object" in e.message
    thesis = pddl.read_domain(THESIS_MOVE)[0].action("move")
    mapping = {"?o": "?obj", "?A": "?from", "?B": "?to"}
    assert set(e.action.preconditions) == {p.substitute(mapping) for p in thesis.preconditions}
    assert set(e.action.effects) == {p.substitute(mapping) for p in thesis.effects}
    assert [(p.name.lstrip("?"), p.type) for p in e.action.parameters] == \
        [("obj", "object"), ("from", "position"), ("to", "position")]
    # the original is untouched: edits return a new model
    assert P("clear", ("?obj",)) not in move.preconditions


def test_names_may_be_variables_or_the_demonstrations_landmarks(inferred, editor):
    move, bindings = inferred
    for given in ("obj is clear", "?obj is clear", "OBJ is clear", "obj1 is clear",
                  P("clear", ("?obj",)), "(clear ?obj)"):
        edited = editor.add(move, "pre", given, bindings).action
        assert P("clear", ("?obj",)) in edited.preconditions
    with pytest.raises(CoreError, match=r"'posM' is not a parameter of move \(its parameters: "
                                        r"obj, from, to; in its demonstration obj1 is obj, posA "
                                        r"is from, posC is to\)"):
        editor.add(move, "precondition", "posM is clear", bindings)


@pytest.mark.parametrize("section,given,message", [
    ("precondition", "to is clear", "'to is clear' is already a precondition of move"),
    ("precondition", "obj is on to", "refused: the preconditions of move would contradict each "
                                     "other: 'to is clear' contradicts 'obj is on to': an element "
                                     "with something on it is not clear"),
    ("precondition", "obj is not on from", "'obj is on from' and 'obj is not on from' cannot "
                                           "both hold"),
    ("effect", "from is not clear", "refused: the effects of move would contradict each other: "
                                    "'from is clear' and 'from is not clear' cannot both hold"),
    ("effect", "to is clear", "'to is clear' contradicts 'obj is on to'"),
    ("precondition", "from is thin", "move: 'thin' needs an object as argument 1, but from is a "
                                     "position: from is thin"),
    ("precondition", P("on", ("?obj",)), "move: 'on' takes 2 arguments \\(object, element\\), "
                                         "got 1"),
    ("precondition", P("under", ("?obj", "?to")), "unknown predicate 'under'"),
    ("precondition", "obj floats", "cannot read 'obj floats' as a fact; say it like"),
    ("precondition", "", "no fact given"),
    ("precondition", "(on ?obj", "not a literal"),
    ("sideways", "obj is clear", "section must be precondition or effect, got 'sideways'"),
    ("effect", P("on", ("?obj", "?obj")), "nothing can be on itself"),
])
def test_refused_additions_say_why(inferred, editor, section, given, message):
    move, bindings = inferred
    with pytest.raises(CoreError, match=message):
        editor.add(move, section, given, bindings)


def test_remove_and_negate(inferred, editor):
    move, bindings = inferred
    e = editor.remove(move, "effect", "to is not clear", bindings)
    assert P("clear", ("?to",), True) not in e.action.effects
    assert e.message == "removed effect 'to is not clear' from move"
    with pytest.raises(CoreError, match=r"'obj is thin' is not a precondition of move \(its "
                                        r"preconditions: to is clear; obj is on from\)"):
        editor.remove(move, "precondition", "obj is thin", bindings)
    # the thesis's move-vacuum requires "fromLoc is not clear"; flipping it back would say
    # "from is clear" next to "obj is on from"
    e = editor.add(move, "precondition", "from is not clear", bindings)
    assert P("clear", ("?from",), True) in e.action.preconditions
    with pytest.raises(CoreError, match="'from is clear' contradicts 'obj is on from'"):
        editor.negate(e.action, "precondition", "from is not clear", bindings)
    e = editor.negate(e.action, "effect", "from is clear", bindings)
    assert e.message == "effect 'from is clear' of move is now 'from is not clear'"


def test_negate_flips_a_condition_and_refuses_contradictions(inferred, editor):
    move, bindings = inferred
    e = editor.negate(move, "effect", "from is clear", bindings)
    assert P("clear", ("?from",), True) in e.action.effects
    assert e.message == "effect 'from is clear' of move is now 'from is not clear'"
    # negating 'to is not clear' in the effects gives 'to is clear', next to 'obj is on to'
    with pytest.raises(CoreError, match="'to is clear' contradicts 'obj is on to'"):
        editor.negate(move, "effect", "to is not clear", bindings)
    with pytest.raises(CoreError, match="'obj is not thin' is not a precondition of move"):
        editor.negate(move, "precondition", "obj is not thin", bindings)
    # a model imported with both a fact and its negation cannot be negated into a duplicate
    odd = ActionModel("odd", move.parameters, [P("thin", ("?obj",)), P("thin", ("?obj",), True)])
    with pytest.raises(CoreError, match="'obj is not thin' is already a precondition of odd: "
                                        "remove 'obj is thin' instead"):
        editor.negate(odd, "precondition", "obj is thin")


def test_parameter_types_move_up_and_down_but_never_into_nonsense(inferred, editor):
    move, _ = inferred
    up = editor.set_type(move, "to", "element")
    assert "to generalised from position to element: move now applies to more things" == \
        up.message
    down = editor.set_type(editor.set_type(move, "obj", "object").action, "obj", "cube")
    assert "specialised from object to cube" in down.message
    with pytest.raises(CoreError, match="cannot make obj an element: 'on' needs an object as "
                                        "argument 1, but obj is an element: obj is on from"):
        editor.set_type(move, "?obj", "element")
    with pytest.raises(CoreError, match=r"unknown type 'cubee' \(known: element, position, "
                                        r"object, cube, base, roof\)"):
        editor.set_type(move, "obj", "cubee")
    with pytest.raises(CoreError, match="'thing' is not a parameter of move"):
        editor.set_type(move, "thing", "cube")
    with pytest.raises(CoreError, match="obj is already a base"):
        editor.set_type(move, "obj", "base")


def test_contradictions_in_ground_states():
    facts = [P("on", ("obj1", "posA")), P("on", ("obj1", "posB")), P("on", ("obj2", "posB")),
             P("on", ("obj3", "obj4")), P("on", ("obj4", "obj3"))]
    found = contradictions(VOCAB, facts, ground=True)
    assert any("one object cannot be on two things at once" in f for f in found)
    assert any("only one object fits on posB" in f for f in found)
    assert any("two things cannot be on each other" in f for f in found)
    # variables may name the same thing, so two supports are not a contradiction when lifted
    assert contradictions(VOCAB, facts[:2]) == []


def test_problems_of_an_imported_action_are_all_listed():
    bad = ActionModel("bad", [Parameter("?x", "position"), Parameter("?y", "cube")],
                      [P("thin", ("?x",)), P("clear", ("?y",)), P("clear", ("?y",), True)],
                      [P("on", ("?y", "?x", "?x"))])
    problems = ActionEditor(VOCAB).problems(bad)
    assert any("'thin' needs an object" in p for p in problems)
    assert any("'on' takes 2 arguments" in p for p in problems)
    assert any("cannot both hold" in p for p in problems)
    assert ActionEditor(VOCAB).problems(
        ActionModel("x", [Parameter("?a", "blob")])) == ["parameter ?a has unknown type 'blob'"]
