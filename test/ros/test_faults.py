#!/usr/bin/env python3
"""Node faults on the whole stack (issue 18), as faults.test launches it (every node with
respawn). After teaching the thesis's first study task (scenario move-base, through the
scenario runner as `make demo` does), each test poses a problem (the base to the other pad),
starts its plan's execution, SIGKILLs one node while the arm moves, and checks:

- the execution ends, with a message that names what went away when the step needed it (no
  wait without a deadline: every wait here has one, and so do the core's and the GUI's);
- the robot holds still;
- roslaunch brings the node back, and the core's session and database are intact;
- the user can re-detect, re-plan and finish (the next test's problem is posed on the scene the
  last one left, so every test also proves the previous fault left the stack usable).

Planner and GUI: execution does not use them, so it must finish; afterwards they answer again.
Perception: the check after the step needs it; if it is back (respawned) by then the step
succeeds, otherwise the execution stops saying perception is not running. Simulator: the arm's
trajectory server goes away mid-motion; the execution stops naming it. Core: the GUI's client
(what the user waits on) reports that the core went away. Last, the core dies during a
demonstration: after the respawn the same demonstration continues and stops normally. Then
each other node dies during a demonstration: planner and GUI are not needed by it (it goes
on); perception is needed for the scene after it (stopping is refused saying so until it is
back, the demonstration kept); the simulator is the arm (a pose is refused while its driver is
dead, instead of saving its last transforms; after the respawn the demonstration goes on).
"""
import math
import os
import signal
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from iropro import PACKAGE_ROOT, liveness, workcell
from iropro.gui.ros_client import RosCoreClient
from iropro.liveness import NodeWatch
from iropro.rosmsg import pose_msg
from iropro.msg import ExecutePlanAction, ExecutePlanActionFeedback, ExecutePlanGoal
from iropro.scenario.format import load_catalog
from iropro.scenario.ros_stack import RosStack
from iropro.scenario.runner import ScenarioRunner

CELL = workcell.load()
TAUGHT = "move-base"
ACTION = "move-vacuum"
SCENE = "objects:\n  - {name: b1, type: base, at: posB}\n"
DEADLINE = 120.0            # s (wall) for any one wait: an execution step on a loaded machine


def wait_until(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"{what}: not within {timeout:.0f} s")


class Joints:
    """The robot's joint velocities as its joint_states report them."""

    def __init__(self):
        self.msg = None
        self.at = 0.0
        rospy.Subscriber("/robot/joint_states", JointState, self._cb, queue_size=1)

    def _cb(self, msg):
        self.msg, self.at = msg, time.monotonic()

    def still(self, speed=0.02):
        fresh = self.msg is not None and time.monotonic() - self.at < 1.0
        return fresh and max(abs(v) for v in (self.msg.velocity or [0.0])) < speed


class FaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_faults")
        for name in ("/iropro_core/list_actions", "/sim/load_scene", "/planner/plan",
                     "/tabletop_segmentation/segment"):
            rospy.wait_for_service(name, timeout=180.0)
        cls.stack = RosStack(CELL)
        cls.stack.wait_ready(120.0)
        cls.joints = Joints()
        catalog = load_catalog(CELL, [os.path.join(PACKAGE_ROOT, "scenarios",
                                                   "72-1-move-base.yaml")])
        runner = ScenarioRunner(cls.stack, catalog, CELL, "", rospy.loginfo,
                                step_pictures=False)
        cls.taught = runner.run([TAUGHT])
        cls.problems = []
        cls.home = cls.stack.tool_pose("right")      # where the taught motion ends
        cls.target = rospy.Publisher("/iropro_core/gripper_target/right", PoseStamped,
                                     queue_size=1, latch=True)

    # ---- helpers ------------------------------------------------------------------------------
    def core(self, service, **request):
        res = self.stack.core(service, timeout=DEADLINE, **request)
        self.assertTrue(res.success, f"{service}: {res.message}")
        return res

    def pose(self, name):
        """A problem on the scene as it is: the base to the pad it is not on; solved."""
        self.core("add_problem", problem=name)
        det = self.core("detect_initial_state", problem=name)
        on = {f.args[0]: f.args[1] for f in det.problem.init if f.name == "on"}
        bases = [o.name for o in det.problem.objects if o.type == "base"]
        self.assertEqual(len(bases), 1, f"one base on the table, got {det.problem.objects}")
        dest = "posM" if on.get(bases[0]) == "posB" else "posB"
        self.core("add_goal", target=name, text=f"{bases[0]} is on {dest}")
        sol = self.core("solve", problem=name)
        self.assertEqual(sol.result.outcome, "plan found", sol.message)
        self.problems.append(name)
        return bases[0], dest

    def start(self, problem, on_failure=""):
        client = actionlib.SimpleActionClient("/iropro_core/execute", ExecutePlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)), "no execute action")
        feedback = []
        client.send_goal(ExecutePlanGoal(problem=problem, check_perception=True,
                                         on_failure=on_failure),
                         feedback_cb=feedback.append)
        wait_until(lambda: any(f.keyframe >= 2 for f in feedback), DEADLINE,
                   "the arm moving towards keyframe 2")
        return client

    def result(self, client):
        wait_until(lambda: client.wait_for_result(rospy.Duration(0.05)), DEADLINE,
                   "the execution's result")
        return client.get_result()

    def kill(self, node):
        watch = NodeWatch(node)
        self.assertTrue(watch.known, f"{node} is not running")
        os.kill(watch.pid, signal.SIGKILL)
        return watch

    def respawned(self, node, watch):
        wait_until(lambda: watch.gone() and NodeWatch(node).known, DEADLINE,
                   f"{node} respawned")

    def drag_home(self):
        """The user drags the gripper marker (drag:=robot: the core moves the arm) back to
        where the taught motion ends, out of the camera's way."""
        msg = PoseStamped(pose=pose_msg(*self.home))
        msg.header.frame_id = "base"
        wait_until(lambda: self.target.get_num_connections() > 0, DEADLINE,
                   "the core listening to gripper targets")
        self.target.publish(msg)

        def there():
            (p, _), (h, _) = self.stack.tool_pose("right"), self.home
            return math.dist(p, h) < 0.02 and self.joints.still()
        wait_until(there, DEADLINE, "the gripper back at its home pose")

    def finish(self, name):
        """Re-detect, re-plan and execute to the end."""
        obj, dest = self.pose(name)
        r = self.result(self.start(name))
        self.assertTrue(r.success, r.message)
        truth = {lm.name: lm for lm in self.stack.ground_truth()}
        self.assertTrue(truth, "the simulator's ground truth is empty")
        return obj, dest

    # ---- faults -------------------------------------------------------------------------------
    def test_0_taught(self):
        (s,) = self.taught
        self.assertTrue(all(t.ok for t in s.tasks), [t.reason for t in s.tasks])

    def test_1_planner_killed_mid_execution(self):
        self.pose("fault-planner")
        client = self.start("fault-planner")
        watch = self.kill("/planner")
        r = self.result(client)
        self.assertTrue(r.success, f"execution does not need the planner: {r.message}")
        self.assertTrue(self.joints.still() or wait_until(self.joints.still, 30, "arm still"))
        self.respawned("/planner", watch)
        self.pose("after-planner")              # solves with the respawned planner

    def test_2_gui_killed_mid_execution(self):
        self.pose("fault-gui")
        client = self.start("fault-gui")
        watch = self.kill("/gui")
        r = self.result(client)
        self.assertTrue(r.success, f"execution does not need the GUI: {r.message}")
        self.respawned("/gui", watch)
        wait_until(lambda: any(t == "/iropro_gui/update" for t, _ in
                               rospy.get_published_topics()), DEADLINE, "the GUI's markers")

    def test_3_perception_killed_mid_execution(self):
        self.pose("fault-perception")
        client = self.start("fault-perception")
        watch = self.kill("/tabletop_segmentation")
        r = self.result(client)
        if not r.success:
            self.assertIn("perception", r.message)
            self.assertIn("scene cannot be checked", r.message)
        wait_until(self.joints.still, 30, "the arm still")
        self.respawned("/tabletop_segmentation", watch)
        self.finish("after-perception")

    def test_4_simulator_killed_mid_execution(self):
        # on_failure "stop": the execution ends at the failure (under the default "replan" the
        # core goes on by itself once the simulator is back: test_4b)
        self.pose("fault-sim")
        client = self.start("fault-sim", on_failure="stop")
        watch = self.kill("/sim")
        r = self.result(client)
        self.assertFalse(r.success, r.message)
        self.assertIn("went away", r.message)
        self.assertIn("/sim", r.message)
        self.assertEqual(list(r.recoveries), [])
        self.respawned("/sim", watch)
        self.stack.wait_ready(DEADLINE)
        wait_until(self.joints.still, 60, "the respawned robot still")
        self.stack.load_scene(SCENE)             # the respawned simulator has its own scene
        self.finish("after-sim")

    def test_4b_simulator_killed_mid_execution_replan(self):
        # on_failure "replan" (the default): after a restart of the robot the core does not
        # plan again and move by itself (what the grippers hold and what the arm did of its
        # last command are not known): it stops, saying so; the user re-detects and re-plans
        self.pose("fault-sim-replan")
        client = self.start("fault-sim-replan")
        watch = self.kill("/sim")
        r = self.result(client)
        self.assertFalse(r.success, r.message)
        self.assertIn("went away", r.message)
        self.assertEqual(len(r.recoveries), 1, r.recoveries)
        self.assertIn("not recovered by itself: the robot's driver (/sim) restarted",
                      r.recoveries[0])
        self.assertEqual(r.replans, 0)
        self.respawned("/sim", watch)
        self.stack.wait_ready(DEADLINE)
        wait_until(self.joints.still, 60, "the respawned robot still")
        self.stack.load_scene(SCENE)
        self.finish("after-sim-replan")

    def test_5_core_killed_mid_execution(self):
        self.pose("fault-core")
        before = self.core("list_actions").names
        feedback = []
        sub = rospy.Subscriber("/iropro_core/execute/feedback", ExecutePlanActionFeedback,
                               lambda m: feedback.append(m.feedback.keyframe))
        gui = RosCoreClient("/iropro_core")
        ended = threading.Event()
        said = []

        def done(success, message):
            said.append((success, message))
            ended.set()
        sent = gui.execute("fault-core", True, done)
        self.assertTrue(sent.success, sent.message)
        # killed on the way to the first keyframe, before anything is held
        wait_until(lambda: feedback and feedback[-1] == 0 and not self.joints.still(0.05),
                   DEADLINE,
                   "the arm moving to keyframe 1")
        watch = self.kill("/iropro_core")
        self.assertTrue(ended.wait(60), "the GUI's client still waits for a dead core")
        success, message = said[0]
        self.assertFalse(success)
        self.assertIn("went away", message)
        wait_until(self.joints.still, 60, "the arm still after the core died")
        self.respawned("/iropro_core", watch)
        rospy.wait_for_service("/iropro_core/list_problems", timeout=DEADLINE)
        self.assertEqual(self.core("list_actions").names, before)
        names = self.core("list_problems").names
        for p in self.problems:
            self.assertIn(p, names)
        self.assertEqual(self.core("open_problem", problem="fault-core").plan.outcome,
                         "plan found")
        sub.unregister()
        # the arm stopped where the dead core's last motion (towards the base) ended, nothing
        # held, over the base: the user drags it out of the camera's view, then re-detects,
        # re-plans and finishes
        self.drag_home()
        self.finish("after-core")

    def test_6_core_killed_during_a_demonstration(self):
        self.core("add_action", action="demo-fault", arm="right")
        self.core("start_demo", action="demo-fault")
        self.core("save_pose", arm="right")
        self.core("save_pose", arm="right")
        watch = self.kill("/iropro_core")
        self.respawned("/iropro_core", watch)
        rospy.wait_for_service("/iropro_core/save_pose", timeout=DEADLINE)
        third = self.core("save_pose", arm="right")
        self.assertIn("pose 3 saved", third.message)
        stop = self.core("stop_demo")
        self.assertIn("3 keyframes", stop.message)

    # ---- the other nodes during a demonstration -------------------------------------------------
    def demonstrate(self, action, poses):
        self.core("add_action", action=action, arm="right")
        self.core("start_demo", action=action)
        for _ in range(poses):
            self.core("save_pose", arm="right")

    def dead(self, watch):
        """Until the killed process no longer answers at its address (SIGKILL is asynchronous);
        its respawn takes seconds longer (a new interpreter, imports, registration)."""
        wait_until(lambda: not liveness.answers(watch.uri, 1.0), 30, f"{watch.node} dead")

    def test_7_planner_killed_during_a_demonstration(self):
        self.demonstrate("demo-planner", 1)
        watch = self.kill("/planner")
        self.dead(watch)
        self.core("save_pose", arm="right")       # a demonstration does not use the planner
        self.assertIn("2 keyframes", self.core("stop_demo").message)
        self.respawned("/planner", watch)
        self.pose("after-planner-demo")            # solves with the respawned planner

    def test_8_gui_killed_during_a_demonstration(self):
        self.demonstrate("demo-gui", 1)
        watch = self.kill("/gui")
        self.dead(watch)
        self.respawned("/gui", watch)
        wait_until(lambda: any(t == "/iropro_gui/update" for t, _ in
                               rospy.get_published_topics()), DEADLINE, "the GUI's markers")
        # the GUI keeps no state of its own: the demonstration goes on in the core
        self.assertIn("pose 2 saved", self.core("save_pose", arm="right").message)
        self.assertIn("2 keyframes", self.core("stop_demo").message)

    def test_9a_perception_killed_during_a_demonstration(self):
        self.demonstrate("demo-perception", 2)
        watch = self.kill("/tabletop_segmentation")
        self.dead(watch)
        stop = self.stack.core("stop_demo", timeout=DEADLINE)   # the scene after needs it
        if not stop.success:
            # refused, saying why; the demonstration is kept for when perception is back
            self.assertIn("perception", stop.message)
            self.respawned("/tabletop_segmentation", watch)

            def stopped():                       # once it is back and has its first cloud
                r = self.stack.core("stop_demo", timeout=DEADLINE)
                self.assertTrue(r.success or "perception" in r.message, r.message)
                return r if r.success else None
            stop = wait_until(stopped, DEADLINE, "stop_demo with perception back")
        self.assertIn("2 keyframes", stop.message)
        self.respawned("/tabletop_segmentation", watch)

    def test_9b_simulator_killed_during_a_demonstration(self):
        self.demonstrate("demo-sim", 1)
        watch = self.kill("/sim")
        self.dead(watch)
        refused = self.stack.core("save_pose", timeout=DEADLINE, arm="right")
        self.assertFalse(refused.success, "a pose saved from a dead simulator's last transforms: "
                                          + refused.message)
        self.assertIn("the robot's driver (/sim) is not running", refused.message)
        self.respawned("/sim", watch)
        wait_until(self.joints.still, 60, "the respawned robot reporting, still")
        self.stack.load_scene(SCENE)             # the respawned simulator has its own scene
        self.assertIn("pose 2 saved", self.core("save_pose", arm="right").message)
        self.assertIn("2 keyframes", self.core("stop_demo").message)


if __name__ == "__main__":
    rostest.rosrun("iropro", "faults", FaultsTest)
