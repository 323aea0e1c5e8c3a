#!/usr/bin/env python3
"""Plans the robot can carry out, on the simulator (issue 13).

The thesis's two top actions, claw-top on the left arm and suction-top on the right, both for
any object, are given to the core as a demonstration records them (keyframes relative to ?obj,
?from and ?to along the teaching paths of scenarios 71-1 and 71-5, with the joints of each
keyframe) through its import service, so the test spends its time on plans, not teaching.
Then, with perception on the simulated camera and the planner as launched:

1. hand-over: a cube on posC for posA. The claw does not reach posA, the cup does not reach
   posC on the table: the plan has the claw put it where both reach and the cup take it on.
2. the three cubes on posA, posM, posC each one place on, posB free: four moves, both arms.
3. a person moves a cube while the plan runs: after the step the core sees it elsewhere,
   detects the scene, plans again from there and still reaches the goal.
4. the hand-over again without perception checks between the steps: the model alone knows
   where the cube stands after the claw set it down, and the cup picks it first time.
Every goal is judged on the simulator's ground truth.
"""
import math
import os
import tempfile
import threading
import unittest

import actionlib
import rospy
import rostest
from core_helpers_ros import kill_core, start_core

from iropro import workcell
from iropro.core import geometry, transfer
from iropro.domain import ActionModel, Domain, Keyframe, Parameter, Predicate
from iropro.kinematics import ArmKinematics
from iropro.msg import ExecutePlanAction, ExecutePlanGoal, PlanResult
from iropro.rosmsg import landmark_from_msg
from iropro.scenario.paths import GRASPS
from iropro.srv import (GetLandmarks, LoadScene, ModelEdit, MoveObject, ProblemCommand, Solve,
                        Transfer)

CELL = workcell.load()
P = Predicate
PAD_TOP = CELL.table.height + CELL.pad_size[2]
CUBE = CELL.object_types["cube"].size
# the teaching paths of scenarios/71-1 (claw-top) and 71-5 (suction-top), demonstrated on an
# object on posC (claw) and posA (cup), set down on posM
CLAW = ("left", "top-turned", "posC", [("?obj", 0.10), ("?obj", -0.035), "close",
                                       ("?from", 0.15), ("?to", 0.15), ("?to", 0.018), "open",
                                       ("?to", 0.12)])
CUP = ("right", "top", "posA", [("?obj", 0.10), ("?obj", -0.002), "close", ("?from", 0.15),
                                ("?to", 0.15), ("?to", 0.052), "open", ("?to", 0.15)])


def taught(name, arm, grasp, start, path, kin):
    pads = {lm.name: lm for lm in CELL.position_landmarks()}
    x, y = CELL.positions[start]
    frames = {"?obj": geometry.top_centre((x, y, PAD_TOP + CUBE[2] / 2), (0, 0, 0, 1), CUBE),
              "?from": geometry.landmark_frame(pads[start]),
              "?to": geometry.landmark_frame(pads["posM"])}
    q = GRASPS[grasp]
    kfs, seed = [], None
    for step in path:
        if step in ("close", "open"):
            kfs.append(Keyframe(arm, "gripper", gripper_command=step,
                                gripper_position=0.0 if step == "close" else 100.0))
            continue
        ref, dz = step
        target = geometry.absolute(frames[ref], ((0.0, 0.0, dz), q))
        seed = kin.ik(target[0], target[1], seed=seed)
        kfs.append(Keyframe(arm, "pose", ref, (0.0, 0.0, dz), q, tuple(seed)))
    pre = [P("on", ("?obj", "?from")), P("clear", ("?to",)), P("clear", ("?obj",)),
           P("stackable", ("?obj", "?to")), P("thin" if arm == "left" else "flat", ("?obj",))]
    eff = [P("on", ("?obj", "?to")), P("clear", ("?from",)), P("on", ("?obj", "?from"), True),
           P("clear", ("?to",), True)]
    return ActionModel(name, [Parameter("?obj", "object"), Parameter("?from", "element"),
                              Parameter("?to", "element")], pre, eff, arm, kfs)


def call(service, srv, **kw):
    rospy.wait_for_service(service, timeout=60)
    return rospy.ServiceProxy(service, srv)(**kw)


def core(service, srv, **kw):
    return call("/iropro_core/" + service, srv, **kw)


def truth():
    return {m.name: landmark_from_msg(m) for m in
            call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks if m.kind == "object"}


class TwoArmsOnTheSimulator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_core_two_arms")
        folder = tempfile.mkdtemp(prefix="iropro-two-arms-")
        cls.proc = start_core(os.path.join(folder, "iropro.db"))
        kin = {a: ArmKinematics(a) for a in ("left", "right")}
        actions = [taught("claw-top", *CLAW, kin["left"]),
                   taught("suction-top", *CUP, kin["right"])]
        dom = Domain("iropro", CELL.types, list(CELL.predicates.values()), actions)
        files = transfer.export_bundle(os.path.join(folder, "actions.json"), dom,
                                       transfer.Contents(actions))
        r = core("import", Transfer, paths=files, format="json", replace=True)
        assert r.success, r.message
        cls.client = actionlib.SimpleActionClient("/iropro_core/execute", ExecutePlanAction)
        assert cls.client.wait_for_server(rospy.Duration(60))

    @classmethod
    def tearDownClass(cls):
        kill_core(cls.proc)

    # ---- the person ---------------------------------------------------------------------------
    def ok(self, res):
        self.assertTrue(res.success, res.message)
        return res

    def pose(self, name, scene, goal):
        """Set the table, detect, state the goal (scene names -> the robot's), solve."""
        objects = "".join(f"  - {{name: {n}, type: cube, at: {at}}}\n" for n, at in scene)
        self.ok(call("/sim/load_scene", LoadScene, scene_yaml="objects:\n" + objects))
        self.ok(core("add_problem", ProblemCommand, problem=name))
        det = self.ok(core("detect_initial_state", ProblemCommand, problem=name))
        robot = {f.args[1]: f.args[0] for f in det.problem.init if f.name == "on"}
        names = {n: robot[at] for n, at in scene}
        self.assertEqual(len(names), len(scene), det.description)
        for n, at in goal:
            self.ok(core("add_goal", ModelEdit, target=name, text=f"{names[n]} is on {at}"))
        sol = core("solve", Solve, problem=name, time_limit=20.0)
        self.assertEqual(sol.result.outcome, PlanResult.OUTCOME_PLAN_FOUND, sol.description)
        self.assertTrue(sol.result.reach_checked, sol.result.warnings)
        return names, sol.result

    def run_plan(self, name, on_feedback=lambda f: None, check_perception=False):
        feedback = []

        def got(f):
            feedback.append(f)
            on_feedback(f)
        self.client.send_goal(ExecutePlanGoal(problem=name, check_perception=check_perception,
                                              skip_perception_check=not check_perception,
                                              on_failure="replan"), feedback_cb=got)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(600)), "execution timed out")
        res = self.client.get_result()
        self.assertTrue(res.success, f"{res.message}; recoveries: {list(res.recoveries)}")
        return res, feedback

    def assert_on(self, goal, tolerance=0.025):
        t = truth()
        for n, at in goal:
            x, y = CELL.positions[at]
            p = t[n].position
            self.assertLess(math.hypot(p[0] - x, p[1] - y), tolerance, f"{n} is at {p}, not {at}")
            self.assertLess(abs(p[2] - (PAD_TOP + CUBE[2] / 2)), 0.012,
                            f"{n} does not stand on {at}'s pad: {p}")

    def arms(self, plan):
        return ["left" if s.action == "claw-top" else "right" for s in plan.steps]

    # ---- the tasks ----------------------------------------------------------------------------
    def test_1_a_cube_from_posc_to_posa_is_handed_over(self):
        names, plan = self.pose("hand-over", [("k1", "posC")], [("k1", "posA")])
        self.assertEqual(self.arms(plan), ["left", "right"], [s.text for s in plan.steps])
        self.assertTrue(plan.optimal, plan.warnings)
        res, _ = self.run_plan("hand-over", check_perception=True)
        self.assertEqual(res.steps_done, 2)
        self.assertEqual(list(res.recoveries), [])
        self.assert_on([("k1", "posA")])

    def test_2_three_cubes_move_one_place_on_with_posb_free(self):
        scene = [("c1", "posA"), ("c2", "posM"), ("c3", "posC")]
        goal = [("c1", "posM"), ("c2", "posC"), ("c3", "posA")]
        names, plan = self.pose("cycle", scene, goal)
        self.assertEqual(len(plan.steps), 4, [s.text for s in plan.steps])
        self.assertTrue(plan.optimal, plan.warnings)
        self.assertEqual(set(self.arms(plan)), {"left", "right"})
        res, _ = self.run_plan("cycle", check_perception=True)
        self.assertEqual(res.steps_done, 4)
        self.assertEqual(list(res.recoveries), [])
        self.assert_on(goal)

    def test_3_a_cube_moved_while_the_plan_runs_is_noticed_and_the_goal_reached(self):
        # c1 from posM to posC (the claw), c2 from posB to posA (the cup). While the first step
        # carries its cube away, a person moves the other cube to the place just left free
        scene = [("c1", "posM"), ("c2", "posB")]
        goal = [("c1", "posC"), ("c2", "posA")]
        names, plan = self.pose("meddled", scene, goal)
        self.assertEqual(len(plan.steps), 2, [s.text for s in plan.steps])
        back = {v: k for k, v in names.items()}
        first, second = (back[s.args[0]] for s in plan.steps)
        freed = dict(scene)[first]
        fx, fy = CELL.positions[freed]
        moved = threading.Event()

        def person(f):
            # step 1, once its cube is set down where it goes (the gripper opened: keyframe 7
            # of 8) and before the step ends
            if f.step == 0 and f.keyframe >= 6 and f.state == "running" and \
                    not moved.is_set():
                moved.set()
                r = call("/sim/move_object", MoveObject, name=second, x=fx, y=fy, yaw=0.0)
                assert r.success, r.message
        res, feedback = self.run_plan("meddled", person, check_perception=True)
        self.assertTrue(moved.is_set())
        self.assertEqual(res.replans, 1, list(res.recoveries))
        self.assertIn("after step 1", res.recoveries[0])
        self.assertIn("detected the scene and planned again", res.recoveries[0])
        self.assertIn("recovering", [f.state for f in feedback])
        self.assertEqual(res.steps_done, 2)
        self.assert_on(goal)

    def test_4_without_perception_checks_the_model_sets_cubes_down_where_they_stand(self):
        # no detection between the steps: the cup's grasp of the cube the claw set down on
        # posB rests on where the model believes it stands. The simulator's positions are tape
        # on the table, 5 mm below the cell's nominal pads; the model puts what it sets down on
        # a position as far below the position's top as the detected objects stood (before,
        # 5 mm high: the cup closed on nothing and the step needed a re-plan)
        names, plan = self.pose("hand-over-unchecked", [("k1", "posC")], [("k1", "posA")])
        self.assertEqual(self.arms(plan), ["left", "right"], [s.text for s in plan.steps])
        res, _ = self.run_plan("hand-over-unchecked", check_perception=False)
        self.assertEqual(res.steps_done, 2)
        self.assertEqual(list(res.recoveries), [])
        self.assert_on([("k1", "posA")])


if __name__ == "__main__":
    rostest.rosrun("iropro", "core_two_arms", TwoArmsOnTheSimulator)
