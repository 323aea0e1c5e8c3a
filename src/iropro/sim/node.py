"""The simulator's ROS face (scripts/sim_node runs SimNode): a Baxter's own interface, the
simulated Kinect, and the simulator's own services for scenes, ground truth and the person.

What a real Baxter offers, with the same names and message types (iropro.baxter.interface lists
them), under ~robot_namespace (default `robot`, relative, so /robot/... in the root namespace):
joint states, the robot's enable state and its enable/stop/reset commands, per arm the
FollowJointTrajectory action, joint commands (position mode; torque mode with zero torques is
zero-gravity teaching) with their timeout and speed ratio, and per gripper its command, state
and properties topics. The camera publishes under ~camera_namespace (default `camera`) what an
OpenNI driver does. The rest is the simulator's and private (~, so /sim/... for node `sim`):
~load_scene, ~reset, ~get_ground_truth, ~ground_truth, ~callers, and ~teach_target/<arm>, the
hand of the simulated person who pushes a zero-g arm (on a real robot the person moves the arm).

One thread owns the simulation. Every pybullet call happens in it (the EGL renderer's context
is bound to that thread), including scene loads and gripper commands: ROS callbacks put work on
a queue and, where they must answer, wait for the result. actionlib calls goal and cancel
callbacks while holding its own lock, so those only enqueue; the simulation thread accepts,
rejects and finishes goals.
"""
from __future__ import annotations

import json
import math
import queue
import threading
import time
from collections import defaultdict
from typing import Callable, Dict, Optional

import numpy as np
import rospy
import actionlib
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from baxter_core_msgs.msg import (AssemblyState, EndEffectorCommand, EndEffectorProperties,
                                  EndEffectorState, JointCommand)
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryFeedback,
                              FollowJointTrajectoryResult)
from geometry_msgs.msg import PoseStamped, TransformStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2, PointField
from std_msgs.msg import Bool, Empty, Float64
from std_srvs.srv import Trigger, TriggerResponse
from trajectory_msgs.msg import JointTrajectoryPoint

from .. import workcell, yamlio
from ..baxter import interface as bx
from ..msg import Landmark, LandmarkArray
from ..rosmsg import landmark_to_msg
from ..srv import (GetLandmarks, GetLandmarksResponse, LoadScene, LoadSceneResponse,
                   MoveObject, MoveObjectResponse)
from . import baxter as robot_mod
from . import camera as camera_mod
from . import scene as scene_mod
from .simulator import ARMS, Simulator
from .trajectory import Goal, GoalRejected, INVALID_GOAL, INVALID_JOINTS, TrajectoryPoint

CLOCK_PERIOD = 0.01          # s of sim time between /clock messages (100 Hz)
CLOCK_SAVE_PERIOD = 0.25     # wall s between writes of ~clock_resume
CLOCK_RESUME_MARGIN = 5.0    # s of sim time a respawned simulator starts ahead of the last write
GRIPPER_STATE_PERIOD = 0.05  # 20 Hz
ROBOT_STATE_PERIOD = 0.05    # 20 Hz
FEEDBACK_PERIOD = 0.05       # 20 Hz
GROUND_TRUTH_PERIOD = 0.2    # 5 Hz, only while someone listens
CALL_TIMEOUT = 30.0          # s of wall time a service waits for the simulation thread
DEFAULT_SPEED_RATIO = 0.3    # of the joint velocity limits, for position-mode commands (Baxter's)


class SimThread:
    """A queue of work for the thread that owns the simulator."""

    def __init__(self, on_error: Callable[[str], None] = print):
        self._q: "queue.Queue" = queue.Queue()
        self._on_error = on_error

    def post(self, fn: Callable[[], None]):
        """Run fn in the simulation thread; nobody waits, so failures are only logged."""
        def run():
            try:
                fn()
            except Exception as exc:      # a bad request must not stop the simulation
                self._on_error(f"sim: request failed: {type(exc).__name__}: {exc}")
        self._q.put((run, None))

    def call(self, fn: Callable[[], object], timeout=CALL_TIMEOUT):
        """Run fn in the simulation thread and return its result (or raise its exception)."""
        box = {}
        done = threading.Event()

        def run():
            try:
                box["value"] = fn()
            except Exception as exc:   # handed back to the caller's thread
                box["error"] = exc
            done.set()

        self._q.put((run, None))
        if not done.wait(timeout):
            raise TimeoutError("the simulator did not answer in time")
        if "error" in box:
            raise box["error"]
        return box.get("value")

    def drain(self):
        while True:
            try:
                fn, _ = self._q.get_nowait()
            except queue.Empty:
                return
            fn()


def cloud_message(frame, frame_id, stamp) -> PointCloud2:
    """Organized XYZRGB cloud (x, y, z float32 and rgb packed in a float32), NaN where empty."""
    h, w = frame.rgb.shape[:2]
    rgb = frame.rgb.astype(np.uint32)
    packed = (rgb[:, :, 0] << 16) | (rgb[:, :, 1] << 8) | rgb[:, :, 2]
    data = np.empty((h, w, 4), dtype=np.float32)
    data[:, :, :3] = frame.xyz
    data[:, :, 3] = packed.view(np.float32)
    msg = PointCloud2()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width = h, w
    msg.fields = [PointField(name, 4 * i, PointField.FLOAT32, 1)
                  for i, name in enumerate(("x", "y", "z", "rgb"))]
    msg.is_bigendian = False
    msg.point_step = 16
    msg.row_step = 16 * w
    msg.is_dense = False
    msg.data = data.tobytes()
    return msg


def image_message(frame, frame_id, stamp) -> Image:
    h, w = frame.rgb.shape[:2]
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width, msg.encoding, msg.is_bigendian, msg.step = h, w, "rgb8", 0, 3 * w
    msg.data = frame.rgb.tobytes()
    return msg


def camera_info_message(k: camera_mod.Intrinsics, frame_id, stamp) -> CameraInfo:
    msg = CameraInfo()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.width, msg.height = k.width, k.height
    msg.distortion_model = "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = k.matrix()
    msg.R = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    msg.P = [k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


def goal_from_msg(msg, to_sim_time) -> Goal:
    traj = msg.trajectory
    points = [TrajectoryPoint(p.time_from_start.to_sec(), np.asarray(p.positions, float),
                              np.asarray(p.velocities, float) if len(p.velocities) else None)
              for p in traj.points]
    stamp = traj.header.stamp
    start = to_sim_time(stamp) if not stamp.is_zero() else 0.0
    return Goal(list(traj.joint_names), points, start,
                {t.name: t.position for t in msg.path_tolerance if t.position > 0},
                {t.name: t.position for t in msg.goal_tolerance if t.position > 0},
                msg.goal_time_tolerance.to_sec())


def caller_of(msg) -> str:
    """The node that sent a request or message (rospy keeps the connection header)."""
    return getattr(msg, "_connection_header", {}).get("callerid", "?")


class SimNode:
    def __init__(self):
        p = lambda n, d: rospy.get_param("~" + n, d)   # noqa: E731
        self.gui = p("gui", False)
        self.camera_rate = float(p("camera_rate", 10.0))
        width = int(p("camera_width", 320))
        height = int(p("camera_height", 240))
        self.publish_clock = p("publish_clock", True)
        self.realtime = p("realtime", True)
        physics_rate = float(p("physics_rate", 240.0))
        self.joint_state_period = 1.0 / float(p("joint_state_rate", 100.0))
        scene_path = p("scene", "")
        cell_path = p("workcell_file", "") or None
        self.names = bx.Names(p("robot_namespace", bx.DEFAULT_NAMESPACE))
        camera_ns = p("camera_namespace", "camera").rstrip("/")
        self.cell = workcell.load(cell_path)
        self.scene = scene_mod.load_file(scene_path, self.cell) if scene_path else None
        self.sim = Simulator(self.cell, scene=self.scene, gui=self.gui, camera_width=width,
                             camera_height=height, physics_rate=physics_rate)
        # A respawned simulator continues the simulated clock (a little ahead) instead of
        # starting again at 0: every node on sim time would see time go backwards (tf buffers
        # cleared, rospy sleeps raising). ~clock_resume is written as the clock runs and
        # outlives the process in the master; a new master starts at 0.
        resume = float(rospy.get_param("~clock_resume", 0.0)) if self.publish_clock else 0.0
        if resume > 0.0:
            self.sim.world.time = resume + CLOCK_RESUME_MARGIN
            rospy.logwarn("sim: restarted; the simulated clock resumes at %.1f s", self.sim.time)
        cam = self.cell.camera
        self.optical_frame = cam["optical_frame"]
        self.thread = SimThread(rospy.logerr)
        self._snap_lock = threading.Lock()
        self._joints: Dict[str, np.ndarray] = {arm: self.sim.arm_joints(arm) for arm in ARMS}
        self._relaxed = {arm: False for arm in ARMS}
        self._goals: Dict[str, Optional[actionlib.ServerGoalHandle]] = {arm: None for arm in ARMS}
        self._callers: Dict[str, set] = defaultdict(set)
        # the robot's controller (iropro.sim.baxter): enable state, limb modes, end effectors
        self.robot = robot_mod.RobotState(enabled=bool(p("start_enabled", False)))
        self.limbs = {arm: robot_mod.LimbControl(arm) for arm in ARMS}
        self.speed_ratio = {arm: DEFAULT_SPEED_RATIO for arm in ARMS}
        self.effectors = {arm: robot_mod.EndEffector(
            arm, robot_mod.gripper_kind(self.cell.arms[arm].gripper)) for arm in ARMS}

        latch = dict(queue_size=1)
        n = self.names
        # /clock is global by ROS convention (every node's sim time listens there)
        self.pub_clock = (rospy.Publisher("/clock", Clock, queue_size=10)
                          if self.publish_clock else None)
        self.pub_joints = rospy.Publisher(n.joint_states(), JointState, queue_size=10)
        self.pub_state = rospy.Publisher(n.state(), AssemblyState, queue_size=5)
        self.pub_cloud = rospy.Publisher(f"{camera_ns}/depth_registered/points", PointCloud2,
                                         **latch)
        self.pub_image = rospy.Publisher(f"{camera_ns}/rgb/image_color", Image, **latch)
        self.pub_info = rospy.Publisher(f"{camera_ns}/rgb/camera_info", CameraInfo, **latch)
        self.pub_truth = rospy.Publisher("~ground_truth", LandmarkArray, queue_size=1)
        self.pub_gripper = {arm: rospy.Publisher(n.gripper(arm, "state"), EndEffectorState,
                                                 queue_size=5) for arm in ARMS}
        self.pub_properties = {arm: rospy.Publisher(n.gripper(arm, "properties"),
                                                    EndEffectorProperties, queue_size=1,
                                                    latch=True) for arm in ARMS}
        for arm in ARMS:
            self.pub_properties[arm].publish(
                EndEffectorProperties(**self.effectors[arm].properties()))
        self._static_tf()

        rospy.Subscriber(n.enable(), Bool, self.on_enable, queue_size=5)
        rospy.Subscriber(n.stop(), Empty, self.on_stop, queue_size=5)
        rospy.Subscriber(n.reset(), Empty, self.on_reset, queue_size=5)
        for arm in ARMS:
            rospy.Subscriber(n.joint_command(arm), JointCommand, self.on_joint_command,
                             callback_args=arm, queue_size=5)
            rospy.Subscriber(n.command_timeout(arm), Float64, self.on_command_timeout,
                             callback_args=arm, queue_size=5)
            rospy.Subscriber(n.speed_ratio(arm), Float64, self.on_speed_ratio,
                             callback_args=arm, queue_size=5)
            rospy.Subscriber(n.gripper(arm, "command"), EndEffectorCommand,
                             self.on_gripper_command, callback_args=arm, queue_size=10)
        self.servers = {}
        for arm in ARMS:
            server = actionlib.ActionServer(
                n.trajectory(arm), FollowJointTrajectoryAction,
                lambda gh, a=arm: self.thread.post(lambda: self._start_goal(a, gh)),
                lambda gh, a=arm: self.thread.post(lambda: self._cancel_goal(a, gh)),
                auto_start=False)
            server.start()
            self.servers[arm] = server

        # the simulator's own services and the simulated person's hand
        rospy.Service("~load_scene", LoadScene, self.srv_load_scene)
        rospy.Service("~reset", Trigger, self.srv_reset)
        rospy.Service("~get_ground_truth", GetLandmarks, self.srv_ground_truth)
        rospy.Service("~move_object", MoveObject, self.srv_move_object)
        rospy.Service("~callers", Trigger, self.srv_callers)
        for arm in ARMS:
            rospy.Subscriber(f"~teach_target/{arm}", PoseStamped, self.on_teach_target,
                             callback_args=arm, queue_size=1)
        rospy.loginfo("sim: %s, camera %dx%d at %.1f Hz (%s renderer), physics %.0f Hz, %s, "
                      "scene %s (%d objects); robot %s, interface under %s", "GUI" if self.gui
                      else "headless", width, height, self.camera_rate, self.sim.world.renderer,
                      physics_rate, "real time" if self.realtime else "as fast as possible",
                      scene_path or "(empty)", len(self.sim.scene),
                      "enabled" if self.robot.enabled else "disabled (set_super_enable)",
                      rospy.resolve_name(n.ns))

    # -- time ---------------------------------------------------------------------------------
    def stamp(self):
        return rospy.Time.from_sec(self.sim.time) if self.publish_clock else rospy.Time.now()

    def to_sim_time(self, stamp):
        """A ROS stamp as simulator seconds."""
        if self.publish_clock:
            return stamp.to_sec()
        return self.sim.time + (stamp - rospy.Time.now()).to_sec()

    def _static_tf(self):
        """The simulated Kinect's frames. On the robot, the calibration publishes base ->
        camera_link and the camera driver the optical frame; here the simulator is both."""
        cam = self.cell.camera
        (xyz, quat), (oxyz, oquat) = camera_mod.mount_pose(cam)
        out = []
        for parent, child, p, q in ((cam["parent"], cam["frame"], xyz, quat),
                                    (cam["frame"], cam["optical_frame"], oxyz, oquat)):
            t = TransformStamped()
            t.header.stamp = rospy.Time(0)
            t.header.frame_id, t.child_frame_id = parent, child
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = p
            (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
             t.transform.rotation.w) = q
            out.append(t)
        self._tf = tf2_ros.StaticTransformBroadcaster()
        self._tf.sendTransform(out)

    # -- the loop -----------------------------------------------------------------------------
    def spin(self):
        sim = self.sim
        next_clock = next_joints = next_camera = next_gripper = next_feedback = next_truth = 0.0
        next_state = next_save = 0.0
        camera_period = 1.0 / self.camera_rate if self.camera_rate > 0 else float("inf")
        wall0, sim0 = time.monotonic(), sim.time
        report_wall, report_sim = wall0, sim0
        while not rospy.is_shutdown():
            self.thread.drain()
            sim.step()
            t = sim.time
            if self.pub_clock is not None and t >= next_clock:
                self.pub_clock.publish(Clock(clock=rospy.Time.from_sec(t)))
                next_clock = t + CLOCK_PERIOD
                if time.monotonic() >= next_save:
                    rospy.set_param("~clock_resume", t)
                    next_save = time.monotonic() + CLOCK_SAVE_PERIOD
            if t >= next_joints:
                self._publish_joints()
                next_joints = t + self.joint_state_period
            if t >= next_feedback:
                self._watchdog()
                self._goal_updates()
                next_feedback = t + FEEDBACK_PERIOD
            if t >= next_gripper:
                self._publish_grippers()
                next_gripper = t + GRIPPER_STATE_PERIOD
            if t >= next_state:
                self.pub_state.publish(AssemblyState(**self.robot.fields()))
                next_state = t + ROBOT_STATE_PERIOD
            if t >= next_truth:
                if self.pub_truth.get_num_connections():
                    self.pub_truth.publish(self._truth_msg())
                next_truth = t + GROUND_TRUTH_PERIOD
            if t >= next_camera:
                if (self.pub_cloud.get_num_connections() or self.pub_image.get_num_connections()
                        or self.pub_info.get_num_connections()):
                    self._publish_camera()
                next_camera = t + camera_period
            now = time.monotonic()
            if self.realtime:
                ahead = (t - sim0) - (now - wall0)
                if ahead > 0.001:
                    time.sleep(ahead)
                elif ahead < -0.5:          # fell behind (slow machine): do not try to catch up
                    wall0 = now - (t - sim0)
            if now - report_wall > 30.0:
                rospy.logdebug("sim: real-time factor %.2f", (t - report_sim) / (now - report_wall))
                report_wall, report_sim = now, t
        self.sim.close()

    def _publish_joints(self):
        names, pos, vel, eff = self.sim.joint_state()
        msg = JointState(name=names, position=pos, velocity=vel, effort=eff)
        msg.header.stamp = self.stamp()
        self.pub_joints.publish(msg)
        with self._snap_lock:
            for arm in ARMS:
                self._joints[arm] = self.sim.arm_joints(arm)

    def _publish_grippers(self):
        stamp = self.stamp()
        for arm in ARMS:
            msg = EndEffectorState(**self.effectors[arm].fields(self.sim, self.robot.enabled))
            msg.timestamp = stamp
            self.pub_gripper[arm].publish(msg)

    def _truth_msg(self):
        msg = LandmarkArray()
        msg.header.stamp, msg.header.frame_id = self.stamp(), "base"
        msg.landmarks = [landmark_to_msg(lm) for lm in self.sim.ground_truth()]
        for m in msg.landmarks:
            m.pose.header.stamp = msg.header.stamp
        return msg

    def _publish_camera(self):
        frame = self.sim.capture()
        stamp = self.stamp()
        self.pub_cloud.publish(cloud_message(frame, self.optical_frame, stamp))
        self.pub_image.publish(image_message(frame, self.optical_frame, stamp))
        self.pub_info.publish(camera_info_message(self.sim.camera.intrinsics, self.optical_frame,
                                                  stamp))

    # -- the robot's state (simulation thread) ----------------------------------------------------
    def _set_relaxed(self, arm, relaxed, why=""):
        if relaxed and self._goals[arm] is not None:
            self._end_goal(arm, "aborted", -1, "the arm was put in torque mode (zero-g)")
        self.sim.set_relaxed(arm, relaxed)
        with self._snap_lock:
            changed = self._relaxed[arm] != bool(relaxed)
            self._relaxed[arm] = bool(relaxed)
        if changed:
            rospy.loginfo("sim: %s arm %s%s", arm, "in zero-g (torque mode)" if relaxed
                          else "holding its position", f" ({why})" if why else "")

    def _end_goal(self, arm, how, code, text):
        gh = self._goals[arm]
        if gh is None:
            return
        result = FollowJointTrajectoryResult(error_code=code, error_string=text)
        if how == "aborted":
            gh.set_aborted(result, text)
        else:
            gh.set_canceled(result, text)
        self._goals[arm] = None
        self.sim.cancel(arm)

    def _disable_effects(self, why):
        """Disabling or stopping: trajectories end, zero-g ends, the arms hold still."""
        for arm in ARMS:
            self._end_goal(arm, "aborted", -1, f"the robot was {why}")
            self.limbs[arm].leave()
            if self._relaxed[arm]:
                self._set_relaxed(arm, False, f"the robot was {why}")

    def _watchdog(self):
        now = time.monotonic()
        for arm in ARMS:
            if self.limbs[arm].expired(now):
                self._set_relaxed(arm, False, f"no torque command for "
                                              f"{self.limbs[arm].timeout:.2f} s")

    def on_enable(self, msg):
        def run():
            was = self.robot.enabled
            what = self.robot.enable(msg.data)
            if was and not self.robot.enabled:
                self._disable_effects("disabled")
            rospy.loginfo("sim: robot %s", what)
        self.thread.post(run)

    def on_stop(self, _msg):
        def run():
            self.robot.stop()
            self._disable_effects("stopped")
            rospy.logwarn("sim: robot stopped (set_super_stop): reset and enable it to go on")
        self.thread.post(run)

    def on_reset(self, _msg):
        self.thread.post(lambda: rospy.loginfo("sim: robot %s", self.robot.reset()))

    def on_command_timeout(self, msg, arm):
        why = self.limbs[arm].set_timeout(msg.data)
        if why:
            rospy.logwarn("sim: %s", why)

    def on_speed_ratio(self, msg, arm):
        v = msg.data
        self.speed_ratio[arm] = min(max(v, 0.0), 1.0) if math.isfinite(v) else DEFAULT_SPEED_RATIO

    def on_joint_command(self, msg, arm):
        now = time.monotonic()

        def run():
            d = self.limbs[arm].command(msg.mode, list(msg.names), list(msg.command),
                                        self.sim.arm_joints(arm), now, self.robot.enabled)
            if d.action == "ignore":
                rospy.logwarn_throttle(5.0, f"sim: {arm} joint command ignored: {d.why}")
            elif d.action == "relax":
                if not self._relaxed[arm]:
                    self._set_relaxed(arm, True, "zero torques")
            else:
                self._end_goal(arm, "aborted", -1, "replaced by a position-mode joint command")
                if self._relaxed[arm]:
                    self._set_relaxed(arm, False, "position command")
                self.sim.move_joints(arm, d.joints, self.speed_ratio[arm] or DEFAULT_SPEED_RATIO)
        self.thread.post(run)

    def on_gripper_command(self, msg, arm):
        def run():
            e = self.effectors[arm]
            if msg.id != e.hardware_id:
                rospy.logwarn_throttle(5.0, f"sim: {arm} gripper command for id {msg.id} "
                                            f"ignored (this gripper is {e.hardware_id})")
                return
            why = e.handle(self.sim, msg.command, msg.args, msg.sender, msg.sequence,
                           self.robot.enabled)
            if why:
                rospy.logwarn("sim: %s gripper '%s' not done: %s", arm, msg.command, why)
        self.thread.post(run)

    # -- trajectories (simulation thread) -------------------------------------------------------
    def _start_goal(self, arm, gh):
        result = FollowJointTrajectoryResult()
        try:
            if not self.robot.enabled:
                raise GoalRejected(INVALID_GOAL, "the robot is not enabled "
                                                 "(set_super_enable true)")
            if self._relaxed[arm]:
                raise GoalRejected(INVALID_GOAL, f"the {arm} arm is in zero-g (torque mode): "
                                                 f"send a position command to hold it first")
            goal = goal_from_msg(gh.get_goal(), self.to_sim_time)
            self.sim.follow(arm, goal)
        except GoalRejected as exc:
            result.error_code, result.error_string = exc.code, str(exc)
            rospy.logwarn("sim: %s arm trajectory refused: %s", arm, exc)
            gh.set_rejected(result, str(exc))
            return
        except ValueError as exc:
            result.error_code, result.error_string = INVALID_JOINTS, str(exc)
            gh.set_rejected(result, str(exc))
            return
        old = self._goals[arm]
        if old is not None:
            r = FollowJointTrajectoryResult(error_code=0, error_string="replaced by a new goal")
            old.set_canceled(r, "replaced by a new goal")
        gh.set_accepted("following")
        self._goals[arm] = gh

    def _cancel_goal(self, arm, gh):
        current = self._goals[arm]
        if current is not None and current.get_goal_id().id == gh.get_goal_id().id:
            self.sim.cancel(arm)
            self._goals[arm] = None
            gh.set_canceled(FollowJointTrajectoryResult(error_code=0, error_string="cancelled"),
                            "cancelled: the arm stopped where it was")
        elif gh.get_goal_status().status in (GoalStatus.PENDING, GoalStatus.ACTIVE):
            gh.set_canceled(FollowJointTrajectoryResult(error_code=0, error_string="cancelled"))

    def _goal_updates(self):
        for arm in ARMS:
            gh = self._goals[arm]
            if gh is None:
                continue
            follower = self.sim.followers[arm]
            if follower.active:
                fb = follower.feedback(self.sim.arm_joints(arm), self.sim.arm_velocities(arm))
                if fb is not None:
                    msg = FollowJointTrajectoryFeedback()
                    msg.header.stamp = self.stamp()
                    msg.joint_names = fb.joint_names
                    msg.desired = JointTrajectoryPoint(positions=fb.desired.tolist(),
                                                       velocities=fb.desired_velocity.tolist())
                    msg.actual = JointTrajectoryPoint(positions=fb.actual.tolist(),
                                                      velocities=fb.actual_velocity.tolist())
                    msg.error = JointTrajectoryPoint(positions=fb.error.tolist())
                    gh.publish_feedback(msg)
                continue
            result = FollowJointTrajectoryResult(error_code=follower.error_code,
                                                 error_string=follower.message)
            if follower.state == follower.SUCCEEDED:
                gh.set_succeeded(result, follower.message)
            else:
                gh.set_aborted(result, follower.message)
            self._goals[arm] = None

    # -- the simulator's services (ROS threads) ---------------------------------------------------
    def _called(self, what, msg):
        self._callers[what].add(caller_of(msg))

    def srv_load_scene(self, req):
        self._called("load_scene", req)
        try:
            if req.scene_yaml.strip():
                scene = scene_mod.load_text(req.scene_yaml, self.cell, "<scene_yaml>")
            elif req.path:
                scene = scene_mod.load_file(req.path, self.cell)
            else:
                return LoadSceneResponse(False, "give scene_yaml or path", [])
        except yamlio.InputError as exc:
            rospy.logwarn("sim: scene refused: %s", exc)
            return LoadSceneResponse(False, str(exc), [])
        truth = self.thread.call(lambda: (self.sim.load_scene(scene), self.sim.ground_truth())[1])
        rospy.loginfo("sim: loaded a scene of %d objects from %s", len(scene), scene.source)
        return LoadSceneResponse(True, f"{len(scene)} objects",
                                 [landmark_to_msg(lm) for lm in truth])

    def srv_reset(self, req):
        self._called("reset", req)

        def reset():
            for arm in ARMS:
                self._end_goal(arm, "aborted", -1, "simulator reset")
                self.limbs[arm].leave()
                self.effectors[arm].reset()
            self.sim.reset()
            with self._snap_lock:
                self._relaxed = {arm: False for arm in ARMS}
        self.thread.call(reset)
        return TriggerResponse(True, f"reset: arms at the start pose, "
                                     f"{len(self.sim.scene)} objects")

    def srv_move_object(self, req):
        self._called("move_object", req)
        try:
            lm = self.thread.call(lambda: self.sim.move_object(req.name, req.x, req.y, req.yaw))
        except ValueError as exc:
            return MoveObjectResponse(False, str(exc), Landmark())
        rospy.loginfo("sim: %s moved to (%.3f, %.3f)", req.name, req.x, req.y)
        return MoveObjectResponse(True, f"{req.name} at ({lm.position[0]:.3f}, "
                                        f"{lm.position[1]:.3f}, {lm.position[2]:.3f})",
                                  landmark_to_msg(lm))

    def srv_ground_truth(self, req):
        self._called("get_ground_truth", req)
        return GetLandmarksResponse(self.thread.call(self._truth_msg))

    def srv_callers(self, _req):
        """Which nodes used the simulator's own (non-robot) services and topics: a test's
        proof that the core and the GUI reach the simulator only as they would a robot."""
        with self._snap_lock:
            out = {k: sorted(v) for k, v in self._callers.items()}
        return TriggerResponse(True, json.dumps(out, sort_keys=True))

    # -- the simulated person (ROS thread) --------------------------------------------------------
    def on_teach_target(self, msg, arm):
        with self._snap_lock:
            self._callers[f"teach_target/{arm}"].add(caller_of(msg))
            relaxed = self._relaxed[arm]
            seed = self._joints[arm].copy()
        if not relaxed:
            rospy.logwarn_throttle(5.0, f"sim: the hand cannot move the {arm} arm: it is not in "
                                        "zero-g (torque mode with zero torques)")
            return
        if msg.header.frame_id not in ("", "base"):
            rospy.logwarn_throttle(5.0, f"sim: teach target in frame '{msg.header.frame_id}' "
                                        "ignored: give it in 'base'")
            return
        p, o = msg.pose.position, msg.pose.orientation
        quat = (o.x, o.y, o.z, o.w)
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z) + quat) or \
                sum(v * v for v in quat) < 1e-9:
            rospy.logwarn_throttle(5.0, "sim: teach target ignored: not a finite pose")
            return
        # IK here, outside the simulation thread: the kinematics has its own pybullet client.
        joints, why = self.sim.teach[arm].solve((p.x, p.y, p.z), quat, seed)
        if joints is None:
            rospy.logwarn_throttle(2.0, f"sim: the {arm} arm cannot follow the hand there: {why}")
            return
        self.thread.post(lambda: self._accept_teach(arm, joints))

    def _accept_teach(self, arm, joints):
        if self.sim.is_relaxed(arm):       # still: the stream may have lapsed meanwhile
            self.sim.teach[arm].accept(joints)


def main():
    rospy.init_node("sim")
    try:
        node = SimNode()
    except yamlio.InputError as exc:
        rospy.logfatal("sim: %s", exc)
        raise SystemExit(1)
    node.spin()
