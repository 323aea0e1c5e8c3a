#!/usr/bin/env python3
"""Learning from recordings on the simulator, through the core's services.

1. A real recording (Participant16, move-vacuum-base: a base from posB to posM) is learned
   (/iropro_core/learn_demo: the table as the recording found it, the robot re-enacts it, the
   scene before and after gives the conditions). Then a problem it was not recorded on: two
   bases, on posA and posB, to go to posB and posM; the planner orders two moves of the
   learned action (the one on posB first), execution runs them, and the simulator's ground
   truth must have both bases there.
2. A demonstration made in the simulator (the relaxed arm pushed through its teach target, as
   the GUI's drag does) is saved as a recording (CSV in the study's format) and a rosbag when
   it stops; that CSV is learned back, and the action it gives moves a base on the simulator.
3. Bad recordings through the service: refused with the reason and kind, nothing added.
"""
import math
import os
import tempfile
import time
import unittest

import rosbag
import rospy
import rostest
import tf2_ros
from core_helpers_ros import kill_core, start_core
from geometry_msgs.msg import PoseStamped

from iropro import package_path, recording, workcell
from iropro.core import keyframe_extraction as kx
from iropro.domain import Predicate
from iropro.kinematics import ArmKinematics
from iropro.rosmsg import action_from_msg, landmark_from_msg, pose_msg
from iropro.scenario.learning import Learner
from iropro.scenario.ros_stack import RosStack

CELL = workcell.load()
DEMOS = package_path("test", "data", "demos")
BASE = os.path.join(DEMOS, "Participant16-interop-traj-move-vacuum-base-5c1112bb6fbe3c2c600d5d9d"
                           "-20181212-141927.csv")
ROOF = os.path.join(DEMOS, "Participant16-interop-traj-move-electric-roof-5c1112bb6fbe3c2c600d5d9d"
                           "-20181212-145105.csv")
NEAR = CELL.perception["on_position_threshold"]
P = Predicate


def dist_to(position, name):
    x, y = CELL.positions[name]
    return math.hypot(position[0] - x, position[1] - y)


class LearnDemoOnSimulatorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_learn_demo")
        cls.tmp = tempfile.mkdtemp(prefix="iropro-learn-demo-")
        cls.recordings = os.path.join(cls.tmp, "recordings")
        cls.proc = start_core(os.path.join(cls.tmp, "iropro.db"), recordings_dir=cls.recordings,
                              recordings_dirs=DEMOS)
        try:
            cls.stack = RosStack(CELL)
            cls.stack.wait_ready(120.0)
            cls.learner = Learner(cls.stack, CELL, lambda s: rospy.loginfo("test: %s", s))
            cls.kin = {a: ArmKinematics(a) for a in ("left", "right")}
            cls.extractor = kx.KeyframeExtractor(CELL, cls.kin)
            cls.tf = tf2_ros.Buffer()
            cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        except Exception:
            kill_core(cls.proc)
            raise

    @classmethod
    def tearDownClass(cls):
        kill_core(cls.proc)
        for k in cls.kin.values():
            k.close()

    def ok(self, res, what=""):
        self.assertTrue(res.success, f"{what}: {res.message}")
        return res

    def core(self, service, **kw):
        return self.stack.core(service, timeout=600.0, **kw)

    def learn(self, path, name=""):
        ext = self.extractor.extract(recording.read_csv(path))
        self.learner.set_recorded_scene(ext)
        return ext, self.ok(self.learner.learn(path, name), f"learn {os.path.basename(path)}")

    def truth(self):
        return {lm.name: lm for lm in self.stack.ground_truth()}

    # ---- 1 ----------------------------------------------------------------------------------
    def test_1_a_learned_action_solves_a_problem_it_was_not_recorded_on(self):
        ext, res = self.learn(BASE, "move-base")
        a = action_from_msg(res.action)
        self.assertEqual([(p.name, p.type) for p in a.parameters],
                         [("?obj", "base"), ("?from", "position"), ("?to", "position")])
        self.assertEqual(set(a.preconditions), {P("on", ("?obj", "?from")), P("clear", ("?to",))})
        self.assertTrue({P("on", ("?obj", "?to")), P("clear", ("?from",))} <= set(a.effects))
        self.assertTrue(any(line.startswith("keyframe 1: approach") for line in res.report))
        # the re-enactment moved the base onto posM (ground truth)
        (moved,) = self.truth().values()
        self.assertLess(dist_to(moved.position, "posM"), NEAR, moved.position)

        # two bases, on posA and posB; the goal: posA's on posB, posB's on posM
        self.learner.fresh_table("objects:\n  - {name: b1, type: base, at: posA}\n"
                                 "  - {name: b2, type: base, at: posB}\n")
        self.ok(self.core("add_problem", problem="shift"))
        det = self.ok(self.core("detect_initial_state", problem="shift"))
        on = {f.args[1]: f.args[0] for f in det.problem.init if f.name == "on"}
        self.assertIn("posA", on, det.description)
        self.assertIn("posB", on, det.description)
        self.ok(self.core("add_goal", target="shift", fact=P("on", (on["posA"], "posB"))))
        self.ok(self.core("add_goal", target="shift", fact=P("on", (on["posB"], "posM"))))
        sol = self.ok(self.core("solve", problem="shift"))
        steps = [(s.action, tuple(s.args)) for s in sol.result.steps]
        self.assertEqual(steps, [("move-base", (on["posB"], "posB", "posM")),
                                 ("move-base", (on["posA"], "posA", "posB"))], sol.description)
        state, result = self.stack.execute("shift", True, 900.0, lambda text: None)
        truth = self.truth()
        self.assertLess(dist_to(truth["b1"].position, "posB"), NEAR, truth["b1"].position)
        self.assertLess(dist_to(truth["b2"].position, "posM"), NEAR, truth["b2"].position)
        for b in ("b1", "b2"):
            self.assertAlmostEqual(truth[b].position[2], CELL.table.height + 0.02, delta=0.01)
        self.assertEqual(state, "succeeded", getattr(result, "message", ""))
        self.assertEqual(result.steps_done, 2, result.message)

    # ---- 2 ----------------------------------------------------------------------------------
    def tool(self, arm):
        t = self.tf.lookup_transform("base", CELL.arms[arm].tool_frame, rospy.Time(0),
                                     rospy.Duration(5.0)).transform
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def push_to(self, pub, arm, position, orientation, tolerance=0.004, timeout=60.0):
        msg = PoseStamped(pose=pose_msg(position, orientation))
        msg.header.frame_id = "base"
        deadline = time.time() + timeout
        while time.time() < deadline:
            msg.header.stamp = rospy.Time.now()
            pub.publish(msg)
            if math.dist(self.tool(arm)[0], position) < tolerance:
                rospy.sleep(0.5)          # the person holds still a moment
                return
            time.sleep(0.1)
        self.fail(f"the {arm} gripper did not reach {position} (it is at {self.tool(arm)[0]})")

    def test_2_a_simulator_demonstration_is_saved_as_a_recording_and_learned_back(self):
        arm = "right"
        pub = rospy.Publisher(f"/sim/teach_target/{arm}", PoseStamped, queue_size=1)
        self.learner.fresh_table("objects:\n  - {name: b1, type: base, at: posB}\n")
        home, down = self.tool(arm)
        self.ok(self.core("add_action", action="taught", arm=arm))
        start = self.ok(self.core("start_demo", action="taught", arm=arm))
        lms = {m.name: landmark_from_msg(m) for m in start.state.landmarks}
        obj = [lm for lm in lms.values() if lm.kind == "object"][0]
        top = obj.position[2] + obj.size[2] / 2.0
        pad = lms["posM"]
        pad_top = pad.position[2] + pad.size[2] / 2.0
        self.ok(self.stack.core("relax_arm", arm=arm, relaxed=True))
        ox, oy = obj.position[:2]
        mx, my = pad.position[:2]
        self.push_to(pub, arm, (ox, oy, top + 0.10), down)
        self.push_to(pub, arm, (ox, oy, top - 0.002), down, tolerance=0.0015)
        grip = self.ok(self.core("gripper", arm=arm, gripper_command="close"))
        self.assertEqual(grip.warnings, [], "the suction cup did not take the base")
        for xyz in ((ox, oy, top + 0.10), (mx, my, pad_top + 0.04 + 0.10),
                    (mx, my, pad_top + 0.04 + 0.006)):
            self.push_to(pub, arm, xyz, down)
        self.ok(self.core("gripper", arm=arm, gripper_command="open"))
        rospy.sleep(1.0)
        self.push_to(pub, arm, (mx, my, pad_top + 0.04 + 0.12), down)
        self.push_to(pub, arm, home, down, tolerance=0.01)
        stop = self.ok(self.core("stop_demo"))
        csvs = [f for f in stop.files if f.endswith(".csv")]
        bags = [f for f in stop.files if f.endswith(".bag")]
        self.assertEqual((len(csvs), len(bags)), (1, 1), stop.message)
        self.assertTrue(csvs[0].startswith(self.recordings), csvs[0])
        # the CSV is in the study's format; the bag holds the joint and gripper states
        with open(csvs[0]) as f:
            self.assertEqual(f.readline().strip(), ",".join(recording.COLUMNS))
        rec = recording.read_csv(csvs[0])
        self.assertGreater(rec.duration, 3.0)
        self.assertGreater(len(rec), 50 * rec.duration)      # the joint states at ~100 Hz
        events = recording.gripper_events(rec, arm, "suction")
        self.assertEqual([e.kind for e in events], ["grasp", "release"])
        with rosbag.Bag(bags[0]) as bag:
            topics = bag.get_type_and_topic_info().topics
            self.assertIn("/robot/joint_states", topics)
            self.assertIn(f"/robot/end_effector/{arm}_gripper/state", topics)
            self.assertGreaterEqual(topics["/robot/joint_states"].message_count, len(rec))
        # the core lists it among the recordings it can learn from
        listed = self.ok(self.core("list_recordings"))
        self.assertIn(csvs[0], listed.names)
        # learned back: the same conditions; it moves a base from posA to posB
        ext, res = self.learn(csvs[0], "taught-back")
        self.assertEqual(ext.arm, arm)
        back = action_from_msg(res.action)
        self.assertEqual(set(back.preconditions), {P("on", ("?obj", "?from")),
                                                   P("clear", ("?to",))})
        self.assertTrue({P("on", ("?obj", "?to")), P("clear", ("?from",))} <= set(back.effects))
        for other in self.ok(self.core("list_actions")).names:      # the planner must use it
            if other != "taught-back":
                self.ok(self.core("delete_action", action=other))
        v = self.learner.verify("taught-back", "base", "posA", "posB", problem="back")
        self.assertTrue(v.ok, v.message)
        self.assertLess(v.object_error_m, 0.02, v.message)

    # ---- 3 ----------------------------------------------------------------------------------
    def test_3_bad_recordings_are_refused_with_the_reason(self):
        before = self.ok(self.core("list_actions")).names
        rec = recording.read_csv(ROOF)
        cases = {}
        no_grasp = recording.Recording(rec.source, rec.times, rec.joints,
                                       {"left": rec.gripper["left"] * 0 + 96.0,
                                        "right": rec.gripper["right"]}, rec.lines)
        cases["no_grasp"] = recording.write_csv(os.path.join(self.tmp, "nograsp.csv"), no_grasp)
        cut = len(rec) // 2 + 200                 # cut while the claw holds the roof
        half = recording.Recording(rec.source, rec.times[:cut],
                                   {a: v[:cut] for a, v in rec.joints.items()},
                                   {a: v[:cut] for a, v in rec.gripper.items()})
        cases["truncated"] = recording.write_csv(os.path.join(self.tmp, "cut.csv"), half)
        right = rec.gripper["right"].copy()
        right[1000:1300] = 0.0                    # the right cup on for 3 s as well
        two = recording.Recording(rec.source, rec.times, rec.joints,
                                  {"left": rec.gripper["left"], "right": right}, rec.lines)
        cases["two_arms"] = recording.write_csv(os.path.join(self.tmp, "two.csv"), two)
        binary = os.path.join(self.tmp, "photo.csv")
        with open(binary, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n\x00\x00")
        cases["malformed"] = binary
        for kind, path in cases.items():
            r = self.stack.core("learn_demo", timeout=60.0, path=path)
            self.assertFalse(r.success, kind)
            self.assertEqual(r.refusal, kind, r.message)
            self.assertIn(os.path.basename(path), r.message)
        # a roof, but not where the recording grasps it (the file named as in ~recordings_dirs)
        self.learner.fresh_table("objects:\n  - {name: r1, type: roof, at: posC}\n")
        r = self.stack.core("learn_demo", timeout=60.0, path=os.path.basename(ROOF))
        self.assertEqual(r.path, ROOF)
        self.assertEqual(r.refusal, "scene", r.message)
        self.assertIn("put it there", r.message)
        self.assertEqual(self.ok(self.core("list_actions")).names, before)


if __name__ == "__main__":
    rostest.rosrun("iropro", "learn_demo", LearnDemoOnSimulatorTest)
