"""A user at rviz, scripted: teaches a move through the GUI's markers on the simulator.

Shared by the GUI's rostests and by bench/gui_screenshot.py. Everything goes through the GUI
(gui_driver.GuiDriver: feedback messages as rviz sends them); the core's latched topics and
the simulator's TF are only read, to know where things are and to check what happened.
"""
import math
import time

import rospy
import tf2_ros

from iropro import workcell
from iropro.msg import ActionModel, WorldState
from iropro.rosmsg import landmark_from_msg

CELL = workcell.load()


class User:
    def __init__(self, driver, arm="right"):
        self.d = driver
        self.arm = arm
        self.tf = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf)

    def tool(self, arm=None):
        arm = arm or self.arm
        t = self.tf.lookup_transform("base", CELL.arms[arm].tool_frame, rospy.Time(0),
                                     rospy.Duration(5.0)).transform
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def drag_to(self, position, orientation, tolerance=0.004, timeout=60.0, arm=None):
        """Drag the gripper marker (POSE_UPDATEs every 0.2 s, as rviz while the mouse moves)
        until the relaxed arm's gripper is there."""
        arm = arm or self.arm
        deadline = time.time() + timeout
        while time.time() < deadline:
            self.d.drag(arm, position, orientation)
            if math.dist(self.tool(arm)[0], position) < tolerance:
                rospy.sleep(0.3)
                return
            time.sleep(0.2)
        raise AssertionError(f"the {arm} gripper did not follow the marker to {position} "
                             f"(it is at {self.tool(arm)[0]}); GUI: {self.d.status().text}")

    def ok(self, status):
        assert status.level in ("ok", "warning", "info"), f"{status.level}: {status.text}"
        return status

    def world(self):
        m = rospy.wait_for_message("iropro_core/world_state", WorldState, timeout=10)
        return {lm.name: landmark_from_msg(lm) for lm in m.landmarks}

    def current_action(self):
        return rospy.wait_for_message("iropro_core/current_action", ActionModel, timeout=10)

    def teach_move(self, dest="posC"):
        """New action on the suction arm; demonstrate taking the one base to dest."""
        d, arm = self.d, self.arm
        home, down = self.tool()
        self.ok(d.main("Actions", "New action", f"on the {arm} arm"))
        self.ok(d.main("Actions", "Demonstration", f"Start demonstration on the {arm} arm"))
        lms = self.world()
        objs = [lm for lm in lms.values() if lm.kind == "object"]
        assert len(objs) == 1, f"the scene should hold one object, perception has {list(lms)}"
        obj, pad = objs[0], lms[dest]
        top, height = obj.position[2] + obj.size[2] / 2.0, obj.size[2]
        pad_top = pad.position[2] + pad.size[2] / 2.0
        self.ok(d.gripper(arm, "[ ] Relax arm"))
        ox, oy = obj.position[:2]
        cx, cy = pad.position[:2]
        save = ("Save pose (relative to",)
        self.drag_to((ox, oy, top + 0.10), down)
        self.ok(d.gripper(arm, *save))
        # the cup seals within a few millimetres: press it 2 mm onto the top
        self.drag_to((ox, oy, top - 0.002), down, tolerance=0.0015)
        self.ok(d.gripper(arm, *save))
        grip = self.ok(d.gripper(arm, "Suction on"))
        assert not grip.details, f"the suction cup did not take the object: {grip.details}"
        for xyz in ((ox, oy, top + 0.15), (cx, cy, pad_top + height + 0.10),
                    (cx, cy, pad_top + height + 0.006)):
            self.drag_to(xyz, down)
            self.ok(d.gripper(arm, *save))
        self.ok(d.gripper(arm, "Suction off"))
        rospy.sleep(1.0)
        self.drag_to((cx, cy, pad_top + height + 0.12), down)
        self.ok(d.gripper(arm, *save))
        self.drag_to(home, down, tolerance=0.01)          # out of the camera's way
        self.ok(d.gripper(arm, "[ ] Freeze arm"))
        return self.ok(d.main("Actions", "Demonstration", "Stop demonstration"))
