#!/usr/bin/env python3
"""The workcell node serves the config's table positions over a service and a latched topic."""
import unittest

import rospy
import rostest

from iropro import workcell
from iropro.msg import LandmarkArray
from iropro.rosmsg import landmark_from_msg
from iropro.srv import GetLandmarks


class WorkcellNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_workcell_node")
        cls.cell = workcell.load()

    def test_service_returns_the_configured_positions(self):
        rospy.wait_for_service("/workcell/landmarks", timeout=30)
        resp = rospy.ServiceProxy("/workcell/landmarks", GetLandmarks)()
        lms = {m.name: landmark_from_msg(m) for m in resp.landmarks.landmarks}
        self.assertEqual(set(lms), {"posA", "posM", "posC", "posB"})
        for name, (x, y) in self.cell.positions.items():
            lm = lms[name]
            self.assertEqual(lm.kind, "position")
            self.assertEqual(lm.frame, "base")
            self.assertAlmostEqual(lm.position[0], x, places=6)
            self.assertAlmostEqual(lm.position[1], y, places=6)
            self.assertAlmostEqual(lm.position[2], self.cell.table.height + 0.0025, places=6)
            self.assertAlmostEqual(lm.size[0], 0.05, places=6)

    def test_latched_topic_matches_the_service(self):
        msg = rospy.wait_for_message("/workcell/positions", LandmarkArray, timeout=30)
        self.assertEqual(sorted(m.name for m in msg.landmarks), ["posA", "posB", "posC", "posM"])


if __name__ == "__main__":
    rostest.rosrun("iropro", "workcell_node", WorkcellNodeTest)
