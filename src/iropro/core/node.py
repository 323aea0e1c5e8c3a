"""iropro_core: the teaching core as a ROS node (a thin shell over iropro.core.session).

Every user operation is a service under ~ (docs/CORE_API.md lists them with their fields and
errors); plan execution is the actionlib server ~execute. The robot is reached only through its
own interfaces (iropro.baxter: joint states, enable state, per-arm trajectory action and joint
commands, the grippers' topics; robot_ros.py is the adapter), perception through an
iropro/Segment service, TF for the gripper tool frames, and the planner's plan service. Every
name is relative (or private), so the stack runs under a namespace.
"""
from __future__ import annotations

import os
import threading
import traceback

import actionlib
import rospy
import tf2_ros
from std_srvs.srv import Trigger, TriggerResponse

from .. import rosmsg, workcell, yamlio
from .. import msg as M
from .. import srv as S
from ..domain import DomainError, Predicate
from . import solving
from .errors import CoreError
from ..baxter.client import BaxterRobot
from .execution import PlanExecutor
from .from_recording import RecordingRefused
from .robot_ros import ARMS, GripperTargets, RosArms, RosRobot  # noqa: F401 (shelf uses them)
from .session import Reply, TeachingCore
from .store import Store, default_path


def ros_planner(service: str, margin: float):
    """The planner callable over /planner/plan: unreachable -> PlannerUnavailable, no answer in
    time_limit + margin -> PlannerTimeout. `optimal` asks for a shortest plan (the planner's A*
    gets `optimal_time_limit` s of the time limit, 0 = the node's default, then falls back)."""
    def plan(domain_pddl, problem_pddl, time_limit, optimal=False, optimal_time_limit=0.0):
        try:
            rospy.wait_for_service(service, timeout=2.0)
        except rospy.ROSException:
            raise solving.PlannerUnavailable(f"no service {service}") from None
        proxy = rospy.ServiceProxy(service, S.Plan)
        box = {}

        def call():
            try:
                box["res"] = proxy(domain_pddl=domain_pddl, problem_pddl=problem_pddl,
                                   time_limit=time_limit, optimal=bool(optimal),
                                   optimal_time_limit=float(optimal_time_limit))
            except Exception as exc:      # noqa: BLE001 (reported below)
                box["err"] = exc
        worker = threading.Thread(target=call, daemon=True)
        worker.start()
        worker.join(time_limit + margin)
        if worker.is_alive():
            raise solving.PlannerTimeout(f"{service} gave no answer in {time_limit + margin:.0f} s")
        if "err" in box:
            raise solving.PlannerUnavailable(f"{service} failed: {box['err']}")
        r = box["res"]
        return solving.PlannerReply(r.outcome, [(s.action, tuple(s.args)) for s in r.steps],
                                    r.message, list(r.warnings), list(r.unreachable_goals),
                                    list(r.impossible_actions), r.seconds, r.expanded_states,
                                    r.optimal)
    return plan


# --------------------------------------------------------------------------------------------
# Messages
# --------------------------------------------------------------------------------------------
def plan_result_msg(sol) -> M.PlanResult:
    m = M.PlanResult()
    if sol is None:
        return m
    m.problem, m.outcome, m.message = sol.problem, sol.outcome, sol.message
    m.steps = [rosmsg.plan_step_to_msg(s) for s in sol.steps]
    m.hints = [h.text for h in sol.hints]
    m.hint_kinds = [h.kind for h in sol.hints]
    m.warnings = list(sol.warnings)
    m.seconds, m.expanded_states = float(sol.seconds), int(sol.expanded_states)
    m.optimal_requested, m.optimal = bool(sol.optimal_requested), bool(sol.optimal)
    m.reach_checked, m.reach_seconds = bool(sol.reach_checked), float(sol.reach_seconds)
    m.at_edge = bool(getattr(sol, "at_edge", False))
    m.planner_domain_pddl, m.planner_problem_pddl = sol.domain_pddl, sol.problem_pddl
    return m


def _fill(res, reply: Reply):
    """Copy a Reply into whichever response fields exist."""
    res.success, res.message = True, reply.message
    for field, value in (("warnings", reply.warnings), ("description", reply.lines),
                         ("names", reply.names), ("keyframes", reply.keyframes),
                         ("notes", [f"{k}: {v}" for k, v in reply.notes.items()]),
                         ("files", reply.files)):
        if hasattr(res, field):
            setattr(res, field, value)
    if reply.action is not None and hasattr(res, "action"):
        res.action = rosmsg.action_to_msg(reply.action)
    if reply.problem is not None and hasattr(res, "problem"):
        res.problem = rosmsg.problem_to_msg(reply.problem)
    if reply.state is not None and hasattr(res, "state"):
        res.state = rosmsg.world_state_to_msg(reply.state)
    if reply.solution is not None:
        if hasattr(res, "plan"):
            res.plan = plan_result_msg(reply.solution)
        if hasattr(res, "result"):
            res.result = plan_result_msg(reply.solution)
    return res


def _given(req):
    """A ModelEdit's fact: the Predicate when given, else the text."""
    if req.fact.name:
        return Predicate(req.fact.name, tuple(req.fact.args), bool(req.fact.negated))
    return req.text


# --------------------------------------------------------------------------------------------
# The node
# --------------------------------------------------------------------------------------------
class CoreNode:
    def __init__(self):
        p = lambda n, d: rospy.get_param("~" + n, d)   # noqa: E731
        self.cell = workcell.load(p("workcell_file", "") or None)
        db_path = p("db_path", "") or default_path()
        tf_buffer = tf2_ros.Buffer()
        self._tf_listener = tf2_ros.TransformListener(tf_buffer)
        self.baxter = BaxterRobot(p("robot_namespace", "robot"),
                                  auto_enable=bool(p("enable_robot", True)),
                                  zero_g_timeout=float(p("zero_g_timeout", 1.0)))
        self.robot = RosRobot(self.cell, self.baxter,
                              p("segment_service", "tabletop_segmentation/segment"),
                              float(p("segment_timeout", 5.0)), tf_buffer,
                              trust_types=bool(p("trust_types", False)))
        self.arms = RosArms(self.robot, float(p("trajectory_margin", 10.0)),
                            float(p("goal_tolerance", 0.005)))
        self.speed_fraction = float(p("speed_fraction", self.cell.speed_fraction))
        self._kinematics = None      # loaded on first use (each holds a pybullet model)
        self._kinematics_lock = threading.Lock()
        self._learning_kinematics = None   # the learner's own (models are not thread-safe)
        saved = p("recordings_dir", "") or os.path.join(
            os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")), "iropro_recordings")
        library = p("recordings_dirs", [])
        if isinstance(library, str):
            library = [d for d in library.split(":") if d]
        if p("save_recordings", True):
            from .trajectory_log import TrajectoryLog
            self.robot.log = TrajectoryLog(saved, self.cell, self.baxter.names)
        self.core = TeachingCore(self.cell, Store(db_path), self.robot,
                                 ros_planner(p("planner_service", "planner/plan"),
                                             float(p("planner_call_margin", 5.0))),
                                 self._executor, p("domain_name", "iropro"),
                                 float(p("planner_time_limit", 10.0)),
                                 float(p("grasp_distance", 0.03)),
                                 kinematics=self._arm_models,
                                 optimal_time_limit=float(p("optimal_time_limit", 5.0)),
                                 max_replans=int(p("max_replans", 3)),
                                 recordings_dirs=[saved] + list(library),
                                 learning_kinematics=self._learning_models)
        self._publishers()
        self._services()
        self._targets = GripperTargets(self.robot, self.arms, self._arm_model,
                                       self.speed_fraction, self.cell.frame)
        self._server = actionlib.SimpleActionServer("~execute", M.ExecutePlanAction,
                                                    self._execute, auto_start=False)
        self._server.start()
        rospy.loginfo("iropro_core: database %s (schema %d), %d actions, %d problems",
                      db_path, self.core.store.schema_version,
                      len(self.core.store.action_names(self.core.domain_name)),
                      len(self.core.store.problem_names(self.core.domain_name)))

    def _arm_model(self, arm):
        """A new model of one arm (each holds a pybullet client), checked against the robot."""
        try:
            from ..kinematics import ArmKinematics
        except ImportError:
            raise CoreError("execution needs iropro.kinematics (the simulator's arm models), "
                            "which is not installed") from None
        try:
            k = ArmKinematics(arm)
        except ValueError as exc:
            raise CoreError(f"cannot load the arm models: {exc}") from None
        if list(k.joint_names) != list(self.robot.joint_names(arm)):
            raise CoreError(f"the {arm} arm model's joints {k.joint_names} are not "
                            f"{self.robot.joint_names(arm)}")
        return k

    def _arm_models(self):
        """Both arms' models, loaded on first use; shared by execution and the core's reach
        analysis (their IK is pure numpy, thread-safe)."""
        with self._kinematics_lock:
            if self._kinematics is None:
                self._kinematics = {a: self._arm_model(a) for a in ARMS}
            return self._kinematics

    def kinematics(self, arm):
        """Execution's model of one arm, loaded on first use."""
        return self._arm_models()[arm]

    def _learning_models(self):
        """Arm models for turning recordings into poses: a set of their own, since learning
        runs in a service thread while execution may use the others."""
        if self._learning_kinematics is None:
            self._learning_kinematics = {a: self._arm_model(a) for a in ARMS}
        return self._learning_kinematics

    def _executor(self, domain):
        kins = self._arm_models()
        self.robot.hold_all()        # a relaxed (teaching) arm does not follow trajectories
        return PlanExecutor(domain, self.core.vocabulary, kins, self.arms,
                            self.robot, self.speed_fraction)

    # ---- topics -------------------------------------------------------------------------------
    def _publishers(self):
        self.pub_world = rospy.Publisher("~world_state", M.WorldState, queue_size=1, latch=True)
        self.pub_action = rospy.Publisher("~current_action", M.ActionModel, queue_size=1,
                                          latch=True)
        self.pub_problem = rospy.Publisher("~current_problem", M.Problem, queue_size=1,
                                           latch=True)
        self.pub_plan = rospy.Publisher("~current_plan", M.PlanResult, queue_size=1, latch=True)

        def world(s):
            m = rosmsg.world_state_to_msg(s)
            m.header.stamp = rospy.Time.now()
            self.pub_world.publish(m)
        self.core.on_world = world
        self.core.on_action = lambda a: self.pub_action.publish(
            rosmsg.action_to_msg(a) if a is not None else M.ActionModel())
        self.core.on_problem = lambda p: self.pub_problem.publish(
            rosmsg.problem_to_msg(p) if p is not None else M.Problem())
        self.core.on_plan = lambda s: self.pub_plan.publish(plan_result_msg(s))
        if self.core.world is not None:
            world(self.core.world)
        for kind, pub in (("action", self.pub_action), ("problem", self.pub_problem)):
            name = getattr(self.core, f"current_{kind}")
            try:
                if name:
                    getattr(self.core, f"open_{kind}")(name)
                    continue
            except CoreError:
                pass
            pub.publish(M.ActionModel() if kind == "action" else M.Problem())

    # ---- services -----------------------------------------------------------------------------
    def _serve(self, name, srv_type, fn):
        response = srv_type._response_class

        def handle(req):
            res = response()
            try:
                reply = fn(req)
                _fill(res, reply)
                rospy.loginfo("%s: %s", name, reply.message)
            except (CoreError, DomainError, yamlio.InputError) as exc:
                res.success, res.message = False, str(exc)
                rospy.logwarn("%s refused: %s", name, exc)
            except Exception as exc:     # a bug must not take the node (and the session) down
                res.success, res.message = False, f"internal error in {name}: {exc}"
                rospy.logerr("%s: %s", name, traceback.format_exc())
            return res
        rospy.Service("~" + name, srv_type, handle)

    def _services(self):
        c = self.core
        A, E, P = S.ActionCommand, S.ModelEdit, S.ProblemCommand
        actions = {
            "list_actions": lambda r: c.list_actions(),
            "add_action": lambda r: c.add_action(r.action, r.arm or "left"),
            "open_action": lambda r: c.open_action(r.action),
            "save_action": lambda r: c.save_action(r.action),
            "quit_action": lambda r: c.quit_action(r.action),
            "rename_action": lambda r: c.rename_action(r.action, r.new_name),
            "copy_action": lambda r: c.copy_action(r.action, r.new_name),
            "delete_action": lambda r: c.delete_action(r.action),
            "detect_conditions": lambda r: c.detect_conditions(r.action, r.which),
            "generate_action": lambda r: c.generate_action(r.action),
            "start_demo": lambda r: c.start_demo(r.action, r.arm),
            "save_pose": lambda r: c.save_pose(r.arm, r.reference),
            "gripper": lambda r: c.gripper(r.arm, r.gripper_command, r.gripper_position),
            "stop_demo": lambda r: c.stop_demo(),
            "replay_demo": lambda r: c.replay_demo(r.action),
            "list_recordings": lambda r: c.list_recordings(),
        }
        for name, fn in actions.items():
            self._serve(name, A, fn)
        edits = {
            "add_condition": lambda r: c.edit_condition(r.target, r.section, _given(r), "add"),
            "delete_condition": lambda r: c.edit_condition(r.target, r.section, _given(r),
                                                           "delete"),
            "negate_condition": lambda r: c.edit_condition(r.target, r.section, _given(r),
                                                           "negate"),
            "change_type": lambda r: c.change_parameter_type(r.target, r.name, r.type),
            "add_initial_fact": lambda r: c.edit_initial_state(r.target, _given(r), "add"),
            "delete_initial_fact": lambda r: c.edit_initial_state(r.target, _given(r), "delete"),
            "add_goal": lambda r: c.edit_goal(r.target, _given(r), "add"),
            "delete_goal": lambda r: c.edit_goal(r.target, _given(r), "delete"),
            "change_object_type": lambda r: c.change_object_type(r.target, r.name, r.type),
        }
        for name, fn in edits.items():
            self._serve(name, E, fn)
        problems = {
            "list_problems": lambda r: c.list_problems(),
            "add_problem": lambda r: c.add_problem(r.problem),
            "open_problem": lambda r: c.open_problem(r.problem),
            "save_problem": lambda r: c.save_problem(r.problem),
            "quit_problem": lambda r: c.quit_problem(r.problem),
            "rename_problem": lambda r: c.rename_problem(r.problem, r.new_name),
            "copy_problem": lambda r: c.copy_problem(r.problem, r.new_name),
            "delete_problem": lambda r: c.delete_problem(r.problem),
            "detect_initial_state": lambda r: c.detect_initial_state(r.problem, r.use_model),
        }
        for name, fn in problems.items():
            self._serve(name, P, fn)
        self._serve("solve", S.Solve, lambda r: c.solve(r.problem, r.time_limit))
        self._serve("show_hints", S.Solve, lambda r: c.show_hints(r.problem))
        self._serve("detect_world", S.Detect, lambda r: c.detect_world())
        self._serve("export", S.Transfer, lambda r: c.export(
            r.paths[0] if r.paths else "", r.format or "json"))
        self._serve("import", S.Transfer, lambda r: c.import_(list(r.paths), r.format,
                                                              r.replace))
        rospy.Service("~learn_demo", S.LearnDemo, self._learn_demo)
        rospy.Service("~describe", S.Describe, self._describe)
        rospy.Service("~stop", Trigger, lambda r: TriggerResponse(True, c.stop().message))
        rospy.Service("~relax_arm", S.SetRelaxed, self._relax)
        rospy.Service("~execution_choice", S.ExecutionChoice, self._choose)

    def _learn_demo(self, req):
        res = S.LearnDemoResponse()
        try:
            res.path = self.core.recording_path(req.path)
            r = self.core.learn_recording(req.path, req.name, req.object_type)
            _fill(res, r)
            res.report = r.report
            rospy.loginfo("learn_demo: %s", r.message)
        except RecordingRefused as exc:
            res.success, res.message, res.refusal = False, str(exc), exc.kind
            rospy.logwarn("learn_demo refused (%s): %s", exc.kind, exc)
        except (CoreError, DomainError, yamlio.InputError) as exc:
            res.success, res.message, res.refusal = False, str(exc), "other"
            rospy.logwarn("learn_demo refused: %s", exc)
        except Exception as exc:         # a bug must not take the node down
            res.success, res.message, res.refusal = False, f"internal error in learn_demo: " \
                                                           f"{exc}", "other"
            rospy.logerr("learn_demo: %s", traceback.format_exc())
        return res

    def _describe(self, req):
        res = S.DescribeResponse()
        try:
            r = self.core.describe(req.problem)
            res.success, res.message, res.description = True, r.message, r.lines
            res.domain_pddl = r.files[0]
            res.problem_pddl = r.files[1] if len(r.files) > 1 else ""
        except (CoreError, DomainError) as exc:
            res.success, res.message = False, str(exc)
        return res

    def _relax(self, req):
        """Zero-gravity teaching on or off, through the robot's joint commands."""
        if req.arm not in ARMS:
            return S.SetRelaxedResponse(False, f"unknown arm '{req.arm}' (left or right)")
        try:
            return S.SetRelaxedResponse(True, self.robot.relax(req.arm, bool(req.relaxed)))
        except CoreError as exc:
            rospy.logwarn("relax_arm refused: %s", exc)
            return S.SetRelaxedResponse(False, str(exc))

    # ---- execution ----------------------------------------------------------------------------
    def _execute(self, goal):
        result = M.ExecutePlanResult()

        def feedback(p):
            self._server.publish_feedback(M.ExecutePlanFeedback(
                step=p.step, steps_total=p.steps_total, keyframe=p.keyframe,
                keyframes_total=p.keyframes_total, text=p.text, state=p.state,
                failure=p.failure, choices=list(p.choices),
                plan=[rosmsg.plan_step_to_msg(s) for s in p.plan]))
        steps = [rosmsg.plan_step_from_msg(s) for s in goal.steps]
        try:
            check = goal.check_perception or not goal.skip_perception_check
            out = self.core.execute(goal.problem, steps, check, feedback,
                                    self._server.is_preempt_requested,
                                    goal.on_failure or "replan", int(goal.max_replans))
        except (CoreError, DomainError) as exc:
            result.success, result.message = False, str(exc)
            rospy.logwarn("execute refused: %s", exc)
            self._server.set_aborted(result, result.message)
            return
        except Exception as exc:
            result.success, result.message = False, f"internal error in execute: {exc}"
            rospy.logerr("execute: %s", traceback.format_exc())
            self._server.set_aborted(result, result.message)
            return
        result.success, result.steps_done, result.message = out.success, out.steps_done, \
            out.message
        result.mismatches = rosmsg.predicates_to_msg(out.mismatches)
        result.recoveries = list(out.recoveries)
        result.replans = int(out.replans)
        final = out.perceived if (out.mismatches and out.perceived) else out.model
        if final is not None:
            result.final_state = rosmsg.world_state_to_msg(final)
        for r in out.recoveries:
            rospy.loginfo("execute: recovery: %s", r)
        rospy.loginfo("execute: %s", out.message)
        end_goal(self._server, result, out)

    def _choose(self, req):
        try:
            r = self.core.choose(req.choice)
            return S.ExecutionChoiceResponse(True, r.message)
        except CoreError as exc:
            return S.ExecutionChoiceResponse(False, str(exc))


def end_goal(server: actionlib.SimpleActionServer, result, out) -> None:
    """End an action goal the way its outcome says: preempted when the user cancelled it (the
    arm stopped where it was), succeeded, or aborted. `out` is any outcome with `cancelled`,
    `success` and `message` (plan execution here, shelf completion in iropro.shelf)."""
    if out.cancelled:
        server.set_preempted(result, out.message)
    elif out.success:
        server.set_succeeded(result, out.message)
    else:
        server.set_aborted(result, out.message)


def main():
    rospy.init_node("iropro_core")
    try:
        CoreNode()
    except (CoreError, yamlio.InputError) as exc:
        rospy.logfatal("iropro_core: %s", exc)
        raise SystemExit(1)
    rospy.spin()
