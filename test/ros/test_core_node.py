#!/usr/bin/env python3
"""iropro_core over ROS, without robot or planner: services answer, refusals come back as
messages (success false), latched topics follow, ~execute refuses what it cannot run, and
the database survives a SIGKILL of the node in the middle of a stream of saves."""
import os
import random
import sqlite3
import tempfile
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from core_helpers_ros import kill_core, start_core

from iropro.msg import ActionModel, ExecutePlanAction, ExecutePlanGoal, PlanResult, Predicate
from iropro.srv import (ActionCommand, Describe, Detect, ModelEdit, ProblemCommand, Solve,
                        Transfer)

THESIS = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "data", "thesis")


def call(name, srv, **kw):
    rospy.wait_for_service("/iropro_core/" + name, timeout=30)
    return rospy.ServiceProxy("/iropro_core/" + name, srv)(**kw)


class CoreNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_core_node")
        cls.tmp = tempfile.mkdtemp(prefix="iropro-core-node-")

    def setUp(self):
        self.db = os.path.join(self.tmp, f"{self.id().split('.')[-1]}.db")
        self.proc = start_core(self.db, planner_service="/no_planner_here/plan",
                               segment_service="/no_perception_here/segment")

    def tearDown(self):
        kill_core(self.proc)

    def test_every_study_operation_is_advertised(self):
        import rosservice
        from iropro.core.session import ACTIVITY_LOG_OPERATIONS
        advertised = set(rosservice.get_service_list(namespace="/iropro_core"))
        for name in set(ACTIVITY_LOG_OPERATIONS.values()) - {"execute"}:
            self.assertIn("/iropro_core/" + name, advertised)
        client = actionlib.SimpleActionClient("/iropro_core/execute", ExecutePlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(30)))

    def test_action_services_and_refusals(self):
        r = call("add_action", ActionCommand, action="move", arm="right")
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.action.name, "move")
        self.assertEqual(r.action.arm, "right")
        latched = rospy.wait_for_message("/iropro_core/current_action", ActionModel, timeout=10)
        self.assertEqual(latched.name, "move")
        r = call("add_action", ActionCommand, action="move vacuum")
        self.assertFalse(r.success)
        self.assertIn("cannot be an action name", r.message)
        r = call("add_condition", ModelEdit, target="move", section="precondition",
                 text="obj is clear")
        self.assertFalse(r.success)
        self.assertIn("'obj' is not a parameter of move (its parameters: none)", r.message)
        r = call("add_condition", ModelEdit, target="move", section="precondition",
                 fact=Predicate(name="on", args=["?obj"]))
        self.assertFalse(r.success)
        r = call("rename_action", ActionCommand, action="move", new_name="move-vacuum")
        self.assertTrue(r.success, r.message)
        self.assertEqual(call("list_actions", ActionCommand).names, ["move-vacuum"])
        r = call("detect_world", Detect)
        self.assertFalse(r.success)
        self.assertIn("perception is not running: no service /no_perception_here/segment",
                      r.message)
        r = call("start_demo", ActionCommand, action="move-vacuum")
        self.assertFalse(r.success)
        self.assertIn("perception is not running", r.message)

    def test_problems_solve_hints_and_execute_refusals(self):
        two = os.path.join(self.tmp, "domain-two.pddl")
        text = open(os.path.join(THESIS, "domain.pddl")).read()
        with open(two, "w") as f:
            f.write(text[:text.index("(:action side-pp")] + ")\n")
        r = call("import", Transfer, paths=[two, os.path.join(THESIS, "swap.pddl")])
        self.assertTrue(r.success, r.message)
        r = call("open_problem", ProblemCommand, problem="study-task3-swap")
        self.assertTrue(r.success, r.message)
        self.assertEqual(set(r.problem.goal[0].args), {"obj1", "posB"})
        r = call("solve", Solve, problem="study-task3-swap")
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.result.outcome, PlanResult.OUTCOME_PLANNER_ERROR)
        self.assertIn("no service /no_planner_here/plan", r.result.message)
        latched = rospy.wait_for_message("/iropro_core/current_plan", PlanResult, timeout=10)
        self.assertEqual(latched.outcome, PlanResult.OUTCOME_PLANNER_ERROR)
        r = call("add_goal", ModelEdit, target="study-task3-swap", text="obj1 is thin")
        self.assertTrue(r.success, r.message)
        r = call("show_hints", Solve, problem="study-task3-swap")
        self.assertTrue(r.success, r.message)
        self.assertIn("no action makes 'obj1 is thin' true: add the effect 'obj is thin' to an "
                      "action", r.result.hints[0])
        self.assertEqual(r.result.hint_kinds[0], "unreachable_goal")
        r = call("add_goal", ModelEdit, target="study-task3-swap", text="obj1 is on posA")
        self.assertFalse(r.success)
        self.assertIn("one object cannot be on two things at once", r.message)
        d = rospy.ServiceProxy("/iropro_core/describe", Describe)(problem="study-task3-swap")
        self.assertIn("(:action move-vacuum", d.domain_pddl)
        self.assertIn("(on obj1 posA)", d.problem_pddl)
        client = actionlib.SimpleActionClient("/iropro_core/execute", ExecutePlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(30)))
        client.send_goal(ExecutePlanGoal(problem="study-task3-swap"))
        self.assertTrue(client.wait_for_result(rospy.Duration(30)))
        res = client.get_result()
        self.assertFalse(res.success)
        self.assertIn("has no plan to execute: solve it first", res.message)

    def test_sigkill_in_the_middle_of_saving_loses_nothing_saved_before(self):
        acked = []
        for round_ in range(2):
            stop = threading.Event()

            def writer(start):
                i = start
                proxy = rospy.ServiceProxy("/iropro_core/add_action", ActionCommand)
                copy = rospy.ServiceProxy("/iropro_core/copy_action", ActionCommand)
                while not stop.is_set():
                    try:
                        if proxy(action=f"a{i}", arm="left").success and \
                                copy(action=f"a{i}", new_name=f"c{i}").success:
                            acked.append(i)
                    except Exception:
                        return          # the node died under us
                    i += 1
            before = len(acked)
            t = threading.Thread(target=writer, args=(1000 * round_,))
            t.start()
            # a few saves acknowledged first (counted, not timed: on a loaded machine one save
            # took over a second and a fixed 2-3 s wait saw a single one), then the kill lands
            # at a random moment of the saves that follow
            deadline = time.monotonic() + 120.0
            while len(acked) - before < 4 and t.is_alive() and time.monotonic() < deadline:
                time.sleep(0.05)
            self.assertGreaterEqual(len(acked) - before, 4, "the core acknowledged no saves")
            time.sleep(random.random())
            kill_core(self.proc)        # SIGKILL while the writer is saving
            stop.set()
            t.join(30)
            db = sqlite3.connect(self.db)
            self.assertEqual(db.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            db.close()
            self.proc = start_core(self.db, planner_service="/no_planner_here/plan")
            names = set(call("list_actions", ActionCommand).names)
            for i in acked:
                self.assertIn(f"a{i}", names)
                self.assertIn(f"c{i}", names)
            # each stored action opens (no half-written rows)
            for n in sorted(names)[:50]:
                self.assertTrue(call("open_action", ActionCommand, action=n).success)


if __name__ == "__main__":
    rostest.rosrun("iropro", "core_node", CoreNodeTest)
