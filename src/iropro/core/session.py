"""TeachingCore: every user operation of iRoPro, as the GUI, scripts and tests see it.

One method per operation the study participants used (the activity logs' event kinds: add/open/
save/quit/rename/copy/delete an action, detect action conditions, change a type, start/stop/
replay a demonstration, add/delete/negate a condition, generate the action, add/open/save/quit a
problem, detect the initial state, add/delete initial facts and goal facts, solve, show hints,
execute). Each one
  * runs under one lock and in ONE database transaction (a crash loses at most that operation),
  * restores the in-memory session if it fails, and
  * returns a Reply (message, warnings, what changed) or raises CoreError with a sentence.
The node (iropro.core.node) maps each method to a service; nothing here imports rospy.

The robot is reached through a Robot object (detect landmarks, tool pose, joints, gripper) and a
planner callable; execution drivers come from an executor factory, so the same core runs on the
simulator, on hardware, or in unit tests. With arm models (kinematics) the core knows what each
action can reach (iropro.core.reach): it plans only steps the arms can do, says where each
action reaches, and seeds execution's IK with the solutions it found.
"""
from __future__ import annotations

import copy
import math
import os
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

from ..domain import (KIND_OBJECT, ActionModel, Domain, Landmark, PlanStep, Predicate,
                      Problem, UNKNOWN_TYPE, WorldState)
from .. import pddl, recording
from . import language, serialize, transfer
from .demonstration import Demonstration, DemonstrationRecorder
from .from_recording import (REENACTMENT, UNREACHABLE, RecordingRefused, after_object,
                             match_object, recorded_demonstration, renamed_objects)
from .editing import ActionEditor
from .errors import CoreError
from .execution import ExecutionResult, MentalModel, PlanExecutor, Progress
from .hints import PLANNER, Hint, HintFinder
from .inference import changed_facts, infer_action
from .keyframe_extraction import KeyframeExtractor, action_name_for
from .problems import ProblemEditor
from .reach import ProblemReach, ReachAnalysis
from .solving import (PLAN_FOUND, PlannerReply, PlannerUnavailable, Solution, Solver,
                      planning_problem)
from .store import Store
from .world import ObjectTracker, Perception, WorldStateBuilder

UPRIGHT_TOLERANCE = 0.006     # m: a learned object's perceived height vs its type's (upright)
SECTION_BEFORE = ("precondition", "preconditions", "before", "pre")
# what execution does when a step fails (ExecutePlan.on_failure) and the choices it offers
REPLAN, ASK, STOP, RETRY, CONTINUE = "replan", "ask", "stop", "retry", "continue"
CHOICES = (RETRY, CONTINUE, REPLAN, STOP)
SECTION_AFTER = ("effect", "effects", "after", "eff")


class Robot:
    """What the core needs from the robot (the node implements it over ROS).

    trusts_types: detect() returns landmarks whose types are right (simulator ground truth).
    """

    trusts_types = False

    def detect(self, expected: Sequence[Landmark] = ()) -> List:
        """The objects on the table: Landmarks, or world.Detected (with perception's note and
        support). expected: the objects the robot believes are there (a prior for perception,
        which confirms or refutes it)."""
        raise CoreError("no perception is connected")

    def tool_pose(self, arm: str):
        raise CoreError("no arm is connected")

    def joints(self, arm: str) -> List[float]:
        raise CoreError("no arm is connected")

    def gripper(self, arm: str, command: str, position: float) -> str:
        """Command the gripper; returns the held object's name when the robot knows it."""
        raise CoreError("no gripper is connected")

    def holds(self, arm: str) -> Optional[bool]:
        """Whether the gripper holds something after the last command (None: cannot tell)."""
        return None

    def start_recording(self) -> None:
        """Start logging the arms' joints and grippers continuously (a demonstration began)."""

    def stop_recording(self, stem: str) -> List[str]:
        """Stop logging and save what was logged as files named after `stem` (the recording
        format of iropro.recording, and whatever else the robot keeps, e.g. a rosbag); returns
        the files written. Robots that cannot log return no files."""
        return []


@dataclass
class Reply:
    message: str
    warnings: List[str] = field(default_factory=list)
    action: Optional[ActionModel] = None
    problem: Optional[Problem] = None
    state: Optional[WorldState] = None
    lines: List[str] = field(default_factory=list)        # English, for the GUI's text panel
    names: List[str] = field(default_factory=list)        # all actions / problems
    notes: Dict[str, str] = field(default_factory=dict)   # landmark -> why (type, place)
    keyframes: int = 0
    solution: Optional[Solution] = None
    files: List[str] = field(default_factory=list)
    # learning from a recording: what was found in it, kept and dropped
    report: List[str] = field(default_factory=list)


class TeachingCore:
    def __init__(self, cell, store: Store, robot: Optional[Robot] = None,
                 planner: Optional[Callable[[str, str, float], PlannerReply]] = None,
                 executor_factory: Optional[Callable[[Domain], PlanExecutor]] = None,
                 domain_name: str = "iropro", time_limit: float = 10.0,
                 grasp_distance: float = 0.03,
                 kinematics: Optional[Callable[[], Dict[str, object]]] = None,
                 optimal_time_limit: float = 5.0, max_replans: int = 3,
                 recordings_dirs: Sequence[str] = (),
                 learning_kinematics: Optional[Callable[[], Dict[str, object]]] = None):
        """kinematics: both arms' models (reach analysis; learning too unless
        learning_kinematics gives it models of its own)."""
        self.cell = cell
        self.store = store
        self.robot = robot or Robot()
        self.domain_name = domain_name
        self.vocabulary = cell.vocabulary()
        self.tracker = ObjectTracker()
        self.builder = WorldStateBuilder(cell, self.tracker)
        self.editor = ActionEditor(self.vocabulary)
        self.problem_editor = ProblemEditor(self.vocabulary, cell.static_facts)
        self.hint_finder = HintFinder(self.vocabulary,
                                      {a: arm.gripper for a, arm in cell.arms.items()})
        self.solver = Solver(planner or _no_planner, self.hint_finder, time_limit,
                             optimal_time_limit=optimal_time_limit)
        self._kinematics = kinematics
        self._reach: Optional[ReachAnalysis] = None
        self._reach_lock = threading.Lock()
        self.grasp_distance = grasp_distance
        self.max_replans = max_replans
        self._choice_lock = threading.Lock()
        self._waiting: Optional[threading.Event] = None
        self._choice = ""
        self.executor_factory = executor_factory
        self.kinematics = learning_kinematics or kinematics
        self.recordings_dirs = [d for d in recordings_dirs if d]
        self._learning = threading.Lock()
        self.recorder = DemonstrationRecorder(grasp_distance)
        self.world: Optional[WorldState] = None
        self.world_notes: Dict[str, str] = {}
        self.current_action = ""
        self.current_problem = ""
        self.busy = ""
        self._stop = threading.Event()
        self._lock = threading.RLock()
        # listeners: the node publishes on these
        self.on_world: Callable[[WorldState], None] = lambda s: None
        self.on_action: Callable[[Optional[ActionModel]], None] = lambda a: None
        self.on_problem: Callable[[Optional[Problem]], None] = lambda p: None
        self.on_plan: Callable[[Optional[Solution]], None] = lambda s: None
        self._restore()

    # =========================================================================================
    # plumbing
    # =========================================================================================
    def _restore(self) -> None:
        with self.store.transaction():
            if self.store.get_domain(self.domain_name) is None:
                self.store.put_domain(self.domain_name, {
                    "types": self.cell.types.parents,
                    "predicates": {p.name: list(p.param_types)
                                   for p in self.cell.predicates.values()},
                    "workcell": self.cell.source})
            self.tracker.load_dict(self.store.get_session("tracker", {}))
            serialize.recorder_from(self.recorder, self.store.get_session("recorder"))
            w = self.store.get_session("world")
            self.world = serialize.state_from(serialize.Located("database: session.world"), w,
                                              "world") if w else None
            self.current_action = self.store.get_session("current_action", "")
            self.current_problem = self.store.get_session("current_problem", "")

    def _save_session(self) -> None:
        self.store.put_session("tracker", self.tracker.to_dict())
        self.store.put_session("recorder", serialize.recorder_to(self.recorder))
        self.store.put_session("world", serialize.state_to(self.world))
        self.store.put_session("current_action", self.current_action)
        self.store.put_session("current_problem", self.current_problem)

    @contextmanager
    def _operation(self):
        """Lock + one transaction + the in-memory session restored if anything fails."""
        with self._lock:
            saved = (copy.deepcopy(self.tracker.to_dict()), serialize.recorder_to(self.recorder),
                     self.world, dict(self.world_notes), self.current_action,
                     self.current_problem)
            try:
                with self.store.transaction():
                    yield
                    self._save_session()
            except BaseException:
                tracker, recorder, world, notes, act, prob = saved
                self.tracker.load_dict(tracker)
                serialize.recorder_from(self.recorder, recorder)
                self.world, self.world_notes = world, notes
                self.current_action, self.current_problem = act, prob
                raise

    def domain(self) -> Domain:
        actions = [self._action(n) for n in self.store.action_names(self.domain_name)]
        return Domain(self.domain_name, self.cell.types, list(self.cell.predicates.values()),
                      actions)

    def _where(self, kind: str, name: str) -> serialize.Located:
        return serialize.Located(f"database: {kind} '{name}'")

    def _action(self, name: str) -> ActionModel:
        real = self._find(self.store.action_names(self.domain_name), name, "action")
        return serialize.action_from(self._where("action", real),
                                     self.store.get_action(self.domain_name, real), "")

    def _problem(self, name: str) -> Problem:
        real = self._find(self.store.problem_names(self.domain_name), name, "problem")
        return serialize.problem_from(self._where("problem", real),
                                      self.store.get_problem(self.domain_name, real), "")

    @staticmethod
    def _find(names: List[str], name: str, kind: str) -> str:
        for n in names:
            if n.lower() == (name or "").lower():
                return n
        if not name:
            raise CoreError(f"no {kind} given (and none is open)")
        raise CoreError(f"no {kind} named '{name}' ({kind}s: {', '.join(names) or 'none yet'})")

    def _put_action(self, a: ActionModel) -> None:
        self.store.put_action(self.domain_name, a.name, serialize.action_to(a))

    def _put_problem(self, p: Problem) -> None:
        self.store.put_problem(self.domain_name, p.name, serialize.problem_to(p))

    def _new_name(self, name: str, kind: str, existing: List[str]) -> str:
        name = (name or "").strip()
        if not transfer.NAME_RE.match(name):
            raise CoreError(f"'{name}' cannot be {kind} name: use one word of letters, digits, "
                            f"'-' and '_' starting with a letter (e.g. move-vacuum)")
        if name.lower() in {"not", "and", "or", "define"}:
            raise CoreError(f"'{name}' is a PDDL keyword and cannot be {kind} name")
        clash = [n for n in existing if n.lower() == name.lower()]
        if clash:
            raise CoreError(f"there is already {kind} named '{clash[0]}'")
        return name

    def _latest_demo(self, action: str):
        row = self.store.latest_demonstration(self.domain_name, action)
        if row is None:
            return None, None, {}
        demo_id, data = row
        demo, bindings = serialize.demonstration_from(self._where("demonstration", action),
                                                      data, "")
        return demo_id, demo, bindings

    def _action_reply(self, a: ActionModel, message: str, warnings=()) -> Reply:
        _, demo, bindings = self._latest_demo(a.name)
        lines = language.describe_action(self.vocabulary, a)
        if bindings:
            lines.append("demonstrated with: " + ", ".join(
                f"{language.strip(k)} = {v}" for k, v in bindings.items()))
        lines += self.reach_lines(a, demo, bindings)
        return Reply(message, list(warnings), action=a, lines=lines,
                     names=self.store.action_names(self.domain_name),
                     keyframes=len(a.keyframes))

    def _problem_reply(self, p: Problem, message: str, warnings=()) -> Reply:
        return Reply(message, list(warnings), problem=p,
                     lines=language.describe_problem(self.vocabulary, p),
                     names=self.store.problem_names(self.domain_name))

    # ---- reach -------------------------------------------------------------------------------
    def reach_analysis(self) -> Optional[ReachAnalysis]:
        """The session's reach analysis, once arm models are there (None without them)."""
        if self._reach is None and self._kinematics is not None:
            try:
                kin = self._kinematics()
            except CoreError:
                return None
            if kin:
                self._reach = ReachAnalysis(self.cell, kin, grasp_distance=self.grasp_distance)
        return self._reach

    def problem_reach(self, domain: Domain, problem: Problem) -> Optional[ProblemReach]:
        """Reach of every action over a problem's landmarks (None: no geometry or no arms)."""
        analysis = self.reach_analysis()
        if analysis is None or not any(lm.kind == "object" for lm in problem.landmarks.values()):
            return None
        prob, _ = planning_problem(domain, problem)
        prob.landmarks = problem.landmarks
        with self._reach_lock:
            return analysis.analyse(domain.actions, prob, self.cell.types)

    def reach_lines(self, a: ActionModel, demo=None, bindings=None) -> List[str]:
        """Where the action reaches, in English, for an object like its demonstrated one."""
        analysis = self.reach_analysis()
        if analysis is None or not a.keyframes:
            return []
        sample = None
        if demo is not None and demo.before is not None and bindings:
            obj = bindings.get("?obj") or next(iter(bindings.values()), "")
            sample = demo.before.landmarks.get(obj)
        phrase = self.hint_finder.gripper(a).split(" (")[0]
        try:
            with self._reach_lock:
                return analysis.describe(a, sample, self.cell.types, phrase)
        except Exception as exc:      # noqa: BLE001 - a panel line must not fail the operation
            return [f"reach of {a.name} not known: {exc}"]

    def _refuse_if_busy(self, what: str) -> None:
        if self.busy:
            raise CoreError(f"cannot {what} while {self.busy}: wait for it or stop it")

    # ---- perception --------------------------------------------------------------------------
    def _perceive(self, among=None, expected: Optional[Sequence[Landmark]] = None) -> Perception:
        """A detection, typed and named. expected: what the robot believes is on the table (by
        default its last world state), passed to perception as a prior."""
        if expected is None:
            expected = [lm for lm in (self.world.landmarks.values() if self.world else ())
                        if lm.kind == KIND_OBJECT]
        boxes = self.robot.detect(list(expected))
        return self.builder.build(boxes, trust_types=self.robot.trusts_types, among=among)

    def _perceive_following(self, objects: Sequence[Landmark]) -> WorldState:
        """For execution checks: names follow the mental model, then a fresh detection with
        the model as perception's prior. Only the model's objects may lend their names: an
        object remembered from an earlier scene, last seen where this plan has just put one of
        its own, must not take the detection (demo_scenarios' build-house: the base set on posB
        was named after a base an earlier scenario had left there, and the plan's base was
        reported missing)."""
        with self._lock:
            self.tracker.follow(objects)
            return self._perceive(among=[lm.name for lm in objects],
                                  expected=list(objects)).state

    # =========================================================================================
    # world
    # =========================================================================================
    def detect_world(self) -> Reply:
        with self._operation():
            p = self._perceive()
            self.world, self.world_notes = p.state, p.notes
        self.on_world(self.world)
        return Reply(f"detected {len(p.state.landmarks)} landmarks, {len(p.state.facts)} facts",
                     p.warnings, state=p.state, notes=p.notes,
                     lines=language.describe_state(self.vocabulary, p.state, with_reasons=True))

    # =========================================================================================
    # actions
    # =========================================================================================
    def list_actions(self) -> Reply:
        names = self.store.action_names(self.domain_name)
        return Reply(f"{len(names)} actions", names=names)

    def add_action(self, name: str, arm: str = "left") -> Reply:
        _check_arm(arm)
        with self._operation():
            name = self._new_name(name, "an action", self.store.action_names(self.domain_name))
            a = ActionModel(name, arm=arm)
            self._put_action(a)
            self.current_action = name
        self.on_action(a)
        return self._action_reply(a, f"new action {name} on the {arm} arm: demonstrate it")

    def open_action(self, name: str) -> Reply:
        with self._operation():
            a = self._action(name)
            self.current_action = a.name
        self.on_action(a)
        return self._action_reply(a, f"opened {a.name}")

    def save_action(self, name: str = "") -> Reply:
        """Everything is already stored; saving checks the action and says what is missing."""
        with self._operation():
            a = self._action(name or self.current_action)
            warnings = self.editor.problems(a)
            if not a.keyframes:
                warnings.append(f"{a.name} has no demonstrated motion yet")
            if not a.effects:
                warnings.append(f"{a.name} has no effects, so the planner never needs it")
        return self._action_reply(a, f"{a.name} is saved", warnings)

    def quit_action(self, name: str = "") -> Reply:
        with self._operation():
            a = self._action(name or self.current_action)
            if self.recorder.active and self.recorder.demo.action == a.name:
                raise CoreError(f"a demonstration of {a.name} is running: stop it first")
            self.current_action = ""
        self.on_action(None)
        return Reply(f"closed {a.name}", names=self.store.action_names(self.domain_name))

    def rename_action(self, name: str, new_name: str) -> Reply:
        with self._operation():
            a = self._action(name or self.current_action)
            if self.recorder.active and self.recorder.demo.action == a.name:
                raise CoreError(f"a demonstration of {a.name} is running: stop it first")
            others = [n for n in self.store.action_names(self.domain_name) if n != a.name]
            new = self._new_name(new_name, "an action", others)
            old, a.name = a.name, new
            self.store.rename_action(self.domain_name, old, new, serialize.action_to(a))
            if self.current_action == old:
                self.current_action = new
        self.on_action(a)
        return self._action_reply(a, f"renamed {old} to {new}")

    def copy_action(self, name: str, new_name: str) -> Reply:
        with self._operation():
            a = self._action(name or self.current_action)
            new = self._new_name(new_name, "an action", self.store.action_names(self.domain_name))
            old = a.name
            a.name = new
            self._put_action(a)
            _, demo, bindings = self._latest_demo(old)
            if demo is not None:
                demo.action = new
                self.store.add_demonstration(self.domain_name, new,
                                             serialize.demonstration_to(demo, bindings))
            self.current_action = new
        self.on_action(a)
        return self._action_reply(a, f"copied {old} to {new} (with its demonstration)")

    def delete_action(self, name: str) -> Reply:
        with self._operation():
            a = self._action(name or self.current_action)
            if self.recorder.active and self.recorder.demo.action == a.name:
                raise CoreError(f"a demonstration of {a.name} is running: stop it first")
            self.store.delete_action(self.domain_name, a.name)
            if self.current_action == a.name:
                self.current_action = ""
        self.on_action(None)
        return Reply(f"deleted {a.name} and its demonstrations",
                     names=self.store.action_names(self.domain_name))

    # ---- conditions from perception -----------------------------------------------------------
    def detect_conditions(self, name: str, which: str) -> Reply:
        """Capture the before-state ('precondition') or the after-state ('effect') of the
        action's demonstration from perception; shows the conditions they imply."""
        w = (which or "").strip().lower()
        if w not in SECTION_BEFORE + SECTION_AFTER:
            raise CoreError(f"detect conditions for 'precondition' or 'effect', got '{which}'")
        with self._operation():
            a = self._action(name or self.current_action)
            if self.recorder.active:
                raise CoreError("a demonstration is running: its start and stop capture the "
                                "states; stop it first")
            p = self._perceive()
            self.world, self.world_notes = p.state, p.notes
            demo_id, demo, bindings = self._latest_demo(a.name)
            if demo is None:
                demo = Demonstration(a.name, a.arm)
            if w in SECTION_BEFORE:
                demo.before = p.state
            else:
                demo.after = p.state
            data = serialize.demonstration_to(demo, bindings)
            if demo_id is None:
                self.store.add_demonstration(self.domain_name, a.name, data)
            else:
                self.store.update_demonstration(demo_id, data)
        self.on_world(self.world)
        lines = language.describe_state(self.vocabulary, p.state, with_reasons=True)
        if demo.complete:
            pre, eff = changed_facts(demo.before, demo.after)
            lines = ["would infer, when: "
                     + ("; ".join(language.facts(self.vocabulary, pre)) or "nothing"),
                     "would infer, then: "
                     + ("; ".join(language.facts(self.vocabulary, eff)) or "nothing")] + lines
        what = "before" if w in SECTION_BEFORE else "after"
        return Reply(f"captured the {what}-state of {a.name}: {len(p.state.facts)} facts",
                     p.warnings, action=a, state=p.state, lines=lines, notes=p.notes)

    # ---- demonstration ------------------------------------------------------------------------
    def start_demo(self, name: str = "", arm: str = "") -> Reply:
        with self._operation():
            self._refuse_if_busy("start a demonstration")
            a = self._action(name or self.current_action)
            arm = _check_arm(arm or a.arm)
            p = self._perceive()
            self.recorder.start(a.name, arm, p.state)
            self.world, self.world_notes = p.state, p.notes
            self.current_action = a.name
            if arm != a.arm:
                a.arm = arm
                self._put_action(a)
        warnings = list(p.warnings)
        start = getattr(self.robot, "start_recording", None)    # robots that cannot log lack it
        if start is not None:
            try:
                start()
            except (OSError, ImportError, CoreError) as exc:   # the demonstration goes on
                warnings.append(f"the motion will not be saved as a recording: {exc}")
        self.on_world(self.world)
        return Reply(f"demonstrating {a.name} on the {arm} arm: move the arm and save poses",
                     warnings, action=a, state=p.state, notes=p.notes,
                     lines=language.describe_state(self.vocabulary, p.state, with_reasons=True))

    def save_pose(self, arm: str = "", reference: str = "") -> Reply:
        with self._operation():
            if not self.recorder.active:
                raise CoreError("no demonstration is running: start one first")
            arm = _check_arm(arm or self.recorder.demo.arm)
            pose = self.robot.tool_pose(arm)
            joints = self.robot.joints(arm)
            kf = self.recorder.save_pose(arm, pose, joints, reference)
            n = len(self.recorder.demo.keyframes)
        how = "chosen" if reference else "nearest"
        d = (sum(v * v for v in kf.position)) ** 0.5
        return Reply(f"pose {n} saved on the {arm} arm, relative to {kf.reference} "
                     f"({how}; {d * 100:.1f} cm from its top centre)", keyframes=n)

    def gripper(self, arm: str = "", command: str = "", position: float = 0.0) -> Reply:
        """Open/close the gripper; during a demonstration this is also a recorded step."""
        with self._operation():
            if not arm:
                if not self.recorder.active:
                    raise CoreError("say which arm's gripper (left or right)")
                arm = self.recorder.demo.arm
            _check_arm(arm)
            if command not in ("open", "close"):
                raise CoreError(f"gripper command must be open or close, got '{command}'")
            if not isinstance(position, (int, float)) or not 0.0 <= position <= 100.0:
                raise CoreError(f"gripper position must be from 0 (closed) to 100 (open) %, "
                                f"got {position!r}")
            if command == "open" and not position:
                position = 100.0
            hint = self.robot.gripper(arm, command, position)
            warnings = []
            if command == "close" and self.robot.holds(arm) is False:
                warnings.append(f"the {arm} gripper closed but holds nothing: put it on the "
                                f"object and close it again")
            if not self.recorder.active:
                return Reply(f"{arm} gripper: {command}", warnings)
            pose = self.robot.tool_pose(arm)
            if warnings:
                pose = None             # nothing was taken: do not pretend the object moves
            self.recorder.gripper(arm, command, position, pose, hint)
            n = len(self.recorder.demo.keyframes)
            held = self.recorder.holding(arm)
        what = f", holding {held}" if held else ""
        return Reply(f"gripper step {n}: {arm} {command}{what}", warnings, keyframes=n)

    def stop_demo(self) -> Reply:
        with self._operation():
            if not self.recorder.active:
                raise CoreError("no demonstration is running")
            # The scene after a demonstration holds the objects it started with: the carried
            # one is where the hand left it, and an object remembered from an earlier scene
            # must not take its name (that would turn "obj moved" into two objects).
            self.tracker.follow(self.recorder.estimates())
            p = self._perceive(among=self.recorder.object_names() or None)
            demo = self.recorder.stop(p.state)
            self.world, self.world_notes = p.state, p.notes
            self.store.add_demonstration(self.domain_name, demo.action,
                                         serialize.demonstration_to(demo, {}))
            a = self._action(demo.action)
        self.on_world(self.world)
        files, saved = self._save_recording(demo.action)
        pre, eff = changed_facts(demo.before, demo.after)
        lines = ["would infer, when: "
                 + ("; ".join(language.facts(self.vocabulary, pre)) or "nothing"),
                 "would infer, then: "
                 + ("; ".join(language.facts(self.vocabulary, eff)) or "nothing")]
        return Reply(f"demonstration of {demo.action} stopped: {len(demo.keyframes)} keyframes; "
                     f"generate the action to use it{saved}", demo.notes + p.warnings, action=a,
                     state=p.state, lines=lines, keyframes=len(demo.keyframes), notes=p.notes,
                     files=files)

    def _save_recording(self, action: str):
        """The continuous recording of the demonstration that just stopped, as files (a failure
        to write them is said, the demonstration itself is kept)."""
        stop = getattr(self.robot, "stop_recording", None)
        if stop is None:
            return [], ""
        try:
            files = stop(action)
        except (OSError, CoreError) as exc:
            return [], f" (its motion could not be saved: {exc})"
        if not files:
            return [], ""
        return files, "; its motion is saved as " + ", ".join(files)

    def generate_action(self, name: str = "") -> Reply:
        """Infer parameters, preconditions and effects from the latest demonstration."""
        with self._operation():
            a = self._action(name or self.current_action)
            demo_id, demo, _ = self._latest_demo(a.name)
            if demo is None:
                raise CoreError(f"{a.name} has not been demonstrated yet: start a demonstration")
            inf = infer_action(a.name, demo, self.vocabulary)
            inf.action.arm = demo.arm
            self._put_action(inf.action)
            self.store.update_demonstration(demo_id,
                                            serialize.demonstration_to(demo, inf.bindings))
            self.current_action = a.name
        self.on_action(inf.action)
        replaced = " (replacing its previous conditions)" if a.preconditions or a.effects else ""
        return self._action_reply(inf.action, f"generated {a.name} from its demonstration"
                                              f"{replaced}", inf.notes)

    def replay_demo(self, name: str = "") -> Reply:
        """Replay the latest demonstration at once on the scene as perceived now."""
        with self._operation():
            self._refuse_if_busy("replay")
            if self.recorder.active:
                raise CoreError("stop the demonstration before replaying it")
            a = self._action(name or self.current_action)
            _, demo, _ = self._latest_demo(a.name)
            if demo is None or not demo.keyframes:
                raise CoreError(f"{a.name} has no demonstration to replay")
            p = self._perceive()
            self.world, self.world_notes = p.state, p.notes
            executor = self._executor()
            self.busy = f"replaying {a.name}"
        self.on_world(self.world)
        try:
            result = executor.replay(demo.keyframes, MentalModel(p.state), a.name)
        finally:
            self.busy = ""
        with self._operation():
            self.world = result.model
            self.tracker.follow(result.model.landmarks.values())
        self.on_world(self.world)
        if not result.success:
            raise CoreError(result.message)
        return Reply(result.message, state=p.state, keyframes=len(demo.keyframes))

    # ---- learning from a recording ----------------------------------------------------------
    def learn_recording(self, path: str, name: str = "", object_type: str = "") -> Reply:
        """A new action from a recorded demonstration (a CSV of iropro.recording's format).

        The keyframes a person would have saved are found in the recording
        (keyframe_extraction); the scene is detected (the recording's object must stand where
        the recording grasps it); the robot re-enacts the keyframes on it, each relative to its
        landmark, so the object is really moved; the scene is detected again, and the action's
        conditions are inferred from the two states as for any demonstration. Refusals are
        RecordingRefused, whose kind says why (malformed, truncated, no_grasp, two_arms,
        several_moves, scene, unreachable)."""
        path = self.recording_path(path)
        self._refuse_if_busy("learn from a recording")
        with self._learning:              # one learner at a time (the arm models are shared)
            return self._learn_recording(path, name, object_type)

    def _learn_recording(self, path: str, name: str, object_type: str) -> Reply:
        try:
            rec = recording.read_csv(path)
            extractor = KeyframeExtractor(self.cell, self._arm_models())
            ext = extractor.extract(rec, object_type)
        except recording.RecordingError as exc:
            raise RecordingRefused(exc.kind, str(exc)) from None
        with self._operation():
            self._refuse_if_busy("learn from a recording")
            if self.recorder.active:
                raise CoreError("a demonstration is running: stop it before learning from a "
                                "recording")
            existing = self.store.action_names(self.domain_name)
            if name:
                name = self._new_name(name, "an action", existing)
            else:
                name = self._free_name(action_name_for(path), existing)
            p = self._perceive()
            obj = match_object(ext, p.state, self.cell.perception["on_position_threshold"])
            learn_type = object_type or (obj.type if obj.type in self.cell.object_types
                                         else ext.object_type)
            notes: List[str] = []
            if not object_type and learn_type != ext.object_type:
                notes.append(f"perception sees a {learn_type} where the recording grasps (its "
                             f"name or gripper suggested a {ext.object_type}): learned for a "
                             f"{learn_type}")
            if learn_type != ext.object_type:
                try:
                    ext = extractor.extract(rec, learn_type)
                except recording.RecordingError as exc:
                    raise RecordingRefused(exc.kind, str(exc)) from None
            if obj.type != learn_type:
                # perception could not tell (or was told otherwise): the recording says what
                # it is, as a user's "change type to" would
                notes.append(f"perception sees {obj.name} as {obj.type}: taken as a "
                             f"{learn_type}, the recording's object")
                self.tracker.override_type(obj.name, learn_type)
                p = self.builder.build(renamed_objects(p.state, obj, obj.name, learn_type),
                                       trust_types=True, keep_names=True)
                obj = p.state.landmarks[obj.name]
            self.world, self.world_notes = p.state, p.notes
            demo, more = recorded_demonstration(ext, name, self.cell, obj,
                                                self.recorder.grasp_distance)
            notes += more
            executor = self._executor()
            self.busy = f"re-enacting {os.path.basename(path)}"
        self.on_world(self.world)
        try:
            result = executor.replay(demo.keyframes, MentalModel(p.state), name)
        finally:
            self.busy = ""
        with self._operation():
            self.world = result.model
            self.tracker.follow(result.model.landmarks.values())
            if not result.success:
                kind = "cancelled" if result.cancelled else UNREACHABLE
                raise RecordingRefused(kind, f"the robot could not re-enact the recording on "
                                             f"this scene, so nothing was learned: "
                                             f"{result.message}")
            after = self._perceive(among=[n for n, lm in p.state.landmarks.items()
                                          if lm.kind == "object"] or None)
            after = self._after_recording(after, result.model.landmarks[obj.name], obj,
                                          learn_type, ext)
            self.world, self.world_notes = after.state, after.notes
            demo.before, demo.after = p.state, after.state
            demo.notes += notes
            inf = infer_action(name, demo, self.vocabulary)
            inf.action.arm = demo.arm
            self._put_action(inf.action)
            self.store.add_demonstration(self.domain_name, name,
                                         serialize.demonstration_to(demo, inf.bindings))
            self.current_action = name
        self.on_world(self.world)
        self.on_action(inf.action)
        reply = self._action_reply(
            inf.action, f"learned {name} from {os.path.basename(path)}: {len(ext.steps)} "
                        f"keyframes on the {ext.arm} arm ({len(ext.dropped)} candidates "
                        f"dropped)", p.warnings + after.warnings + notes + inf.notes)
        reply.report = ext.report()
        reply.state = after.state
        return reply

    def _after_recording(self, after, expected, obj, learn_type: str, ext):
        """The scene after a re-enactment, with the recording's object under its name (the
        tracker may have named it anew: its perceived type changed with its pose), and checked:
        it must stand upright where the recording put it, else nothing is learned."""
        threshold = self.cell.perception["on_position_threshold"]
        found = after_object(after.state, expected, threshold)
        what = f"the {learn_type} ({obj.name})"
        if found is None:
            raise RecordingRefused(REENACTMENT, f"after the re-enactment perception sees no "
                                                f"object where the robot put {what}: nothing was "
                                                f"learned")
        height = self.cell.object_types[learn_type].size[2]
        if abs(found.size[2] - height) > UPRIGHT_TOLERANCE:
            raise RecordingRefused(REENACTMENT, f"after the re-enactment {what} does not stand "
                                                f"upright (perception sees a box "
                                                f"{found.size[2] * 100:.1f} cm tall, a "
                                                f"{learn_type} is {height * 100:.1f} cm): "
                                                f"nothing was learned")
        self.tracker.merge(obj.name, found.name)
        fixed = self.builder.build(renamed_objects(after.state, found, obj.name, learn_type),
                                   trust_types=True, keep_names=True)
        fixed.warnings = after.warnings + fixed.warnings
        place = min(self.cell.positions, key=lambda n: math.hypot(
            self.cell.positions[n][0] - ext.release_point[0],
            self.cell.positions[n][1] - ext.release_point[1]))
        if not fixed.state.holds(Predicate("on", (obj.name, place))):
            sits = [f for f in fixed.state.facts if f.name == "on" and f.args[0] == obj.name]
            where = ", ".join(self.vocabulary.english(f) for f in sits) or \
                "on no table position or object"
            raise RecordingRefused(REENACTMENT, f"after the re-enactment {what} is not on "
                                                f"{place}, where the recording put it "
                                                f"(perception: {where}): nothing was learned")
        return fixed

    def list_recordings(self) -> Reply:
        """The recordings (.csv) in the recordings folders, to learn from."""
        files = []
        for d in self.recordings_dirs:
            try:
                files += sorted(os.path.join(d, f) for f in os.listdir(d)
                                if f.lower().endswith(".csv"))
            except OSError:
                continue
        where = ", ".join(self.recordings_dirs) or "no folder"
        return Reply(f"{len(files)} recording{'s' if len(files) != 1 else ''} in {where}",
                     names=files)

    def recording_path(self, path: str) -> str:
        """A recording's file: as given, or a bare name found in the recordings folders."""
        path = (path or "").strip()
        if not path:
            raise RecordingRefused(recording.MALFORMED, "no recording given: name a .csv file")
        if os.path.isabs(path) or os.path.exists(path):
            return path
        for d in self.recordings_dirs:
            candidate = os.path.join(d, path)
            if os.path.exists(candidate):
                return candidate
        return path

    def _arm_models(self) -> Dict[str, object]:
        if self.kinematics is None:
            raise CoreError("no arm models are connected: the recording's joints cannot be "
                            "turned into gripper poses")
        return self.kinematics()

    @staticmethod
    def _free_name(base: str, existing: Sequence[str]) -> str:
        taken = {n.lower() for n in existing}
        if base.lower() not in taken:
            return base
        k = 2
        while f"{base}-{k}".lower() in taken:
            k += 1
        return f"{base}-{k}"

    # ---- editing ------------------------------------------------------------------------------
    def edit_condition(self, name: str, section: str, given, op: str = "add") -> Reply:
        """op: add, delete (remove) or negate a precondition or effect (Predicate or English)."""
        with self._operation():
            a = self._action(name or self.current_action)
            _, _, bindings = self._latest_demo(a.name)
            if op == "add":
                e = self.editor.add(a, section, given, bindings)
            elif op in ("delete", "remove"):
                e = self.editor.remove(a, section, given, bindings)
            elif op == "negate":
                e = self.editor.negate(a, section, given, bindings)
            else:
                raise CoreError(f"unknown condition operation '{op}' (add, delete, negate)")
            self._put_action(e.action)
        self.on_action(e.action)
        return self._action_reply(e.action, e.message, e.warnings)

    def change_parameter_type(self, name: str, parameter: str, new_type: str) -> Reply:
        with self._operation():
            a = self._action(name or self.current_action)
            e = self.editor.set_type(a, parameter, new_type)
            self._put_action(e.action)
        self.on_action(e.action)
        return self._action_reply(e.action, e.message, e.warnings)

    # =========================================================================================
    # problems
    # =========================================================================================
    def list_problems(self) -> Reply:
        names = self.store.problem_names(self.domain_name)
        return Reply(f"{len(names)} problems", names=names)

    def add_problem(self, name: str) -> Reply:
        with self._operation():
            if not self.store.action_names(self.domain_name):
                raise CoreError("teach an action first: a problem is solved with the actions "
                                "the robot knows")
            name = self._new_name(name, "a problem", self.store.problem_names(self.domain_name))
            p = Problem(name, self.domain_name)
            self._put_problem(p)
            self.current_problem = name
        self.on_problem(p)
        return self._problem_reply(p, f"new problem {name}: detect its initial state")

    def open_problem(self, name: str) -> Reply:
        with self._operation():
            p = self._problem(name)
            self.current_problem = p.name
            plan = self.store.latest_plan(self.domain_name, p.name)
        self.on_problem(p)
        r = self._problem_reply(p, f"opened {p.name}")
        if plan:
            r.solution = serialize.solution_from(self._where("plan", p.name), plan, "")
            self.on_plan(r.solution)
        return r

    def save_problem(self, name: str = "") -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            warnings = []
            if not p.objects:
                warnings.append(f"{p.name} has no objects: detect its initial state")
            if not p.goal:
                warnings.append(f"{p.name} has no goal yet")
        return self._problem_reply(p, f"{p.name} is saved", warnings)

    def quit_problem(self, name: str = "") -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            self.current_problem = ""
        self.on_problem(None)
        return Reply(f"closed {p.name}", names=self.store.problem_names(self.domain_name))

    def rename_problem(self, name: str, new_name: str) -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            others = [n for n in self.store.problem_names(self.domain_name) if n != p.name]
            new = self._new_name(new_name, "a problem", others)
            old, p.name = p.name, new
            self.store.rename_problem(self.domain_name, old, new, serialize.problem_to(p))
            if self.current_problem == old:
                self.current_problem = new
        self.on_problem(p)
        return self._problem_reply(p, f"renamed {old} to {new}")

    def copy_problem(self, name: str, new_name: str) -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            new = self._new_name(new_name, "a problem", self.store.problem_names(self.domain_name))
            old, p.name = p.name, new
            self._put_problem(p)
            self.current_problem = new
        self.on_problem(p)
        return self._problem_reply(p, f"copied {old} to {new}")

    def delete_problem(self, name: str) -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            self.store.delete_problem(self.domain_name, p.name)
            if self.current_problem == p.name:
                self.current_problem = ""
        self.on_problem(None)
        return Reply(f"deleted {p.name} and its plans",
                     names=self.store.problem_names(self.domain_name))

    def detect_initial_state(self, name: str = "", use_model: bool = False) -> Reply:
        """Objects and initial facts from perception, or (use_model) from the robot's world
        model, e.g. where the last execution left things (thesis 7.4.1)."""
        with self._operation():
            p = self._problem(name or self.current_problem)
            if use_model:
                if self.world is None:
                    raise CoreError("the robot has no world model yet: detect the scene")
                state, warnings, notes = self.world, [], dict(self.world_notes)
            else:
                perc = self._perceive()
                self.world, self.world_notes = perc.state, perc.notes
                state, warnings, notes = perc.state, perc.warnings, perc.notes
            e = self.problem_editor.redetect(p, state)
            self._put_problem(e.problem)
            self.current_problem = p.name
        self.on_world(self.world)
        self.on_problem(e.problem)
        r = self._problem_reply(e.problem, e.message, warnings + e.warnings)
        r.state, r.notes = state, notes
        r.lines += language.describe_state(self.vocabulary, state, with_reasons=True)
        r.lines += self._reach_summary(e.problem)
        return r

    def _reach_summary(self, p: Problem) -> List[str]:
        """Work out the new scene's reach now (the solve that follows finds it cached)."""
        try:
            reach = self.problem_reach(self.domain(), p)
        except Exception as exc:      # noqa: BLE001 - detection itself worked
            return [f"reach not worked out: {exc}"]
        if reach is None:
            return []
        n = sum(len(r.holds.get(g.number, ())) for r in reach.actions.values() for g in r.groups)
        return [f"reach: {len(reach.actions)} actions checked over {len(reach.columns)} "
                f"positions and {reach.levels} levels ({n} reachable bindings, "
                f"{reach.seconds * 1000:.0f} ms)"] + reach.warnings

    def edit_initial_state(self, name: str, given, op: str = "add") -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            if op == "add":
                e = self.problem_editor.add_init(p, given)
            elif op in ("delete", "remove"):
                e = self.problem_editor.remove_init(p, given)
            else:
                raise CoreError(f"unknown initial-state operation '{op}' (add, delete)")
            self._put_problem(e.problem)
        self.on_problem(e.problem)
        r = self._problem_reply(e.problem, e.message, e.warnings)
        r.lines += self._reach_summary(e.problem)
        return r

    def edit_goal(self, name: str, given, op: str = "add") -> Reply:
        with self._operation():
            p = self._problem(name or self.current_problem)
            if op == "add":
                e = self.problem_editor.add_goal(p, given)
            elif op in ("delete", "remove"):
                e = self.problem_editor.remove_goal(p, given)
            else:
                raise CoreError(f"unknown goal operation '{op}' (add, delete)")
            self._put_problem(e.problem)
        self.on_problem(e.problem)
        return self._problem_reply(e.problem, e.message, e.warnings)

    def change_object_type(self, name: str, obj: str, new_type: str) -> Reply:
        """Correct a perceived type; remembered for later detections of the same object."""
        with self._operation():
            p = self._problem(name or self.current_problem)
            was_unknown = any(n.lower() == obj.lower() and lm.type == UNKNOWN_TYPE
                              for n, lm in p.landmarks.items())
            e = self.problem_editor.set_object_type(p, obj, new_type)
            real = [n for n in e.problem.objects if n.lower() == obj.lower()][0]
            if was_unknown:
                # its place was never derived (unknown objects get no facts): derive them now
                perc = self.builder.build(list(lm for lm in e.problem.landmarks.values()
                                               if lm.kind == "object"), trust_types=True,
                                          keep_names=True)
                redo = self.problem_editor.redetect(e.problem, perc.state)
                e.problem = redo.problem
                e.warnings += ["the initial state was derived again from the detection"]
            self.tracker.override_type(real, new_type)
            if self.world is not None and real in self.world.landmarks:
                self.world.landmarks[real].type = new_type
            self._put_problem(e.problem)
        self.on_problem(e.problem)
        r = self._problem_reply(e.problem, e.message, e.warnings)
        r.lines += self._reach_summary(e.problem)
        return r

    # ---- planning -----------------------------------------------------------------------------
    def solve(self, name: str = "", time_limit: float = 0.0) -> Reply:
        check_time_limit(time_limit)
        with self._lock:
            p = self._problem(name or self.current_problem)
            domain = self.domain()
        reach = self.problem_reach(domain, p)             # no lock held while planning
        sol = self.solver.solve(domain, p, time_limit, reach, self._reach)
        with self._operation():
            self._problem(p.name)          # still there?
            self.store.add_plan(self.domain_name, p.name, serialize.solution_to(sol))
        self.on_plan(sol)
        r = self._problem_reply(p, sol.message, sol.warnings)
        r.solution = sol
        r.lines = ([f"{i + 1}. {s.text}" for i, s in enumerate(sol.steps)] +
                   [f"hint: {h.text}" for h in sol.hints])
        return r

    def show_hints(self, name: str = "") -> Reply:
        """Hints from the model as it is now, plus what the planner said at the last solve."""
        with self._lock:
            p = self._problem(name or self.current_problem)
            domain = self.domain()
            plan = self.store.latest_plan(self.domain_name, p.name)
        prob, warnings = planning_problem(domain, p)
        reach = self.problem_reach(domain, p)
        hints = self.hint_finder.find(domain, prob, reach=reach, analysis=self._reach)
        if plan:
            for h in plan.get("hints", []):
                if h.get("kind") == PLANNER and h.get("text") not in [x.text for x in hints]:
                    hints.append(Hint(PLANNER, h["text"]))
        r = self._problem_reply(p, f"{len(hints)} hint{'s' if len(hints) != 1 else ''} for "
                                   f"{p.name}" if hints else
                                f"nothing in the model stops {p.name} from being solved",
                                warnings)
        r.lines = ([h.text for h in hints] + language.describe_problem(self.vocabulary, p)
                   + [line for a in domain.actions
                      for line in language.describe_action(self.vocabulary, a)])
        r.solution = Solution(p.name, plan["outcome"] if plan else "", r.message, hints=hints)
        return r

    # ---- execution ----------------------------------------------------------------------------
    def _executor(self) -> PlanExecutor:
        if self.executor_factory is None:
            raise CoreError("no arms are connected: execution is not available")
        ex = self.executor_factory(self.domain())
        ex.perceive = self._perceive_following
        ex.should_stop = self._stop.is_set
        analysis = self.reach_analysis()
        if analysis is not None:
            ex.seed_for = analysis.cache.seed_for
            ex.unreachable = analysis.cache.veto
        self._stop.clear()
        return ex

    def stop(self) -> Reply:
        """Stop a running execution or replay (the arm halts)."""
        was = self.busy
        self._stop.set()
        return Reply(f"stopping: {was}" if was else "nothing is running")

    def execute(self, name: str = "", steps: Sequence[PlanStep] = (),
                check_perception: bool = True,
                feedback: Callable[[Progress], None] = lambda p: None,
                should_stop: Callable[[], bool] = lambda: False,
                on_failure: str = REPLAN, max_replans: int = 0) -> ExecutionResult:
        """Run a plan. When a step fails (no IK after re-targeting, the gripper closed on
        nothing, perception disagrees with the model), on_failure says what happens:
        replan: detect the scene, take it as the problem's new initial state, plan again to
        the same goal and go on (at most max_replans times, 0 = self.max_replans); ask: wait
        for choose() (retry, continue, replan, stop); stop: end there. result.recoveries says
        what was done about each failure."""
        policy = (on_failure or REPLAN).strip().lower()
        if policy not in (REPLAN, ASK, STOP):
            raise CoreError(f"on_failure must be replan, ask or stop, got '{on_failure}'")
        limit = int(max_replans) if max_replans else self.max_replans
        with self._operation():
            self._refuse_if_busy("execute")
            if self.recorder.active:
                raise CoreError("a demonstration is running: stop it before executing a plan")
            p = self._problem(name or self.current_problem)
            if not steps:
                plan = self.store.latest_plan(self.domain_name, p.name)
                if not plan or plan.get("outcome") != PLAN_FOUND:
                    raise CoreError(f"{p.name} has no plan to execute: solve it first")
                steps = serialize.solution_from(self._where("plan", p.name), plan, "").steps
            if not p.landmarks:
                raise CoreError(f"{p.name} has no geometry (imported from PDDL?): detect its "
                                f"initial state first")
            missing = [s for s in steps for a in s.args if a not in p.objects]
            if missing:
                raise CoreError(f"the plan names objects that {p.name} does not have "
                                f"({', '.join(sorted(set(a for s in missing for a in s.args)))})"
                                f": solve it again")
            executor = self._executor()
            user_stop = executor.should_stop
            stop_now = lambda: user_stop() or should_stop()      # noqa: E731
            executor.should_stop = stop_now
            plan = list(steps)

            def progress(pr: Progress) -> None:
                pr.plan = plan
                feedback(pr)
            executor.feedback = progress
            self.busy = f"executing {p.name}"
        model = MentalModel(p.initial_state())
        start, done, replans, check_first = 0, 0, 0, True
        assumed = self._assumed_facts(p)
        recoveries: List[str] = []
        executor.arms.watch_robot(True)
        try:
            while True:
                result = executor.execute(plan, model, check_perception, start, check_first,
                                          assumed=assumed)
                check_first = True
                done += max(0, result.steps_done - start)
                if result.success or result.cancelled:
                    break
                failure = result.message
                at = result.steps_done            # the step to go on from
                choice = policy
                restarted = executor.arms.robot_restarted()
                if policy == ASK:
                    choice = self._wait_for_choice(failure, at, plan, progress, stop_now)
                    # the person has seen what happened: go on with the robot as it is now
                    executor.arms.watch_robot(True)
                elif restarted and choice == REPLAN:
                    # what the grippers hold and what the arm did of its last command are not
                    # known after a restart: the person checks the robot, then plans again
                    why = (f"not recovered by itself: the robot's driver ({restarted}) restarted "
                           f"during the execution")
                    recoveries.append(f"{failure}: {why}")
                    result.message = f"{failure}; {why}"
                    break
                if choice == STOP:
                    if policy == ASK:
                        recoveries.append(f"{failure}: stopped, as chosen")
                    break
                trouble = executor.release_and_home(model)
                if trouble:
                    recoveries.append(f"{failure}: cannot recover, {trouble}")
                    result.message = f"{failure}; {trouble}"
                    break
                if choice == RETRY:
                    recoveries.append(f"{failure}: step {at + 1} tried again, as chosen")
                    start = at
                    continue
                if choice == CONTINUE:
                    start = self._skip_failed(result, model, plan, at, executor)
                    recoveries.append(f"{failure}: step {at + 1} taken as done, as chosen; "
                                      f"going on with step {start + 1}")
                    continue
                # replan
                if replans >= limit:
                    recoveries.append(f"{failure}: not planned again (already {replans} "
                                      f"time{'s' if replans != 1 else ''}, the limit)")
                    result.message = f"{failure}; gave up after {replans} re-plan" \
                                     f"{'s' if replans != 1 else ''}"
                    break
                replans += 1
                progress(Progress(at, len(plan), 0, 0, f"re-planning after: {failure}",
                                  state="recovering", failure=failure))
                sol, prob, seen = self._replan(p.name, model)
                if sol.found:
                    model = MentalModel(prob.initial_state())
                    assumed = self._assumed_facts(prob)
                if not sol.found:
                    why = sol.message
                    hints = "; ".join(h.text for h in sol.hints)
                    recoveries.append(f"{failure}: detected the scene and planned again: "
                                      f"{why}" + (f" ({hints})" if hints else ""))
                    result.message = f"{failure}; planned again from what perception sees: " \
                                     f"{why}"
                    result.model = model.state
                    break
                if not sol.steps:
                    recoveries.append(f"{failure}: detected the scene: the goal holds already")
                    result = ExecutionResult(True, done, "done: the goal holds (seen after "
                                                         "re-detecting the scene)",
                                             model=model.state, perceived=seen)
                    break
                recoveries.append(f"{failure}: detected the scene and planned again from "
                                  f"what is there: {len(sol.steps)} step"
                                  f"{'s' if len(sol.steps) != 1 else ''} "
                                  f"({'; '.join(s.text for s in sol.steps)})")
                plan[:] = list(sol.steps)
                start, check_first = 0, False
        finally:
            executor.arms.watch_robot(False)
            self.busy = ""
            with self._choice_lock:
                self._waiting = None
        result.steps_done = done
        result.recoveries, result.replans = recoveries, replans
        if result.success and recoveries:
            result.message += f" (after {len(recoveries)} recover" \
                              f"{'ies' if len(recoveries) != 1 else 'y'})"
        with self._operation():
            self.world = result.perceived if (result.mismatches and result.perceived) \
                else result.model
            if self.world is not None:
                # later detections name objects after where the model last saw them
                self.tracker.follow(self.world.landmarks.values())
        if self.world is not None:
            self.on_world(self.world)
        return result

    def _assumed_facts(self, p: Problem) -> Dict[Predicate, bool]:
        """Facts about table positions alone that the problem's initial state gives otherwise
        than its own geometry does: the user's edits (a deleted 'posA is clear' keeps posA out
        of plans), with the user's value. The perception check leaves them alone."""
        objects = [lm for lm in p.landmarks.values() if lm.kind == KIND_OBJECT]
        derived = set(self.builder.build(objects, trust_types=True, keep_names=True).state.facts)
        positions = {n for n, lm in p.landmarks.items() if lm.kind != KIND_OBJECT}
        positions |= set(self.cell.positions)
        init = set(p.init)
        out: Dict[Predicate, bool] = {}
        for f in derived ^ init:
            if f.args and all(a in positions for a in f.args):
                out[f] = f in init
        return out

    # ---- recovery -----------------------------------------------------------------------------
    def _replan(self, name: str, model: MentalModel):
        """Detect the scene (names following the model), make it the problem's initial state,
        plan again to its goal: (solution or None, problem, detected state or None)."""
        try:
            with self._operation():
                p = self._problem(name)
                objects = [lm for lm in model.state.landmarks.values() if lm.kind == "object"]
                self.tracker.follow(objects)
                # the objects keep the names the plan gave them, wherever a person put them
                perc = self._perceive(among=[lm.name for lm in objects], expected=objects)
                self.world, self.world_notes = perc.state, perc.notes
                e = self.problem_editor.redetect(p, perc.state)
                lost = sorted({a for g in p.goal for a in g.args} - set(e.problem.objects))
                if lost:
                    # the goal cannot be planned for without them: say so, change nothing
                    return Solution(name, "no plan", f"perception no longer sees "
                                                     f"{language.and_list(lost)}, which the "
                                                     f"goal names"), p, perc.state
                self._put_problem(e.problem)
                domain = self.domain()
        except CoreError as exc:
            return Solution(name, "no plan", f"the scene could not be detected: {exc}"), \
                self._problem(name), None
        self.on_problem(e.problem)
        reach = self.problem_reach(domain, e.problem)
        sol = self.solver.solve(domain, e.problem, 0.0, reach, self._reach)
        with self._operation():
            self.store.add_plan(self.domain_name, name, serialize.solution_to(sol))
        self.on_plan(sol)
        return sol, e.problem, perc.state

    def _skip_failed(self, result: ExecutionResult, model: MentalModel, plan, at: int,
                     executor: PlanExecutor) -> int:
        """'continue': the failed step counts as done. Its effects go into the model, and the
        objects' poses come from perception when it answers. Returns where to go on."""
        if result.failed_step is not None and not result.mismatches and at < len(plan):
            step = plan[at]
            try:
                _, eff = self.domain().action(step.action).ground(step.args)
                model.state.apply(eff, f"effect of {step.pddl()} (done by hand)")
            except Exception:      # noqa: BLE001 - an unknown action: nothing to apply
                pass
            at += 1
        try:
            seen = self._perceive_following([lm for lm in model.state.landmarks.values()
                                             if lm.kind == "object"])
            executor._adopt_poses(model, seen)
        except CoreError:
            pass
        return at

    def _wait_for_choice(self, failure: str, at: int, plan, progress, stop_now) -> str:
        with self._choice_lock:
            self._waiting = threading.Event()
            self._choice = ""
            event = self._waiting
        text = f"step {at + 1} failed: waiting for a choice ({', '.join(CHOICES)})"
        progress(Progress(at, len(plan), 0, 0, text, state="waiting_for_choice",
                          failure=failure, choices=list(CHOICES)))
        while not event.wait(0.1):
            if stop_now() or self._stop.is_set():
                return STOP
        with self._choice_lock:
            choice, self._waiting = self._choice, None
        if choice != STOP:
            progress(Progress(at, len(plan), 0, 0, f"chosen: {choice}", state="recovering",
                              failure=failure))
        return choice

    def choose(self, choice: str) -> Reply:
        """Answer an execution that waits after a failed step (on_failure 'ask')."""
        c = (choice or "").strip().lower()
        with self._choice_lock:
            if self._waiting is None:
                raise CoreError("no execution is waiting for a choice")
            if c not in CHOICES:
                raise CoreError(f"choose one of {', '.join(CHOICES)}, not '{choice}'")
            self._choice = c
            self._waiting.set()
        return Reply(f"execution: {c}")

    # =========================================================================================
    # transfer
    # =========================================================================================
    def export(self, path: str, fmt: str = "json") -> Reply:
        with self._lock:
            domain = self.domain()
            problems = [self._problem(n) for n in self.store.problem_names(self.domain_name)]
            if fmt == "pddl":
                files = transfer.export_pddl(path, domain, problems)
            elif fmt == "json":
                c = transfer.Contents(domain.actions, problems=problems)
                for a in domain.actions:
                    for _, d in self.store.demonstrations(self.domain_name):
                        if d.get("action") == a.name:
                            c.demonstrations.append(serialize.demonstration_from(
                                self._where("demonstration", a.name), d, ""))
                c.plans = [serialize.solution_from(self._where("plan", d["problem"]), d, "")
                           for d in self.store.plans(self.domain_name)]
                files = transfer.export_bundle(path, domain, c)
            else:
                raise CoreError(f"export format must be pddl or json, got '{fmt}'")
        return Reply(f"exported {len(domain.actions)} actions and {len(problems)} problems to "
                     f"{', '.join(files)}", files=files)

    def import_(self, paths: Sequence[str], fmt: str = "", replace: bool = False) -> Reply:
        paths = [p for p in paths if p]
        if not paths:
            raise CoreError("no file given to import")
        fmt = fmt or ("json" if paths[0].endswith(".json") else "pddl")
        if fmt == "json":
            if len(paths) != 1:
                raise CoreError("import one JSON bundle at a time")
            c = transfer.import_bundle(paths[0], self.vocabulary)
        elif fmt == "pddl":
            c = transfer.import_pddl(list(paths), self.vocabulary)
        else:
            raise CoreError(f"import format must be pddl or json, got '{fmt}'")
        with self._operation():
            actions = self.store.action_names(self.domain_name)
            problems = self.store.problem_names(self.domain_name)
            clashes = [a.name for a in c.actions if a.name.lower() in map(str.lower, actions)] + \
                [p.name for p in c.problems if p.name.lower() in map(str.lower, problems)]
            if clashes and not replace:
                raise CoreError(f"already there: {', '.join(clashes)}; import with replace to "
                                f"overwrite them, or rename them first")
            for a in c.actions:
                for old in [n for n in actions if n.lower() == a.name.lower()]:
                    self.store.delete_action(self.domain_name, old)
                self._put_action(a)
            for p in c.problems:
                for old in [n for n in problems if n.lower() == p.name.lower()]:
                    self.store.delete_problem(self.domain_name, old)
                p.domain = self.domain_name
                self._put_problem(p)
            for demo, bindings in c.demonstrations:
                self.store.add_demonstration(self.domain_name, demo.action,
                                             serialize.demonstration_to(demo, bindings))
            for s in c.plans:
                self.store.add_plan(self.domain_name, s.problem, serialize.solution_to(s))
        return Reply(f"imported {len(c.actions)} actions, {len(c.problems)} problems, "
                     f"{len(c.demonstrations)} demonstrations, {len(c.plans)} plans",
                     c.warnings, files=list(paths),
                     names=self.store.action_names(self.domain_name))

    def describe(self, problem: str = "") -> Reply:
        """The whole domain (and a problem) as PDDL and in English: the debug summary."""
        with self._lock:
            domain = self.domain()
            lines = []
            for a in domain.actions:
                lines += language.describe_action(self.vocabulary, a)
            r = Reply(f"{len(domain.actions)} actions", lines=lines,
                      names=self.store.action_names(self.domain_name))
            r.files = [pddl.write_domain(domain)]
            if problem:
                p = self._problem(problem)
                prob, r.warnings = planning_problem(domain, p)
                r.files.append(pddl.write_problem(prob))
                r.problem = p
                r.lines += language.describe_problem(self.vocabulary, p)
        return r


MAX_TIME_LIMIT = 3600.0


def _check_arm(arm) -> str:
    if arm not in ("left", "right"):
        raise CoreError(f"arm must be left or right, got '{arm}'")
    return arm


def check_time_limit(time_limit, field: str = "time_limit") -> None:
    """A planning time limit from a request: 0 (the core's default) up to an hour. NaN, an
    infinity or a negative number would reach the planner's command line and the call's own
    deadline as they are (no deadline at all, or one in the past)."""
    try:
        t = float(time_limit)
    except (TypeError, ValueError):
        raise CoreError(f"{field} must be a number of seconds, got {time_limit!r}") from None
    if not math.isfinite(t) or t < 0 or t > MAX_TIME_LIMIT:
        raise CoreError(f"{field} must be from 0 (0: the core's ~planner_time_limit) to "
                        f"{MAX_TIME_LIMIT:.0f} s, got {t:g}")


def _no_planner(domain_pddl, problem_pddl, time_limit):
    raise PlannerUnavailable("no planner is connected")


# The original GUI's activity-log event codes (shared/data/activity-logs) -> the iropro_core
# service that does the same. Every code in the logs is in one of the two tables below (a unit
# test reads the logs and checks it; the node test checks each service is advertised).
ACTIVITY_LOG_OPERATIONS = {
    "1.1": "add_action", "1.2": "open_action", "2.0.2": "save_action", "2.0.3": "quit_action",
    "2.0.4": "rename_action", "2.1.1": "detect_conditions", "2.1.2": "change_type",
    "2.2.1": "start_demo", "2.2.2": "stop_demo", "2.2.4": "replay_demo",
    "2.3.1": "delete_condition", "2.3.2": "add_condition", "2.3.3": "generate_action",
    "3.1": "add_problem", "3.2": "open_problem", "4.0.2": "save_problem", "4.0.3": "quit_problem",
    "4.1.1": "detect_initial_state", "4.1.2": "change_object_type",
    "4.1.3": "delete_initial_fact", "4.1.4": "add_initial_fact", "4.2.1": "add_goal",
    "4.2.2": "delete_goal", "4.2.3": "solve", "4.3.1": "show_hints", "4.3.2": "execute",
}
NOT_CORE_OPERATIONS = {
    "0": "a study login: iropro keeps one session per database file (~db_path)",
    "2.0.1": "the GUI redrawing its view", "4.0.1": "the GUI redrawing its view",
    "2.0.5": "the GUI switching tabs", "4.0.5": "the GUI switching tabs",
    "4.3.0": "the GUI logging solve's answer (outcome no plan)",
    "4.3.0.1": "the GUI logging solve's answer (outcome plan found)",
}
