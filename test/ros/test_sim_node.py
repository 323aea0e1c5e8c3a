#!/usr/bin/env python3
"""sim.launch over ROS: joint states, TF, camera, trajectory action, grippers, teaching, scenes."""
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectoryPoint

from iropro import workcell
from iropro.kinematics import ArmKinematics, rotation_matrix
from iropro.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryGoal,
                        FollowJointTrajectoryResult, GripperState, LandmarkArray)
from iropro.srv import GetLandmarks, LoadScene, SetGripper, SetRelaxed

CELL = workcell.load()
LEFT = [f"left_{s}" for s in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]


def matrix(t):
    q = (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
    T = np.eye(4)
    T[:3, :3] = rotation_matrix(q)
    T[:3, 3] = (t.translation.x, t.translation.y, t.translation.z)
    return T


class SimNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_sim_node")
        for s in ("/sim/gripper", "/sim/set_relaxed", "/sim/load_scene", "/sim/reset",
                  "/sim/get_ground_truth"):
            rospy.wait_for_service(s, timeout=60)
        cls.gripper = rospy.ServiceProxy("/sim/gripper", SetGripper)
        cls.relax = rospy.ServiceProxy("/sim/set_relaxed", SetRelaxed)
        cls.load = rospy.ServiceProxy("/sim/load_scene", LoadScene)
        cls.reset = rospy.ServiceProxy("/sim/reset", Trigger)
        cls.truth = rospy.ServiceProxy("/sim/get_ground_truth", GetLandmarks)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.left = actionlib.SimpleActionClient("/robot/limb/left/follow_joint_trajectory",
                                                FollowJointTrajectoryAction)
        assert cls.left.wait_for_server(rospy.Duration(60))
        cls.kin = ArmKinematics("left")

    def setUp(self):
        self.assertTrue(self.reset().success)

    def joints(self, names=LEFT):
        msg = rospy.wait_for_message("/robot/joint_states", JointState, timeout=10)
        return np.array([msg.position[msg.name.index(n)] for n in names])

    def tool(self, frame="left_gripper"):
        t = self.tf.lookup_transform("base", frame, rospy.Time(0), rospy.Duration(10)).transform
        return np.array([t.translation.x, t.translation.y, t.translation.z])

    def wait_until(self, cond, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if cond():
                return True
            time.sleep(0.1)
        return False

    # ------------------------------------------------------------------------------------------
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
        self.assertLess(np.linalg.norm(self.tool("right_gripper") - CELL.arms["right"].start_position), 0.005)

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

    def test_gripper_service(self):
        r = self.gripper(arm="left", command="position", position=40.0)
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.state.kind, GripperState.KIND_CLAW)
        self.assertAlmostEqual(r.state.position, 40.0, delta=2.0)
        r = self.gripper(arm="left", command="position", position=140.0)
        self.assertFalse(r.success)
        self.assertIn("0 (closed) .. 100", r.message)
        self.assertFalse(self.gripper(arm="left", command="squeeze").success)
        self.assertFalse(self.gripper(arm="middle", command="open").success)
        r = self.gripper(arm="right", command="close")
        self.assertTrue(r.success)
        self.assertEqual((r.state.kind, r.state.position, r.state.holding), ("suction", 100.0, False))
        state = rospy.wait_for_message("/robot/end_effector/right/state", GripperState, timeout=10)
        self.assertEqual(state.position, 100.0)
        self.assertTrue(self.gripper(arm="right", command="open").success)

    def test_relaxed_arm_follows_the_teach_target_and_a_held_one_does_not(self):
        pub = rospy.Publisher("/sim/teach_target/left", PoseStamped, queue_size=1)
        self.assertTrue(self.wait_until(lambda: pub.get_num_connections() > 0, 10))
        t = self.tf.lookup_transform("base", "left_gripper", rospy.Time(0), rospy.Duration(10)).transform
        target = PoseStamped()
        target.header.frame_id = "base"
        target.pose.position.x = t.translation.x + 0.05
        target.pose.position.y = t.translation.y - 0.15
        target.pose.position.z = t.translation.z - 0.10
        target.pose.orientation = t.rotation
        start = self.tool()
        pub.publish(target)                            # not relaxed: ignored
        rospy.sleep(1.0)
        self.assertLess(np.linalg.norm(self.tool() - start), 0.003)
        self.assertTrue(self.relax(arm="left", relaxed=True).success)
        for frame, x in (("camera_link", target.pose.position.x), ("base", float("nan"))):
            bad = PoseStamped()
            bad.header.frame_id = frame
            bad.pose.position.x, bad.pose.position.y = x, target.pose.position.y
            bad.pose.position.z, bad.pose.orientation = target.pose.position.z, t.rotation
            pub.publish(bad)                           # wrong frame / not finite: ignored
            rospy.sleep(0.7)
            self.assertLess(np.linalg.norm(self.tool() - start), 0.003, frame)
        goal = np.array([target.pose.position.x, target.pose.position.y, target.pose.position.z])
        pub.publish(target)
        self.assertTrue(self.wait_until(lambda: np.linalg.norm(self.tool() - goal) < 0.01, 20),
                        f"tool at {self.tool()}, target {goal}")
        self.assertTrue(self.relax(arm="left", relaxed=False).success)
        self.assertFalse(self.relax(arm="middle", relaxed=True).success)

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


if __name__ == "__main__":
    rostest.rosrun("iropro", "sim_node", SimNodeTest)
