#!/usr/bin/env python3
"""sim.launch over ROS, as a Baxter: joint states, TF, camera, enable state, trajectory action,
joint commands (zero-g teaching), grippers through their command/state topics; and the
simulator's own services (scenes, ground truth, the simulated person's hand)."""
import json
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from baxter_core_msgs.msg import (AssemblyState, EndEffectorCommand, EndEffectorProperties,
                                  EndEffectorState, JointCommand)
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryGoal,
                              FollowJointTrajectoryResult)
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from std_msgs.msg import Bool, Empty, Float64
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint

from iropro import workcell
from iropro.baxter import interface as bx
from iropro.baxter.client import BaxterRobot, RobotError
from iropro.kinematics import ArmKinematics, rotation_matrix
from iropro.msg import LandmarkArray
from iropro.srv import GetLandmarks, LoadScene

CELL = workcell.load()
LEFT = bx.joint_names("left")


def matrix(t):
    q = (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
    T = np.eye(4)
    T[:3, :3] = rotation_matrix(q)
    T[:3, 3] = (t.translation.x, t.translation.y, t.translation.z)
    return T


def wait_until(cond, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


class Latest:
    """The newest message on a topic."""

    def __init__(self, topic, msg_type):
        self.msg = None
        self.sub = rospy.Subscriber(topic, msg_type, self._on, queue_size=1)

    def _on(self, msg):
        self.msg = msg


class SimNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_node")
        for s in ("/sim/load_scene", "/sim/reset", "/sim/get_ground_truth", "/sim/callers"):
            rospy.wait_for_service(s, timeout=60)
        cls.load = rospy.ServiceProxy("/sim/load_scene", LoadScene)
        cls.reset = rospy.ServiceProxy("/sim/reset", Trigger)
        cls.truth = rospy.ServiceProxy("/sim/get_ground_truth", GetLandmarks)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.left = actionlib.SimpleActionClient("/robot/limb/left/follow_joint_trajectory",
                                                FollowJointTrajectoryAction)
        assert cls.left.wait_for_server(rospy.Duration(60))
        cls.kin = ArmKinematics("left")
        cls.state = Latest("/robot/state", AssemblyState)
        cls.grip = {a: Latest(f"/robot/end_effector/{a}_gripper/state", EndEffectorState)
                    for a in ("left", "right")}
        cls.pub_enable = rospy.Publisher("/robot/set_super_enable", Bool, queue_size=1)
        cls.pub_stop = rospy.Publisher("/robot/set_super_stop", Empty, queue_size=1)
        cls.pub_reset = rospy.Publisher("/robot/set_super_reset", Empty, queue_size=1)
        cls.pub_cmd = rospy.Publisher("/robot/limb/left/joint_command", JointCommand,
                                      queue_size=10)
        cls.pub_timeout = rospy.Publisher("/robot/limb/left/joint_command_timeout", Float64,
                                          queue_size=1, latch=True)
        cls.pub_grip = {a: rospy.Publisher(f"/robot/end_effector/{a}_gripper/command",
                                           EndEffectorCommand, queue_size=10)
                        for a in ("left", "right")}
        cls.teach = rospy.Publisher("/sim/teach_target/left", PoseStamped, queue_size=1)
        for pub in (cls.pub_enable, cls.pub_cmd, cls.teach) + tuple(cls.pub_grip.values()):
            assert wait_until(lambda: pub.get_num_connections() > 0, 20), pub.resolved_name
        assert wait_until(lambda: cls.state.msg is not None, 20)
        cls.started_disabled = not cls.state.msg.enabled
        cls.seq = 0

    def setUp(self):
        self.assertTrue(self.reset().success)
        self.enable(True)
        # TF lags the reset by a few messages: wait until it shows the arm where it is now
        self.assertTrue(wait_until(lambda: np.linalg.norm(
            self.tool() - self.kin.fk(self.joints())[0]) < 0.002, 10))

    def enable(self, on):
        self.pub_enable.publish(Bool(on))
        self.assertTrue(wait_until(lambda: self.state.msg.enabled == on, 10),
                        f"the robot did not become {'enabled' if on else 'disabled'}")

    def joints(self, names=LEFT):
        msg = rospy.wait_for_message("/robot/joint_states", JointState, timeout=10)
        return np.array([msg.position[msg.name.index(n)] for n in names])

    def tool(self, frame="left_gripper"):
        t = self.tf.lookup_transform("base", frame, rospy.Time(0), rospy.Duration(10)).transform
        return np.array([t.translation.x, t.translation.y, t.translation.z])

    def send_grip(self, arm, command, args="", hw_id=None):
        """A raw EndEffectorCommand; returns the first state that echoes it (None: none did)."""
        SimNodeTest.seq += 1
        seq = SimNodeTest.seq
        ident = self.grip[arm].msg.id if hw_id is None else hw_id
        self.pub_grip[arm].publish(EndEffectorCommand(id=ident, command=command, args=args,
                                                      sender="test", sequence=seq))
        ok = wait_until(lambda: self.grip[arm].msg.command_sequence == seq, 3.0)
        return self.grip[arm].msg if ok else None

    # ------------------------------------------------------------------------------------------
    def test_the_robot_starts_disabled_and_refuses_to_move_until_enabled(self):
        self.assertTrue(self.started_disabled, "a Baxter is disabled after power-up")
        self.enable(False)
        self.left.send_goal(self.goal([(1.0, self.joints())]))
        self.assertTrue(self.left.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.left.get_state(), GoalStatus.REJECTED)
        self.assertIn("not enabled", self.left.get_result().error_string)
        self.enable(True)
        # a stop disables it; enabling is refused until a reset
        self.pub_stop.publish(Empty())
        self.assertTrue(wait_until(lambda: self.state.msg.stopped, 10))
        self.assertFalse(self.state.msg.enabled)
        self.pub_enable.publish(Bool(True))
        rospy.sleep(0.5)
        self.assertFalse(self.state.msg.enabled)
        self.pub_reset.publish(Empty())
        self.assertTrue(wait_until(lambda: not self.state.msg.stopped, 10))
        self.enable(True)
        self.assertTrue(self.state.msg.ready)

    def test_joint_states_name_every_joint(self):
        msg = rospy.wait_for_message("/robot/joint_states", JointState, timeout=10)
        expected = set(LEFT) | {n.replace("left", "right") for n in LEFT} | {
            "head_pan", "l_gripper_l_finger_joint", "l_gripper_r_finger_joint"}
        self.assertEqual(set(msg.name), expected)
        self.assertTrue(np.all(np.isfinite(msg.position)))
        self.assertGreater(msg.header.stamp.to_sec(), 0.0)

    def test_tf_to_the_tool_frames_matches_forward_kinematics(self):
        time.sleep(0.5)
        q = self.joints()
        p, _ = self.kin.fk(q)
        self.assertLess(np.linalg.norm(self.tool() - p), 0.002)
        self.assertLess(np.linalg.norm(self.tool() - CELL.arms["left"].start_position), 0.005)
        self.assertLess(np.linalg.norm(self.tool("right_gripper") -
                                       CELL.arms["right"].start_position), 0.005)

    def test_camera_gives_an_organized_metric_cloud_on_the_table(self):
        cloud = rospy.wait_for_message("/camera/depth_registered/points", PointCloud2, timeout=30)
        self.assertEqual((cloud.height, cloud.width), (240, 320))
        self.assertEqual(cloud.header.frame_id, "camera_rgb_optical_frame")
        self.assertEqual([f.name for f in cloud.fields], ["x", "y", "z", "rgb"])
        data = np.frombuffer(cloud.data, dtype=np.float32).reshape(240, 320, 4)
        xyz = data[:, :, :3].astype(float)
        finite = np.all(np.isfinite(xyz), axis=2)
        self.assertGreater(finite.sum(), 50000)
        T = matrix(self.tf.lookup_transform("base", "camera_rgb_optical_frame", rospy.Time(0),
                                            rospy.Duration(10)).transform)
        pts = xyz[finite] @ T[:3, :3].T + T[:3, 3]
        on_table = np.abs(pts[:, 2] - CELL.table.height) < 0.005
        self.assertGreater(on_table.sum(), 5000)
        info = rospy.wait_for_message("/camera/rgb/camera_info", CameraInfo, timeout=10)
        self.assertEqual((info.width, info.height), (320, 240))
        self.assertAlmostEqual(info.K[0], 262.5)
        self.assertAlmostEqual(info.K[2], 159.5)
        img = rospy.wait_for_message("/camera/rgb/image_color", Image, timeout=10)
        self.assertEqual((img.encoding, img.width, img.height), ("rgb8", 320, 240))

    def goal(self, points):
        g = FollowJointTrajectoryGoal()
        g.trajectory.joint_names = LEFT
        for t, q in points:
            g.trajectory.points.append(JointTrajectoryPoint(positions=list(q),
                                                            time_from_start=rospy.Duration(t)))
        return g

    def test_trajectory_action_moves_the_arm_with_feedback(self):
        q0 = self.joints()
        q1 = q0.copy()
        q1[0] += 0.25
        feedback = []
        self.left.send_goal(self.goal([(1.5, q1)]), feedback_cb=feedback.append)
        self.assertTrue(self.left.wait_for_result(rospy.Duration(20)))
        self.assertEqual(self.left.get_state(), GoalStatus.SUCCEEDED)
        self.assertEqual(self.left.get_result().error_code, FollowJointTrajectoryResult.SUCCESSFUL)
        self.assertGreater(len(feedback), 5)
        self.assertEqual(list(feedback[-1].joint_names), LEFT)
        self.assertLess(np.max(np.abs(self.joints() - q1)), 0.02)

    def test_trajectories_past_a_limit_are_refused_naming_the_joint(self):
        q0 = self.joints()
        far = q0.copy()
        far[3] = 2.9                                   # left_e1 upper limit 2.618
        self.left.send_goal(self.goal([(3.0, far)]))
        self.assertTrue(self.left.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.left.get_state(), GoalStatus.REJECTED)
        res = self.left.get_result()
        self.assertEqual(res.error_code, FollowJointTrajectoryResult.INVALID_GOAL)
        self.assertIn("left_e1", res.error_string)
        fast = q0.copy()
        fast[4] += 1.0                                 # 1 rad in 0.1 s on left_w0 (limit 4 rad/s)
        self.left.send_goal(self.goal([(0.1, fast)]))
        self.assertTrue(self.left.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.left.get_state(), GoalStatus.REJECTED)
        self.assertIn("left_w0", self.left.get_result().error_string)
        self.assertIn("velocity", self.left.get_result().error_string)
        self.assertLess(np.max(np.abs(self.joints() - q0)), 0.005)    # nothing moved

    def test_cancel_stops_the_arm_where_it_is(self):
        q0 = self.joints()
        q1 = q0.copy()
        q1[0] += 0.8
        self.left.send_goal(self.goal([(4.0, q1)]))
        rospy.sleep(1.0)
        self.left.cancel_goal()
        self.assertTrue(self.left.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.left.get_state(), GoalStatus.PREEMPTED)
        stopped = self.joints()
        rospy.sleep(1.0)
        after = self.joints()
        self.assertLess(np.max(np.abs(after - stopped)), 0.01)
        self.assertGreater(stopped[0] - q0[0], 0.05)
        self.assertLess(stopped[0], q1[0] - 0.2)

    def test_position_mode_joint_command_moves_and_holds_the_arm(self):
        q0 = self.joints()
        q1 = q0.copy()
        q1[1] -= 0.2                                  # left_s1 only
        self.pub_cmd.publish(JointCommand(mode=bx.POSITION_MODE, command=[q1[1]],
                                          names=["left_s1"]))
        self.assertTrue(wait_until(lambda: np.max(np.abs(self.joints() - q1)) < 0.01, 15),
                        f"joints {self.joints()}, wanted {q1}")
        rospy.sleep(0.5)
        self.assertLess(np.max(np.abs(self.joints() - q1)), 0.01)
        # a command naming a joint of another limb is ignored as a whole
        self.pub_cmd.publish(JointCommand(mode=bx.POSITION_MODE, command=[0.0, 0.0],
                                          names=["left_s0", "right_s0"]))
        rospy.sleep(1.0)
        self.assertLess(np.max(np.abs(self.joints() - q1)), 0.01)

    def test_gripper_topics_calibrate_go_and_refuse_bad_commands(self):
        props = rospy.wait_for_message("/robot/end_effector/left_gripper/properties",
                                       EndEffectorProperties, timeout=10)
        self.assertEqual(props.ui_type, bx.ELECTRIC_GRIPPER)
        right = rospy.wait_for_message("/robot/end_effector/right_gripper/properties",
                                       EndEffectorProperties, timeout=10)
        self.assertEqual(right.ui_type, bx.SUCTION_CUP_GRIPPER)
        self.assertTrue(wait_until(lambda: self.grip["left"].msg is not None, 10))
        self.assertEqual(self.grip["left"].msg.id, props.id)
        s = self.send_grip("left", "clear_calibration")
        self.assertEqual(s.calibrated, bx.STATE_FALSE)
        s = self.send_grip("left", "go", json.dumps({"position": 40.0}))
        self.assertEqual(s.error, bx.STATE_TRUE, "an uncalibrated gripper must not move")
        s = self.send_grip("left", "calibrate")
        self.assertEqual((s.calibrated, s.error), (bx.STATE_TRUE, bx.STATE_FALSE))
        self.send_grip("left", "go", json.dumps({"position": 40.0}))
        self.assertTrue(wait_until(lambda: self.grip["left"].msg.moving == bx.STATE_FALSE, 5))
        self.assertAlmostEqual(self.grip["left"].msg.position, 40.0, delta=2.0)
        for cmd, args in (("go", json.dumps({"position": 140.0})), ("squeeze", ""),
                          ("go", "not json"), ("go", "{}")):
            s = self.send_grip("left", cmd, args)
            self.assertEqual(s.error, bx.STATE_TRUE, (cmd, args))
        self.assertAlmostEqual(self.grip["left"].msg.position, 40.0, delta=2.0)
        self.assertIsNone(self.send_grip("left", "go", json.dumps({"position": 90.0}),
                                         hw_id=12345), "a command for another id is ignored")
        # the suction cup: sucks, finds nothing (missed after its attempt), releases
        s = self.send_grip("right", "go", json.dumps({"grip_attempt_seconds": 0.5}))
        self.assertTrue(json.loads(s.state)["sucking"])
        self.assertTrue(wait_until(lambda: self.grip["right"].msg.missed == bx.STATE_TRUE, 5))
        self.assertEqual(self.grip["right"].msg.gripping, bx.STATE_FALSE)
        s = self.send_grip("right", "release")
        self.assertFalse(json.loads(s.state)["sucking"])
        # disabled: commands are not carried out
        self.enable(False)
        s = self.send_grip("left", "go", json.dumps({"position": 90.0}))
        self.assertEqual(s.enabled, bx.STATE_FALSE)
        rospy.sleep(0.5)
        self.assertAlmostEqual(self.grip["left"].msg.position, 40.0, delta=2.0)

    def test_zero_g_lets_the_hand_move_the_arm_until_the_torque_stream_stops(self):
        t = self.tf.lookup_transform("base", "left_gripper", rospy.Time(0),
                                     rospy.Duration(10)).transform
        target = PoseStamped()
        target.header.frame_id = "base"
        target.pose.position.x = t.translation.x + 0.05
        target.pose.position.y = t.translation.y - 0.15
        target.pose.position.z = t.translation.z - 0.10
        target.pose.orientation = t.rotation
        goal = np.array([target.pose.position.x, target.pose.position.y, target.pose.position.z])
        start = self.tool()
        self.teach.publish(target)                     # held (position mode): ignored
        rospy.sleep(1.0)
        self.assertLess(np.linalg.norm(self.tool() - start), 0.003)
        zero = JointCommand(mode=bx.TORQUE_MODE, command=[0.0] * 7, names=LEFT)
        push = JointCommand(mode=bx.TORQUE_MODE, command=[0.0] * 6 + [1.0], names=LEFT)
        self.pub_timeout.publish(Float64(0.5))
        self.pub_cmd.publish(push)                     # real torques are not simulated
        rospy.sleep(0.3)
        self.teach.publish(target)
        rospy.sleep(0.7)
        self.assertLess(np.linalg.norm(self.tool() - start), 0.003)
        stream_until = [time.monotonic() + 30.0]

        def stream():
            while time.monotonic() < stream_until[0] and not rospy.is_shutdown():
                self.pub_cmd.publish(zero)
                time.sleep(0.05)
        import threading
        th = threading.Thread(target=stream, daemon=True)
        th.start()
        try:
            rospy.sleep(0.3)
            for frame, x in (("camera_link", target.pose.position.x), ("base", float("nan"))):
                bad = PoseStamped()
                bad.header.frame_id = frame
                bad.pose.position.x, bad.pose.position.y = x, target.pose.position.y
                bad.pose.position.z, bad.pose.orientation = target.pose.position.z, t.rotation
                self.teach.publish(bad)                # wrong frame / not finite: ignored
                rospy.sleep(0.5)
                self.assertLess(np.linalg.norm(self.tool() - start), 0.003, frame)

            def pushed():
                self.teach.publish(target)
                return np.linalg.norm(self.tool() - goal) < 0.01
            self.assertTrue(wait_until(pushed, 20), f"tool at {self.tool()}, target {goal}")
        finally:
            stream_until[0] = 0.0
            th.join()
        # the stream stopped: after the timeout the arm holds, and the hand cannot move it
        rospy.sleep(1.0)
        here = self.tool()
        target.pose.position.z += 0.08
        self.teach.publish(target)
        rospy.sleep(1.0)
        self.assertLess(np.linalg.norm(self.tool() - here), 0.003)

    def test_client_library_drives_grippers_and_zero_g(self):
        robot = BaxterRobot()
        self.enable(False)
        robot.ensure_enabled()                          # enables a disabled robot
        self.assertTrue(self.state.msg.enabled)
        self.assertFalse(robot.grippers["left"].command("close"), "the claw closed on nothing")
        self.assertLess(self.grip["left"].msg.position, 2.0)
        self.assertFalse(robot.grippers["left"].command("open"))
        self.assertGreater(self.grip["left"].msg.position, 98.0)
        self.assertFalse(robot.grippers["right"].command("close"), "the cup sealed on nothing")
        self.assertFalse(robot.grippers["right"].command("open"))
        with self.assertRaises(RobotError):
            robot.grippers["right"].command("position", 50.0)
        limb = robot.limbs["left"]
        limb.relax()
        start = self.tool()
        target = PoseStamped()
        target.header.frame_id = "base"
        target.pose.position.x, target.pose.position.y = start[0], start[1] + 0.1
        target.pose.position.z = start[2]
        t = self.tf.lookup_transform("base", "left_gripper", rospy.Time(0),
                                     rospy.Duration(10)).transform
        target.pose.orientation = t.rotation

        def pushed():
            self.teach.publish(target)
            return abs(self.tool()[1] - (start[1] + 0.1)) < 0.01
        self.assertTrue(wait_until(pushed, 20), "the zero-g arm did not follow the hand")
        limb.hold()
        rospy.sleep(0.3)
        here = self.tool()
        target.pose.position.y -= 0.1
        self.teach.publish(target)
        rospy.sleep(1.0)
        self.assertLess(np.linalg.norm(self.tool() - here), 0.003, "a held arm moved")

    def test_load_scene_ground_truth_and_bad_scenes(self):
        r = self.load(scene_yaml="objects:\n  - {name: c1, type: cube, at: posM}\n"
                                 "  - {name: c2, type: cube, on: c1}\n")
        self.assertTrue(r.success, r.message)
        self.assertEqual(sorted(o.name for o in r.objects), ["c1", "c2"])
        truth = {lm.name: lm for lm in self.truth().landmarks.landmarks}
        self.assertEqual(set(truth), {"c1", "c2"})
        x, y = CELL.positions["posM"]
        p = truth["c2"].pose.pose.position
        self.assertAlmostEqual(p.x, x, delta=0.003)
        self.assertAlmostEqual(p.y, y, delta=0.003)
        self.assertAlmostEqual(p.z, CELL.table.height + 0.075, delta=0.003)
        self.assertEqual(truth["c2"].type, "cube")
        self.assertAlmostEqual(truth["c2"].size.x, 0.066)
        self.assertEqual(truth["c2"].pose.header.frame_id, "base")
        topic = rospy.wait_for_message("/sim/ground_truth", LandmarkArray, timeout=10)
        self.assertEqual(sorted(lm.name for lm in topic.landmarks), ["c1", "c2"])
        bad = self.load(scene_yaml="objects:\n  - {name: c1, type: cube, at: posM}\n"
                                   "  - {name: r9, type: pyramid, at: posA}\n")
        self.assertFalse(bad.success)
        self.assertIn("r9", bad.message)
        self.assertIn(":3:", bad.message)
        self.assertEqual(len(self.truth().landmarks.landmarks), 2)       # the scene is unchanged
        self.assertFalse(self.load(path="/nonexistent/scene.yaml").success)
        callers = json.loads(rospy.ServiceProxy("/sim/callers", Trigger)().message)
        self.assertIn(rospy.get_name(), callers["load_scene"])


if __name__ == "__main__":
    rostest.rosrun("iropro", "sim_node", SimNodeTest)
