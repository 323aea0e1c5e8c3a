"""CoreClient over ROS: the core's services under /iropro_core/, its execute action, and the
shelf node's services. Converts replies to plain Python (iropro.rosmsg) for the controller."""
from __future__ import annotations

import threading
import time
from typing import Callable, Dict, Tuple

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from std_srvs.srv import Trigger

from .. import liveness
from .. import msg as M
from .. import srv as S
from .. import rosmsg
from .client import CoreClient, Reply
from .view import PlanView, ShelfProposal, ShelfView

ACTION_SERVICES = ("list_actions", "add_action", "open_action", "save_action", "quit_action",
                   "rename_action", "copy_action", "delete_action", "detect_conditions",
                   "generate_action", "start_demo", "save_pose", "gripper", "stop_demo",
                   "replay_demo", "list_recordings")
EDIT_SERVICES = ("add_condition", "delete_condition", "negate_condition", "change_type",
                 "add_initial_fact", "delete_initial_fact", "add_goal", "delete_goal",
                 "change_object_type")
PROBLEM_SERVICES = ("list_problems", "add_problem", "open_problem", "save_problem",
                    "quit_problem", "rename_problem", "copy_problem", "delete_problem",
                    "detect_initial_state")
SHELF_TYPES = {"select": S.SelectShelfArrangement, "specify": S.SpecifyShelfParameter,
               "confirm": S.ConfirmShelfArrangement}
STATUS_WORDS = {M.ShelfProposals.OK: "ok", M.ShelfProposals.EMPTY: "empty",
                M.ShelfProposals.BAD_PLACEMENT: "bad placement",
                M.ShelfProposals.CONFLICT: "conflict"}
SHELF_NAMES = ("rows", "columns", "stacks", "row_gap", "column_gap")


def service_types(core_ns: str) -> Dict[str, Tuple[str, type]]:
    out = {}
    for names, t in ((ACTION_SERVICES, S.ActionCommand), (EDIT_SERVICES, S.ModelEdit),
                     (PROBLEM_SERVICES, S.ProblemCommand)):
        for n in names:
            out[n] = (f"{core_ns}/{n}", t)
    out["solve"] = (f"{core_ns}/solve", S.Solve)
    out["show_hints"] = (f"{core_ns}/show_hints", S.Solve)
    out["detect_world"] = (f"{core_ns}/detect_world", S.Detect)
    out["describe"] = (f"{core_ns}/describe", S.Describe)
    out["learn_demo"] = (f"{core_ns}/learn_demo", S.LearnDemo)
    out["relax_arm"] = (f"{core_ns}/relax_arm", S.SetRelaxed)
    out["stop"] = (f"{core_ns}/stop", Trigger)
    out["execution_choice"] = (f"{core_ns}/execution_choice", S.ExecutionChoice)
    return out


def plan_view(m) -> PlanView:
    return PlanView(m.problem, m.outcome, m.message,
                    [rosmsg.plan_step_from_msg(s) for s in m.steps], list(m.hints),
                    list(m.hint_kinds), list(m.warnings), float(m.seconds))


def shelf_view(m) -> ShelfView:
    spec = {}
    for n in SHELF_NAMES:
        v = getattr(m.specified, n)
        if v != M.ShelfArrangement.UNSET:
            spec[n] = int(v)
    props = [ShelfProposal(int(p.rank), p.text, float(p.probability)) for p in m.proposals]
    selected = int(m.selected.rank) if m.has_selection else 0
    return ShelfView(STATUS_WORDS.get(m.status, str(m.status)), m.message, props, selected,
                     bool(m.confirmed), spec)


class RosCoreClient(CoreClient):
    def __init__(self, core_ns: str = "iropro_core", shelf_ns: str = "shelf",
                 wait: float = 2.0):
        self.core_ns = core_ns.rstrip("/")
        self.shelf_ns = shelf_ns.rstrip("/")
        self.wait = wait                # how long a service may be missing before "not running"
        self.types = service_types(self.core_ns)
        self._proxies: Dict[str, rospy.ServiceProxy] = {}
        self._lock = threading.Lock()
        self.executor = actionlib.SimpleActionClient(f"{self.core_ns}/execute",
                                                     M.ExecutePlanAction)
        self.watch_period = 0.5         # s between checks that the executing core is alive

    def _proxy(self, name: str, srv_type):
        with self._lock:
            p = self._proxies.get(name)
            if p is None:
                p = self._proxies[name] = rospy.ServiceProxy(name, srv_type)
            return p

    def call(self, service: str, **request) -> Reply:
        if service.startswith("shelf/"):
            return self._shelf(service[len("shelf/"):], request)
        if service not in self.types:
            return Reply(False, f"the GUI knows no core service '{service}'")
        name, srv_type = self.types[service]
        try:
            rospy.wait_for_service(name, timeout=self.wait)
        except rospy.ROSException:
            return Reply(False, f"the teaching core does not answer: no service {name} "
                                f"(is iropro_core running?)")
        try:
            res = self._proxy(name, srv_type)(srv_type._request_class(**request))
        except (rospy.ServiceException, rospy.ROSException, TypeError) as exc:
            return Reply(False, f"{name} failed: {exc}")
        return self._reply(service, res)

    def _reply(self, service: str, res) -> Reply:
        r = Reply(bool(getattr(res, "success", getattr(res, "ok", True))),
                  getattr(res, "message", ""))
        r.warnings = list(getattr(res, "warnings", []))
        r.description = list(getattr(res, "description", []))
        r.names = list(getattr(res, "names", []))
        r.notes = list(getattr(res, "notes", []))
        r.report = list(getattr(res, "report", []))
        a = getattr(res, "action", None)
        if a is not None and a.name:
            r.action = rosmsg.action_from_msg(a)
        p = getattr(res, "problem", None)
        if p is not None and p.name:
            r.problem = rosmsg.problem_from_msg(p)
        st = getattr(res, "state", None)
        if st is not None and st.landmarks:
            r.state = rosmsg.world_state_from_msg(st)
        for field in ("plan", "result"):
            m = getattr(res, field, None)
            if m is not None and isinstance(m, M.PlanResult) and (m.problem or m.outcome):
                r.plan = plan_view(m)
        return r

    def _shelf(self, name: str, request) -> Reply:
        srv_type = SHELF_TYPES.get(name)
        if srv_type is None:
            return Reply(False, f"the shelf node has no service '{name}'")
        full = f"{self.shelf_ns}/{name}"
        try:
            rospy.wait_for_service(full, timeout=self.wait)
            res = self._proxy(full, srv_type)(srv_type._request_class(**request))
        except rospy.ROSException:
            return Reply(False, f"the shelf node does not answer: no service {full}")
        except (rospy.ServiceException, TypeError) as exc:
            return Reply(False, f"{full} failed: {exc}")
        r = Reply(bool(res.success), res.message)
        if hasattr(res, "proposals") and res.success:
            r.shelf = shelf_view(res.proposals)
        if name == "confirm" and res.success and "poses" not in res.message:
            r.message = (f"{res.message}: {res.rows} x {res.columns} x {res.stacks} grid, "
                         f"{len(res.poses)} poses, "
                         f"{sum(1 for o in res.occupied_by if not o)} still to place")
        return r

    # ---- execution ----------------------------------------------------------------------------
    def execute(self, problem: str, check_perception: bool,
                done: Callable[[bool, str], None], on_failure: str = "replan") -> Reply:
        if not self.executor.wait_for_server(rospy.Duration(self.wait)):
            return Reply(False, f"the teaching core's {self.core_ns}/execute action is not "
                                f"running")

        once = threading.Lock()

        def report(success: bool, message: str) -> None:
            if once.acquire(blocking=False):      # the result or the watchdog, whichever first
                done(success, message)

        def finished(status, result):
            message = result.message if result is not None else \
                self.executor.get_goal_status_text()
            report(status == GoalStatus.SUCCEEDED and bool(result and result.success), message)

        server = liveness.server_node(self.executor)
        watch = liveness.NodeWatch(server) if server else None

        def watchdog():
            """A core that dies mid-execution sends no result: say so instead of waiting."""
            while not rospy.is_shutdown() and not once.locked():
                time.sleep(self.watch_period)
                if not once.locked() and watch.gone():
                    report(False, f"the teaching core ({server}) went away during the "
                                  f"execution; the robot finishes at most its current motion "
                                  f"and holds still. When the core is back, detect the scene "
                                  f"and plan again")
                    return

        self.executor.send_goal(M.ExecutePlanGoal(problem=problem,
                                                  check_perception=check_perception,
                                                  skip_perception_check=not check_perception,
                                                  on_failure=on_failure),
                                done_cb=finished)
        if watch is not None and watch.known:
            threading.Thread(target=watchdog, daemon=True, name="execution watchdog").start()
        return Reply(True, f"sent {problem}'s plan to the robot")

    def cancel_execution(self) -> None:
        try:
            if self.executor.get_state() in (GoalStatus.ACTIVE, GoalStatus.PENDING):
                self.executor.cancel_goal()
        except (actionlib.ActionException, AttributeError, rospy.ROSException):
            pass
