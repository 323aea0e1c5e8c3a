#!/usr/bin/env python3
"""Bad interactions through the GUI, sent exactly as rviz sends them: each gives a visible
message (the status panel and /iropro_gui/status) and changes nothing in the core or the
simulator.

- dragging a held arm: refused, the arm does not move, the marker goes back to the gripper;
- dragging a relaxed arm where it cannot reach: a warning, the marker shows the real gripper;
- a menu entry of an action deleted meanwhile (the id rviz still had): refused by the core with
  the reason, the remaining actions untouched;
- a click on a submenu's title: refused;
- solving with no actions: refused before the planner, no plan stored;
- executing with no plan: refused, no goal sent to the execute action, nothing moves;
- and the way round rviz's missing text input: a typed name from iropro_cli reaches the menus,
  a bad one is refused.
"""
import math
import subprocess
import time
import unittest

import rospy
import rostest
from gui_driver import GuiDriver
from gui_loop import User

from iropro.msg import ExecutePlanActionGoal
from iropro.srv import ActionCommand, ProblemCommand

DOWN = (1.0, 0.0, 0.0, 0.0)


def call(name, srv, **kw):
    rospy.wait_for_service(name, timeout=60)
    return rospy.ServiceProxy(name, srv)(**kw)


def actions():
    return list(call("/iropro_core/list_actions", ActionCommand).names)


class GuiBadInteractionsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_gui_bad_interactions")
        cls.d = GuiDriver()
        cls.user = User(cls.d, "left")
        cls.goals = []
        rospy.Subscriber("/iropro_core/execute/goal", ExecutePlanActionGoal, cls.goals.append)
        cls.d.wait_for_markers("main_menu", "gripper_left", "gripper_right", timeout=90)

    def refused(self, status, *words):
        self.assertEqual(status.level, "refused", status.text)
        for w in words:
            self.assertIn(w, status.text)
        # and it is what the status panel shows (wrapped into lines there)
        want = " ".join(status.text.split())
        deadline = time.time() + 3.0
        while True:
            shown = " ".join(" ".join(self.d.panel("status")).split())
            if want in shown or time.time() > deadline:
                break
            time.sleep(0.1)
        self.assertIn(want, shown)

    def test_1_dragging_a_held_arm_moves_nothing(self):
        before = self.user.tool("left")[0]
        target = (before[0], before[1] - 0.15, before[2])
        seen = len(self.d.statuses)
        for _ in range(8):
            self.d.drag("left", target, DOWN)
            time.sleep(0.2)
        said = [s for s in self.d.statuses[seen:] if s.source == "drag/left"]
        self.assertTrue(said, "no message for the drag")
        self.assertEqual(said[-1].level, "refused")
        self.assertIn("held", said[-1].text)
        self.assertIn("Relax arm first", " ".join(self.d.panel("status")))
        time.sleep(1.5)
        after = self.user.tool("left")[0]
        self.assertLess(math.dist(before, after), 0.005, "the held arm moved")
        shown = self.d.marker_pose("gripper_left")[0]
        self.assertLess(math.dist(shown, after), 0.01, "the marker did not go back")

    def test_2_dragging_out_of_reach_is_said(self):
        self.user.ok(self.d.gripper("left", "[ ] Relax arm"))
        before = self.user.tool("left")[0]
        seen = len(self.d.statuses)
        self.d.drag("left", (2.5, 0.5, 0.1), DOWN)          # far beyond the arm
        deadline = time.time() + 15
        said = []
        while time.time() < deadline and not said:
            said = [s for s in self.d.statuses[seen:] if s.source == "reach/left"]
            time.sleep(0.2)
        self.assertTrue(said, f"no warning; last status {self.d.status().text}")
        self.assertEqual(said[0].level, "warning")
        self.assertIn("cannot reach", said[0].text)
        now = self.user.tool("left")[0]
        self.assertLess(math.dist(self.d.marker_pose("gripper_left")[0], now), 0.01)
        self.assertLess(now[0], 1.3, f"the arm went to {now} (from {before})")
        self.user.ok(self.d.gripper("left", "[ ] Freeze arm"))

    def test_3_a_menu_entry_of_a_deleted_action(self):
        d = self.d
        self.user.ok(d.main("Actions", "New action", "on the left arm"))
        self.user.ok(d.main("Actions", "New action", "on the left arm"))
        self.assertEqual(actions(), ["action1", "action2"])
        stale = d.entry_id("main_menu", "Actions", "Open", "action1")
        self.user.ok(d.main("Actions", "Delete", "delete action1"))
        self.assertEqual(actions(), ["action2"])
        s = d.click_id("main_menu", stale)                 # the menu rviz still showed
        self.refused(s, "no action named 'action1'", "nothing was changed")
        self.assertEqual(actions(), ["action2"])
        sub = d.entry_id("main_menu", "Actions")
        self.refused(d.click_id("main_menu", sub), "submenu")

    def test_4_solving_with_no_actions(self):
        d = self.d
        if not actions():
            self.user.ok(d.main("Actions", "New action", "on the left arm"))
        self.user.ok(d.main("Problems", "New problem"))
        for name in actions():
            self.user.ok(d.main("Actions", "Delete", f"delete {name}"))
        self.assertEqual(actions(), [])
        s = d.main("Problems", "Solve problem1")
        self.refused(s, "knows no actions", "Nothing was solved")
        opened = call("/iropro_core/open_problem", ProblemCommand, problem="problem1")
        self.assertTrue(opened.success, opened.message)
        self.assertEqual(opened.plan.outcome, "", "a plan was stored for problem1")

    def test_5_executing_with_no_plan(self):
        d = self.d
        if "problem1" not in call("/iropro_core/list_problems", ProblemCommand).names:
            self.user.ok(d.main("Actions", "New action", "on the left arm"))
            self.user.ok(d.main("Problems", "New problem"))
        before = self.user.tool("right")[0]
        s = d.main("Problems", "Execute plan")
        self.refused(s, "no plan to execute for problem1", "nothing moved")
        rospy.sleep(1.0)
        self.assertEqual(self.goals, [], "a goal went to /iropro_core/execute")
        self.assertLess(math.dist(before, self.user.tool("right")[0]), 0.005)

    def test_6_typed_names_from_the_cli_reach_the_menus(self):
        d = self.d
        self.user.ok(d.main("Actions", "New action", "on the right arm"))
        name = actions()[-1]
        run = subprocess.run(["rosrun", "iropro", "iropro_cli", "rename-action", name,
                              "grasp-base"], capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.assertIn("grasp-base", actions())
        deadline = time.time() + 10
        while time.time() < deadline:
            try:
                d.entry_id("main_menu", "Actions", "Open", "grasp-base")
                break
            except AssertionError:
                time.sleep(0.2)
        d.entry_id("main_menu", "Actions", "Open", "grasp-base")     # fails if still absent
        bad = subprocess.run(["rosrun", "iropro", "iropro_cli", "rename-action", "grasp-base",
                              "not a name"], capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("refused", bad.stdout)
        self.assertIn("grasp-base", actions())


if __name__ == "__main__":
    rostest.rosrun("iropro", "gui_bad_interactions", GuiBadInteractionsTest)
