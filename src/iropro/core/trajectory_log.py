"""A demonstration's continuous motion, saved as a recording (docs/LEARNING.md).

While a demonstration runs, every joint state and gripper state message of the robot (its own
topics: `<robot>/joint_states`, `<robot>/end_effector/<side>_gripper/state`) goes into a
rosbag as it came and into a recording (iropro.recording: one row per joint state, with the
grippers' latest columns: the claw's opening in percent, the suction cup 0 while it sucks and
100 while off, as the study's files). stop() saves both as <folder>/<stem>-<date>-<time>.csv
and .bag. The same on the simulator and on a Baxter: nothing here knows which.
"""
from __future__ import annotations

import os
import threading
import time
from typing import List

import rospy
from baxter_core_msgs.msg import EndEffectorState
from sensor_msgs.msg import JointState

from .. import recording
from ..baxter import interface as bx
from ..kinematics import JOINT_SUFFIXES
from .errors import CoreError

ARMS = ("left", "right")


def gripper_column(kind: str, msg: EndEffectorState) -> float:
    """The recording's gripper column from the robot's end-effector state."""
    if kind == "claw":
        return float(msg.position)
    s = bx.state_json(msg.state)
    on = bool(s.get("sucking", s.get("vacuum", msg.gripping == EndEffectorState.STATE_TRUE)))
    return recording.suction_column(on)


class TrajectoryLog:
    def __init__(self, folder: str, cell, names: "bx.Names"):
        self.folder = folder
        self.cell = cell
        self._lock = threading.Lock()
        self._log = None
        self._bag = None
        self._bag_path = ""
        self.error = ""
        self._topics = {"joints": rospy.resolve_name(names.joint_states())}
        rospy.Subscriber(names.joint_states(), JointState, self._on_joints, queue_size=50)
        for arm in ARMS:
            topic = rospy.resolve_name(names.gripper(arm, "state"))
            self._topics[arm] = topic
            rospy.Subscriber(names.gripper(arm, "state"), EndEffectorState, self._on_gripper,
                             arm, queue_size=10)

    @property
    def active(self) -> bool:
        return self._log is not None

    def start(self) -> None:
        import rosbag                    # python3-rosbag (tools/setup_deps.sh)
        with self._lock:
            self._close_bag()
            self.error = ""
            os.makedirs(self.folder, exist_ok=True)
            self._bag_path = os.path.join(self.folder, f".recording-{os.getpid()}.bag.part")
            self._bag = rosbag.Bag(self._bag_path, "w")
            self._log = recording.SampleLog("live")

    def _on_joints(self, msg: JointState) -> None:
        with self._lock:
            if self._log is None:
                return
            self._write(self._topics["joints"], msg, msg.header.stamp)
            pos = dict(zip(msg.name, msg.position))
            try:
                q = {a: [pos[f"{a}_{j}"] for j in JOINT_SUFFIXES] for a in ARMS}
            except KeyError:
                return                  # not both arms in this message
            self._log.add(msg.header.stamp.to_sec(), q)

    def _on_gripper(self, msg: EndEffectorState, arm: str) -> None:
        with self._lock:
            if self._log is None:
                return
            self._write(self._topics[arm], msg, msg.timestamp)
            self._log.set_gripper(arm, gripper_column(self.cell.arms[arm].gripper, msg))

    def _write(self, topic, msg, stamp):
        if self._bag is None:
            return
        try:
            self._bag.write(topic, msg, stamp if stamp and not stamp.is_zero() else None)
        except Exception as exc:     # noqa: BLE001 (a full disk must not stop the demonstration)
            self.error = f"the rosbag could not be written: {exc}"
            self._close_bag()

    def _close_bag(self):
        if self._bag is not None:
            try:
                self._bag.close()
            except Exception:        # noqa: BLE001 (closing what failed already)
                pass
            self._bag = None

    def stop(self, stem: str) -> List[str]:
        """Save what was logged; returns the files written."""
        with self._lock:
            log, self._log = self._log, None
            self._close_bag()
            bag_part, self._bag_path = self._bag_path, ""
        if log is None:
            return []
        stem = "".join(c if c.isalnum() or c in "-_" else "-" for c in stem) or "demonstration"
        base = os.path.join(self.folder, f"{stem}-{time.strftime('%Y%m%d-%H%M%S')}")
        rec = log.recording()
        if rec is None:
            if bag_part and os.path.exists(bag_part):
                os.remove(bag_part)
            raise CoreError("no joint states arrived while the demonstration ran: nothing to "
                            "save")
        files = [recording.write_csv(base + ".csv", rec)]
        if bag_part and os.path.exists(bag_part) and not self.error:
            os.replace(bag_part, base + ".bag")
            files.append(base + ".bag")
        return files
