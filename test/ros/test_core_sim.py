#!/usr/bin/env python3
"""The teaching cycle of the thesis on the simulator, through the core's services only; the core
reaches the simulator only through the robot's own interfaces (at the end, the simulator's
record of who used its own services and topics must not name the core).

1. A base on posA. A scripted demonstration with the same calls the GUI makes: start_demo,
   relax the right arm, push the gripper with /sim/teach_target/right and save_pose at each
   keyframe, gripper close / open, stop_demo (perception sees the base on posC).
2. generate_action gives the thesis's `move` (chapter 3.3) without "obj is clear"; the user
   adds it and generalises obj to object, as the thesis does.
3. Appendix F's swap: bases on posA and posB, posC free; goal swapped. detect_initial_state,
   add_goal x2, solve with the planner: three moves.
4. /iropro_core/execute with check_perception; then the simulator's ground truth must have the
   two bases swapped.
5. Thesis task 4 (stack a cube on a base): no plan, and the hint names the type to generalise;
   after change_type the same action stacks (the place shown on a pad lands on the base).
6. From the world model: the cube back onto posC, cancelled mid-step: preempted, the arm
   stops.
"""
import math
import os
import tempfile
import time
import unittest

import actionlib
import rospy
import rostest
import tf2_ros
from core_helpers_ros import kill_core, simulator_users, start_core
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from iropro import pddl, workcell
from iropro.domain import Predicate
from iropro.msg import ExecutePlanAction, ExecutePlanGoal, PlanResult, WorldState
from iropro.rosmsg import action_from_msg, landmark_from_msg, pose_msg
from iropro.srv import (ActionCommand, GetLandmarks, LoadScene, ModelEdit, ProblemCommand,
                        SetRelaxed, Solve)

CELL = workcell.load()
ARM = "right"                    # the suction cup: a base is flat, so it seals
THESIS_MOVE = """(define (domain iRoPro) (:requirements :strips :typing)
  (:types element position object - element cube base roof - object)
  (:predicates (clear ?e - element) (on ?o - object ?e - element))
  (:action move :parameters (?o - object ?A - position ?B - position)
    :precondition (and (on ?o ?A) (clear ?o) (clear ?B))
    :effect (and (on ?o ?B) (clear ?A) (not (on ?o ?A)) (not (clear ?B)))))"""


def call(service, srv, **kw):
    rospy.wait_for_service(service, timeout=60)
    return rospy.ServiceProxy(service, srv)(**kw)


def core(service, srv, **kw):
    return call("/iropro_core/" + service, srv, **kw)


class CoreOnSimulatorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_core_sim")
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        cls.teach = rospy.Publisher(f"/sim/teach_target/{ARM}", PoseStamped, queue_size=1)
        cls.db = os.path.join(tempfile.mkdtemp(prefix="iropro-core-sim-"), "iropro.db")
        cls.proc = start_core(cls.db)

    @classmethod
    def tearDownClass(cls):
        kill_core(cls.proc)

    # ---- the "user" ---------------------------------------------------------------------------
    def tool(self):
        t = self.tf.lookup_transform("base", CELL.arms[ARM].tool_frame, rospy.Time(0),
                                     rospy.Duration(5.0)).transform
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def push_to(self, position, orientation, tolerance=0.004, timeout=60.0):
        """Push the relaxed arm's gripper to a pose and wait until it is there."""
        msg = PoseStamped(pose=pose_msg(position, orientation))
        msg.header.frame_id = "base"
        deadline = time.time() + timeout
        while time.time() < deadline:
            msg.header.stamp = rospy.Time.now()
            self.teach.publish(msg)
            pos, _ = self.tool()
            if math.dist(pos, position) < tolerance:
                rospy.sleep(0.3)
                return
            time.sleep(0.2)
        self.fail(f"the {ARM} gripper did not reach {position} (it is at {self.tool()[0]})")

    def ok(self, res):
        self.assertTrue(res.success, res.message)
        return res

    # ---- the test -----------------------------------------------------------------------------
    def test_teach_edit_solve_execute_the_swap(self):
        self.ok(call("/sim/load_scene", LoadScene,
                     scene_yaml="objects:\n  - {name: b1, type: base, at: posA}\n"))
        home, down = self.tool()
        # 1. the demonstration
        self.ok(core("add_action", ActionCommand, action="move", arm=ARM))
        start = self.ok(core("start_demo", ActionCommand, action="move", arm=ARM))
        lms = {m.name: landmark_from_msg(m) for m in start.state.landmarks}
        objs = [n for n, lm in lms.items() if lm.kind == "object"]
        self.assertEqual(len(objs), 1, start.message + " ".join(start.notes))
        obj = lms[objs[0]]
        self.assertEqual(obj.type, "base", start.notes)
        top = obj.position[2] + obj.size[2] / 2.0
        height = obj.size[2]
        pad = lms["posC"]
        pad_top = pad.position[2] + pad.size[2] / 2.0
        self.ok(call("/iropro_core/relax_arm", SetRelaxed, arm=ARM, relaxed=True))
        ox, oy = obj.position[:2]
        cx, cy = pad.position[:2]
        self.push_to((ox, oy, top + 0.10), down)
        self.ok(core("save_pose", ActionCommand, arm=ARM))
        # the cup seals only within a few millimetres: press it 2 mm onto the top
        self.push_to((ox, oy, top - 0.002), down, tolerance=0.0015)
        self.ok(core("save_pose", ActionCommand, arm=ARM))
        grip = self.ok(core("gripper", ActionCommand, arm=ARM, gripper_command="close"))
        self.assertEqual(grip.warnings, [], "the suction cup did not take the base")
        for xyz in ((ox, oy, top + 0.15), (cx, cy, pad_top + height + 0.10),
                    (cx, cy, pad_top + height + 0.006)):
            self.push_to(xyz, down)
            self.ok(core("save_pose", ActionCommand, arm=ARM))
        r = self.ok(core("gripper", ActionCommand, arm=ARM, gripper_command="open"))
        rospy.sleep(1.0)
        self.push_to((cx, cy, pad_top + height + 0.12), down)
        self.ok(core("save_pose", ActionCommand, arm=ARM))
        self.push_to(home, down, tolerance=0.01)        # out of the camera's way
        stop = self.ok(core("stop_demo", ActionCommand))
        self.assertEqual(stop.keyframes, 8)
        # 2. the inferred model is the thesis's move, less "obj is clear"
        gen = self.ok(core("generate_action", ActionCommand, action="move"))
        move = action_from_msg(gen.action)
        thesis = pddl.read_domain(THESIS_MOVE)[0].action("move")
        ren = {"?o": "?obj", "?A": "?from", "?B": "?to"}
        self.assertEqual(set(move.effects), {e.substitute(ren) for e in thesis.effects},
                         gen.description)
        self.assertEqual({p.substitute(ren) for p in thesis.preconditions} - set(
            move.preconditions), {Predicate("clear", ("?obj",))})
        self.assertEqual([(p.name, p.type) for p in move.parameters],
                         [("?obj", "base"), ("?from", "position"), ("?to", "position")])
        self.ok(core("add_condition", ModelEdit, target="move", section="precondition",
                     text="obj is clear"))
        r = self.ok(core("change_type", ModelEdit, target="move", name="obj", type="object"))
        move = action_from_msg(r.action)
        self.assertEqual(set(move.preconditions),
                         {p.substitute(ren) for p in thesis.preconditions})
        # 3. appendix F's swap
        self.ok(call("/sim/load_scene", LoadScene, scene_yaml=(
            "objects:\n  - {name: b1, type: base, at: posA}\n"
            "  - {name: b2, type: base, at: posB}\n")))
        truth0 = {m.name: landmark_from_msg(m) for m in
                  call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks
                  if m.kind == "object"}
        self.ok(core("add_problem", ProblemCommand, problem="swap"))
        det = self.ok(core("detect_initial_state", ProblemCommand, problem="swap"))
        on = {f.args[1]: f.args[0] for f in det.problem.init if f.name == "on"}
        self.assertIn("posA", on, det.description)
        self.assertIn("posB", on, det.description)
        self.ok(core("add_goal", ModelEdit, target="swap", text=f"{on['posA']} is on posB"))
        self.ok(core("add_goal", ModelEdit, target="swap", text=f"{on['posB']} is on posA"))
        sol = core("solve", Solve, problem="swap", time_limit=30.0)
        self.assertEqual(sol.result.outcome, PlanResult.OUTCOME_PLAN_FOUND, sol.result.message)
        self.assertEqual(len(sol.result.steps), 3, sol.description)
        for s in sol.result.steps:
            self.assertRegex(s.text, r"^move obj\d+ from pos[ABCM] to pos[ABCM]$")
        # 4. execution, checked by perception after every step
        client = actionlib.SimpleActionClient("/iropro_core/execute", ExecutePlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)))
        feedback = []
        client.send_goal(ExecutePlanGoal(problem="swap", check_perception=True),
                         feedback_cb=feedback.append)
        self.assertTrue(client.wait_for_result(rospy.Duration(900)), "execution timed out")
        res = client.get_result()
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.steps_done, 3)
        self.assertGreaterEqual(len(feedback), 3 * 8)
        self.assertIn("step 3/3", feedback[-1].text)
        truth = {m.name: landmark_from_msg(m) for m in
                 call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks
                 if m.kind == "object"}
        threshold = CELL.perception["on_position_threshold"]
        for name, was, now in (("b1", "posA", "posB"), ("b2", "posB", "posA")):
            x, y = CELL.positions[now]
            p = truth[name].position
            self.assertLess(math.hypot(p[0] - x, p[1] - y), threshold,
                            f"{name} (on {was} at the start) is at {p}, not on {now}; "
                            f"it started at {truth0[name].position}")
            self.assertLess(abs(p[2] - truth0[name].position[2]), 0.01, f"{name} is not "
                                                                        f"standing on the pad")
        world = rospy.wait_for_message("/iropro_core/world_state", WorldState, timeout=10)
        facts = {(f.name, tuple(f.args)) for f in world.facts}
        self.assertIn(("on", (on["posA"], "posB")), facts)
        self.assertIn(("on", (on["posB"], "posA")), facts)
        # 5. thesis task 4: stack a cube on a base. With ?to a position there is no plan, and
        #    the hint says which type to generalise; after that the place demonstrated on a
        #    pad lands on the base's top
        self.ok(call("/sim/load_scene", LoadScene, scene_yaml=(
            "objects:\n  - {name: c1, type: cube, at: posA}\n"
            "  - {name: b3, type: base, at: posB}\n")))
        self.ok(core("add_problem", ProblemCommand, problem="stack"))
        det = self.ok(core("detect_initial_state", ProblemCommand, problem="stack"))
        types = {o.name: o.type for o in det.problem.objects}
        cube = [n for n, t in types.items() if t == "cube"][0]
        base = [n for n, t in types.items() if t == "base"][0]
        self.ok(core("add_goal", ModelEdit, target="stack", text=f"{cube} is on {base}"))
        sol = core("solve", Solve, problem="stack")
        self.assertEqual(sol.result.outcome, PlanResult.OUTCOME_NO_PLAN, sol.result.message)
        self.assertIn("generalise to's type from position to element in move",
                      " ".join(sol.result.hints))
        self.ok(core("change_type", ModelEdit, target="move", name="to", type="element"))
        sol = core("solve", Solve, problem="stack")
        self.assertEqual(sol.result.outcome, PlanResult.OUTCOME_PLAN_FOUND, sol.result.message)
        self.assertEqual([s.text for s in sol.result.steps], [f"move {cube} from posA to {base}"])
        client.send_goal(ExecutePlanGoal(problem="stack", check_perception=True))
        self.assertTrue(client.wait_for_result(rospy.Duration(600)))
        res = client.get_result()
        self.assertTrue(res.success, res.message)
        truth = {m.name: landmark_from_msg(m) for m in
                 call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks}
        c, b = truth["c1"], truth["b3"]
        self.assertLess(math.hypot(c.position[0] - b.position[0], c.position[1] - b.position[1]),
                        0.02, f"the cube is at {c.position}, the base at {b.position}")
        self.assertAlmostEqual(c.position[2] - c.size[2] / 2.0, b.position[2] + b.size[2] / 2.0,
                               delta=0.01)
        # 6. from the world model (where the last execution left things), take the cube off
        #    again, and cancel during the step: the arm stops
        self.ok(core("change_type", ModelEdit, target="move", name="from", type="element"))
        self.ok(core("add_problem", ProblemCommand, problem="back"))
        det = self.ok(core("detect_initial_state", ProblemCommand, problem="back",
                           use_model=True))
        self.assertIn(Predicate("on", (cube, base)),
                      {Predicate(f.name, tuple(f.args)) for f in det.problem.init})
        self.ok(core("add_goal", ModelEdit, target="back", text=f"{cube} is on posC"))
        sol = core("solve", Solve, problem="back")
        self.assertEqual(sol.result.outcome, PlanResult.OUTCOME_PLAN_FOUND, sol.result.message)
        feedback = []
        client.send_goal(ExecutePlanGoal(problem="back", check_perception=True),
                         feedback_cb=feedback.append)
        deadline = time.time() + 120
        while len(feedback) < 2 and time.time() < deadline:
            time.sleep(0.05)
        self.assertGreaterEqual(len(feedback), 2, "no progress before the cancel")
        client.cancel_goal()
        self.assertTrue(client.wait_for_result(rospy.Duration(60)))
        self.assertEqual(client.get_state(), actionlib.GoalStatus.PREEMPTED)
        res = client.get_result()
        self.assertFalse(res.success)
        self.assertIn("cancelled during step 1/1", res.message)
        rospy.sleep(1.0)
        js = rospy.wait_for_message("/robot/joint_states", JointState, timeout=10)
        speeds = [abs(v) for n, v in zip(js.name, js.velocity) if n.startswith(ARM + "_")]
        self.assertLess(max(speeds), 0.05, f"the {ARM} arm is still moving: {speeds}")
        # 7. the core used nothing of the simulator but the robot's interface
        users = simulator_users()
        self.assertIn(rospy.get_name(), users, "the record of the simulator's users is empty")
        self.assertNotIn("/iropro_core", users, f"the core used the simulator's own "
                                                f"interface: {users.get('/iropro_core')}")


if __name__ == "__main__":
    rostest.rosrun("iropro", "core_sim", CoreOnSimulatorTest)
