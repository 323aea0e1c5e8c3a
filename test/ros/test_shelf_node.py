#!/usr/bin/env python3
"""The shelf node: world state in, proposals and markers out, specify/select/confirm, bad requests.

The test stands in for the teaching core: it publishes iropro/WorldState on
/iropro_core/world_state (latched) with cubes on the configured shelf board."""
import time
import unittest

import rospy
import rostest
from visualization_msgs.msg import Marker, MarkerArray

from iropro.domain import Landmark, WorldState
from iropro.msg import ShelfProposals, WorldState as WorldStateMsg
from iropro.rosmsg import world_state_to_msg
from iropro.shelf import load_config
from iropro.srv import (ConfirmShelfArrangement, SelectShelfArrangement, SpecifyShelfParameter)

C, H = 0.066, 0.05


class ShelfNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_shelf_node")
        cls.cfg = load_config()
        cls.last = None
        cls.markers = None
        rospy.Subscriber("/shelf/arrangements", ShelfProposals, cls._on_proposals)
        rospy.Subscriber("/shelf/markers", MarkerArray, cls._on_markers)
        cls.world = rospy.Publisher("/iropro_core/world_state", WorldStateMsg, queue_size=1,
                                    latch=True)
        for name in ("specify", "select", "confirm"):
            rospy.wait_for_service(f"/shelf/{name}", timeout=60)
        cls.specify = rospy.ServiceProxy("/shelf/specify", SpecifyShelfParameter)
        cls.select = rospy.ServiceProxy("/shelf/select", SelectShelfArrangement)
        cls.confirm = rospy.ServiceProxy("/shelf/confirm", ConfirmShelfArrangement)

    @classmethod
    def _on_proposals(cls, msg):
        cls.last = msg

    @classmethod
    def _on_markers(cls, msg):
        cls.markers = msg

    def cube(self, name, row=0, col=0, gap=0.0, level=1, dx=0.0):
        b = self.cfg.board
        return Landmark(name, "object", "cube",
                        (b.center[0] - b.size[0] / 2 + C / 2 + row * (C + gap) + dx,
                         b.center[1] - b.size[1] / 2 + C / 2 + col * (C + gap),
                         b.top + (level - 0.5) * H), size=(C, C, H))

    def publish(self, landmarks):
        supply = Landmark("supply", "object", "cube", (0.656, 0.25, -0.155), size=(C, C, H))
        pad = Landmark("posC", "position", "position", (0.656, 0.25, -0.1775),
                       size=(0.05, 0.05, 0.005))
        self.world.publish(world_state_to_msg(WorldState(landmarks + [supply, pad])))

    def wait_for(self, check, what, timeout=20.0):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if self.last is not None and check(self.last):
                return self.last
            time.sleep(0.05)
        self.fail(f"timed out waiting for {what}; last proposals: {self.last}")

    # The steps depend on each other, so they run in order in one test.
    def test_teaching_session(self):
        # 1. nothing on the board: proposals from the prior
        m = self.wait_for(lambda m: m.status == m.EMPTY and len(m.proposals) == 4, "empty board")
        self.assertEqual((m.proposals[0].rows, m.proposals[0].columns), (1, 1))
        r = self.confirm(rows=0)
        self.assertFalse(r.success)
        self.assertIn("no objects on the shelf board", r.message)

        # 2. two cubes in a row, 3 cm apart (the supply cube and posC are elsewhere)
        self.publish([self.cube("obj1"), self.cube("obj2", row=1, gap=0.03)])
        m = self.wait_for(lambda m: list(m.placed) == ["obj1", "obj2"], "two placements")
        self.assertEqual(m.status, m.OK)
        self.assertEqual((m.observed.rows, m.observed.columns, m.observed.row_gap), (2, 1, 1))
        top = m.proposals[0]
        self.assertEqual((top.rows, top.columns, top.stacks, top.row_gap), (2, 1, 1, 1))
        self.assertEqual([p.rank for p in m.proposals], [1, 2, 3, 4])
        self.assertGreater(top.probability, m.proposals[1].probability)

        # 3. markers: the board, both cubes, four labelled proposals
        end = time.time() + 10
        while time.time() < end and (self.markers is None or
                                     sum(1 for x in self.markers.markers
                                         if x.ns == "shelf_placed") != 2):
            time.sleep(0.05)
        ns = [x.ns for x in self.markers.markers]
        self.assertEqual(ns.count("shelf_placed"), 2)
        for rank in (1, 2, 3, 4):
            self.assertIn(f"shelf_proposal_{rank}", ns)
        texts = [x.text for x in self.markers.markers if x.type == Marker.TEXT_VIEW_FACING]
        self.assertTrue(any(t.startswith("#1  ") for t in texts), texts)

        # 4. specification: bad values refused, good ones narrow, clear restores
        r = self.specify(parameter="m", value=9, clear=False)
        self.assertFalse(r.success)
        self.assertIn("columns (m) must be 1..7, got 9", r.message)
        r = self.specify(parameter="rows", value=1, clear=False)
        self.assertFalse(r.success)
        self.assertIn("2 rows are already placed", r.message)
        r = self.specify(parameter="stacks", value=2, clear=False)
        self.assertTrue(r.success, r.message)
        self.assertTrue(all(p.stacks == 2 for p in r.proposals.proposals))
        self.assertEqual(r.proposals.specified.stacks, 2)
        r = self.specify(parameter="", value=0, clear=True)
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.proposals.specified.stacks, -1)

        # 5. selection
        r = self.select(rank=5)
        self.assertFalse(r.success)
        self.assertIn("proposal 5 does not exist: there are 4 proposals (1..4)", r.message)
        r = self.select(rank=1)
        self.assertTrue(r.success, r.message)
        self.assertTrue(r.proposals.has_selection)
        self.assertEqual(r.selected.row_gap, 1)

        # 6. confirm: as many rows as fit (4 at this spacing on the 0.38 m board), in base
        r = self.confirm(rows=0)
        self.assertTrue(r.success, r.message)
        self.assertEqual((r.rows, r.columns, r.stacks), (4, 1, 1))
        self.assertEqual(len(r.poses), 4)
        self.assertEqual(sorted(o for o in r.occupied_by if o), ["obj1", "obj2"])
        b = self.cfg.board
        xs = sorted(p.pose.position.x for p in r.poses)
        x0 = b.center[0] - b.size[0] / 2 + C / 2
        for k, x in enumerate(xs):
            self.assertAlmostEqual(x, x0 + k * (C + 0.03), places=4)
        for p in r.poses:
            self.assertEqual(p.header.frame_id, "base")
            self.assertAlmostEqual(p.pose.position.z, b.top + H / 2, places=4)
        self.wait_for(lambda m: m.confirmed, "confirmed flag")
        r = self.confirm(rows=-3)
        self.assertFalse(r.success)
        self.assertIn("rows must be 0", r.message)

        # 6b. nothing demonstrated along the rows: the ~board/clearance override (0.035) spaces them
        self.publish([self.cube("obj1")])
        self.wait_for(lambda m: list(m.placed) == ["obj1"], "one placement")
        for name, value in (("n", 2), ("m", 1), ("dn", 1)):
            self.assertTrue(self.specify(parameter=name, value=value, clear=False).success)
        r = self.confirm(rows=0)
        self.assertTrue(r.success, r.message)
        xs = sorted(p.pose.position.x for p in r.poses)
        self.assertEqual(len(xs), 4)
        for a, b2 in zip(xs, xs[1:]):
            self.assertAlmostEqual(b2 - a, C + 0.035, places=4)
        self.specify(parameter="", value=0, clear=True)

        # 7. bad placements are reported by name, and block confirmation
        self.publish([self.cube("obj1"), self.cube("obj2", dx=0.03)])
        m = self.wait_for(lambda m: m.status == m.BAD_PLACEMENT, "bad placement")
        self.assertEqual(sorted(m.bad_objects), ["obj1", "obj2"])
        self.assertIn("obj1 and obj2 overlap", m.message)
        self.assertEqual(len(m.proposals), 0)
        r = self.confirm(rows=0)
        self.assertFalse(r.success)
        self.assertIn("overlap", r.message)
        r = self.select(rank=1)
        self.assertFalse(r.success)

        # 8. a floating object too
        self.publish([self.cube("obj1"), self.cube("obj3", row=2, level=2)])
        m = self.wait_for(lambda m: m.status == m.BAD_PLACEMENT and "obj3" in m.bad_objects,
                          "floating object")
        self.assertIn("obj3 floats between levels", m.message)

        # 9. the board emptied again
        self.publish([])
        self.wait_for(lambda m: m.status == m.EMPTY, "empty board again")
        r = self.confirm(rows=0)
        self.assertFalse(r.success)


if __name__ == "__main__":
    rostest.rosrun("iropro", "shelf_node", ShelfNodeTest)
