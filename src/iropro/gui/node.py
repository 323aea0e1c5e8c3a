"""The GUI node `gui`: an interactive-marker server between rviz and iropro_core.

It moves messages and nothing else: rviz's feedback becomes Commands (menu.py) run by the
GuiController against the core's services (ros_client.py); the core's latched topics become the
CoreView; menus, markers and panels are rebuilt from it (menu.py, markers.py, panels.py). Drags
of a gripper marker go where ~drag says: `hand` (simulation) publishes them as the simulated
person's hand (sim/teach_target/<arm>) while that arm is relaxed; `robot` sends them to the core
(iropro_core/gripper_target/<arm>), which moves the arm there through the robot's trajectory
action, so dragging works on a real robot too. Names are relative (the stack may run under a
namespace).

Threads: rospy callbacks only record what happened and mark the display dirty; one worker runs
the (possibly long) core calls one at a time; a drawing thread republishes what changed and
keeps the gripper markers on the real grippers (TF). Plain threads with wall-clock sleeps, so
the GUI keeps drawing whatever /clock does.
"""
from __future__ import annotations

import math
import os
import queue
import threading
import time
from dataclasses import dataclass
from typing import Dict, List, Optional

import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from interactive_markers.interactive_marker_server import InteractiveMarkerServer
from std_srvs.srv import Trigger, TriggerResponse
from visualization_msgs.msg import InteractiveMarkerFeedback, MarkerArray

from .. import msg as M
from .. import rosmsg, workcell, yamlio
from . import markers, menu, panels
from .controller import GuiController, is_slow
from .ros_client import RosCoreClient, plan_view, shelf_view
from .stable_menu import StableMenuHandler
from .view import Progress

ARMS = ("left", "right")
IMMEDIATE = ("stop", "view", "explain", "reference")


@dataclass
class Drag:
    target: tuple            # (position, orientation) last sent
    sent: float              # wall time of the last target
    moved: float             # wall time the gripper last moved
    last: tuple              # gripper position then


class ParamError(ValueError):
    """A ~param the node cannot use (the message names it)."""


def vector_param(name, default, n=3, value=None):
    """~name as n finite numbers, or ParamError naming it."""
    v = rospy.get_param("~" + name, default) if value is None else value
    try:
        out = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        out = ()
    if len(out) != n or not all(math.isfinite(x) for x in out):
        raise ParamError(f"~{name} must be {n} numbers (x, y, z in base), got {v!r}")
    return out


def _dist(a, b) -> float:
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


class GuiNode:
    def __init__(self):
        p = lambda n, d: rospy.get_param("~" + n, d)   # noqa: E731
        self.cell = workcell.load(p("workcell_file", "") or None)
        self.vocabulary = self.cell.vocabulary()
        self.frame = p("frame", self.cell.frame)
        self.server_name = p("server_name", "iropro_gui")
        self.core_ns = p("core_namespace", "iropro_core").rstrip("/")
        self.shelf_ns = p("shelf_namespace", "shelf").rstrip("/")
        self.drag_mode = p("drag", "hand")
        if self.drag_mode not in ("hand", "robot"):
            raise ParamError(f"~drag must be hand (the simulated person pushes the arm) or "
                             f"robot (the core moves the arm), got {self.drag_mode!r}")
        self.teach_prefix = (p("teach_topic_prefix", "sim/teach_target") if
                             self.drag_mode == "hand" else
                             p("target_topic_prefix", "iropro_core/gripper_target")).rstrip("/")
        self.menu_position = vector_param("menu_position", [0.6, -1.55, 0.25])
        self.pose_rate = float(p("pose_rate", 5.0))
        self.reach_timeout = float(p("reach_timeout", 3.0))
        self.reach_tolerance = float(p("reach_tolerance", 0.02))
        self.layout = markers.PanelLayout(frame=self.frame,
                                          text_height=float(p("text_height", 0.052)))
        columns = p("panel_columns", {}) or {}
        if not isinstance(columns, dict):
            raise ParamError(f"~panel_columns must map column names (top, left, right) to "
                             f"[x, y, z], got {columns!r}")
        for name, xyz in columns.items():
            if name not in self.layout.columns:
                raise ParamError(f"~panel_columns: unknown column '{name}' (top, left, right)")
            self.layout.columns[name] = vector_param(f"panel_columns/{name}", xyz, value=xyz)

        self.client = RosCoreClient(self.core_ns, self.shelf_ns,
                                    wait=float(p("service_wait", 2.0)))
        self.controller = GuiController(self.client, check_perception=bool(
            p("check_perception", True)), refresher=self._resubscribe, changed=self.touch)
        self.controller.display.on_failure = str(p("on_failure", "ask"))
        d = self.controller.display
        d.user = p("user", "") or os.environ.get("USER", "")
        d.session = os.path.basename(str(rospy.get_param(f"{self.core_ns}/db_path", "") or ""))

        self.lock = threading.RLock()
        self.dirty = threading.Event()
        self.names_stale = threading.Event()
        self.jobs: "queue.Queue" = queue.Queue()
        self.busy = ""
        self.busy_source = ""
        self.server = InteractiveMarkerServer(self.server_name)
        self.pub_panels = rospy.Publisher(f"{self.server_name}/panels", MarkerArray,
                                          queue_size=1, latch=True)
        self.pub_status = rospy.Publisher(f"{self.server_name}/status", M.GuiStatus,
                                          queue_size=20, latch=True)
        self.status_number = 0
        self.pending_status: List = []
        self.controller.on_status = self._publish_status
        self.pub_teach = {a: rospy.Publisher(f"{self.teach_prefix}/{a}", PoseStamped,
                                             queue_size=1) for a in ARMS}
        self.tf = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(self.tf)
        self.menus: Dict[str, StableMenuHandler] = {}
        self.applied: Dict[str, list] = {}          # marker -> menu entries last sent
        self.objects: Dict[str, tuple] = {}         # object marker -> what it shows
        self.gripper_shown: Dict[str, tuple] = {}   # arm -> (description, pose)
        self.last_pose_feedback: Dict[str, float] = {a: 0.0 for a in ARMS}
        self.drags: Dict[str, Optional[Drag]] = {a: None for a in ARMS}
        self.last_panels = None
        self.subscribers: List[rospy.Subscriber] = []

        self._static_markers()
        self._subscribe()
        rospy.Service("~refresh", Trigger, self._srv_refresh)
        threading.Thread(target=self._work, name="gui-worker", daemon=True).start()
        threading.Thread(target=self._draw_loop, name="gui-draw", daemon=True).start()
        self.controller.refresh_names()
        self.controller.refresh_recordings()
        self.touch()
        server = rospy.resolve_name(self.server_name)
        rospy.loginfo("gui: interactive markers on %s (feedback %s/feedback), panels on "
                      "%s/panels, driving %s; drags: %s (%s/<arm>)", server, server, server,
                      rospy.resolve_name(self.core_ns), self.drag_mode,
                      rospy.resolve_name(self.teach_prefix))

    def _publish_status(self, status):
        """Queued, and sent after the redraw that shows it: whoever hears a status can rely on
        the menus and panels being up to date with it."""
        with self.lock:
            self.status_number += 1
            m = M.GuiStatus(number=self.status_number, level=status.level, text=status.text,
                            details=list(status.details), source=status.source)
            self.pending_status.append(m)
        rospy.loginfo("gui status [%s]: %s", status.level, status.text)
        self.touch()

    # ---- subscriptions --------------------------------------------------------------------------
    def _subscribe(self):
        ns = self.core_ns
        S = rospy.Subscriber
        self.subscribers = [
            S(f"{ns}/current_action", M.ActionModel, self._on_action, queue_size=5),
            S(f"{ns}/current_problem", M.Problem, self._on_problem, queue_size=5),
            S(f"{ns}/current_plan", M.PlanResult, self._on_plan, queue_size=5),
            S(f"{ns}/world_state", M.WorldState, self._on_world, queue_size=2),
            S(f"{self.shelf_ns}/arrangements", M.ShelfProposals, self._on_shelf, queue_size=2),
            S(f"{ns}/execute/goal", M.ExecutePlanActionGoal, self._on_exec_goal, queue_size=5),
            S(f"{ns}/execute/feedback", M.ExecutePlanActionFeedback, self._on_exec_feedback,
              queue_size=20),
            S(f"{ns}/execute/result", M.ExecutePlanActionResult, self._on_exec_result,
              queue_size=5),
        ]

    def _resubscribe(self):
        """Refresh: subscribe again, so every latched topic of the core is delivered anew, and
        send every marker to rviz from scratch."""
        for s in self.subscribers:
            s.unregister()
        with self.lock:
            # markers are sent again in full, but not erased first: a fresh marker context
            # would drop rviz's clicks for a second (the server's two-clients rule)
            self.applied.clear()
            self.objects.clear()
            self.gripper_shown.clear()
            self.last_panels = None
            self._static_markers()
        self._subscribe()
        time.sleep(0.3)

    def _on_action(self, m):
        self.controller.on_action(rosmsg.action_from_msg(m) if m.name else None)
        self.names_stale.set()        # renamed, added or deleted by someone: read the names
        self.touch()

    def _on_problem(self, m):
        self.controller.on_problem(rosmsg.problem_from_msg(m) if m.name else None)
        self.names_stale.set()
        self.touch()

    def _on_plan(self, m):
        self.controller.on_plan(plan_view(m))
        self.touch()

    def _on_world(self, m):
        self.controller.on_world(rosmsg.world_state_from_msg(m))
        self.touch()

    def _on_shelf(self, m):
        self.controller.on_shelf(shelf_view(m))
        self.touch()

    def _on_exec_goal(self, m):
        plan = self.controller.view.plan_for(m.goal.problem)
        total = len(m.goal.steps) or (len(plan.steps) if plan else 0)
        self.controller.on_progress(Progress(problem=m.goal.problem or (
            self.controller.view.problem.name if self.controller.view.problem else ""),
            state="running", steps_total=total))
        self.touch()

    def _on_exec_feedback(self, m):
        f = m.feedback
        old = self.controller.view.progress
        state = f.state or "running"
        self.controller.on_progress(Progress(old.problem, state, f.step, f.steps_total,
                                             f.keyframe, f.keyframes_total, f.text, "",
                                             f.step, f.failure, list(f.choices)))
        if state == "waiting_for_choice":
            self.controller.say(f"step {f.step + 1} failed: {f.failure}. The robot waits: "
                                f"iRoPro menu > Execution waits (retry, continue, re-plan, "
                                f"stop)", "warning")
        self.touch()

    def _on_exec_result(self, m):
        old = self.controller.view.progress
        state = {GoalStatus.SUCCEEDED: "succeeded", GoalStatus.PREEMPTED: "stopped"}.get(
            m.status.status, "failed")
        if state == "succeeded" and not m.result.success:
            state = "failed"
        self.controller.on_progress(Progress(old.problem, state, old.step, old.steps_total,
                                             old.keyframe, old.keyframes_total, old.text,
                                             m.result.message or m.status.text,
                                             int(m.result.steps_done),
                                             recoveries=list(m.result.recoveries)))
        self.controller.display.busy = ""
        self.touch()

    # ---- rviz feedback --------------------------------------------------------------------------
    def _handler(self, marker_name: str) -> StableMenuHandler:
        h = self.menus.get(marker_name)
        if h is None:
            h = self.menus[marker_name] = StableMenuHandler(
                lambda cmd, fb, n=marker_name: self._selected(n, cmd, fb))
        return h

    def _selected(self, marker_name, cmd, feedback):
        source = f"{marker_name}/{feedback.menu_entry_id}"
        if cmd is None:
            self.controller.say("that menu entry is a submenu or has gone: open the menu "
                                "again (nothing was changed)", "refused", source=source)
            self.touch()
            return
        rospy.loginfo("gui: %s > %s", marker_name, cmd.key)
        if cmd.kind in IMMEDIATE:
            self.controller.run(cmd, source)
            self.touch()
            return
        with self.lock:
            if self.busy:
                self.controller.say(f"busy with {self.busy}: wait for it, or Problems > Stop "
                                    f"the robot (nothing was changed)", "refused",
                                    source=source)
                self.touch()
                return
            self.busy = cmd.service or cmd.kind
            self.busy_source = source
        if is_slow(cmd):
            self.controller.display.busy = f"{cmd.service or cmd.kind} ..."
            self.controller.say(f"working: {cmd.service or cmd.kind}", "busy", source=source)
            self.touch()
        self.jobs.put((cmd, source))

    def _work(self):
        while not rospy.is_shutdown():
            try:
                cmd, source = self.jobs.get(timeout=0.5)
            except queue.Empty:
                if self.names_stale.is_set():
                    self.names_stale.clear()
                    self.controller.refresh_names()
                    self.touch()
                continue
            try:
                self.controller.run(cmd, source)
            except Exception as exc:           # noqa: BLE001  (a GUI bug must not kill the GUI)
                rospy.logerr("gui: %s failed: %s", cmd.key, exc)
                self.controller.say(f"internal error in the GUI while doing {cmd.kind}: {exc}",
                                    "refused", source=source)
            finally:
                with self.lock:
                    self.busy = self.busy_source = ""
                if cmd.kind != "execute":      # execution ends with its result
                    self.controller.display.busy = ""
                self.touch()

    def _marker_feedback(self, feedback):
        kind, arm = markers.marker_kind(feedback.marker_name)
        if kind != "gripper" or arm not in ARMS:
            return
        if feedback.event_type == InteractiveMarkerFeedback.POSE_UPDATE:
            self._drag(arm, feedback)
        elif feedback.event_type == InteractiveMarkerFeedback.MOUSE_UP:
            if self.drag_mode == "hand" and not self.controller.display.relaxed.get(arm, False):
                self._snap(arm)

    def _drag(self, arm, feedback):
        self.last_pose_feedback[arm] = time.time()
        # the simulated hand moves only a relaxed arm; the core moves a held one (robot)
        if self.drag_mode == "hand" and self.controller.drag_refused(arm):
            self.drags[arm] = None
            self._snap(arm)
            self.touch()
            return
        msg = PoseStamped()
        msg.header.frame_id = feedback.header.frame_id or self.frame
        msg.header.stamp = rospy.Time(0)
        msg.pose = feedback.pose
        if msg.header.frame_id != self.frame:
            try:
                import tf2_geometry_msgs  # noqa: F401  (registers PoseStamped)
                msg = self.tf.transform(msg, self.frame, rospy.Duration(0.2))
            except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                    tf2_ros.ConnectivityException) as exc:
                self.controller.say(f"cannot use a drag in frame {feedback.header.frame_id}: "
                                    f"{exc}", "refused")
                self.touch()
                return
        msg.header.stamp = rospy.Time.now()
        self.pub_teach[arm].publish(msg)
        pos, quat = rosmsg.pose_tuple(msg.pose)
        now = time.time()
        real = self._tool(arm)
        self.drags[arm] = Drag((pos, quat), now, now, real[0] if real else pos)

    # ---- drawing --------------------------------------------------------------------------------
    def touch(self):
        self.dirty.set()

    def _draw_loop(self):
        period = 1.0 / max(self.pose_rate, 0.5)
        next_pose = 0.0
        while not rospy.is_shutdown():
            if self.dirty.wait(timeout=0.05):
                self.dirty.clear()
                try:
                    self.redraw()
                except Exception as exc:     # noqa: BLE001
                    rospy.logerr("gui: redraw failed: %s", exc)
            if time.time() >= next_pose:
                next_pose = time.time() + period
                try:
                    self._follow_grippers()
                except Exception as exc:     # noqa: BLE001
                    rospy.logerr("gui: gripper markers: %s", exc)

    def redraw(self):
        c = self.controller
        with self.lock:
            view, display = c.view, c.display
            self._set_menu(markers.MAIN_MENU, menu.main_menu(view, display, self.vocabulary,
                                                             self.cell))
            for arm in ARMS:
                self._gripper(arm)
                self._set_menu(markers.gripper_name(arm),
                               menu.gripper_menu(arm, view, display, self.cell))
            self._objects()
            for lm in self.cell.position_landmarks():
                self._set_menu(markers.position_name(lm.name),
                               menu.position_menu(lm.name, display))
            self.server.applyChanges()
            shown = panels.all_panels(view, display, self.vocabulary, self.cell)
            key = [(p.name, p.focused, [(ln.text, ln.color, ln.scale) for ln in p.lines])
                   for p in shown]
            if key != self.last_panels:
                self.last_panels = key
                self.pub_panels.publish(markers.panel_markers(shown, self.layout))
            # a job's final word waits until the job is over, so whoever hears it may click again
            held = [m for m in self.pending_status
                    if self.busy and m.source == self.busy_source and m.level != "busy"]
            statuses = [m for m in self.pending_status if m not in held]
            self.pending_status = held
        for m in statuses:
            m.header.stamp = rospy.Time.now()
            self.pub_status.publish(m)

    def _set_menu(self, marker_name: str, tree: menu.MenuNode):
        h = self._handler(marker_name)
        h.rebuild(tree)
        entries = [(e.id, e.parent_id, e.title) for e in h.entries()]
        if self.applied.get(marker_name) != entries and self.server.get(marker_name):
            h.apply(self.server, marker_name)
            self.applied[marker_name] = entries

    def _static_markers(self):
        self.server.insert(markers.main_menu_marker(self.menu_position, self.frame),
                           self._noop)
        for lm in self.cell.position_landmarks():
            self.server.insert(markers.position_marker(lm), self._noop)

    def _noop(self, feedback):
        pass

    def _tool(self, arm):
        frame = self.cell.arms[arm].tool_frame
        try:
            t = self.tf.lookup_transform(self.frame, frame, rospy.Time(0),
                                         rospy.Duration(0.0)).transform
        except (tf2_ros.LookupException, tf2_ros.ExtrapolationException,
                tf2_ros.ConnectivityException):
            return None
        return ((t.translation.x, t.translation.y, t.translation.z),
                (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w))

    def _gripper(self, arm):
        """(Re)send a gripper marker when it is new or its look (relaxed/held) changed."""
        relaxed = self.controller.display.relaxed.get(arm, False)
        shown = self.gripper_shown.get(arm)
        if shown is not None and shown[0] == relaxed:
            return
        tool = self._tool(arm)
        if tool is None:
            x, y, z = self.cell.arms[arm].start_position
            tool = ((x, y, z), (1.0, 0.0, 0.0, 0.0))
        im = markers.gripper_marker(arm, self.cell.arms[arm].gripper, tool[0], tool[1],
                                    self.frame, relaxed=relaxed)
        self.server.insert(im, self._marker_feedback)
        self.gripper_shown[arm] = (relaxed, tool)
        self.applied.pop(markers.gripper_name(arm), None)

    def _snap(self, arm):
        tool = self._tool(arm)
        if tool is None:
            return
        with self.lock:
            self.server.setPose(markers.gripper_name(arm), markers.pose(*tool))
            self.server.applyChanges()

    def _follow_grippers(self):
        now = time.time()
        for arm in ARMS:
            tool = self._tool(arm)
            if tool is None:
                continue
            if now - self.last_pose_feedback[arm] < 0.7:
                continue                      # the user is dragging it
            drag = self.drags[arm]
            if drag is not None:
                if _dist(tool[0], drag.last) > 0.002:
                    drag.moved, drag.last = now, tool[0]
                off = _dist(tool[0], drag.target[0])
                if off <= self.reach_tolerance:
                    self.drags[arm] = None
                elif now - max(drag.sent, drag.moved) > self.reach_timeout:
                    self.drags[arm] = None
                    self.controller.say(
                        f"the {arm} gripper stopped {off * 100:.1f} cm from where it was "
                        f"dragged: the arm cannot reach there (or is not relaxed); the marker "
                        f"shows where the gripper is", "warning", source=f"reach/{arm}")
                    self.touch()
                else:
                    continue                  # on its way: leave the marker at the target
            with self.lock:
                if self.server.get(markers.gripper_name(arm)) is None:
                    continue
                self.server.setPose(markers.gripper_name(arm), markers.pose(*tool))
                self.server.applyChanges()

    def _objects(self):
        world = self.controller.view.world
        want = {}
        if world is not None:
            for lm in world.landmarks.values():
                if lm.kind != "object":
                    continue
                t = self.cell.object_types.get(lm.type)
                rgb = t.color if t is not None else markers.UNKNOWN_COLOR
                want[markers.object_name(lm.name)] = (lm, rgb)
        shown = [n for n in list(self.server.marker_contexts) + list(self.objects)
                 if markers.marker_kind(n)[0] == "object"]
        for name in dict.fromkeys(shown):
            if name not in want:
                self.server.erase(name)
                self.objects.pop(name, None)
                self.applied.pop(name, None)
        for name, (lm, rgb) in want.items():
            look = (lm.type, tuple(round(v, 4) for v in lm.position),
                    tuple(round(v, 3) for v in lm.orientation), lm.size, rgb)
            if self.objects.get(name) != look:
                self.server.insert(markers.object_marker(lm, rgb), self._noop)
                self.objects[name] = look
                self.applied.pop(name, None)
            self._set_menu(name, menu.object_menu(lm.name, lm.type, self.controller.view,
                                                  self.controller.display, self.vocabulary))

    def _srv_refresh(self, _req):
        self.controller.run(menu.command("refresh"))
        self.touch()
        return TriggerResponse(True, self.controller.display.status.text)


def main():
    rospy.init_node("gui")
    try:
        GuiNode()
    except (yamlio.InputError, ParamError) as exc:
        rospy.logfatal("gui: %s", exc)
        raise SystemExit(1)
    rospy.spin()
