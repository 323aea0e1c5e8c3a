"""The Stack over ROS: the teaching core's services and action, the simulated person's hand
(sim/teach_target/<arm>: it pushes the arm the core put in zero-g), the simulator's scene and
ground truth, and the camera. Names are relative, so a stack under a namespace is driven from
inside it.

Every call has a wall-clock deadline (the simulator's clock may run faster or slower than the
wall, and stops when the simulator does): a service call runs in a worker thread that is given
up on, an execution goal is cancelled, a missing picture is reported instead of waited for.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, List

import actionlib
from actionlib.simple_action_client import SimpleGoalState
import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image

from .. import msg as M
from .. import rosmsg
from .. import srv as S
from ..domain import Landmark
from . import paths
from .runner import Stack, StackError, _landmark

# iropro_core's services and their types (docs/CORE_API.md)
CORE_SERVICES = {}
for _names, _type in (
        (("list_actions", "add_action", "open_action", "save_action", "quit_action",
          "rename_action", "copy_action", "delete_action", "detect_conditions",
          "generate_action", "start_demo", "save_pose", "gripper", "stop_demo", "replay_demo",
          "list_recordings"),
         S.ActionCommand),
        (("learn_demo",), S.LearnDemo),
        (("add_condition", "delete_condition", "negate_condition", "change_type",
          "add_initial_fact", "delete_initial_fact", "add_goal", "delete_goal",
          "change_object_type"), S.ModelEdit),
        (("list_problems", "add_problem", "open_problem", "save_problem", "quit_problem",
          "rename_problem", "copy_problem", "delete_problem", "detect_initial_state"),
         S.ProblemCommand),
        (("solve", "show_hints"), S.Solve),
        (("detect_world",), S.Detect),
        (("export", "import"), S.Transfer),
        (("describe",), S.Describe),
        (("relax_arm",), S.SetRelaxed)):
    for _n in _names:
        CORE_SERVICES[_n] = _type

STATES = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.ABORTED: "aborted",
          GoalStatus.PREEMPTED: "preempted", GoalStatus.REJECTED: "rejected",
          GoalStatus.RECALLED: "recalled", GoalStatus.LOST: "lost"}


def call_with_deadline(_service: str, _srv_type, _timeout: float, **request):
    """One service call that gives up after `_timeout` wall seconds (StackError says which).
    (Underscored names: requests have fields called name, type and timeout.)"""
    box = {}

    def run():
        try:
            rospy.wait_for_service(_service, timeout=max(0.5, _timeout))
            box["res"] = rospy.ServiceProxy(_service, _srv_type)(**request)
        except Exception as exc:       # noqa: BLE001 (handed to the caller below)
            box["err"] = exc
    worker = threading.Thread(target=run, daemon=True, name=f"call {_service}")
    worker.start()
    worker.join(_timeout)
    if worker.is_alive():
        raise StackError(f"{_service} gave no answer in {_timeout:.0f} s")
    if "err" in box:
        raise StackError(f"{_service}: {box['err']}")
    return box["res"]


class RosStack(Stack):
    def __init__(self, cell, core_ns: str = "iropro_core",
                 camera_topic: str = "camera/rgb/image_color",
                 info_topic: str = "camera/rgb/camera_info"):
        self.cell = cell
        self.core_ns = core_ns.rstrip("/")
        self.camera_topic = camera_topic
        self.info_topic = info_topic
        self.tf = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(self.tf)
        self._teach = {arm: rospy.Publisher(f"sim/teach_target/{arm}", PoseStamped,
                                            queue_size=1) for arm in ("left", "right")}
        self._exec = actionlib.SimpleActionClient(f"{self.core_ns}/execute", M.ExecutePlanAction)

    def wait_ready(self, timeout: float) -> None:
        """Wait until the camera's and both tools' transforms are known. Services come up before
        the simulator's first TF messages: a demonstration started in that gap failed because
        perception could not yet place the cloud in `base`."""
        frames = [self.cell.camera["optical_frame"]] + \
            [self.cell.arms[a].tool_frame for a in ("left", "right")]
        deadline = time.monotonic() + timeout
        for frame in frames:
            while not self.tf.can_transform(self.cell.frame, frame, rospy.Time(0)):
                if time.monotonic() > deadline or rospy.is_shutdown():
                    raise StackError(f"no transform {self.cell.frame} -> {frame} after "
                                     f"{timeout:.0f} s: is the simulator publishing TF?")
                time.sleep(0.05)

    # ---- the core -----------------------------------------------------------------------------
    def core(self, service: str, timeout: float = 30.0, **request):
        if service not in CORE_SERVICES:
            raise StackError(f"iropro_core has no service {service}")
        srv_type = CORE_SERVICES[service]
        f = request.get("fact")
        if f is not None and not isinstance(f, M.Predicate):
            request["fact"] = M.Predicate(name=f.name, args=list(f.args),
                                          negated=bool(f.negated))
        return call_with_deadline(f"{self.core_ns}/{service}", srv_type, timeout, **request)

    def execute(self, problem: str, check_perception: bool, timeout: float,
                feedback: Callable[[str], None]):
        deadline = time.monotonic() + timeout
        if not self._exec.wait_for_server(rospy.Duration(0)):
            while time.monotonic() < deadline and not self._exec.wait_for_server(
                    rospy.Duration(0)):
                time.sleep(0.1)
            if not self._exec.wait_for_server(rospy.Duration(0)):
                raise StackError(f"{self.core_ns}/execute is not running")
        self._exec.send_goal(M.ExecutePlanGoal(problem=problem,
                                               check_perception=check_perception,
                                               skip_perception_check=not check_perception),
                             feedback_cb=lambda fb: feedback(fb.text))

        def finished() -> bool:
            # the goal's status may say SUCCEEDED a moment before its result arrives: done is
            # when the client has the result (SimpleGoalState.DONE), not when the status says so
            return self._exec.simple_state == SimpleGoalState.DONE
        while not finished():
            if time.monotonic() > deadline:
                self._exec.cancel_goal()
                stop = time.monotonic() + 15.0
                while not finished() and time.monotonic() < stop:
                    time.sleep(0.05)
                return "timeout", _Timeout(f"no result in {timeout:.0f} s: cancelled (the arm "
                                           f"stops where it is)")
            time.sleep(0.05)
        return STATES.get(self._exec.get_state(), "ended"), self._exec.get_result()

    # ---- the simulator ------------------------------------------------------------------------
    def load_scene(self, scene_yaml: str) -> None:
        r = call_with_deadline("sim/load_scene", S.LoadScene, 30.0, scene_yaml=scene_yaml)
        if not r.success:
            raise StackError(f"the simulator refused the scene: {r.message}")

    def reset_sim(self) -> None:
        """sim/reset: both arms back at the start pose, grippers open, the last scene."""
        from std_srvs.srv import Trigger
        r = call_with_deadline("sim/reset", Trigger, 30.0)
        if not r.success:
            raise StackError(f"the simulator refused to reset: {r.message}")

    def ground_truth(self) -> List[Landmark]:
        r = call_with_deadline("sim/get_ground_truth", S.GetLandmarks, 15.0)
        return [_landmark(m) for m in r.landmarks.landmarks if m.kind == M.Landmark.KIND_OBJECT]

    def tool_pose(self, arm: str) -> paths.Pose:
        frame = self.cell.arms[arm].tool_frame
        deadline = time.monotonic() + 5.0
        while True:
            try:
                t = self.tf.lookup_transform(self.cell.frame, frame, rospy.Time(0)).transform
                return ((t.translation.x, t.translation.y, t.translation.z),
                        (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))
            except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                    tf2_ros.ConnectivityException) as exc:
                if time.monotonic() > deadline:
                    raise StackError(f"no transform {self.cell.frame} -> {frame}: {exc}") \
                        from None
                time.sleep(0.05)

    def sim_time(self) -> float:
        return rospy.get_time()

    def push(self, arm: str, pose: paths.Pose) -> None:
        msg = PoseStamped(pose=rosmsg.pose_msg(*pose))
        msg.header.frame_id = self.cell.frame
        msg.header.stamp = rospy.Time.now()
        self._teach[arm].publish(msg)

    def snapshot(self, path: str, title: str = "") -> str:
        """The next camera image after now, cropped to the table, enlarged and labelled with
        the objects' and positions' names (iropro.scenario.picture), as a PNG."""
        import cv2
        import numpy as np
        from tf import transformations as tft
        from . import picture
        box = {}
        got = threading.Event()
        after = rospy.Time.now()

        def on_image(img):
            if img.header.stamp >= after and not got.is_set():
                box["img"] = img
                got.set()

        def on_info(info):
            box.setdefault("info", info)
        sub = rospy.Subscriber(self.camera_topic, Image, on_image, queue_size=1)
        info_sub = rospy.Subscriber(self.info_topic, CameraInfo, on_info, queue_size=1)
        try:
            deadline = time.monotonic() + 20.0
            while not (got.is_set() and "info" in box):
                if time.monotonic() > deadline:
                    raise StackError(f"no image on {self.camera_topic} (or no "
                                     f"{self.info_topic}) in 20 s")
                time.sleep(0.05)
        finally:
            sub.unregister()
            info_sub.unregister()
        img, info = box["img"], box["info"]
        if img.encoding not in ("rgb8", "bgr8"):
            raise StackError(f"cannot save a {img.encoding} image")
        a = np.frombuffer(img.data, dtype=np.uint8).reshape(img.height, img.width, 3)
        if img.encoding == "rgb8":
            a = a[:, :, ::-1]
        try:
            t = self.tf.lookup_transform(img.header.frame_id, self.cell.frame, rospy.Time(0),
                                         rospy.Duration(0)).transform
            m = tft.quaternion_matrix((t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))
            m[:3, 3] = (t.translation.x, t.translation.y, t.translation.z)
            k = (info.K[0], info.K[4], info.K[2], info.K[5])
            out = picture.annotate(np.ascontiguousarray(a), m, k, picture.table_corners(self.cell),
                                   picture.scene_labels(self.cell, self.ground_truth()),
                                   title=title)
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                tf2_ros.ConnectivityException) as exc:
            rospy.logwarn("run_scenario: no camera pose (%s): the picture has no labels", exc)
            out = cv2.resize(a, (img.width * 2, img.height * 2), interpolation=cv2.INTER_CUBIC)
        if not cv2.imwrite(path, out):
            raise StackError(f"cannot write {path}")
        return path


class _Timeout:
    """Stands in for an ExecutePlan result when none came."""

    def __init__(self, message: str):
        self.success = False
        self.message = message
        self.steps_done = 0
