"""shelf_completion: the robot completes a confirmed shelf arrangement (thesis 6.2.5-6.2.6).

A thin ROS shell over iropro.shelf.completion. The actionlib server ~complete
(iropro/CompleteShelf) takes the names of taught actions; for each, the latest demonstration (a
pick from the supply spot and a place on the shelf board, recorded by iropro_core) is read
through the core's ~export (a JSON bundle: no second writer on the core's database). The grid
comes from the shelf node's ~confirm; scenes are detected through the core's ~detect_world, so
object names and the shelf node's view stay the ones the core publishes. The arms are driven the
way iropro_core drives them (its RosArms / RosRobot over the robot's own interfaces and
PlanExecutor: IK for every keyframe of a placement before the arm moves, minimum-jerk
trajectories to robot/limb/<arm>/follow_joint_trajectory). An arm the core keeps in zero-g for
teaching is held through the core's ~relax_arm first (the core owns teaching mode).

Params (defaults in launch/shelf_completion.launch): ~config_file and the shelf config sections
(board/top, board/center, board/size, board/yaw: the board the result is checked on),
~workcell_file, ~confirm_service, ~detect_service, ~export_service, ~relax_service,
~robot_namespace, ~trajectory_margin, ~goal_tolerance, ~speed_fraction,
~tolerance (m, the check), ~supply_timeout (s to wait for the supply to refill),
~supply_poll (s).
"""
from __future__ import annotations

import math
import os
import tempfile
import threading
import traceback

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import Point

from .. import rosmsg, workcell, yamlio
from .. import msg as M
from .. import srv as S
from ..core.errors import CoreError
from ..core.execution import PlanExecutor
from ..baxter.client import BaxterRobot
from ..core.node import end_goal
from ..core.robot_ros import RosArms, RosRobot
from . import config as shelf_config
from .completion import (CompletionError, CompletionPlanner, ShelfCompleter, TargetCell,
                         drop_unreachable_rows, latest_demonstrations, place_demonstration)
from .estimate import ShelfBoard

SECTIONS = ("bounds", "prior", "dataset", "estimation", "board", "study")


def load_config():
    """The shelf config as the shelf node reads it: the file, then ~section overrides."""
    path = rospy.get_param("~config_file", "") or shelf_config.DEFAULT_PATH
    base = yamlio.load_file(path)
    shelf_config.parse(base)
    params = {k: v for k, v in rospy.get_param("~", {}).items() if k in SECTIONS}
    return shelf_config.from_mapping(shelf_config.merged(base.data, params))


class CompletionNode:
    def __init__(self):
        p = lambda n, d: rospy.get_param("~" + n, d)   # noqa: E731
        self.cfg = load_config()
        self.board = ShelfBoard.from_settings(self.cfg.board)
        self.cell = workcell.load(p("workcell_file", "") or None)
        self.confirm_service = p("confirm_service", "shelf/confirm")
        self.detect_service = p("detect_service", "iropro_core/detect_world")
        self.export_service = p("export_service", "iropro_core/export")
        self.relax_service = p("relax_service", "iropro_core/relax_arm")
        self.tolerance = float(p("tolerance", 0.01))
        self.supply_timeout = float(p("supply_timeout", 10.0))
        self.supply_poll = float(p("supply_poll", 0.5))
        self.speed_fraction = float(p("speed_fraction", self.cell.speed_fraction))
        tf_buffer = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(tf_buffer)
        self.robot = RosRobot(self.cell, BaxterRobot(p("robot_namespace", "robot")), "", 1.0,
                              tf_buffer)
        self.arms = RosArms(self.robot, float(p("trajectory_margin", 10.0)),
                            float(p("goal_tolerance", 0.005)))
        self._kinematics = None
        self._busy = threading.Lock()
        self._server = actionlib.SimpleActionServer("~complete", M.CompleteShelfAction,
                                                    self._complete, auto_start=False)
        self._server.start()
        rospy.loginfo("shelf_completion: board top z=%.3f; grid from %s, scenes from %s",
                      self.board.top, self.confirm_service, self.detect_service)

    # ---- the pieces ---------------------------------------------------------------------------
    def _call(self, name, srv_type, **kw):
        try:
            rospy.wait_for_service(name, timeout=5.0)
        except rospy.ROSException:
            raise CompletionError(f"{name} is not available (is it launched?)") from None
        try:
            return rospy.ServiceProxy(name, srv_type)(**kw)
        except rospy.ServiceException as exc:
            raise CompletionError(f"{name} failed: {exc}") from None

    def perceive(self):
        res = self._call(self.detect_service, S.Detect)
        if not res.success:
            raise CompletionError(f"detecting the scene failed: {res.message}")
        return rosmsg.world_state_from_msg(res.state)

    def demonstrations(self, actions):
        folder = tempfile.mkdtemp(prefix="iropro-shelf-completion-")
        path = os.path.join(folder, "bundle.json")
        res = self._call(self.export_service, S.Transfer, paths=[path], format="json")
        if not res.success:
            raise CompletionError(f"reading the demonstrations through {self.export_service} "
                                  f"failed: {res.message}")
        try:
            return latest_demonstrations(path, actions)
        finally:
            try:
                os.remove(path)
                os.rmdir(folder)
            except OSError:
                pass

    def grid(self, rows):
        res = self._call(self.confirm_service, S.ConfirmShelfArrangement, rows=rows)
        if not res.success:
            raise CompletionError(f"the shelf goal cannot be confirmed: {res.message}")
        cells = []
        for i, (ps, occ) in enumerate(zip(res.poses, res.occupied_by)):
            if ps.header.frame_id and ps.header.frame_id != self.cell.frame:
                raise CompletionError(f"grid pose {i + 1} is in frame '{ps.header.frame_id}', "
                                      f"not '{self.cell.frame}'")
            pos, quat = rosmsg.pose_tuple(ps.pose)
            cells.append(TargetCell(i, tuple(pos), tuple(quat), occ))
        return cells, res.message

    def executor(self, arms):
        if self._kinematics is None:
            from ..kinematics import ArmKinematics
            self._kinematics = {}
        for a in arms:
            if a not in self._kinematics:
                self._kinematics[a] = ArmKinematics(a)
        self._hold(arms)
        return PlanExecutor(None, self.cell.vocabulary(), self._kinematics, self.arms,
                            self.robot, self.speed_fraction)

    def _hold(self, arms):
        """An arm the core keeps relaxed for teaching refuses trajectories: the core holds it
        first (nothing to do when no core runs)."""
        try:
            rospy.wait_for_service(self.relax_service, timeout=0.5)
        except rospy.ROSException:
            return
        proxy = rospy.ServiceProxy(self.relax_service, S.SetRelaxed)
        for arm in arms:
            try:
                proxy(arm, False)
            except rospy.ServiceException as exc:
                rospy.logwarn("shelf_completion: could not hold the %s arm: %s", arm, exc)

    def on_board(self, lm) -> bool:
        u, v, _ = self.board.to_shelf(lm.position)
        hx, hy = self.board.half
        return abs(u) <= hx and abs(v) <= hy and lm.position[2] > self.board.top

    # ---- the action ---------------------------------------------------------------------------
    def _complete(self, goal):
        result = M.CompleteShelfResult()
        if not self._busy.acquire(blocking=False):
            result.message = "a completion is already running"
            self._server.set_aborted(result, result.message)
            return
        try:
            self._run(goal, result)
        except (CompletionError, CoreError, yamlio.InputError, ValueError) as exc:
            result.success, result.message = False, str(exc)
            rospy.logwarn("shelf_completion: %s", exc)
            self._server.set_aborted(result, result.message)
        except Exception as exc:
            result.success, result.message = False, f"internal error in complete: {exc}"
            rospy.logerr("shelf_completion: %s", traceback.format_exc())
            self._server.set_aborted(result, result.message)
        finally:
            self._busy.release()

    def _run(self, goal, result):
        actions = [a for a in goal.actions if a.strip()]
        if not actions:
            raise CompletionError("name at least one taught action to re-run (a demonstrated "
                                  "pick from the supply and place on the shelf)")
        if goal.rows < 0:
            raise CompletionError(f"rows must be 0 (as many as fit) or a number, got {goal.rows}")
        tolerance = goal.tolerance if goal.tolerance > 0 else self.tolerance
        demos = [place_demonstration(d, a) for d, a in
                 zip(self.demonstrations(actions), actions)]
        cells, confirmed = self.grid(goal.rows)
        rospy.loginfo("shelf_completion: %s", confirmed)
        height = demos[0].placed.size[2]
        plan = CompletionPlanner(self.board.top, height).plan(cells, demos)
        ex = self.executor(sorted({d.arm for d in demos}))
        completer = ShelfCompleter(ex, self.perceive, tolerance, self.supply_timeout,
                                   self.supply_poll, wait=lambda s: rospy.sleep(s),
                                   on_board=self.on_board)
        state = self.perceive()
        bad = completer.unreachable(plan, demos, state)
        if bad:
            if goal.rows:
                raise CompletionError("the arm cannot reach " + "; ".join(
                    f"cell {i + 1} ({why})" for i, why in sorted(bad.items())))
            plan = drop_unreachable_rows(plan, sorted(bad))
        for note in plan.notes:
            rospy.loginfo("shelf_completion: %s", note)
        kept = [c for c in cells if c.index not in {d.index for d in plan.dropped}]

        def feedback(pr):
            self._server.publish_feedback(M.CompleteShelfFeedback(
                placement=pr.placement, placements_total=pr.placements_total,
                keyframe=pr.keyframe, keyframes_total=pr.keyframes_total, text=pr.text))
        completer.feedback = feedback
        completer.should_stop = self._server.is_preempt_requested
        out = completer.run(plan, demos, kept)
        result.success, result.message, result.placed = out.success, out.message, len(out.placed)
        if out.check is not None:
            result.max_error = out.check.max_error
            for c in out.check.cells:
                result.cells.append(Point(*c.cell.position))
                result.objects.append(c.object)
                result.errors.append(c.error if math.isfinite(c.error) else float("inf"))
        rospy.loginfo("shelf_completion: %s", out.message)
        end_goal(self._server, result, out)


def main():
    rospy.init_node("shelf_completion")
    try:
        CompletionNode()
    except (yamlio.InputError, CoreError, ValueError) as exc:
        rospy.logfatal("shelf_completion: %s", exc)
        raise SystemExit(1)
    rospy.spin()
