"""The simulator's ROS face (scripts/sim_node runs SimNode): topics, services, actions.

One thread owns the simulation. Every pybullet call happens in it (the EGL renderer's context
is bound to that thread), including scene loads and gripper commands: ROS callbacks put work on
a queue and, where they must answer, wait for the result. actionlib calls goal and cancel
callbacks while holding its own lock, so those only enqueue; the simulation thread accepts,
rejects and finishes goals.
"""
from __future__ import annotations

import math
import queue
import threading
import time
from typing import Callable, Dict, Optional

import numpy as np
import rospy
import actionlib
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, TransformStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2, PointField
from std_srvs.srv import Trigger, TriggerResponse
from trajectory_msgs.msg import JointTrajectoryPoint

from .. import workcell, yamlio
from ..msg import (FollowJointTrajectoryAction, FollowJointTrajectoryFeedback,
                   FollowJointTrajectoryResult, GripperState, Landmark, LandmarkArray)
from ..rosmsg import landmark_to_msg
from ..srv import (GetLandmarks, GetLandmarksResponse, LoadScene, LoadSceneResponse,
                   MoveObject, MoveObjectResponse, SetGripper, SetGripperResponse, SetRelaxed,
                   SetRelaxedResponse)
from . import camera as camera_mod
from . import scene as scene_mod
from .simulator import ARMS, Simulator
from .trajectory import Goal, GoalRejected, INVALID_JOINTS, TrajectoryPoint

CLOCK_PERIOD = 0.01          # s of sim time between /clock messages (100 Hz)
GRIPPER_STATE_PERIOD = 0.05  # 20 Hz
FEEDBACK_PERIOD = 0.05       # 20 Hz
GROUND_TRUTH_PERIOD = 0.2    # 5 Hz, only while someone listens
GRIPPER_SETTLE_TIMEOUT = 1.5  # s of sim time a gripper command may take before the reply
CALL_TIMEOUT = 30.0          # s of wall time a service waits for the simulation thread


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
    msg.fields = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
                  PointField("z", 8, PointField.FLOAT32, 1), PointField("rgb", 12, PointField.FLOAT32, 1)]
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


class SimNode:
    def __init__(self):
        self.gui = rospy.get_param("~gui", False)
        self.camera_rate = float(rospy.get_param("~camera_rate", 10.0))
        width = int(rospy.get_param("~camera_width", 320))
        height = int(rospy.get_param("~camera_height", 240))
        self.publish_clock = rospy.get_param("~publish_clock", True)
        self.realtime = rospy.get_param("~realtime", True)
        physics_rate = float(rospy.get_param("~physics_rate", 240.0))
        self.joint_state_period = 1.0 / float(rospy.get_param("~joint_state_rate", 100.0))
        scene_path = rospy.get_param("~scene", "")
        cell_path = rospy.get_param("~workcell_file", "") or None
        self.cell = workcell.load(cell_path)
        self.scene = scene_mod.load_file(scene_path, self.cell) if scene_path else None
        self.sim = Simulator(self.cell, scene=self.scene, gui=self.gui, camera_width=width,
                             camera_height=height, physics_rate=physics_rate)
        cam = self.cell.camera
        self.optical_frame = cam["optical_frame"]
        self.thread = SimThread(rospy.logerr)
        self._snap_lock = threading.Lock()
        self._joints: Dict[str, np.ndarray] = {arm: self.sim.arm_joints(arm) for arm in ARMS}
        self._relaxed = {arm: False for arm in ARMS}
        self._goals: Dict[str, Optional[actionlib.ServerGoalHandle]] = {arm: None for arm in ARMS}

        latch = dict(queue_size=1)
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=10) if self.publish_clock else None
        self.pub_joints = rospy.Publisher("/robot/joint_states", JointState, queue_size=10)
        self.pub_cloud = rospy.Publisher("/camera/depth_registered/points", PointCloud2, **latch)
        self.pub_image = rospy.Publisher("/camera/rgb/image_color", Image, **latch)
        self.pub_info = rospy.Publisher("/camera/rgb/camera_info", CameraInfo, **latch)
        self.pub_truth = rospy.Publisher("/sim/ground_truth", LandmarkArray, queue_size=1)
        self.pub_gripper = {arm: rospy.Publisher(f"/robot/end_effector/{arm}/state", GripperState,
                                                 queue_size=5) for arm in ARMS}
        self._static_tf()

        rospy.Service("/sim/gripper", SetGripper, self.srv_gripper)
        rospy.Service("/sim/set_relaxed", SetRelaxed, self.srv_relaxed)
        rospy.Service("/sim/load_scene", LoadScene, self.srv_load_scene)
        rospy.Service("/sim/reset", Trigger, self.srv_reset)
        rospy.Service("/sim/get_ground_truth", GetLandmarks, self.srv_ground_truth)
        rospy.Service("/sim/move_object", MoveObject, self.srv_move_object)
        for arm in ARMS:
            rospy.Subscriber(f"/sim/teach_target/{arm}", PoseStamped, self.on_teach_target,
                             callback_args=arm, queue_size=1)
        self.servers = {}
        for arm in ARMS:
            server = actionlib.ActionServer(
                f"/robot/limb/{arm}/follow_joint_trajectory", FollowJointTrajectoryAction,
                lambda gh, a=arm: self.thread.post(lambda: self._start_goal(a, gh)),
                lambda gh, a=arm: self.thread.post(lambda: self._cancel_goal(a, gh)),
                auto_start=False)
            server.start()
            self.servers[arm] = server
        rospy.loginfo("sim: %s, camera %dx%d at %.1f Hz (%s renderer), physics %.0f Hz, %s, "
                      "scene %s (%d objects)", "GUI" if self.gui else "headless", width, height,
                      self.camera_rate, self.sim.world.renderer, physics_rate,
                      "real time" if self.realtime else "as fast as possible",
                      scene_path or "(empty)", len(self.sim.scene))

    # -- time ---------------------------------------------------------------------------------
    def stamp(self):
        return rospy.Time.from_sec(self.sim.time) if self.publish_clock else rospy.Time.now()

    def to_sim_time(self, stamp):
        """A ROS stamp as simulator seconds."""
        if self.publish_clock:
            return stamp.to_sec()
        return self.sim.time + (stamp - rospy.Time.now()).to_sec()

    def _static_tf(self):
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
            if t >= next_joints:
                self._publish_joints()
                next_joints = t + self.joint_state_period
            if t >= next_feedback:
                self._goal_updates()
                next_feedback = t + FEEDBACK_PERIOD
            if t >= next_gripper:
                self._publish_grippers()
                next_gripper = t + GRIPPER_STATE_PERIOD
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
            self.pub_gripper[arm].publish(self._gripper_msg(arm, stamp))

    def _gripper_msg(self, arm, stamp=None):
        s = self.sim.gripper_state(arm)
        msg = GripperState(arm=arm, kind=s["kind"], position=float(s["position"]),
                           holding=bool(s["holding"]), held_object=s["held_object"])
        msg.header.stamp = stamp or self.stamp()
        return msg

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
        self.pub_info.publish(camera_info_message(self.sim.camera.intrinsics, self.optical_frame, stamp))

    # -- trajectories (simulation thread) -------------------------------------------------------
    def _start_goal(self, arm, gh):
        result = FollowJointTrajectoryResult()
        try:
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
        if self._goals[arm] is not None and self._goals[arm].get_goal_id().id == gh.get_goal_id().id:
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

    # -- services (ROS threads) -----------------------------------------------------------------
    def srv_gripper(self, req):
        if req.arm not in ARMS:
            return SetGripperResponse(False, f"unknown arm '{req.arm}' (left or right)", GripperState())
        try:
            self.thread.call(lambda: self.sim.set_gripper(req.arm, req.command, req.position))
        except ValueError as exc:
            return SetGripperResponse(False, str(exc), self.thread.call(lambda: self._gripper_msg(req.arm)))
        # Answer once the fingers have stopped (or the cup had its chance to seal).
        t_end = self.thread.call(lambda: self.sim.time) + GRIPPER_SETTLE_TIMEOUT
        while not rospy.is_shutdown():
            settled, t = self.thread.call(lambda: (self.sim.gripper_settled(req.arm), self.sim.time))
            if settled or t >= t_end:
                break
            time.sleep(0.01)
        state = self.thread.call(lambda: self._gripper_msg(req.arm))
        return SetGripperResponse(True, "", state)

    def srv_relaxed(self, req):
        if req.arm not in ARMS:
            return SetRelaxedResponse(False, f"unknown arm '{req.arm}' (left or right)")

        def relax():
            if req.relaxed and self._goals[req.arm] is not None:
                self._goals[req.arm].set_aborted(
                    FollowJointTrajectoryResult(error_code=-1, error_string="the arm was relaxed"),
                    "the arm was relaxed for teaching")
                self._goals[req.arm] = None
            self.sim.set_relaxed(req.arm, req.relaxed)
        self.thread.call(relax)
        with self._snap_lock:
            self._relaxed[req.arm] = bool(req.relaxed)
        rospy.loginfo("sim: %s arm %s", req.arm, "relaxed (teaching)" if req.relaxed else "held")
        return SetRelaxedResponse(True, "relaxed" if req.relaxed else "held")

    def srv_load_scene(self, req):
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
        return LoadSceneResponse(True, f"{len(scene)} objects", [landmark_to_msg(lm) for lm in truth])

    def srv_reset(self, _req):
        def reset():
            for arm in ARMS:
                if self._goals[arm] is not None:
                    self._goals[arm].set_aborted(
                        FollowJointTrajectoryResult(error_code=-1, error_string="simulator reset"),
                        "simulator reset")
                    self._goals[arm] = None
            self.sim.reset()
        self.thread.call(reset)
        with self._snap_lock:
            self._relaxed = {arm: False for arm in ARMS}
        return TriggerResponse(True, f"reset: arms at the start pose, {len(self.sim.scene)} objects")

    def srv_move_object(self, req):
        try:
            lm = self.thread.call(lambda: self.sim.move_object(req.name, req.x, req.y, req.yaw))
        except ValueError as exc:
            return MoveObjectResponse(False, str(exc), Landmark())
        rospy.loginfo("sim: %s moved to (%.3f, %.3f)", req.name, req.x, req.y)
        return MoveObjectResponse(True, f"{req.name} at ({lm.position[0]:.3f}, "
                                        f"{lm.position[1]:.3f}, {lm.position[2]:.3f})",
                                  landmark_to_msg(lm))

    def srv_ground_truth(self, _req):
        return GetLandmarksResponse(self.thread.call(self._truth_msg))

    # -- teaching (ROS thread) ------------------------------------------------------------------
    def on_teach_target(self, msg, arm):
        with self._snap_lock:
            relaxed = self._relaxed[arm]
            seed = self._joints[arm].copy()
        if not relaxed:
            rospy.logwarn_throttle(5.0, f"sim: teach target for the {arm} arm ignored: the arm is "
                                        "not relaxed (call /sim/set_relaxed first)")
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
        self.thread.post(lambda: self.sim.teach[arm].accept(joints))


def main():
    rospy.init_node("sim")
    try:
        node = SimNode()
    except yamlio.InputError as exc:
        rospy.logfatal("sim: %s", exc)
        raise SystemExit(1)
    node.spin()
