"""Problems, hints and solving: the swap problem of appendix F end to end, without ROS."""
import copy
import os

import pytest
from conftest import THESIS
from core_helpers import CELL, at, breadth_first_planner, perceived

from iropro import pddl
from iropro.core import planning_task
from iropro.core import solving as S
from iropro.core.editing import ActionEditor
from iropro.core.errors import CoreError
from iropro.core.hints import HintFinder
from iropro.core.inference import infer_action
from iropro.core.problems import ProblemEditor, problem_from_state
from iropro.core.world import ObjectTracker, WorldStateBuilder
from iropro.domain import ActionModel, Domain, Parameter, PlanStep, Predicate, Problem
from test_core_teaching import demonstrate_move

P = Predicate
VOCAB = CELL.vocabulary()


def taught_move(obj_type="object"):
    inf = infer_action("move", demonstrate_move()[0], VOCAB)
    ed = ActionEditor(VOCAB)
    a = ed.add(inf.action, "precondition", "obj is clear").action
    if obj_type != "base":
        a = ed.set_type(a, "obj", obj_type).action
    return a


def domain_with(*actions):
    return Domain("iropro", CELL.types, list(CELL.predicates.values()), list(actions))


def swap_scene():
    """Appendix F's swap: two bases on posA and posB, posC (and posM) free."""
    b = WorldStateBuilder(CELL, ObjectTracker())
    state = b.build([at("posA", "base"), at("posB", "base")]).state
    prob = problem_from_state("swap", "iropro", state).problem
    return prob, state


@pytest.fixture
def editor():
    return ProblemEditor(VOCAB, CELL.static_facts)


# ---- problems -------------------------------------------------------------------------------
def test_a_detected_problem_matches_appendix_f(editor):
    prob, _ = swap_scene()
    thesis, _ = pddl.read_problem(open(os.path.join(THESIS, "swap.pddl")).read(), "swap.pddl")
    assert prob.objects == {"posA": "position", "posM": "position", "posC": "position",
                            "posB": "position", "obj1": "base", "obj2": "base"}
    # the detected initial state is the thesis's (whose negated facts mean: absent), except
    # that the study's swap task let a base stand on a base; the work cell's stacking rules
    # (the house task's) do not
    differs = {P("stackable", ("obj1", "obj2")), P("stackable", ("obj2", "obj1"))}
    assert set(prob.init) == set(thesis.init) - differs
    e = editor.add_goal(editor.add_goal(prob, "obj1 is on posB").problem, "obj2 is on posA")
    assert set(e.problem.goal) == set(thesis.goal)


def test_unknown_objects_stay_visible_but_out_of_the_problem():
    b = WorldStateBuilder(CELL, ObjectTracker())
    x, y = CELL.positions["posC"]
    state = b.build([at("posA", "base"), perceived(x, y, (0.3, 0.1, 0.1))]).state
    e = problem_from_state("p", "iropro", state)
    assert "obj2" in e.problem.landmarks and "obj2" not in e.problem.objects
    assert "obj2 has an unknown type" in e.warnings[0]


@pytest.mark.parametrize("op,given,message", [
    ("add_init", "obj1 is on posC", "one object cannot be on two things at once"),
    ("add_init", "posA is clear", "'posA is clear' contradicts 'obj1 is on posA'"),
    ("add_init", "posC is clear", "'posC is clear' is already in the initial state"),
    ("add_init", "posB is not clear", "'posB is not clear' is already so"),
    ("add_init", "posA is thin", "'thin' needs an object as argument 1, but posA is a position"),
    ("add_init", "obj9 is clear", r"'obj9' is not an object of problem swap \(objects: posA"),
    ("remove_init", "obj1 is on posB", "'obj1 is on posB' is not in the initial state of swap"),
    ("add_goal", "obj1 is on obj1", "nothing can be on itself"),
    ("add_goal", "obj1 is on", "cannot read 'obj1 is on' as a fact"),
    ("remove_goal", "obj2 is on posA", r"'obj2 is on posA' is not in the goal of swap \(goal: "
                                       r"obj1 is on posB\)"),
])
def test_problem_refusals_say_why(editor, op, given, message):
    prob, _ = swap_scene()
    prob = editor.add_goal(prob, "obj1 is on posB").problem
    with pytest.raises(CoreError, match=message):
        getattr(editor, op)(prob, given)


def test_goal_refusals_and_warnings(editor):
    prob, _ = swap_scene()
    prob = editor.add_goal(prob, "obj1 is on posB").problem
    with pytest.raises(CoreError, match="'obj1 is on posB' is already in the goal"):
        editor.add_goal(prob, "obj1 is on posB")
    with pytest.raises(CoreError, match="refused: the goal would contradict itself: 'obj1 is on "
                                        "posB' and 'obj1 is on posC': one object"):
        editor.add_goal(prob, "obj1 is on posC")
    with pytest.raises(CoreError, match="only one object fits on posB"):
        editor.add_goal(prob, "obj2 is on posB")
    e = editor.add_goal(prob, "posC is clear")
    assert e.warnings == ["'posC is clear' is already true initially"]
    # "posB is not clear" in the initial state means: remove "posB is clear" (closed world)
    e = editor.add_init(prob, "posC is not clear")
    assert P("clear", ("posC",)) not in e.problem.init and "so 'posC is not clear'" in e.message


def test_changing_an_objects_type_applies_the_new_types_rules(editor):
    b = WorldStateBuilder(CELL, ObjectTracker())
    prob = problem_from_state("p", "iropro", b.build([at("posA", "roof"),
                                                      at("posB", "base")]).state).problem
    assert P("thin", ("obj1",)) in prob.init and P("stackable", ("obj1", "obj2")) in prob.init
    e = editor.set_object_type(prob, "obj1", "base")
    assert "obj1 is now a base (was roof)" in e.message
    init = set(e.problem.init)
    assert P("flat", ("obj1",)) in init and P("thin", ("obj1",)) not in init
    assert P("stackable", ("obj1", "obj2")) not in init     # a base never goes on a base
    assert P("on", ("obj1", "posA")) in init                # where it is does not change
    with pytest.raises(CoreError, match="obj1 is a perceived object: its type must be object or "
                                        "one of its subtypes"):
        editor.set_object_type(prob, "obj1", "position")
    with pytest.raises(CoreError, match="unknown type 'rooof'"):
        editor.set_object_type(prob, "obj1", "rooof")
    with pytest.raises(CoreError, match="'obj7' is not an object of p"):
        editor.set_object_type(prob, "obj7", "cube")
    with pytest.raises(CoreError, match="obj1 is already a roof"):
        editor.set_object_type(prob, "obj1", "roof")
    # a problem from PDDL has no geometry: the type check names the facts it breaks
    bare = Problem("bare", objects={"obj1": "base", "posA": "position"},
                   init=[P("on", ("obj1", "posA"))])
    with pytest.raises(CoreError, match="cannot make obj1 a position: initial fact: 'on' needs "
                                        "an object as argument 1"):
        editor.set_object_type(bare, "obj1", "position")


# ---- hints ----------------------------------------------------------------------------------
def hints_for(domain, prob, **kw):
    return HintFinder(VOCAB).find(domain, prob, **kw)


def test_hint_goal_already_true_and_contradictory_goal():
    prob, _ = swap_scene()
    prob.goal = [P("on", ("obj1", "posA"))]
    h = hints_for(domain_with(taught_move()), prob)
    assert h[0].kind == "goal_true" and "'obj1 is on posA' hold initially" in h[0].text
    prob.goal = [P("on", ("obj1", "posB")), P("clear", ("posB",))]     # as imported: unchecked
    h = hints_for(domain_with(taught_move()), prob)
    assert [x.kind for x in h] == ["contradictory_goal"]
    assert "'posB is clear' contradicts 'obj1 is on posB'" in h[0].text


def test_hint_goal_no_action_can_make_true_names_the_type_to_generalise():
    prob, _ = swap_scene()
    prob.goal = [P("on", ("obj1", "obj2"))]
    h = hints_for(domain_with(taught_move()), prob)
    assert [x.kind for x in h] == ["unreachable_goal"]
    assert h[0].text == ("no action makes 'obj1 is on obj2' true: 'obj is on to' is an effect "
                         "of move, but its parameter types do not accept these objects; "
                         "generalise to's type from position to element in move")


def test_hint_goal_no_effect_says_which_effect_to_add():
    prob, _ = swap_scene()
    prob.goal = [P("on", ("obj1", "posC"))]
    push = ActionModel("push", [Parameter("?obj", "object"), Parameter("?to", "position")],
                       [P("clear", ("?to",))], [P("clear", ("?obj",), True)])
    h = hints_for(domain_with(push), prob)
    assert h[0].text.startswith("no action makes 'obj1 is on posC' true: add the effect "
                                "'obj is on to' to an action")


def test_hint_objects_no_parameter_accepts():
    b = WorldStateBuilder(CELL, ObjectTracker())
    prob = problem_from_state("p", "iropro", b.build([at("posA", "base"),
                                                      at("posB", "roof")]).state).problem
    prob.goal = [P("on", ("obj2", "posC"))]
    h = hints_for(domain_with(taught_move("base")), prob)
    kinds = [x.kind for x in h]
    assert kinds[0] == "unusable_object"
    assert h[0].text == ("no action can use obj2 (a roof): the actions' parameters accept base "
                         "and position. Generalise a parameter's type, e.g. obj of move from "
                         "base to object, or teach an action for roofs")
    assert "unreachable_goal" in kinds


def test_hint_objects_when_no_action_has_parameters_yet():
    # an action whose demonstration failed has no parameters: the hint says to teach one
    # (this crashed solve with "max() arg is an empty sequence" before)
    b = WorldStateBuilder(CELL, ObjectTracker())
    prob = problem_from_state("p", "iropro", b.build([at("posA", "cube"),
                                                      at("posB", "roof")]).state).problem
    prob.goal = [P("on", ("obj1", "obj2"))]
    h = hints_for(domain_with(ActionModel("move-vacuum", [], [], [])), prob)
    unusable = [x.text for x in h if x.kind == "unusable_object"]
    assert unusable[0] == ("no action can use obj1 (a cube): no action has parameters yet. "
                           "Teach an action for cubes (demonstrate it and generate its "
                           "conditions)")
    assert any("obj2 (a roof)" in t for t in unusable)


def test_hint_precondition_never_true_and_never_made_true():
    prob, _ = swap_scene()
    prob.goal = [P("on", ("obj1", "posC"))]
    thin = ActionEditor(VOCAB).add(taught_move(), "precondition", "obj is thin").action
    h = hints_for(domain_with(thin), prob)
    assert [x.kind for x in h] == ["impossible_precondition"]
    assert h[0].text == ("move needs 'obj is thin', but that is true of no object initially and "
                         "no action makes it true: remove the precondition from move, or correct "
                         "the initial state")
    not_flat = ActionEditor(VOCAB).add(taught_move(), "precondition", "obj is not flat").action
    h = hints_for(domain_with(not_flat), prob)
    assert "'obj is flat' holds for every possible choice initially" in h[0].text


def test_hint_unknown_objects_and_planner_material():
    b = WorldStateBuilder(CELL, ObjectTracker())
    x, y = CELL.positions["posC"]
    prob = problem_from_state("p", "iropro", b.build([at("posA", "base"),
                                                      perceived(x, y, (0.3, 0.3, 0.3))]).state
                              ).problem
    prob.goal = [P("on", ("obj1", "posB"))]
    h = hints_for(domain_with(taught_move()), prob,
                  unreachable_goals=["(on obj1 posB)"],
                  impossible_actions=["move: precondition (thin ?obj) never holds"])
    texts = [x.text for x in h]
    assert "obj2's type is unknown, so the planner does not know it exists: set its type" in texts
    assert ("the planner found that 'obj1 is on posB' can never be reached from the initial "
            "state with these actions") in texts
    assert "the planner found an action that can never be used: move: precondition obj is " \
           "thin never holds" in texts
    assert hints_for(domain_with(), prob)[0].kind == "no_actions"


# ---- solving --------------------------------------------------------------------------------
def solver(planner=None):
    return S.Solver(planner or breadth_first_planner(), HintFinder(VOCAB))


def test_the_swap_problem_is_solved_in_three_steps_in_english():
    prob, _ = swap_scene()
    prob.goal = [P("on", ("obj1", "posB")), P("on", ("obj2", "posA"))]
    sol = solver().solve(domain_with(taught_move()), prob)
    assert sol.outcome == S.PLAN_FOUND and len(sol.steps) == 3
    assert sol.message == "plan found: 3 steps"
    texts = [s.text for s in sol.steps]
    # one of the two plans of table 3.2 (with posM free there are more; all are 3 moves)
    assert all(t.startswith("move obj") and " from pos" in t and " to pos" in t for t in texts)
    # the planner sees the objects named after what and where they are (obj1 is the base on
    # posA, the first column), so the plan cannot depend on the names they were given
    assert "(:action move" in sol.domain_pddl and "(on base1 posA)" in sol.problem_pddl
    assert "obj1" not in sol.problem_pddl


def test_step_text_is_derived_from_the_effects_whatever_the_name():
    from iropro.core.language import step_text
    a = copy.deepcopy(taught_move())
    a.name = "shuffle"
    assert step_text(VOCAB, a, ("obj1", "posA", "posB")) == "shuffle obj1 from posA to posB"
    flip = ActionModel("flip", [Parameter("?x", "position")], [], [P("clear", ("?x",))])
    assert step_text(VOCAB, flip, ("posA",)) == "flip posA: makes posA is clear"


def test_outcomes_goal_true_no_plan_timeout_and_planner_errors():
    prob, _ = swap_scene()
    dom = domain_with(taught_move())
    prob.goal = [P("on", ("obj1", "posA"))]
    sol = solver().solve(dom, prob)
    assert sol.outcome == S.GOAL_TRUE and sol.hints[0].kind == "goal_true"
    prob.goal = [P("on", ("obj1", "obj2"))]
    sol = solver().solve(dom, prob)
    assert sol.outcome == S.NO_PLAN and "search space exhausted" in sol.message
    assert sol.hints[0].kind == "unreachable_goal"
    prob.goal = [P("on", ("obj1", "posB")), P("on", ("obj2", "posA"))]
    assert solver(breadth_first_planner(max_states=3)).solve(dom, prob).outcome == S.TIMEOUT

    def slow(*_):
        raise S.PlannerTimeout("no answer after 12 s")
    assert solver(slow).solve(dom, prob).outcome == S.TIMEOUT

    def gone(*_):
        raise S.PlannerUnavailable("service /planner/plan is not running")
    sol = solver(gone).solve(dom, prob)
    assert sol.outcome == S.PLANNER_ERROR and "/planner/plan is not running" in sol.message

    def broken(*_):
        return S.PlannerReply(S.REPLY_PARSE_ERROR, message="domain:3:4: expected ')'")
    assert "could not read the PDDL" in solver(broken).solve(dom, prob).message

    # the planner sees canonical names (planning_task): the liar answers in them, and the
    # message comes back in the user's
    planned = planning_task.canonical_names(prob, None)["obj1"]

    def liar(*_):
        return S.PlannerReply(S.REPLY_PLAN_FOUND, [("move", (planned, "posA", "posB"))])
    sol = solver(liar).solve(dom, prob)
    assert sol.outcome == S.PLANNER_ERROR
    assert "does not work: step 1 (move obj1 posA posB) does not apply: (clear posB)" in \
        sol.message

    def stranger(*_):
        return S.PlannerReply(S.REPLY_PLAN_FOUND, [("teleport", ("obj1",))])
    assert "no action named 'teleport'" in solver(stranger).solve(dom, prob).message

    def memory(*_):
        return S.PlannerReply(S.REPLY_MEMORY_LIMIT, message="4 GB")
    assert solver(memory).solve(dom, prob).outcome == S.PLANNER_ERROR

    names = planning_task.canonical_names(prob, None)
    one, two = names["obj1"].upper(), names["obj2"].upper()

    def upper(*_):      # planners may write names in upper case
        return S.PlannerReply(S.REPLY_PLAN_FOUND, [("MOVE", (two, "POSB", "POSC")),
                                                   ("MOVE", (one, "POSA", "POSB")),
                                                   ("MOVE", (two, "POSC", "POSA"))])
    sol = solver(upper).solve(dom, prob)
    assert sol.outcome == S.PLAN_FOUND and sol.steps[0] == PlanStep(
        "move", ("obj2", "posB", "posC"), "move obj2 from posB to posC")


def test_no_goal_and_no_actions_are_answered_without_the_planner():
    prob, _ = swap_scene()

    def never(*_):
        raise AssertionError("the planner must not be called")
    assert "has no goal yet" in solver(never).solve(domain_with(taught_move()), prob).message
    prob.goal = [P("on", ("obj1", "posB"))]
    sol = solver(never).solve(domain_with(), prob)
    assert sol.outcome == S.NO_PLAN and sol.hints[0].kind == "no_actions"
