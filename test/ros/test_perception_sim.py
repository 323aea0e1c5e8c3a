#!/usr/bin/env python3
"""tabletop_segmentation on the simulator's camera (/camera/depth_registered/points, 320x240 as
sim.launch starts it): every object of the cell is found once, where the simulator put it, with
its type's size (within 1 cm); stacked, the house's three objects are told apart and rest on
each other, with the sizes a single view can show."""
import time
import unittest

import numpy as np
import rospy
import rostest

from iropro.msg import SegmentationResult
from iropro.srv import GetLandmarks, LoadScene, Segment

SCENES = {
    "rotated": """objects:
  - {name: c, type: cube, x: 0.62, y: 0.10, yaw: 0.4}
  - {name: b, type: base, x: 0.80, y: -0.20, yaw: -0.5}
  - {name: r, type: roof, x: 0.70, y: -0.40, yaw: 1.0}
""",
    "touching": """objects:
  - {name: c, type: cube, x: 0.650, y: 0.0}
  - {name: b, type: base, x: 0.703, y: 0.0}
""",
    "house": """objects:
  - {name: b, type: base, at: posM}
  - {name: c, type: cube, on: b}
  - {name: r, type: roof, on: c}
""",
}


def footprint(size):
    return sorted([size.x, size.y], reverse=True)


class PerceptionOnSimulatorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_perception_sim")
        for s in ("/sim/load_scene", "/sim/get_ground_truth", "/tabletop_segmentation/segment"):
            rospy.wait_for_service(s, timeout=120)
        cls.load = rospy.ServiceProxy("/sim/load_scene", LoadScene)
        cls.truth = rospy.ServiceProxy("/sim/get_ground_truth", GetLandmarks)
        cls.segment = rospy.ServiceProxy("/tabletop_segmentation/segment", Segment)

    def scene(self, path=None, text=None):
        reply = self.load(scene_yaml=text or "", path=path or "")
        self.assertTrue(reply.success, reply.message)
        time.sleep(1.0)  # let the camera render the settled scene
        result = self.segment(timeout=10.0).result
        self.assertEqual(result.status, SegmentationResult.OK, result.message)
        return result, self.truth().landmarks.landmarks

    def match(self, result, truth):
        """The found object whose centre is within 2 cm of each true one's; exactly one each."""
        pairs = []
        for t in truth:
            tp = t.pose.pose.position
            near = [o for o in result.objects
                    if np.linalg.norm([o.pose.pose.position.x - tp.x, o.pose.pose.position.y - tp.y,
                                       o.pose.pose.position.z - tp.z]) < 0.02]
            self.assertEqual(len(near), 1, f"{t.name} ({t.type}) at {tp.x:.3f}, {tp.y:.3f}: "
                                           f"{result.message}")
            pairs.append((t, near[0]))
        return pairs

    def check_separate_objects(self, result, truth):
        self.assertEqual(len(result.objects), len(truth), result.message)
        for t, o in self.match(result, truth):
            for got, want in zip(footprint(o.size) + [o.size.z], footprint(t.size) + [t.size.z]):
                self.assertAlmostEqual(got, want, delta=0.01,
                                       msg=f"{t.name} ({t.type}): {o.size} vs {t.size}")
            self.assertAlmostEqual(o.pose.pose.position.z, t.pose.pose.position.z, delta=0.01)
            self.assertEqual(o.kind, "object")
            # The mean colour is the type's (red cube, blue base, green roof).
            got = np.argmax([o.color.r, o.color.g, o.color.b])
            self.assertEqual(got, np.argmax([t.color.r, t.color.g, t.color.b]), t.name)
        self.assertEqual(list(result.supported_by), [-1] * len(truth))

    def test_default_scene(self):
        # One object of each type on posA, posB, posC (config/scenes/default.yaml).
        path = rospy.get_param("~default_scene")
        result, truth = self.scene(path=path)
        self.assertAlmostEqual(result.table.pose.pose.position.z, -0.18, delta=0.005)
        self.check_separate_objects(result, truth)

    def test_rotated_objects(self):
        self.check_separate_objects(*self.scene(text=SCENES["rotated"]))

    def test_touching_objects(self):
        self.check_separate_objects(*self.scene(text=SCENES["touching"]))

    def test_house_stack(self):
        result, truth = self.scene(text=SCENES["house"])
        self.assertEqual(len(result.objects), 3, result.message)
        pairs = self.match(result, truth)
        found = {t.name: (i, o) for t, o in pairs for i in [result.objects.index(o)]}
        # Base on the table, cube on the base, roof on the cube.
        self.assertEqual(result.supported_by[found["b"][0]], -1)
        self.assertEqual(result.supported_by[found["c"][0]], found["b"][0])
        self.assertEqual(result.supported_by[found["r"][0]], found["c"][0])
        for t, o in pairs:
            # Heights and levels are all seen; of the footprint, the long side is, the short one
            # is partly hidden by what stands on the object (or, for the roof, by its own ridge).
            self.assertAlmostEqual(o.size.z, t.size.z, delta=0.01, msg=t.name)
            self.assertAlmostEqual(o.pose.pose.position.z, t.pose.pose.position.z, delta=0.01,
                                   msg=t.name)
            self.assertAlmostEqual(footprint(o.size)[0], footprint(t.size)[0], delta=0.01,
                                   msg=t.name)
            self.assertLessEqual(footprint(o.size)[1], footprint(t.size)[1] + 0.01, msg=t.name)


if __name__ == "__main__":
    rostest.rosrun("iropro", "perception_sim", PerceptionOnSimulatorTest)
