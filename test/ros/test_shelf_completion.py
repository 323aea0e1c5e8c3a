#!/usr/bin/env python3
"""Shelf completion in the simulator (issue 8), through the real nodes only.

For each arrangement: the shelf scene (board + a supply of cubes at posC) is loaded; the "user"
demonstrates one or two placements with the core's services exactly as the GUI does (start_demo,
relax the left arm, push the claw with /sim/teach_target/left, save_pose, gripper close/open,
stop_demo); the scene is detected (the shelf node sees the placements), parameters the
demonstration does not show are specified on /shelf/specify; then /shelf_completion/complete
re-runs the demonstrations at every empty cell of the confirmed grid. The result is checked
against the SIMULATOR'S ground truth, not against what the completion node reports: one cube at
every cell within 1 cm, nothing else on the board, and the grid has the arrangement's shape
(rows x columns x stacks, touching or apart as asked).

The claw closes across the cube; where neighbours touch along one axis the user turns the
gripper so that the jaw closes along the other (as a user would, to keep the fingers out of the
way), and the completion re-runs that motion.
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
from core_helpers_ros import kill_core, start_core
from geometry_msgs.msg import PoseStamped
from std_srvs.srv import Trigger

from iropro import workcell
from iropro.msg import CompleteShelfAction, CompleteShelfGoal, ShelfProposals
from iropro.rosmsg import landmark_from_msg, pose_msg
from iropro.shelf import config as shelf_config
from iropro.srv import (ActionCommand, Detect, GetLandmarks, LoadScene, SetRelaxed,
                        SpecifyShelfParameter)

CELL = workcell.load()
SHELF = shelf_config.load()
ARM = "left"                          # the claw
CUBE = CELL.object_types["cube"].size
BOARD_TOP = SHELF.board.top
SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "scenes",
                     "shelf.yaml")
TOLERANCE = 0.01
GRASP_ABOVE_BOTTOM = 0.012            # the claw's tool point above the cube's bottom at a grasp
RELEASE_ABOVE = 0.003                 # let go with the cube's bottom this far above the board
RESULTS = []                          # (arrangement, cells, placed by robot, max error, seconds)


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def jaw(yaw):
    """The gripper pointing down, turned by yaw about base z (0: jaw closing along base y)."""
    return quat_mul((0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)), (0.0, 1.0, 0.0, 0.0))


JAW_Y = jaw(0.0)                      # fingers at the cube's +-y faces
JAW_X = jaw(math.pi / 2.0)            # fingers at the cube's +-x faces


def call(service, srv, **kw):
    rospy.wait_for_service(service, timeout=60)
    return rospy.ServiceProxy(service, srv)(**kw)


def core(service, srv, **kw):
    return call("/iropro_core/" + service, srv, **kw)


def groups(values, tol=0.005):
    out = []
    for v in sorted(values):
        if out and v - out[-1][-1] <= tol:
            out[-1].append(v)
        else:
            out.append([v])
    return [sum(g) / len(g) for g in out]


class ShelfCompletionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_shelf_completion")
        cls.tf = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf)
        cls.teach = rospy.Publisher(f"/sim/teach_target/{ARM}", PoseStamped, queue_size=1)
        cls.db = os.path.join(tempfile.mkdtemp(prefix="iropro-shelf-completion-"), "iropro.db")
        cls.proc = start_core(cls.db, segment_service="ground_truth_segmentation/segment",
                              trust_types=True)
        cls.client = actionlib.SimpleActionClient("/shelf_completion/complete",
                                                  CompleteShelfAction)
        if not cls.client.wait_for_server(rospy.Duration(60)):
            kill_core(cls.proc)           # tearDownClass does not run when setUpClass fails
            raise AssertionError("no /shelf_completion/complete")
        cls.proposals = None
        rospy.Subscriber("/shelf/arrangements", ShelfProposals, cls._on_proposals, queue_size=1)

    @classmethod
    def _on_proposals(cls, msg):
        cls.proposals = msg

    @classmethod
    def tearDownClass(cls):
        kill_core(cls.proc)
        if RESULTS:
            lines = ["", "arrangement             cells  robot placed  max error mm  seconds"]
            for name, n, placed, err, secs in RESULTS:
                lines.append(f"{name:<24}{n:>5}{placed:>14}{err * 1000:>14.2f}{secs:>9.0f}")
            print("\n".join(lines))

    # ---- the "user" ---------------------------------------------------------------------------
    def ok(self, res):
        self.assertTrue(res.success, res.message)
        return res

    def tool(self):
        t = self.tf.lookup_transform("base", CELL.arms[ARM].tool_frame, rospy.Time(0),
                                     rospy.Duration(5.0)).transform
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def push_to(self, position, orientation, tolerance=0.003, timeout=90.0, step=0.01):
        """Push the relaxed gripper along the straight line to a pose, as a hand would (a target
        far away would let the arm's joints take it there along a curve, sweeping the claw's
        fingers through whatever is near), and wait until it is there."""
        start = self.tool()[0]
        n = max(1, int(math.ceil(math.dist(start, position) / step)))
        for k in range(1, n):
            via = tuple(a + (b - a) * k / n for a, b in zip(start, position))
            self._push(via, orientation, 0.006, timeout, turn_tolerance=0.2)
        self._push(position, orientation, tolerance, timeout)

    def _push(self, position, orientation, tolerance, timeout, turn_tolerance=0.03):
        msg = PoseStamped(pose=pose_msg(position, orientation))
        msg.header.frame_id = "base"
        deadline = time.time() + timeout
        while time.time() < deadline:
            msg.header.stamp = rospy.Time.now()
            self.teach.publish(msg)
            pos, quat = self.tool()
            turn = 2.0 * math.acos(min(1.0, abs(sum(a * b for a, b in zip(quat, orientation)))))
            if math.dist(pos, position) < tolerance and turn < turn_tolerance:
                if turn_tolerance < 0.1:
                    rospy.sleep(0.3)
                return
            time.sleep(0.05)
        self.fail(f"the {ARM} gripper did not reach {position} {orientation} (it is at "
                  f"{self.tool()})")

    def save(self):
        self.ok(core("save_pose", ActionCommand, arm=ARM))

    def demonstrate(self, action, x, y, orientation):
        """Pick the cube at the supply spot and place it with its centre at (x, y) on the
        board."""
        self.ok(core("add_action", ActionCommand, action=action, arm=ARM))
        start = self.ok(core("start_demo", ActionCommand, action=action, arm=ARM))
        lms = [landmark_from_msg(m) for m in start.state.landmarks]
        supply = min((lm for lm in lms if lm.kind == "object"),
                     key=lambda lm: math.dist(lm.position[:2], CELL.positions["posC"]))
        self.assertLess(math.dist(supply.position[:2], CELL.positions["posC"]), 0.01)
        sx, sy, sz = supply.position
        bottom = sz - CUBE[2] / 2.0
        self.ok(call("/iropro_core/relax_arm", SetRelaxed, arm=ARM, relaxed=True))
        home = self.tool()[0]
        self.ok(core("gripper", ActionCommand, arm=ARM, gripper_command="open",
                     gripper_position=100.0))
        self.push_to((sx, sy, bottom + CUBE[2] + 0.10), orientation, tolerance=0.005)
        self.save()
        # just above it, then straight down: the fingers clear the cube by 5 mm a side. The
        # approaches are shown to 1.5 mm: the robot re-runs them as shown, and an approach that
        # comes in a few mm to the side pushes a touching neighbour by as much
        self.push_to((sx, sy, bottom + CUBE[2] + 0.01), orientation, tolerance=0.0015)
        self.save()
        self.push_to((sx, sy, bottom + GRASP_ABOVE_BOTTOM), orientation, tolerance=0.0015)
        self.save()
        grip = self.ok(core("gripper", ActionCommand, arm=ARM, gripper_command="close"))
        self.assertEqual(grip.warnings, [], "the claw did not take the cube")
        self.push_to((sx, sy, bottom + CUBE[2] + 0.15), orientation, tolerance=0.005)
        self.save()
        self.push_to((x, y, BOARD_TOP + CUBE[2] + 0.10), orientation, tolerance=0.005)
        self.save()
        self.push_to((x, y, BOARD_TOP + CUBE[2] + 0.015), orientation, tolerance=0.0015)
        self.save()
        self.push_to((x, y, BOARD_TOP + RELEASE_ABOVE + GRASP_ABOVE_BOTTOM), orientation,
                     tolerance=0.0015)
        self.save()
        self.ok(core("gripper", ActionCommand, arm=ARM, gripper_command="open",
                     gripper_position=100.0))
        rospy.sleep(1.0)
        self.push_to((x, y, BOARD_TOP + CUBE[2] + 0.10), orientation, tolerance=0.005)
        self.save()
        self.push_to(home, orientation, tolerance=0.02)         # out of the camera's way
        stop = self.ok(core("stop_demo", ActionCommand))
        self.assertEqual(stop.keyframes, 11, stop.message)    # open, 8 poses, close, open
        self.ok(call("/iropro_core/relax_arm", SetRelaxed, arm=ARM, relaxed=False))

    def truth(self):
        return [landmark_from_msg(m) for m in
                call("/sim/get_ground_truth", GetLandmarks).landmarks.landmarks
                if m.kind == "object"]

    def on_board(self, lm):
        c, s = math.cos(SHELF.board.yaw), math.sin(SHELF.board.yaw)
        dx = lm.position[0] - SHELF.board.center[0]
        dy = lm.position[1] - SHELF.board.center[1]
        return (abs(c * dx + s * dy) <= SHELF.board.size[0] / 2 and
                abs(-s * dx + c * dy) <= SHELF.board.size[1] / 2 and lm.position[2] > BOARD_TOP)

    def wait_proposals(self, placed, timeout=20.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            p = self.proposals
            if p is not None and len(p.placed) == placed and p.status == ShelfProposals.OK:
                return p
            time.sleep(0.2)
        p = self.proposals
        seen = core("detect_world", Detect).state.landmarks
        self.fail(f"the shelf node does not show {placed} placement(s): "
                  f"{p.message if p else 'nothing published'}; the core sees "
                  + ", ".join(f"{m.name} at ({m.pose.pose.position.x:.3f}, "
                              f"{m.pose.pose.position.y:.3f}, {m.pose.pose.position.z:.3f}) in "
                              f"'{m.pose.header.frame_id}'" for m in seen if m.kind == "object"))

    # ---- one arrangement ----------------------------------------------------------------------
    def complete(self, name, demos, specify, rows, shape, touching):
        """demos: [(x, y, orientation)]; specify: {parameter: value}; rows: for ~confirm;
        shape: (rows, columns, stacks) expected; touching: (rows, columns) touching or apart."""
        only = os.environ.get("SHELF_COMPLETION_ONLY", "")
        if only and name not in only.split(","):
            self.skipTest(f"SHELF_COMPLETION_ONLY={only}")
        t0 = time.time()
        core("stop_demo", ActionCommand)           # a demonstration an earlier failure left
        call("/iropro_core/relax_arm", SetRelaxed, arm=ARM, relaxed=False)
        call("/sim/reset", Trigger)             # the arms at the start pose
        self.ok(call("/sim/load_scene", LoadScene, path=SCENE))
        rospy.sleep(1.0)
        self.ok(call("/shelf/specify", SpecifyShelfParameter, parameter="", clear=True))
        for k, (x, y, q) in enumerate(demos):
            self.demonstrate(f"{name}_place{k + 1}", x, y, q)
        self.ok(core("detect_world", Detect))
        shown = self.wait_proposals(len(demos))
        for parameter, value in specify.items():
            self.ok(call("/shelf/specify", SpecifyShelfParameter, parameter=parameter,
                         value=value))
        top = self.proposals.proposals[0]
        rospy.loginfo("%s: shows %s; top proposal %s", name, shown.observed.text, top.text)
        goal = CompleteShelfGoal(actions=[f"{name}_place{k + 1}" for k in range(len(demos))],
                                 rows=rows)
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(600)),
                        f"{name}: completion did not finish in 600 s")
        res = self.client.get_result()
        self.assertTrue(res.success, f"{name}: {res.message}")
        seconds = time.time() - t0
        # the check, on the simulator's ground truth
        cells = [(c.x, c.y, c.z) for c in res.cells]
        want_rows, want_cols, want_stacks = shape
        self.assertEqual(len(cells), want_rows * want_cols * want_stacks, res.message)
        xs, ys, zs = (groups([c[i] for c in cells]) for i in range(3))
        self.assertEqual((len(xs), len(ys), len(zs)), shape, f"{name}: cells {cells}")
        for axis, values, touch in (("rows", xs, touching[0]), ("columns", ys, touching[1])):
            for a, b in zip(values, values[1:]):
                clearance = b - a - CUBE[0]
                if touch:
                    self.assertAlmostEqual(clearance, 0.0, delta=0.002, msg=f"{name}: {axis}")
                else:
                    self.assertGreater(clearance, SHELF.estimation.touch_tolerance,
                                       f"{name}: {axis} should be apart")
        for k, z in enumerate(zs):
            self.assertAlmostEqual(z, BOARD_TOP + (k + 0.5) * CUBE[2], delta=0.003)
        cubes = [lm for lm in self.truth() if self.on_board(lm)]
        self.assertEqual(len(cubes), len(cells),
                         f"{name}: {len(cubes)} cubes on the board for {len(cells)} cells")
        worst = 0.0
        left = list(cubes)
        for c in cells:
            near = min(left, key=lambda lm: math.dist(lm.position, c))
            err = math.dist(near.position, c)
            self.assertLessEqual(err, TOLERANCE, f"{name}: cell {c}: {near.name} is "
                                                 f"{err * 100:.2f} cm off")
            q = near.orientation
            yaw = math.degrees(math.atan2(2 * (q[3] * q[2] + q[0] * q[1]),
                                          1 - 2 * (q[1] ** 2 + q[2] ** 2)))
            rospy.loginfo("%s: cell (%.3f, %.3f, %.3f): %s off by (%+.1f, %+.1f, %+.1f) mm, yaw "
                          "%+.1f deg", name, *c, near.name,
                          *((a - b) * 1000 for a, b in zip(near.position, c)), yaw)
            worst = max(worst, err)
            left.remove(near)
        self.assertEqual(res.placed, len(cells) - len(demos), res.message)
        RESULTS.append((name, len(cells), res.placed, worst, seconds))
        rospy.loginfo("%s: %s (ground truth: max error %.2f mm, %.0f s)", name, res.message,
                      worst * 1000, seconds)

    def refused(self, goal):
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(60)))
        self.assertEqual(self.client.get_state(), actionlib.GoalStatus.ABORTED)
        res = self.client.get_result()
        self.assertFalse(res.success)
        self.assertEqual(res.placed, 0)
        return res.message

    def test_0_bad_goals_are_refused_with_the_reason(self):
        self.assertIn("name at least one taught action", self.refused(CompleteShelfGoal()))
        self.assertIn("rows must be 0", self.refused(CompleteShelfGoal(actions=["x"], rows=-1)))
        self.assertIn("action 'never_taught' has no demonstration",
                      self.refused(CompleteShelfGoal(actions=["never_taught"])))

    # ---- the arrangements of issue 8 ------------------------------------------------------------
    # Board: x 0.49..0.87 (depth, rows), y 0.33..0.57 (width, columns), top z -0.16.
    def test_1_four_rows_apart(self):
        """4x1x1 with gaps: two cubes shown one behind the other, 3 cm apart; as many rows as
        fit gives four."""
        self.complete("rows4", [(0.530, 0.45, JAW_Y), (0.530 + CUBE[0] + 0.03, 0.45, JAW_Y)],
                      {}, 0, (4, 1, 1), (False, True))

    def test_2_two_by_two_by_two(self):
        """2x2x2: one cube shown; rows 2, columns 2, stacks 2, rows and columns apart. (With
        columns touching it passes too, but a first-column cube is pushed up to 7 mm while its
        neighbour is set down: docs/SHELF.md. Touching is covered by 1x3x1 and 2x3x1.)"""
        self.complete("cube2x2x2", [(0.560, 0.380, JAW_X)],
                      {"rows": 2, "columns": 2, "stacks": 2, "row_gap": 1, "column_gap": 1},
                      2, (2, 2, 2), (False, False))

    def test_3_three_columns_touching(self):
        """1x3x1 touching: one cube shown, columns = 3 (touching is the default)."""
        self.complete("cols3", [(0.600, 0.375, JAW_X)], {"columns": 3, "column_gap": 0}, 0,
                      (1, 3, 1), (True, True))

    def test_4_two_rows_three_columns(self):
        """2x3x1: two cubes shown one behind the other 3 cm apart, columns = 3 touching, exactly
        two rows."""
        self.complete("grid2x3", [(0.540, 0.375, JAW_X), (0.540 + CUBE[0] + 0.03, 0.375, JAW_X)],
                      {"columns": 3, "column_gap": 0}, 2, (2, 3, 1), (False, True))


if __name__ == "__main__":
    rostest.rosrun("iropro", "shelf_completion", ShelfCompletionTest)
