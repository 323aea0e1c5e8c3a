"""The core's robot adapter: the teaching core's Robot, ArmDriver and GripperDriver over the
robot's own interfaces (iropro.baxter), perception over its Segment service, and TF.

Nothing here knows the simulator: the same code drives a real Baxter (docs/REAL_ROBOT.md).
Perception is any node serving iropro/Segment (tabletop_segmentation on the camera, or the
simulator's ground-truth stand-in, whose types the core may trust: ~trust_types).

GripperTargets moves an arm to a gripper pose given on a topic (IK, then the arm's trajectory
action): the GUI's drag of a gripper marker on a robot that no simulated hand can push.
"""
from __future__ import annotations

import threading
from typing import Dict, Optional

import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped

from .. import msg as M
from .. import rosmsg
from .. import srv as S
from ..baxter.client import BaxterRobot, Cancelled as RobotCancelled, RobotError, went_away
from .errors import CoreError
from .execution import ArmDriver, Cancelled, GripperDriver, MotionError, min_jerk_trajectory
from .session import Robot
from .world import Detected

ARMS = ("left", "right")


class RosRobot(Robot, GripperDriver):
    def __init__(self, cell, robot: BaxterRobot, segment_service: str, segment_timeout: float,
                 tf_buffer, trust_types: bool = False):
        self.cell = cell
        self.baxter = robot
        self.trusts_types = bool(trust_types)
        self.segment_service = segment_service
        self.segment_timeout = segment_timeout
        self.tf = tf_buffer
        self._holding: Dict[str, Optional[bool]] = {}
        self.log = None          # a trajectory_log.TrajectoryLog when demonstrations are saved
        self._driver_watch = None   # during an execution (watch_robot)

    def joint_names(self, arm):
        """The arm's joints in the order iropro.kinematics uses (left_s0 ... left_w2)."""
        return self.baxter.limbs[arm].joint_names

    def wait_still(self, arm, timeout=1.5, speed=0.02):
        self.baxter.limbs[arm].wait_still(timeout, speed)

    # Robot
    def detect(self, expected=()):
        """Segment the scene, with what the robot expects there as perception's prior."""
        name = self.segment_service
        try:
            rospy.wait_for_service(name, timeout=2.0)
        except rospy.ROSException:
            raise CoreError(f"perception is not running: no service "
                            f"{rospy.resolve_name(name)}") from None
        try:
            prior = [rosmsg.landmark_to_msg(lm) for lm in expected]
            res = rospy.ServiceProxy(name, S.Segment)(timeout=self.segment_timeout,
                                                      expected=prior).result
        except rospy.ServiceException as exc:
            raise CoreError(f"perception call {rospy.resolve_name(name)} failed: {exc}") from None
        if res.status not in (M.SegmentationResult.OK, M.SegmentationResult.NO_OBJECTS):
            raise CoreError(f"perception failed: {res.message}")
        out = []
        for k, m in enumerate(res.objects):
            frame = m.pose.header.frame_id or self.cell.frame
            if frame != self.cell.frame:
                m.pose = self._to_base(m.pose)
            out.append(Detected(rosmsg.landmark_from_msg(m),
                                res.notes[k] if k < len(res.notes) else "",
                                res.supported_by[k] if k < len(res.supported_by) else -1))
        return out

    def _to_base(self, pose_stamped):
        import tf2_geometry_msgs  # noqa: F401  (registers PoseStamped with tf2)
        try:
            return self.tf.transform(pose_stamped, self.cell.frame, rospy.Duration(1.0))
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                tf2_ros.ConnectivityException) as exc:
            raise CoreError(f"cannot put a landmark from {pose_stamped.header.frame_id} into "
                            f"{self.cell.frame}: {exc}") from None

    def tool_pose(self, arm):
        """Where the gripper is now (a pose to save). Transforms outlive the robot's driver: a
        dead driver's last pose is refused, not saved as if the arm were there."""
        frame = self.cell.arms[arm].tool_frame
        try:
            self.baxter.require_driver(f"the {arm} gripper's pose")
        except RobotError as exc:
            raise CoreError(str(exc)) from None
        try:
            t = self.tf.lookup_transform(self.cell.frame, frame, rospy.Time(0),
                                         rospy.Duration(1.0)).transform
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                tf2_ros.ConnectivityException) as exc:
            raise CoreError(f"where is the {arm} gripper? no transform {self.cell.frame} -> "
                            f"{frame}: {exc}") from None
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def joints(self, arm):
        try:
            return self.baxter.joints(arm)
        except RobotError as exc:
            raise CoreError(str(exc)) from None

    def gripper(self, arm, command, position):
        """Baxter's grippers do not know what they hold: no name is returned, the core takes
        the object nearest the tool (iropro.core.demonstration)."""
        action = {"open": "open", "close": "close"}.get(command, "position")
        try:
            self._holding[arm] = self.baxter.grippers[arm].command(action, float(position))
        except RobotError as exc:
            raise CoreError(f"the {arm} gripper refused '{command}': {exc}") from None
        return ""

    def holds(self, arm):
        return self._holding.get(arm)

    # a demonstration's continuous motion (docs/LEARNING.md)
    def start_recording(self):
        if self.log is not None:
            self.log.start()

    def stop_recording(self, stem):
        if self.log is None or not self.log.active:
            return []
        return self.log.stop(stem)

    # GripperDriver (execution)
    def command(self, arm, command, position):
        what = f"the {arm} gripper's '{command}'"
        self.check_driver(what)
        try:
            self.gripper(arm, command, position)
        except CoreError as exc:
            self.check_driver(what)
            raise MotionError(str(exc)) from None
        self.check_driver(what)

    # the robot's restarts during one execution (ArmDriver.watch_robot)
    def watch_robot(self, on: bool) -> None:
        self._driver_watch = self.baxter.driver_watch() if on else None

    def robot_restarted(self) -> str:
        watch = self._driver_watch
        return watch.node if watch is not None and watch.gone() else ""

    def check_driver(self, what: str) -> None:
        """MotionError naming the robot's driver when it restarted since watch_robot(True)."""
        driver = self.robot_restarted()
        if driver:
            raise MotionError(went_away(f"the robot's driver ({driver})",
                                        f"the plan's execution ({what})"))

    # teaching
    def relax(self, arm: str, relaxed: bool) -> str:
        """Zero-g on (a person moves the arm) or off (it holds where it is)."""
        limb = self.baxter.limbs[arm]
        try:
            if relaxed:
                limb.relax()
            else:
                limb.hold()
        except RobotError as exc:
            raise CoreError(str(exc)) from None
        return "relaxed: move the arm by hand" if relaxed else "held"

    def hold_all(self) -> None:
        """Before the robot moves by itself: no arm stays in zero-g (it would refuse)."""
        for arm in ARMS:
            if self.baxter.limbs[arm].relaxed:
                self.relax(arm, False)

    def relaxed(self, arm: str) -> bool:
        return self.baxter.limbs[arm].relaxed


class RosArms(ArmDriver):
    """Execution's arms: each trajectory through the arm's FollowJointTrajectory action."""

    def __init__(self, robot: RosRobot, margin: float, goal_tolerance: float):
        self.robot = robot
        self.margin = margin
        self.goal_tolerance = goal_tolerance

    def joints(self, arm):
        return self.robot.joints(arm)

    def follow(self, arm, joint_names, points, should_stop):
        limb = self.robot.baxter.limbs[arm]
        what = f"the {arm} arm's motion"
        self.robot.check_driver(what)
        try:
            limb.follow(joint_names, points, should_stop, self.margin, self.goal_tolerance)
        except RobotCancelled:
            raise Cancelled() from None
        except RobotError as exc:
            # a motion that failed because the robot restarted says so (not, e.g., "ended
            # without a result" or a deadline passed on the respawned robot's clock)
            self.robot.check_driver(what)
            raise MotionError(str(exc)) from None
        self.robot.check_driver(what)
        limb.wait_still()

    def watch_robot(self, on: bool) -> None:
        self.robot.watch_robot(on)

    def robot_restarted(self) -> str:
        return self.robot.robot_restarted()


class GripperTargets:
    """~gripper_target/<arm> (geometry_msgs/PoseStamped in base): the arm moves its gripper
    there (IK seeded with its joints, one trajectory at speed_fraction of the joint limits).
    Targets that arrive during a motion are not queued: when it ends, the arm goes to the
    newest (a drag sends several a second; cancelling each motion would make the arm stutter).
    A relaxed arm is held first."""

    def __init__(self, robot: RosRobot, arms: RosArms, make_kinematics, speed_fraction: float,
                 frame: str = "base"):
        self.robot = robot
        self.arms = arms
        # its own arm models (one per worker thread: a model is not thread-safe), made on the
        # first target: make_kinematics(arm) -> ArmKinematics
        self.make_kinematics = make_kinematics
        self._kinematics: Dict[str, object] = {}
        self.speed_fraction = speed_fraction
        self.frame = frame
        self._pending: Dict[str, Optional[PoseStamped]] = {a: None for a in ARMS}
        self._cv = threading.Condition()
        for arm in ARMS:
            rospy.Subscriber(f"~gripper_target/{arm}", PoseStamped, self._on_target,
                             callback_args=arm, queue_size=1)
            threading.Thread(target=self._work, args=(arm,), daemon=True,
                             name=f"gripper target {arm}").start()

    def _on_target(self, msg, arm):
        with self._cv:
            self._pending[arm] = msg
            self._cv.notify_all()

    def _work(self, arm):
        while not rospy.is_shutdown():
            with self._cv:
                while self._pending[arm] is None and not rospy.is_shutdown():
                    self._cv.wait(0.5)
                msg, self._pending[arm] = self._pending[arm], None
            if msg is None:
                continue
            try:
                self.move(arm, msg)
            except (CoreError, MotionError, ValueError) as exc:
                rospy.logwarn_throttle(2.0, f"gripper target for the {arm} arm: {exc}")
            except Cancelled:
                pass

    def move(self, arm, msg: PoseStamped) -> None:
        if msg.header.frame_id not in ("", self.frame):
            raise CoreError(f"give gripper targets in '{self.frame}', not "
                            f"'{msg.header.frame_id}'")
        pos, quat = rosmsg.pose_tuple(msg.pose)
        if arm not in self._kinematics:
            self._kinematics[arm] = self.make_kinematics(arm)
        kin = self._kinematics[arm]
        start = list(self.robot.joints(arm))
        try:
            goal = kin.ik(pos, quat, seed=start)
        except Exception as exc:       # IKError: the message says why
            raise CoreError(f"cannot reach {tuple(round(v, 3) for v in pos)}: {exc}") from None
        if self.robot.relaxed(arm):
            self.robot.relax(arm, False)
        points = min_jerk_trajectory(start, list(goal), kin.max_velocity, self.speed_fraction)
        self.arms.follow(arm, kin.joint_names, points, rospy.is_shutdown)
