#!/usr/bin/env python3
"""The GUI's Shelf menu and object markers against the shelf node as launched.

The test stands in for the teaching core's world state (/iropro_core/world_state, latched: two
cubes in a row on the shelf board, 3 cm apart) and talks to the GUI as rviz does. Checked:
object boxes in their type's colour with name and type; "use as reference landmark" reaching
the gripper menu; "change type" without a problem explained, not done; the Shelf menu showing
the shelf node's proposals; specify (a refused value changes nothing), select, confirm — each
checked on /shelf/arrangements.
"""
import time
import unittest

import rospy
import rostest
from gui_driver import GuiDriver

from iropro import workcell
from iropro.domain import Landmark, WorldState
from iropro.msg import ShelfProposals, WorldState as WorldStateMsg
from iropro.rosmsg import world_state_to_msg
from iropro.shelf import load_config

C, H = 0.066, 0.05
CELL = workcell.load()


class GuiShelfTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_gui_shelf")
        cls.last = None
        rospy.Subscriber("/shelf/arrangements", ShelfProposals, cls._on_proposals)
        cls.world = rospy.Publisher("/iropro_core/world_state", WorldStateMsg, queue_size=1,
                                    latch=True)
        b = load_config().board
        cubes = [Landmark(f"obj{i + 1}", "object", "cube",
                          (b.center[0] - b.size[0] / 2 + C / 2 + i * (C + 0.03),
                           b.center[1] - b.size[1] / 2 + C / 2, b.top + H / 2), size=(C, C, H))
                 for i in range(2)]
        cls.world.publish(world_state_to_msg(WorldState(cubes)))
        cls.d = GuiDriver()
        cls.d.wait_for_markers("main_menu", "object_obj1", "object_obj2", timeout=60)

    @classmethod
    def _on_proposals(cls, msg):
        cls.last = msg

    def wait_for(self, check, what, timeout=20.0):
        end = time.time() + timeout
        while time.time() < end:
            if self.last is not None and check(self.last):
                return self.last
            time.sleep(0.05)
        self.fail(f"timed out waiting for {what}; last proposals: {self.last}")

    def menu_has(self, *path, timeout=10.0):
        end = time.time() + timeout
        while True:
            try:
                return self.d.entry_id("main_menu", *path)
            except AssertionError:
                if time.time() > end:
                    raise
                time.sleep(0.1)

    def test_1_objects_are_boxes_in_their_types_colour(self):
        m = self.d.markers["object_obj1"]
        box, label = m.controls[0].markers
        want = CELL.object_types["cube"].color
        self.assertEqual([round(v, 3) for v in (box.color.r, box.color.g, box.color.b)],
                         [round(v, 3) for v in want])
        self.assertEqual(label.text, "obj1 (cube)")
        self.assertAlmostEqual(box.scale.x, C, places=4)
        s = self.d.click("object_obj1", "Use as reference landmark")
        self.assertEqual(s.level, "ok", s.text)
        end = time.time() + 5
        while not self.d.entries("gripper_left")[0].title.endswith("(relative to obj1)"):
            self.assertLess(time.time(), end, self.d.menu_text("gripper_left"))
            time.sleep(0.1)
        s = self.d.click("object_obj2", "Change type")
        self.assertEqual(s.level, "info")
        self.assertIn("open or make one", s.text)

    def test_2_shelf_menu_specify_select_confirm(self):
        m = self.wait_for(lambda m: list(m.placed) == ["obj1", "obj2"], "the two cubes placed")
        self.menu_has("Shelf", "Suggested arrangements", "1. " + m.proposals[0].text)
        # a value the placements contradict: refused, nothing specified
        s = self.d.main("Shelf", "Specify", "rows", "1")
        self.assertEqual(s.level, "refused", s.text)
        self.assertIn("nothing was changed", s.text)
        time.sleep(0.5)
        self.assertEqual(self.last.specified.rows, self.last.specified.UNSET)
        # a good one
        s = self.d.main("Shelf", "Specify", "stacks", "2")
        self.assertEqual(s.level, "ok", s.text)
        m = self.wait_for(lambda m: m.specified.stacks == 2, "stacks specified")
        self.assertTrue(all(p.stacks == 2 for p in m.proposals))
        self.menu_has("Shelf", "Specify", "stacks (now 2)")
        # select the second proposal, then confirm it
        second = m.proposals[1]
        s = self.d.main("Shelf", "Suggested arrangements", f"2. {second.text}")
        self.assertEqual(s.level, "ok", s.text)
        m = self.wait_for(lambda m: m.has_selection and m.selected.rank == 2, "the selection")
        self.menu_has("Shelf", "Suggested arrangements", f"[x] 2. {second.text}")
        s = self.d.main("Shelf", "Confirm")
        self.assertEqual(s.level, "ok", s.text)
        self.assertIn("poses", s.text)
        self.wait_for(lambda m: m.confirmed, "confirmed")


if __name__ == "__main__":
    rostest.rosrun("iropro", "gui_shelf", GuiShelfTest)
