#!/usr/bin/env python3
"""The stack under a namespace (stack_namespace.test: iropro.launch in <group ns="cell1">).

1. Every node, topic and service of the stack is under /cell1 (only /clock, /tf, /tf_static
   and rosout's topics are global, by ROS convention): two cells could share a master.
2. A demonstration through the GUI as rviz would send it (drag:=robot: each drag of the gripper
   marker goes to the core, which moves the arm through the robot's trajectory action), from
   this namespace with relative names only: the base moves from posA to posC, and
   generate_action infers the move.
3. Nothing in the stack used the simulator's own interface but this test (the simulated person).
"""
import math
import unittest

import rosgraph
import rospy
import rostest
from core_helpers_ros import simulator_users
from gui_driver import GuiDriver
from gui_loop import CELL, User

from iropro.rosmsg import action_from_msg, landmark_from_msg
from iropro.srv import ActionCommand, GetLandmarks, LoadScene

NS = "/cell1"
GLOBAL = {"/clock", "/tf", "/tf_static", "/rosout", "/rosout_agg"}


def call(service, srv, **kw):
    rospy.wait_for_service(service, timeout=120)
    return rospy.ServiceProxy(service, srv)(**kw)


class StackUnderNamespaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_stack_namespace")
        assert rospy.get_namespace() == NS + "/", rospy.get_namespace()
        for s in ("iropro_core/list_actions", "sim/load_scene", "planner/plan",
                  "tabletop_segmentation/segment", "workcell/landmarks", "shelf/specify",
                  "gui/refresh"):
            rospy.wait_for_service(s, timeout=120)
        cls.driver = GuiDriver(server="iropro_gui")
        cls.user = User(cls.driver, arm="right")
        cls.driver.wait_for_markers("main_menu", "gripper_right", timeout=120)

    def test_1_everything_is_under_the_namespace(self):
        master = rosgraph.Master(rospy.get_name())
        pubs, subs, services = master.getSystemState()
        nodes = {n for _, ns in pubs + subs + services for n in ns}
        outside = sorted(n for n in nodes if not n.startswith(NS + "/") and n != "/rosout")
        self.assertEqual(outside, [], "nodes outside the namespace")
        for kind, entries in (("topic", pubs + subs), ("service", services)):
            names = {name for name, _ in entries}
            stray = sorted(n for n in names if not n.startswith(NS + "/") and n not in GLOBAL
                           and not n.startswith("/rosout/"))
            self.assertEqual(stray, [], f"{kind}s outside the namespace")
        for name in ("robot/joint_states", "robot/state", "camera/depth_registered/points",
                     "iropro_gui/update", "iropro_core/world_state"):
            self.assertIn(rospy.resolve_name(name), {n for n, _ in pubs}, name)
        self.assertIn(NS + "/robot/limb/right/follow_joint_trajectory/goal", {n for n, _ in subs})

    def test_2_a_demonstration_through_the_gui_under_the_namespace(self):
        res = call("sim/load_scene", LoadScene,
                   scene_yaml="objects:\n  - {name: b1, type: base, at: posA}\n")
        self.assertTrue(res.success, res.message)
        stop = self.user.teach_move(dest="posC")
        self.assertIn("stopped", stop.text)
        truth = {m.name: landmark_from_msg(m) for m in
                 call("sim/get_ground_truth", GetLandmarks).landmarks.landmarks}
        x, y = CELL.positions["posC"]
        p = truth["b1"].position
        self.assertLess(math.hypot(p[0] - x, p[1] - y),
                        CELL.perception["on_position_threshold"], f"b1 is at {p}")
        names = list(call("iropro_core/list_actions", ActionCommand).names)
        self.assertEqual(len(names), 1, names)
        gen = call("iropro_core/generate_action", ActionCommand, action=names[0])
        self.assertTrue(gen.success, gen.message)
        move = action_from_msg(gen.action)
        self.assertEqual([p.type for p in move.parameters], ["base", "position", "position"],
                         gen.description)
        self.assertIn("on", {e.name for e in move.effects})

    def test_3_only_the_test_used_the_simulators_own_interface(self):
        users = simulator_users(NS + "/sim")
        self.assertEqual(set(users) - {rospy.get_name()}, set(), users)


if __name__ == "__main__":
    rostest.rosrun("iropro", "stack_namespace", StackUnderNamespaceTest)
