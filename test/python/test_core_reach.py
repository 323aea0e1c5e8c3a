"""Reach-aware planning: what each action reaches where (columns and stack levels), the PDDL
that carries it, plans over both arms (hand-overs), plans that do not depend on names, their
length against a brute-force search, and the hints when the arms cannot do it.

Most tests use a cell of two gantry arms whose limits are boxes (core_helpers): the left one
stops short of posA, the right one short of posC, so what is reachable is known exactly. The
planner is our own iropro_ff through its command line; plans are checked by brute_force's
replay, which decides reach from the 'on' facts and shares nothing with the PDDL."""
import numpy as np
import pybullet
import pytest
from core_helpers import (CELL, LEFT_GANTRY, RIGHT_GANTRY, GantryKinematics, ff_planner,
                          gantry_move, table_problem)

from iropro.core import planning_task
from iropro.core import solving as S
from iropro.core.brute_force import check_plan, shortest_plan
from iropro.core.hints import HintFinder
from iropro.core.reach import ReachAnalysis
from iropro.core.solving import planning_problem
from iropro.domain import Domain, Predicate
from iropro.kinematics import ArmKinematics

P = Predicate
GRIPPERS = {"left": "claw", "right": "suction"}


def two_arm_cell(**gantries):
    kin = {"left": GantryKinematics(**gantries.get("left", LEFT_GANTRY)),
           "right": GantryKinematics(**gantries.get("right", RIGHT_GANTRY))}
    return ReachAnalysis(CELL, kin)


def thesis_domain(*actions):
    return Domain("iropro", CELL.types, list(CELL.predicates.values()), list(actions))


def claw_and_cup():
    claw = gantry_move("claw-top", "left")
    claw.preconditions.append(P("thin", ("?obj",)))
    cup = gantry_move("suction-top", "right")
    cup.preconditions.append(P("flat", ("?obj",)))
    return thesis_domain(claw, cup)


def solve(domain, prob, ra=None, planner=None):
    ra = ra or two_arm_cell()
    pp, _ = planning_problem(domain, prob)
    pp.landmarks = prob.landmarks
    reach = ra.analyse(domain.actions, pp, CELL.types)
    solver = S.Solver(planner or ff_planner(), HintFinder(CELL.vocabulary(), GRIPPERS))
    return solver.solve(domain, prob, 20.0, reach, ra), reach, pp


def arms_of(domain, sol):
    return [domain.action(s.action).arm for s in sol.steps]


# ---- the arm model ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def baxter():
    k = {arm: ArmKinematics(arm) for arm in ("left", "right")}
    yield k
    for v in k.values():
        v.close()


@pytest.mark.parametrize("arm", ["left", "right"])
def test_the_numpy_chain_is_pybullets_forward_kinematics(baxter, arm):
    k = baxter[arm]
    rng = np.random.default_rng(3)
    for q in rng.uniform(k.lower, k.upper, (30, 7)):
        p, quat = k.fk(q)
        k._set(q)
        s = k._p.getLinkState(k._body, k._tool, computeForwardKinematics=True)
        assert np.linalg.norm(p - np.array(s[4])) < 1e-6
        R = np.array(pybullet.getMatrixFromQuaternion(s[5])).reshape(3, 3)
        R2 = np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
        assert np.abs(R - R2).max() < 1e-5


def test_a_batch_item_runs_exactly_the_iterations_ik_runs_alone(baxter):
    k = baxter["left"]
    targets = [k.fk(q) for q in ([0.2, -0.6, 0.1, 1.2, -0.1, 0.9, 0.3],
                                 [-0.3, -0.4, 0.2, 1.5, 0.1, 0.6, -0.2])]
    seed = [0.0, -0.5, 0.0, 1.0, 0.0, 1.0, 0.0]
    batch = k.solve_batch([t[0] for t in targets], [t[1] for t in targets], [seed, seed])
    for (p, q), r in zip(targets, batch):
        assert r.within(0.002, 0.02)
        assert np.allclose(k.ik(p, q, seed=seed), r.joints, atol=1e-9)


# ---- what each action reaches where ----------------------------------------------------------
def test_each_keyframe_group_depends_on_one_parameters_place():
    ra = two_arm_cell()
    prog = ra.program(gantry_move("claw-top", "left"))
    _, groups = ra._program(gantry_move("claw-top", "left"))
    assert [(g.keyframes, g.identities, g.situations) for g in groups] == [
        ((0, 1), ("?obj",), ("?obj",)),            # approach and grasp: where the object is
        ((2,), ("?from",), ("?obj",)),             # the lift above what it stood on
        ((3, 4, 5), ("?to",), ("?to",))]           # carry, set down and back up: the goal
    assert prog.grasped == {2: "?obj"} and prog.moved == {"?obj": "?to"}


def test_reach_is_decided_per_column_and_level_and_said_in_english():
    ra = two_arm_cell()
    claw = gantry_move("claw-top", "left")
    prob = table_problem([("c1", "cube", "posB"), ("c2", "cube", "c1")])
    r = ra.analyse([claw], prob, CELL.types)
    a = r.actions["claw-top"]
    prog = ra.program(claw)
    for col in ("posB", "posC", "posM"):
        assert all(ra.can_pick(a, prog, col, lv) for lv in (1, 2))
        assert all(ra.can_place(a, prog, col, lv, "?to") for lv in (0, 1))
    assert not any(ra.can_pick(a, prog, "posA", lv) for lv in (1, 2))
    assert not ra.can_place(a, prog, "posA", 0, "?to")
    assert ra.describe(claw, None, CELL.types, "the claw") == [
        "reach: the claw (claw-top) reaches posB, posC and posM; not posA"]


def test_an_arm_that_reaches_a_position_only_above_the_table_says_so():
    # the cup's gantry cannot go below z -0.10 at any y: it takes nothing off the table,
    # only from a stack (levels 2 and 3), and puts things only on top of others
    ra = two_arm_cell(right=dict(lower=(0.3, -0.9, -0.10, -3.0, -1, -1, -1),
                                 upper=(1.0, 0.9, 0.6, 3.0, 1, 1, 1)))
    cup = gantry_move("suction-top", "right")
    text = ra.describe(cup, None, CELL.types, "the suction cup")[0]
    assert "posA only higher up (takes from on top of 1 or 2 objects, puts on top of " \
           "1 or 2 objects)" in text


def test_the_ik_answers_are_kept_and_a_second_detection_costs_only_new_targets():
    ra = two_arm_cell()
    dom = claw_and_cup()
    first = ra.analyse(dom.actions, table_problem([("c1", "cube", "posC")]), CELL.types)
    assert first.solved == first.targets > 0
    # the same cube 1 cm off: only the targets of its detected pose are new
    moved = table_problem([("c1", "cube", "posC")])
    lm = moved.landmarks["c1"]
    lm.position = (lm.position[0] + 0.01, lm.position[1], lm.position[2])
    again = ra.analyse(dom.actions, moved, CELL.types)
    assert 0 < again.solved < first.solved / 4
    assert again.facts() and ra.analyse(dom.actions, moved, CELL.types) is again


# ---- plans over both arms ---------------------------------------------------------------------
def test_a_cube_from_posc_to_posa_is_handed_over_through_a_position_both_reach():
    dom = claw_and_cup()
    prob = table_problem([("c1", "cube", "posC")], ["(on c1 posA)"])
    sol, reach, pp = solve(dom, prob)
    assert sol.outcome == S.PLAN_FOUND and sol.reach_checked
    assert arms_of(dom, sol) == ["left", "right"]              # the claw, then the cup
    handover = sol.steps[0].args[2]
    assert handover in ("posB", "posM") and sol.steps[1].args[1] == handover
    check_plan(dom, pp, reach, [(s.action, s.args) for s in sol.steps])
    assert "(reach-claw-top-1 cube1 posC level1)" in sol.problem_pddl
    assert "(reach-claw-top-3 posA posA level0)" not in sol.problem_pddl


def test_the_three_cube_cycle_uses_both_arms_and_is_as_short_as_brute_force_finds():
    dom = claw_and_cup()
    prob = table_problem([("a", "cube", "posA"), ("m", "cube", "posM"), ("c", "cube", "posC")],
                         ["(on a posM)", "(on m posC)", "(on c posA)"])
    sol, reach, pp = solve(dom, prob)
    best, _ = shortest_plan(dom, pp, reach)
    assert sol.outcome == S.PLAN_FOUND and len(best) == 4
    check_plan(dom, pp, reach, [(s.action, s.args) for s in sol.steps])
    assert sol.optimal and len(sol.steps) == len(best)      # A* proved it, brute force agrees
    assert set(arms_of(dom, sol)) == {"left", "right"}


def test_without_reach_the_planner_would_give_the_claw_a_move_it_cannot_do():
    # the bug this prevents: both actions apply, and the tie goes to whichever comes first
    dom = claw_and_cup()
    prob = table_problem([("c1", "cube", "posC")], ["(on c1 posA)"])
    blind = S.Solver(ff_planner(), HintFinder(CELL.vocabulary())).solve(dom, prob, 20.0)
    assert [s.action for s in blind.steps] == ["claw-top"] and not blind.reach_checked
    assert any("reach was not checked" in w for w in blind.warnings)
    ra = two_arm_cell()
    pp, _ = planning_problem(dom, prob)
    pp.landmarks = prob.landmarks
    with pytest.raises(ValueError, match="out of reach"):
        check_plan(dom, pp, ra.analyse(dom.actions, pp, CELL.types),
                   [(s.action, s.args) for s in blind.steps])


def test_a_pile_carried_whole_takes_its_riders_places_along():
    # claw-side takes a cube with what stands on it (no 'obj is clear'); the cup can only
    # work at posA and posM here, so the rider must be taken off where the pile went
    side = gantry_move("claw-side", "left", obj_type="cube", from_type="position",
                       to_type="position", clear=False)
    side.preconditions.append(P("clear", ("?obj",), True))
    cup = gantry_move("suction-top", "right")
    dom = thesis_domain(side, cup)
    ra = two_arm_cell(right=dict(lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1),
                                 upper=(0.7, 0.1, 0.6, 3.0, 1, 1, 1)))   # not posB (x 0.76)
    prob = table_problem([("c1", "cube", "posB"), ("c2", "cube", "c1")],
                         ["(on c1 posM)", "(on c2 posA)"])
    sol, reach, pp = solve(dom, prob, ra)
    assert sol.outcome == S.PLAN_FOUND
    assert [s.action for s in sol.steps] == ["claw-side", "suction-top"]
    assert sol.steps[1].args == ("c2", "c1", "posA")
    check_plan(dom, pp, reach, [(s.action, s.args) for s in sol.steps])
    assert "claw-side-carrying-1" in sol.domain_pddl


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_same_scene_and_goal_give_the_same_plan_whatever_the_names_and_order(seed):
    dom = claw_and_cup()
    scene = [("a", "cube", "posA"), ("m", "cube", "posM"), ("c", "cube", "posC")]
    goal = ["(on a posM)", "(on m posC)", "(on c posA)"]
    sol, _, _ = solve(dom, table_problem(scene, goal))
    rng = np.random.default_rng(seed)
    names = ["x" + str(int(v)) for v in rng.choice(1000, 3, replace=False)]
    rename = dict(zip("amc", names))
    order = list(rng.permutation(3))
    shuffled = [(rename[n], t, at) for n, t, at in (scene[i] for i in order)]
    goal2 = [g.replace(" a ", f" {rename['a']} ").replace(" m ", f" {rename['m']} ")
             .replace(" c ", f" {rename['c']} ") for g in goal]
    prob2 = table_problem(shuffled, goal2)
    prob2.init = list(reversed(prob2.init))
    sol2, _, _ = solve(dom, prob2)
    back = {v: k for k, v in rename.items()}
    assert [(s.action, tuple(back.get(x, x) for x in s.args)) for s in sol2.steps] == \
        [(s.action, s.args) for s in sol.steps]
    assert sol2.problem_pddl == sol.problem_pddl


@pytest.mark.parametrize("case", range(6))
def test_planned_lengths_match_brute_force_on_small_problems(case):
    dom = claw_and_cup()
    scenes = [
        ([("c1", "cube", "posC")], ["(on c1 posA)"]),
        ([("c1", "cube", "posA")], ["(on c1 posC)"]),
        ([("c1", "cube", "posB"), ("c2", "cube", "c1")], ["(on c1 c2)"]),
        ([("c1", "cube", "posA"), ("c2", "cube", "posC")], ["(on c1 posC)", "(on c2 posA)"]),
        ([("c1", "cube", "posM"), ("c2", "cube", "posC"), ("c3", "cube", "posB")],
         ["(on c2 c1)", "(on c3 c2)"]),
        ([("b1", "base", "posA"), ("k1", "cube", "posM"), ("r1", "roof", "posC")],
         ["(on b1 posB)", "(on k1 b1)", "(on r1 k1)"]),
    ]
    objs, goal = scenes[case]
    sol, reach, pp = solve(dom, table_problem(objs, goal))
    best, _ = shortest_plan(dom, pp, reach)
    if best is None:
        assert sol.outcome == S.NO_PLAN
        return
    assert sol.outcome == S.PLAN_FOUND
    check_plan(dom, pp, reach, [(s.action, s.args) for s in sol.steps])
    assert sol.optimal and len(sol.steps) == len(best)


def test_a_place_only_at_the_edge_of_reach_is_used_when_no_plan_does_without_and_said():
    # the cup's gantry stops 5 mm short of posC: within what execution accepts, not within
    # the IK's own tolerance
    ra = two_arm_cell(right=dict(lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1),
                                 upper=(1.0, 0.245, 0.6, 3.0, 1, 1, 1)))
    cup = gantry_move("suction-top", "right")
    dom = thesis_domain(cup)
    assert "posC only at the edge of its reach" in ra.describe(cup, None, CELL.types)[0]
    sol, reach, pp = solve(dom, table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]), ra)
    assert sol.outcome == S.PLAN_FOUND and sol.at_edge
    assert any("step 1 works at the edge of the arm's reach" in w for w in sol.warnings)
    # with a way round through places well inside, that way is taken instead
    claw = gantry_move("claw-top", "left")
    sol, _, _ = solve(thesis_domain(claw, cup),
                      table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]), ra)
    assert sol.outcome == S.PLAN_FOUND and not sol.at_edge and len(sol.steps) == 2


# ---- when the arms cannot do it: hints ------------------------------------------------------
def test_a_roof_for_posa_names_the_claws_reach_and_the_cups_grip():
    dom = claw_and_cup()
    sol, _, _ = solve(dom, table_problem([("r1", "roof", "posC")], ["(on r1 posA)"]))
    assert sol.outcome == S.NO_PLAN
    texts = [h.text for h in sol.hints if h.kind == "reach"]
    assert "no action can put r1 on posA: the claw (claw-top) does not reach posA and the " \
           "suction cup (suction-top) cannot hold a roof ('r1 is flat' is not so)" in texts


def test_an_object_no_arm_can_take_from_where_it_stands_is_named():
    dom = claw_and_cup()
    sol, _, _ = solve(dom, table_problem([("b1", "base", "posC")], ["(on b1 posA)"]))
    assert sol.outcome == S.NO_PLAN
    assert "no action can take b1 from posC, where it stands: the suction cup (suction-top) " \
           "does not reach posC and the claw (claw-top) cannot hold a base ('b1 is thin' is " \
           "not so)" in [h.text for h in sol.hints]


def test_no_position_both_arms_reach_means_no_hand_over_and_the_hint_says_so():
    dom = claw_and_cup()
    ra = two_arm_cell(left=dict(lower=(0.3, 0.1, -0.3, -3.0, -1, -1, -1),
                                upper=(1.0, 0.9, 0.6, 3.0, 1, 1, 1)),      # posC only
                      right=dict(lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1),
                                 upper=(1.0, -0.1, 0.6, 3.0, 1, 1, 1)))    # posA only
    sol, _, _ = solve(dom, table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]), ra)
    assert sol.outcome == S.NO_PLAN
    assert any(h.text.startswith("no chain of moves takes c1 from posC to posA") and
               "a hand-over needs a position both reach" in h.text for h in sol.hints)


def test_an_action_without_motion_is_left_out_and_said():
    dom = claw_and_cup()
    dom.actions[1].keyframes = []
    sol, _, _ = solve(dom, table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]))
    assert sol.outcome == S.NO_PLAN
    assert any(h.text.startswith("suction-top has no demonstrated motion") for h in sol.hints)


# ---- the planning task --------------------------------------------------------------------
def test_canonical_names_follow_type_and_place_not_the_given_names():
    prob = table_problem([("zz", "cube", "posC"), ("aa", "cube", "posA"), ("b", "base", "posB")])
    names = planning_task.canonical_names(prob, None)
    assert names["aa"] == "cube1" and names["zz"] == "cube2" and names["b"] == "base1"
    assert names["posA"] == "posA"


def test_the_solver_asks_for_a_shortest_plan_on_thesis_sized_problems_and_says_if_not():
    asked = []

    def planner(d, p, limit, optimal=False, optimal_time_limit=0.0):
        asked.append((optimal, optimal_time_limit))
        return ff_planner()(d, p, limit)
    dom = claw_and_cup()
    sol, _, _ = solve(dom, table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]),
                      planner=planner)
    assert asked == [(True, 5.0)] and sol.optimal_requested and not sol.optimal
    assert any("could not prove" in w and "more steps than needed" in w for w in sol.warnings)

    def proving(d, p, limit, optimal=False, optimal_time_limit=0.0):
        r = ff_planner()(d, p, limit)
        r.optimal = optimal
        return r
    sol, _, _ = solve(dom, table_problem([("c1", "cube", "posC")], ["(on c1 posA)"]),
                      planner=proving)
    assert sol.optimal and sol.message.endswith("(the fewest possible)")
    big = table_problem([(f"c{i}", "cube", p) for i, p in enumerate(
        ["posA", "posB", "posC", "posM"])] + [("c9", "cube", "c0"), ("c8", "cube", "c1"),
                                              ("c7", "cube", "c2")])
    assert not S.Solver(planner, HintFinder(CELL.vocabulary())).wants_optimal(big)


def test_a_plan_that_breaks_reach_is_refused_as_a_planner_error():
    dom = claw_and_cup()
    prob = table_problem([("c1", "cube", "posC")], ["(on c1 posA)"])

    def liar(d, p, limit, **_):   # claw-top straight to posA, with made-up places
        return S.PlannerReply(S.REPLY_PLAN_FOUND, [("claw-top", (
            "cube1", "posC", "posA", "posC", "level1", "level0", "posA", "level0", "level1"))])
    sol, _, _ = solve(dom, prob, planner=liar)
    assert sol.outcome == S.PLANNER_ERROR and "reach-claw-top-3" in sol.message
