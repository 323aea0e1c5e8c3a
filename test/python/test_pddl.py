import os

import pytest
from conftest import THESIS

from iropro import pddl, workcell
from iropro.domain import ActionModel, Domain, Parameter, Predicate, Problem

P = Predicate
PROBLEMS = ["swap.pddl", "blocks-world-task2.pddl", "blocks-world-task34.pddl", "house.pddl"]


def _read(name):
    with open(os.path.join(THESIS, name)) as f:
        return f.read()


def test_appendix_f_domain_round_trips():
    dom, warnings = pddl.read_domain(_read("domain.pddl"), "domain.pddl")
    assert warnings == []
    assert [a.name for a in dom.actions] == ["move-vacuum", "move-grip", "side-pp"]
    assert dom.types.ancestors("roof") == ["roof", "object", "element"]
    vac = dom.action("move-vacuum")
    assert P("clear", ("?fromLoc",), True) in vac.preconditions
    assert P("on", ("?obj", "?fromLoc"), True) in vac.effects
    assert len(vac.preconditions) == 6 and len(vac.effects) == 4
    text = pddl.write_domain(dom)
    again, _ = pddl.read_domain(text, "written")
    assert again == dom
    assert pddl.write_domain(again) == text


@pytest.mark.parametrize("name", PROBLEMS)
def test_appendix_f_problems_round_trip(name):
    dom, _ = pddl.read_domain(_read("domain.pddl"))
    prob, warnings = pddl.read_problem(_read(name), name, dom)
    assert prob.goal and prob.init and prob.objects
    text = pddl.write_problem(prob)
    again, warnings2 = pddl.read_problem(text, "written", dom)
    assert warnings2 == []
    assert (again.name, again.domain, again.objects, again.init, again.goal) == \
        (prob.name, prob.domain, prob.objects, prob.init, prob.goal)


def test_thesis_habits_are_accepted_with_warnings():
    dom, _ = pddl.read_domain(_read("domain.pddl"))
    prob, warnings = pddl.read_problem(_read("swap.pddl"), "swap.pddl", dom)
    assert prob.goal == [P("on", ("obj1", "posB")), P("on", ("obj2", "posA"))]
    assert any("without (and ...)" in w for w in warnings)
    neg = [w for w in warnings if "negated initial fact" in w]
    assert len(neg) == 2 and "swap.pddl:7:15:" in neg[0]
    assert P("clear", ("posB",)) not in prob.init
    assert prob.objects == {"posA": "position", "posB": "position", "posC": "position",
                            "posM": "position", "obj1": "base", "obj2": "base"}


def test_a_domain_built_from_the_workcell_round_trips():
    cell = workcell.load()
    move = ActionModel("move", [Parameter("?obj", "cube"), Parameter("?from", "position"),
                                Parameter("?to", "element")],
                       [P("on", ("?obj", "?from")), P("clear", ("?to",)),
                        P("clear", ("?from",), True)],
                       [P("on", ("?obj", "?to")), P("on", ("?obj", "?from"), True)])
    noop = ActionModel("wait", [], [], [])
    dom = Domain("iropro", cell.types, list(cell.predicates.values()), [move, noop],
                 constants={"table": "position"})
    text = pddl.write_domain(dom)
    back, _ = pddl.read_domain(text)
    assert back.actions == dom.actions and back.types == dom.types
    assert back.constants == dom.constants
    assert [p.params for p in back.predicates] == [p.params for p in dom.predicates]
    prob = Problem("p", objects={"obj1": "cube", "posA": "position"},
                   init=[P("on", ("obj1", "posA"))], goal=[P("clear", ("posA",), False)])
    back_p, _ = pddl.read_problem(pddl.write_problem(prob), "p", back)
    assert back_p.goal == prob.goal and back_p.init == prob.init


@pytest.mark.parametrize("text,where,message", [
    ("(define (domain d) (:predicates (p ?x))", "1:1", "never closed"),
    ("(define (domain d)))", "1:20", "unbalanced ')'"),
    ("(define (domain d) (:types a - nothere) (:predicates (p ?x - b)))", "1:1",
     "unknown type 'b'"),
    ("(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) "
     ":precondition (q ?x)))", "2:", "unknown predicate 'q'"),
    ("(define (domain d) (:predicates (p ?x))\n (:action a :parameters (?x) "
     ":precondition (p ?y)))", "2:", "unknown variable '?y'"),
    ("(define (domain d) (:predicates (p ?x) (p ?y)))", "1:", "declared twice"),
    ("(define (domain d) (:frobnicate))", "1:21", "unknown domain section ':frobnicate'"),
])
def test_bad_domains_are_located(text, where, message):
    with pytest.raises(pddl.PddlError) as info:
        pddl.read_domain(text, "bad.pddl")
    assert f"bad.pddl:{where}" in str(info.value) and message in str(info.value)


def test_bad_problems_are_located():
    dom, _ = pddl.read_domain(_read("domain.pddl"))
    cases = [
        ("(define (problem p) (:domain iRoPro) (:objects a - cube) (:init (on a b)) "
         "(:goal (clear a)))", "unknown object 'b'"),
        ("(define (problem p) (:domain iRoPro) (:objects a - cube) (:init (on a)) "
         "(:goal (clear a)))", "'on' takes 2 arguments"),
        ("(define (problem p) (:domain iRoPro) (:objects a - blob) (:init) (:goal (clear a)))",
         "unknown type 'blob'"),
        ("(define (problem p) (:domain iRoPro) (:objects a - cube) (:init (clear ?a)) "
         "(:goal (clear a)))", "not ground"),
        ("(define (problem p) (:domain iRoPro) (:objects a a - cube) (:init) (:goal (clear a)))",
         "declared twice"),
        ("(define (problem p) (:domain iRoPro) (:objects a - cube) (:init))", "no :goal"),
    ]
    for text, message in cases:
        with pytest.raises(pddl.PddlError, match=message):
            pddl.read_problem(text, "bad.pddl", dom)
