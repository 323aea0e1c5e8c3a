#!/usr/bin/env python3
"""The whole teach-plan-execute loop through the GUI, driven exactly as rviz drives it.

Feedback messages on /iropro_gui/feedback only (MENU_SELECT with the ids of the published
menus, POSE_UPDATE drags of the gripper marker), on the simulator with perception, the planner
and the core running as launched. Each step is checked in the core (its latched topics and read
services), and the final goal in the simulator's ground truth:
1. teach a move of a base from posA to posC by dragging the suction arm's marker;
2. generate it, add "obj is clear", generalise obj to object (the thesis's corrections);
3. a problem: detect the initial state, goal "the base is on posB", solve (one step);
4. execute; the base is on posB in /sim/get_ground_truth, the plan panel says done;
5. back to posA from where the execution left it (the robot's world model), and Stop while the
   robot is on its way: the execution ends preempted, the panel says stopped.
"""
import math
import time
import unittest

import rospy
import rostest
from gui_driver import GuiDriver
from gui_loop import CELL, User

from iropro.domain import Predicate
from iropro.gui import panels
from actionlib_msgs.msg import GoalStatus
from iropro.msg import ExecutePlanActionResult, PlanResult, Problem
from iropro.rosmsg import action_from_msg, landmark_from_msg
from iropro.srv import ActionCommand, GetLandmarks, LoadScene

P = Predicate


def call(name, srv, **kw):
    rospy.wait_for_service(name, timeout=60)
    return rospy.ServiceProxy(name, srv)(**kw)


class GuiLoopTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_gui_loop")
        cls.d = GuiDriver()
        cls.user = User(cls.d, "right")
        cls.d.wait_for_markers("main_menu", "gripper_left", "gripper_right", timeout=90)
        res = call("/sim/load_scene", LoadScene,
                   scene_yaml="objects:\n  - {name: b1, type: base, at: posA}\n")
        assert res.success, res.message

    def test_1_teach_fix_solve_execute(self):
        d, user = self.d, self.user
        # 1. teaching by dragging
        stop = user.teach_move("posC")
        self.assertIn("8 keyframes", stop.text)
        names = call("/iropro_core/list_actions", ActionCommand).names
        self.assertEqual(names, ["action1"])
        truth = {m.name: landmark_from_msg(m) for m in
                 call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks}
        x, y = CELL.positions["posC"]
        self.assertLess(math.hypot(truth["b1"].position[0] - x, truth["b1"].position[1] - y),
                        0.03, "the demonstration did not put the base on posC")
        # 2. its conditions, fixed in the menus
        user.ok(d.main("Actions", "Demonstration", "Generate"))
        a = action_from_msg(user.current_action())
        self.assertEqual([(p.name, p.type) for p in a.parameters],
                         [("?obj", "base"), ("?from", "position"), ("?to", "position")])
        self.assertNotIn(P("clear", ("?obj",)), a.preconditions)
        user.ok(d.main("Actions", "Conditions", "Add precondition", "...", "obj is clear"))
        user.ok(d.main("Actions", "Parameters", "obj (base)", "object"))
        a = action_from_msg(user.current_action())
        self.assertIn(P("clear", ("?obj",)), a.preconditions)
        self.assertEqual(a.type_of()["?obj"], "object")
        self.assertEqual(len(a.keyframes), 8)
        self.assertIn("obj is clear", [line.strip() for line in d.panel("action model")])
        # 3. the problem
        user.ok(d.main("Problems", "New problem"))
        det = user.ok(d.main("Problems", "Detect initial state", "with the camera"))
        prob = rospy.wait_for_message("/iropro_core/current_problem", Problem, timeout=10)
        on = {f.args[1]: f.args[0] for f in prob.init if f.name == "on"}
        self.assertIn("posC", on, det.text)
        obj = on["posC"]
        user.ok(d.main("Problems", "Goal", "Add a goal fact", "...", f"{obj} is on posB"))
        prob = rospy.wait_for_message("/iropro_core/current_problem", Problem, timeout=10)
        self.assertEqual([(g.name, tuple(g.args), g.negated) for g in prob.goal],
                         [("on", (obj, "posB"), False)])
        solved = user.ok(d.main("Problems", "Solve problem1"))
        self.assertIn("plan found", solved.text)
        plan = rospy.wait_for_message("/iropro_core/current_plan", PlanResult, timeout=10)
        self.assertEqual(plan.outcome, PlanResult.OUTCOME_PLAN_FOUND)
        self.assertEqual([s.text for s in plan.steps], [f"action1 {obj} from posC to posB"])
        self.assertEqual(d.panel("plan")[0], "Plan for problem1: plan found, 1 step")
        for have, want in zip(d.panel_colors["plan"][0], panels.GOOD):     # green
            self.assertAlmostEqual(have, want, places=5)
        # 4. execution, progress in the panel, the goal in the simulator's ground truth
        done = d.main("Problems", "Execute plan", timeout=600)
        self.assertEqual(done.level, "ok", done.text)
        self.assertTrue(done.text.startswith("executed"), done.text)
        truth = {m.name: landmark_from_msg(m) for m in
                 call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks}
        x, y = CELL.positions["posB"]
        p = truth["b1"].position
        self.assertLess(math.hypot(p[0] - x, p[1] - y), CELL.perception["on_position_threshold"],
                        f"the base is at {p}, not on posB")
        rospy.sleep(1.0)
        self.assertIn(f"1. action1 {obj} from posC to posB   - done", d.panel("plan"))

    def test_2_stop_while_executing(self):
        d, user = self.d, self.user
        prob = rospy.wait_for_message("/iropro_core/current_problem", Problem, timeout=10)
        self.assertEqual(prob.name, "problem1", "test 1 did not leave its problem open")
        obj = prob.goal[0].args[0]
        user.ok(d.main("Problems", "Detect initial state",
                       "from where the last execution left things"))
        user.ok(d.main("Problems", "Goal", f"{obj} is on posB", "remove"))
        user.ok(d.main("Problems", "Goal", "Add a goal fact", "...", f"{obj} is on posA"))
        self.assertIn("plan found", user.ok(d.main("Problems", "Solve problem1")).text)
        results = []
        rospy.Subscriber("/iropro_core/execute/result", ExecutePlanActionResult, results.append)
        source, seen = d.send("main_menu", "Problems", "Execute plan")
        deadline = time.time() + 60
        while not any(line.startswith(">> 1.") for line in d.panel("plan")):
            self.assertLess(time.time(), deadline, f"no progress shown: {d.panel('plan')}")
            time.sleep(0.1)
        stop = d.main("Problems", "Stop the robot")
        self.assertEqual(stop.level, "ok", stop.text)
        end = d.answer(source, seen, timeout=120)
        self.assertEqual(end.level, "refused", end.text)
        self.assertTrue(end.text.startswith("execution stopped"), end.text)
        deadline = time.time() + 10
        while not results:
            self.assertLess(time.time(), deadline, "no result from the execute action")
            time.sleep(0.1)
        self.assertEqual(results[-1].status.status, GoalStatus.PREEMPTED)
        time.sleep(0.5)
        self.assertTrue(any(line.endswith("- stopped") for line in d.panel("plan")),
                        d.panel("plan"))


if __name__ == "__main__":
    rostest.rosrun("iropro", "gui_loop", GuiLoopTest)
