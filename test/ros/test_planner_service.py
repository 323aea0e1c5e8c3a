#!/usr/bin/env python3
"""The planner node answers /planner/plan: a plan (checked by both validators), an unsolvable task
with its hint material, a parse error with its location, a request's own time limit, and the
optimal mode (a shortest plan, or the satisficing one with a warning when its budget runs out),
and ~search (a named search configuration; an unknown name leaves the default)."""
import os
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
from roslib.packages import find_node

from iropro.srv import Plan, PlanRequest, PlanResponse

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import validate_plan  # noqa: E402  (tools/validate_plan.py: its own PDDL reader)
THESIS = os.path.join(HERE, "..", "data", "thesis")


def read(name):
    with open(os.path.join(THESIS, name)) as f:
        return f.read()


def hanoi(n):
    objs = " ".join(f"d{i}" for i in range(1, n + 1))
    init = [f"(smaller {p} d{i})" for i in range(1, n + 1) for p in ("p1", "p2", "p3")]
    init += [f"(smaller d{j} d{i})" for i in range(1, n + 1) for j in range(i + 1, n + 1)]
    init += ["(clear p2)", "(clear p3)", "(clear d1)"]
    init += [f"(on d{i} d{i + 1})" for i in range(1, n)]
    init.append(f"(on d{n} p1)")
    return (f"(define (problem h) (:domain hanoi) (:objects p1 p2 p3 {objs}) "
            f"(:init {' '.join(init)}) "
            f"(:goal (and (on d{n} p3))))")


HANOI_DOMAIN = """(define (domain hanoi) (:requirements :strips)
  (:predicates (clear ?x) (on ?x ?y) (smaller ?x ?y))
  (:action move :parameters (?disc ?from ?to)
    :precondition (and (smaller ?to ?disc) (on ?disc ?from) (clear ?disc) (clear ?to))
    :effect (and (clear ?from) (on ?disc ?to) (not (on ?disc ?from)) (not (clear ?to)))))"""


def gripper(n):
    balls = [f"ball{i}" for i in range(1, n + 1)]
    init = ["(room rooma)", "(room roomb)", "(gripper left)", "(gripper right)", "(at-robby rooma)",
            "(free left)", "(free right)"] + [f"(ball {b}) (at {b} rooma)" for b in balls]
    goal = " ".join(f"(at {b} roomb)" for b in balls)
    return (f"(define (problem g) (:domain gripper-strips) (:objects rooma roomb left right "
            f"{' '.join(balls)}) (:init {' '.join(init)}) (:goal (and {goal})))")


def read_ipc(rel):
    with open(os.path.join(HERE, "..", "data", "ipc", rel)) as f:
        return f.read()


class PlannerServiceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_planner_service")
        rospy.wait_for_service("/planner/plan", timeout=30)
        cls.plan = rospy.ServiceProxy("/planner/plan", Plan)

    def validate(self, domain, problem, steps):
        tool = find_node("iropro", "iropro_validate_plan")
        self.assertTrue(tool, "iropro_validate_plan is not built")
        with tempfile.TemporaryDirectory() as tmp:
            paths = []
            plan = "\n".join(s.text for s in steps)
            for name, text in (("d.pddl", domain), ("p.pddl", problem), ("plan", plan)):
                paths.append(os.path.join(tmp, name))
                with open(paths[-1], "w") as f:
                    f.write(text)
            r = subprocess.run([tool[0]] + paths, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        # and by the validator that shares nothing with the planner, so that a parser bug cannot
        # hide in both
        v = validate_plan.validate(domain, problem, plan)
        self.assertTrue(v.valid, v.message)

    def test_plan_found_uses_the_problems_spelling(self):
        domain, problem = read("domain.pddl"), read("swap.pddl")
        resp = self.plan(PlanRequest(domain_pddl=domain, problem_pddl=problem, time_limit=0))
        self.assertEqual(resp.outcome, PlanResponse.PLAN_FOUND, resp.message)
        self.assertGreaterEqual(len(resp.steps), 3)
        for s in resp.steps:
            self.assertIn(s.action, ("move-vacuum", "move-grip", "side-pp"))
            self.assertEqual(s.text, "(" + " ".join([s.action] + list(s.args)) + ")")
            for a in s.args:
                # not lower-cased
                self.assertIn(a, ("obj1", "obj2", "posA", "posB", "posC", "posM"))
        self.validate(domain, problem, resp.steps)
        # Appendix F's habits come back as warnings, with their place in the text.
        self.assertIn("problem:13:8: warning: the goal is a list of facts without (and ...); "
                      "read as their conjunction", resp.warnings)
        self.assertTrue(any("negated initial fact (not (clear posB)) ignored" in w
                            for w in resp.warnings))
        self.assertGreater(resp.expanded_states, 0)
        self.assertGreater(resp.seconds, 0.0)

    def test_unsolvable_comes_with_hint_material(self):
        resp = self.plan(PlanRequest(domain_pddl=read("domain.pddl"),
                                     problem_pddl=read("blocks-world-task2.pddl")))
        self.assertEqual(resp.outcome, PlanResponse.UNSOLVABLE, resp.message)
        self.assertEqual(list(resp.unreachable_goals), ["(on obj4 obj3)", "(on obj2 obj4)"])
        self.assertEqual(len(resp.impossible_actions), 1)
        self.assertTrue(resp.impossible_actions[0].startswith("side-pp: "), resp.impossible_actions)
        self.assertEqual(len(resp.steps), 0)
        self.assertIn("unreachable", resp.message)

    def test_empty_plan(self):
        problem = ("(define (problem done) (:domain iRoPro) (:objects posA - position obj1 - cube) "
                   "(:init (on obj1 posA) (clear obj1)) (:goal (and (on obj1 posA))))")
        resp = self.plan(PlanRequest(domain_pddl=read("domain.pddl"), problem_pddl=problem))
        self.assertEqual(resp.outcome, PlanResponse.EMPTY_PLAN, resp.message)
        self.assertEqual(len(resp.steps), 0)

    def test_parse_error_says_where(self):
        problem = "(define (problem b) (:domain iRoPro)\n  (:objects x - sphere) (:goal (clear x)))"
        resp = self.plan(PlanRequest(domain_pddl=read("domain.pddl"), problem_pddl=problem))
        self.assertEqual(resp.outcome, PlanResponse.PARSE_ERROR)
        self.assertEqual(resp.message, "problem:2:17: error: unknown type 'sphere'")
        resp = self.plan(PlanRequest(domain_pddl="(define (domain d)", problem_pddl=problem))
        self.assertEqual(resp.outcome, PlanResponse.PARSE_ERROR)
        self.assertTrue(resp.message.startswith("domain:1:1: error: unbalanced '('"), resp.message)

    def test_request_time_limit(self):
        resp = self.plan(PlanRequest(domain_pddl=HANOI_DOMAIN, problem_pddl=hanoi(18),
                                     time_limit=0.3))
        self.assertEqual(resp.outcome, PlanResponse.TIME_LIMIT, resp.message)
        self.assertTrue(resp.message.startswith("time limit of 0.3 s reached"), resp.message)
        # The limit is CPU time (SearchLimits): how soon it stops after 0.3 s of it is the
        # gtest Planner.TimeLimit's check; here the wall clock would measure the machine's load.
        # The node is still there afterwards.
        resp = self.plan(PlanRequest(domain_pddl=read("domain.pddl"),
                                     problem_pddl=read("house.pddl")))
        self.assertEqual(resp.outcome, PlanResponse.PLAN_FOUND, resp.message)

    def test_optimal_plan_is_proved_shortest(self):
        domain, problem = read("domain.pddl"), read("house.pddl")
        sat = self.plan(PlanRequest(domain_pddl=domain, problem_pddl=problem))
        # Not asked for, but the node's ~improve_time_limit proves such a small plan shortest.
        self.assertTrue(sat.optimal, sat.message)
        resp = self.plan(PlanRequest(domain_pddl=domain, problem_pddl=problem, optimal=True,
                                     optimal_time_limit=5.0))
        self.assertEqual(resp.outcome, PlanResponse.PLAN_FOUND, resp.message)
        self.assertTrue(resp.optimal, resp.message)
        self.assertIn("(proved shortest)", resp.message)
        self.assertLessEqual(len(resp.steps), len(sat.steps))
        self.validate(domain, problem, resp.steps)

    def test_optimal_falls_back_with_a_warning(self):
        domain, problem = read_ipc("gripper/domain.pddl"), gripper(40)
        resp = self.plan(PlanRequest(domain_pddl=domain, problem_pddl=problem, optimal=True,
                                     optimal_time_limit=0.05))
        self.assertEqual(resp.outcome, PlanResponse.PLAN_FOUND, resp.message)
        self.assertFalse(resp.optimal)
        warning = [w for w in resp.warnings if w.startswith("no shortest plan proved")]
        self.assertEqual(len(warning), 1, resp.warnings)
        self.assertIn("time budget of 0.05 s", warning[0])
        self.validate(domain, problem, resp.steps)
        # optimal_time_limit 0: the node's ~optimal_time_limit (0.2 s in planner_service.test).
        resp = self.plan(PlanRequest(domain_pddl=domain, problem_pddl=problem, optimal=True))
        self.assertFalse(resp.optimal)
        self.assertTrue(any("time budget of 0.2 s" in w for w in resp.warnings), resp.warnings)

    def test_search_parameter(self):
        domain, problem = read_ipc("gripper/domain.pddl"), gripper(4)
        by = {}
        for ns in ("", "/lama", "/bad"):
            rospy.wait_for_service(ns + "/planner/plan", timeout=30)
            resp = rospy.ServiceProxy(ns + "/planner/plan", Plan)(
                PlanRequest(domain_pddl=domain, problem_pddl=problem))
            self.assertEqual(resp.outcome, PlanResponse.PLAN_FOUND, resp.message)
            self.validate(domain, problem, resp.steps)
            by[ns] = resp.message
        # The default (launch/planner.launch: ehc-lama+bfws) starts with enforced hill-climbing,
        # which solves gripper; ~search lama runs the landmark search alone; "fastest" is no
        # search, so that node keeps the default.
        self.assertIn(" by enforced hill-climbing", by[""])
        self.assertIn(" by lazy greedy search on h_FF + landmark count", by["/lama"])
        self.assertIn(" by enforced hill-climbing", by["/bad"])


if __name__ == "__main__":
    rostest.rosrun("iropro", "planner_service", PlannerServiceTest)
