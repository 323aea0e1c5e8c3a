"""Running scenarios: a person's steps, one after the other, against a Stack.

The runner plays the person of the thesis's protocol: it sets the table (the simulator's scene),
teaches (kinesthetic demonstration through the relaxed arm, condition edits, type changes,
copies), poses each problem (detect, correct, goals), asks for a plan, executes it and then
checks the table itself (the simulator's ground truth), taking a picture for the report.
Everything goes through a Stack: the core's services and action, the simulator's teaching
interface, its camera and ground truth (ros_stack.RosStack), or a stand-in in unit tests.

Nothing waits forever: every call and every wait has a deadline; a task that fails (refused
step, no plan, execution failure, timeout) ends with the reason and the core's hints, and the
next task (or scenario) still runs.
"""
from __future__ import annotations

import math
import os
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from .. import pddl
from ..domain import KIND_OBJECT, Landmark, Predicate, WorldState
from . import paths
from .facts import FactReader, GroundTruthJudge, nearest_names
from .format import (Catalog, Demonstrate, EXPECT_NO_PLAN, Edit, Gripper, Home,
                     INITIAL_MODEL, Move, REFERENCE_NEAREST, Scenario, SetTable, Task)

PLAN_FOUND, GOAL_TRUE, NO_PLAN = "plan found", "goal already true", "no plan"


class StackError(Exception):
    """The stack did not answer (timeout, a node down): the message says which call."""


class TaskFailed(Exception):
    """Ends a task: why, and what the core suggests."""

    def __init__(self, reason: str, hints: Sequence[str] = ()):
        super().__init__(reason)
        self.reason = reason
        self.hints = list(hints)


# ------------------------------------------------------------------------------------------
# What the runner needs from the system
# ------------------------------------------------------------------------------------------
class Stack:
    """The running system, as a person at the GUI and the robot sees it."""

    # the teaching core (docs/CORE_API.md): returns the response object (success, message, ...)
    def core(self, service: str, timeout: float = 30.0, **request):
        raise NotImplementedError

    def execute(self, problem: str, check_perception: bool, timeout: float,
                feedback: Callable[[str], None]):
        """Run /iropro_core/execute; returns (final goal state name, result)."""
        raise NotImplementedError

    # the simulator
    def load_scene(self, scene_yaml: str) -> None:
        raise NotImplementedError

    def ground_truth(self) -> List[Landmark]:
        raise NotImplementedError

    def tool_pose(self, arm: str) -> paths.Pose:
        raise NotImplementedError

    def push(self, arm: str, pose: paths.Pose) -> None:
        """Where the person's hand pushes the relaxed arm's gripper (a teach target)."""
        raise NotImplementedError

    def snapshot(self, path: str, title: str = "") -> str:
        """Save the camera's image of the table as a PNG; returns the path (StackError when
        there is no picture)."""
        raise NotImplementedError

    # time (wall clock: the simulator may run faster or slower than real time)
    def now(self) -> float:
        return time.monotonic()

    def sim_time(self) -> float:
        """The simulated clock (what the robot's motions take); the wall clock without one."""
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        time.sleep(seconds)


# ------------------------------------------------------------------------------------------
# Results
# ------------------------------------------------------------------------------------------
@dataclass
class Check:
    fact: str
    holds: bool
    reason: str


@dataclass
class TaskResult:
    scenario: str
    name: str
    title: str
    expected: str
    planned: bool = False
    executed: bool = False
    goal_satisfied_in_sim: bool = False
    plan: List[str] = field(default_factory=list)
    outcome: str = ""
    plan_seconds: float = 0.0           # the solve service's round trip
    planner_seconds: float = 0.0        # the planner's own time, as it reports
    exec_seconds: float = 0.0
    exec_sim_seconds: float = 0.0       # the same on the simulator's clock (the robot's time)
    teach_seconds: float = 0.0
    ok: bool = False                    # everything as the scenario expects
    reason: str = ""                    # why not ok
    hints: List[str] = field(default_factory=list)
    checks: List[Check] = field(default_factory=list)
    log: List[str] = field(default_factory=list)         # what the person did, and the answers
    action_text: List[str] = field(default_factory=list)  # the domain in English at solve time
    problem_text: List[str] = field(default_factory=list)
    domain_pddl: str = ""
    problem_pddl: str = ""
    planner_domain_pddl: str = ""       # the planning task: reach-aware, objects renamed
    planner_problem_pddl: str = ""
    optimal: bool = False               # the planner proved the plan shortest
    picture: str = ""
    step_pictures: List[Tuple[int, str]] = field(default_factory=list)   # after step k
    names: Dict[str, str] = field(default_factory=dict)   # scene name -> the robot's name
    recoveries: List[str] = field(default_factory=list)   # what execution did about failures
    steps: List[Tuple[str, Tuple[str, ...]]] = field(default_factory=list)   # (action, args)

    def summary(self) -> dict:
        return {"name": self.name, "scenario": self.scenario, "plan": self.plan,
                "planned": self.planned, "executed": self.executed,
                "goal_satisfied_in_sim": self.goal_satisfied_in_sim,
                "plan_seconds": round(self.plan_seconds, 4),
                "exec_seconds": round(self.exec_seconds, 2),
                "expected": self.expected, "ok": self.ok, "reason": self.reason,
                "hints": self.hints, "recoveries": self.recoveries}


@dataclass
class ScenarioResult:
    name: str
    title: str
    source: str
    path: str
    tasks: List[TaskResult] = field(default_factory=list)
    start: str = ""                     # how the session was prepared
    bundle: str = ""                    # the core's export at the end (json)
    pddl_files: List[str] = field(default_factory=list)
    seconds: float = 0.0


# ------------------------------------------------------------------------------------------
# The runner
# ------------------------------------------------------------------------------------------
@dataclass
class Timing:
    """Deadlines, in wall-clock seconds."""
    call: float = 30.0                  # a core service
    detect: float = 30.0                # a service that detects the scene
    solve_margin: float = 20.0          # on top of the planner's time limit
    plan_time_limit: float = 10.0
    step: float = 90.0                  # execution, per plan step ...
    execution_base: float = 60.0        # ... plus this
    move: float = 40.0                  # the hand reaching one waypoint
    settle: float = 0.3                 # the hand still before a pose is saved


class ScenarioRunner:
    def __init__(self, stack: Stack, catalog: Catalog, cell, report_dir: str = "",
                 say: Callable[[str], None] = print, timing: Timing = Timing(),
                 hand_lead: float = 0.012, step_pictures: bool = True):
        self.stack = stack
        self.catalog = catalog
        self.cell = cell
        self.report_dir = report_dir
        self.say = say
        self.timing = timing
        self.hand_lead = hand_lead
        self.step_pictures = step_pictures
        self.facts = FactReader(cell.vocabulary())
        self.results: List[ScenarioResult] = []
        self.ran: Dict[str, ScenarioResult] = {}
        self.last_run = ""

    # ---- scenarios ----------------------------------------------------------------------------
    def run(self, names: Sequence[str]) -> List[ScenarioResult]:
        """Run scenarios in order; what one requires runs first unless it already ran."""
        for name in names:
            for link in self.catalog.chain(name):
                if link.lower() not in self.ran:
                    self.run_scenario(link)
        return self.results

    def run_scenario(self, name: str) -> ScenarioResult:
        loaded = self.catalog.get(name)
        s = loaded.scenario
        res = ScenarioResult(s.name, s.title, s.source, s.path)
        t0 = self.stack.now()
        self.say(f"[demo] scenario {s.name}: {s.title} ({os.path.basename(s.path)})")
        try:
            res.start = self._prepare(s)
            self.say(f"[demo]   {res.start}")
        except (TaskFailed, StackError) as exc:
            res.start = f"could not prepare the session: {exc}"
            self.say(f"[demo]   {res.start}")
            for task in s.tasks:
                tr = TaskResult(s.name, task.name, task.title, task.expect,
                                reason=res.start)
                res.tasks.append(tr)
            self._finish(res, t0)
            return res
        for i, task in enumerate(s.tasks):
            self.say(f"[demo] task {i + 1}/{len(s.tasks)} {task.name}: {task.title}")
            tr = self.run_task(s, task)
            res.tasks.append(tr)
            mark = "OK" if tr.ok else "FAILED"
            self.say(f"[demo]   {mark}: planned {_yes(tr.planned)}, executed "
                     f"{_yes(tr.executed)}, goal true in the simulator "
                     f"{_yes(tr.goal_satisfied_in_sim)}, plan {tr.plan_seconds * 1000:.0f} ms, "
                     f"execution {tr.exec_seconds:.1f} s" +
                     (f" - {tr.reason}" if tr.reason else ""))
            for h in tr.hints:
                self.say(f"[demo]   hint: {h}")
        self._finish(res, t0)
        return res

    def _finish(self, res: ScenarioResult, t0: float) -> None:
        if self.report_dir:
            folder = os.path.join(self.report_dir, res.name)
            os.makedirs(folder, exist_ok=True)
            bundle = os.path.join(folder, "session.json")
            try:
                r = self.stack.core("export", timeout=self.timing.call, paths=[bundle],
                                    format="json")
                if r.success:
                    res.bundle = bundle
                r = self.stack.core("export", timeout=self.timing.call,
                                    paths=[os.path.join(folder, "pddl")], format="pddl")
                if r.success:
                    res.pddl_files = list(r.files)
            except StackError as exc:
                self.say(f"[demo]   could not export the session: {exc}")
        res.seconds = self.stack.now() - t0
        self.results.append(res)
        self.ran[res.name.lower()] = res
        self.last_run = res.name.lower()

    def _prepare(self, s: Scenario) -> str:
        """Bring the core's session to where the scenario starts."""
        req = s.requires.lower()
        if req and self.last_run == req:
            return f"continues from {s.requires} (the session as it left it)"
        if req and _needs_world(s):
            raise TaskFailed(f"{s.name} continues from where {s.requires} left the table, but "
                             f"other scenarios ran since: run it right after {s.requires}")
        self._clear_session()
        if not req:
            return "a fresh session: every action and problem deleted"
        done = self.ran.get(req)
        if done is None or not done.bundle:
            raise TaskFailed(f"{s.requires} has not run in this session (run it first)")
        r = self._core("import", paths=[done.bundle], format="json", replace=True)
        return f"starts from what {s.requires} taught: {r.message}"

    def _clear_session(self) -> None:
        for kind in ("problem", "action"):
            names = self._core(f"list_{kind}s").names
            for n in names:
                self._core(f"delete_{kind}", **{kind: n})

    # ---- one task -----------------------------------------------------------------------------
    def run_task(self, s: Scenario, task: Task) -> TaskResult:
        tr = TaskResult(s.name, task.name, task.title, task.expect)
        try:
            self._task(task, tr)
        except TaskFailed as exc:
            tr.reason, tr.hints = exc.reason, tr.hints or exc.hints
        except StackError as exc:
            tr.reason = f"no answer: {exc}"
        except Exception as exc:       # a bug here must not stop the other tasks
            tr.reason = f"runner error: {type(exc).__name__}: {exc}"
            tr.log.append(traceback.format_exc())
        try:
            self._judge(task, tr)
        except StackError as exc:
            tr.reason = tr.reason or f"cannot check the simulator: {exc}"
        if self.report_dir:
            try:
                folder = os.path.join(self.report_dir, s.name, task.name)
                os.makedirs(folder, exist_ok=True)
                tr.picture = self.stack.snapshot(os.path.join(folder, "final.png"),
                                                 f"{s.name} / {task.name}")
            except StackError as exc:
                tr.log.append(f"no picture: {exc}")
        tr.ok = not tr.reason and self._as_expected(task, tr)
        if not tr.ok and not tr.reason:
            tr.reason = self._why_not(task, tr)
        return tr

    def _as_expected(self, task: Task, tr: TaskResult) -> bool:
        if task.expect == EXPECT_NO_PLAN:
            return not tr.planned and tr.outcome == NO_PLAN
        if not tr.planned:
            return False
        if task.execute:
            return tr.executed and all(c.holds for c in tr.checks)
        return True

    def _why_not(self, task: Task, tr: TaskResult) -> str:
        if task.expect == EXPECT_NO_PLAN:
            return f"expected no plan, the planner said: {tr.outcome}"
        failed = [c for c in tr.checks if not c.holds]
        if failed:
            return "in the simulator: " + "; ".join(
                f"'{c.fact}' is false ({c.reason})" for c in failed)
        return "not done"

    def _task(self, task: Task, tr: TaskResult) -> None:
        t0 = self.stack.now()
        if task.scene_yaml:
            self.set_table(task.scene_yaml, tr)
        for step in task.teach:
            if isinstance(step, Demonstrate):
                self.demonstrate(step, tr)
            elif isinstance(step, SetTable):
                self.set_table(step.scene_yaml, tr)
            else:
                self.edit(step, tr)
        tr.teach_seconds = self.stack.now() - t0
        self.pose_problem(task, tr)
        self.solve(task, tr)
        if task.execute and tr.planned and tr.plan:
            self.run_plan(task, tr)

    def set_table(self, scene_yaml: str, tr: TaskResult) -> None:
        self.stack.load_scene(scene_yaml)
        objs = ", ".join(f"{o.name} ({o.type})" for o in self.stack.ground_truth())
        tr.log.append(f"set the table: {objs}")
        self.say(f"[demo]   the table: {objs}")

    # ---- teaching -----------------------------------------------------------------------------
    def _core(self, service: str, tr: Optional[TaskResult] = None, timeout: float = 0.0,
              refuse_ok: bool = False, **request):
        r = self.stack.core(service, timeout=timeout or self.timing.call, **request)
        if tr is not None:
            shown = {k: v for k, v in request.items() if v not in ("", None, False, [], 0.0)}
            args = ", ".join(f"{k}={v}" for k, v in shown.items())
            tr.log.append(f"{service}({args}): {'' if r.success else 'REFUSED: '}{r.message}")
            for w in getattr(r, "warnings", []) or []:
                tr.log.append(f"  warning: {w}")
        if not r.success and not refuse_ok:
            raise TaskFailed(f"{service} was refused: {r.message}")
        return r

    def demonstrate(self, demo: Demonstrate, tr: TaskResult) -> None:
        self.say(f"[demo]   teaching {demo.action} by demonstration on the {demo.arm} arm")
        self._core("add_action", tr, action=demo.action, arm=demo.arm)
        start = self._core("start_demo", tr, timeout=self.timing.detect, action=demo.action,
                           arm=demo.arm)
        seen = [_landmark(m) for m in start.state.landmarks]
        names = nearest_names(self.stack.ground_truth(), seen)
        home = self.stack.tool_pose(demo.arm)
        self._core("relax_arm", tr, arm=demo.arm, relaxed=True)
        try:
            for step in demo.path:
                if isinstance(step, Move):
                    self.move_hand(demo.arm, self._target(step), step.tolerance, step.step)
                    if step.save:
                        ref = self._reference(step, names)
                        self._core("save_pose", tr, arm=demo.arm, reference=ref)
                elif isinstance(step, Gripper):
                    r = self._core("gripper", tr, arm=demo.arm, gripper_command=step.command,
                                   gripper_position=step.position)
                    if step.command == "close" and r.warnings:
                        raise TaskFailed(f"demonstration of {demo.action}: {r.warnings[0]}")
                    self.stack.sleep(0.5 if step.command == "open" else 0.2)
                elif isinstance(step, Home):
                    self.move_hand(demo.arm, home, 0.01)
        except (TaskFailed, StackError):
            self._abandon_demo(demo, home, tr)
            raise
        finally:
            # the arm must not stay relaxed, whatever happened
            try:
                self.stack.core("relax_arm", timeout=self.timing.call, arm=demo.arm,
                                relaxed=False)
            except StackError:
                pass
        stop = self._core("stop_demo", tr, timeout=self.timing.detect)
        tr.log += [f"  {line}" for line in stop.description]
        self.say(f"[demo]   {stop.message}")
        if demo.generate:
            gen = self._core("generate_action", tr, action=demo.action)
            tr.log += [f"  {line}" for line in gen.description]
            self.say(f"[demo]   generated {demo.action}: " + "; ".join(gen.description[1:3]))
            # what a person checks on the screen: one object moved from one place to another
            params = sorted(p.name.lstrip("?") for p in gen.action.parameters)
            if params != ["from", "obj", "to"]:
                raise TaskFailed(
                    f"the demonstration of {demo.action} was inferred as "
                    f"{demo.action}({', '.join(params)}) instead of one object moved from one "
                    f"place to another (obj, from, to): the detections before and after it do "
                    f"not agree on the objects' names. The core said: "
                    f"{' / '.join(gen.description[:3])}")
        if demo.replay:
            self._core("replay_demo", tr, timeout=self.timing.step, action=demo.action)

    def _abandon_demo(self, demo: Demonstrate, home: paths.Pose, tr: TaskResult) -> None:
        """After a failed demonstration: the arm out of the camera's view, the demonstration
        stopped (the core keeps it; the next scenario's fresh session deletes it). Best effort:
        the failure itself is what the report says."""
        tr.log.append(f"the demonstration of {demo.action} failed: taking the arm back and "
                      f"stopping the demonstration")
        try:
            self.stack.core("gripper", timeout=self.timing.call, arm=demo.arm,
                            gripper_command="open", gripper_position=100.0)
            self.move_hand(demo.arm, home, 0.02)
        except (TaskFailed, StackError) as exc:
            tr.log.append(f"  could not take the arm back: {exc}")
        try:
            r = self.stack.core("stop_demo", timeout=self.timing.detect)
            tr.log.append(f"stop_demo(): {r.message}")
        except StackError as exc:
            tr.log.append(f"  could not stop the demonstration: {exc}")

    def _target(self, step: Move) -> paths.Pose:
        if step.to == "base":
            return paths.waypoint_pose(None, step.offset, step.orientation)
        if step.to in self.cell.positions:
            pad = {lm.name: lm for lm in self.cell.position_landmarks()}[step.to]
            frame = paths.landmark_frame(pad.position, pad.orientation, pad.size)
        else:
            truth = {o.name: o for o in self.stack.ground_truth()}
            if step.to not in truth:
                raise TaskFailed(f"line {step.line}: {step.to} is not on the table any more")
            o = truth[step.to]
            frame = paths.landmark_frame(o.position, o.orientation, o.size)
        return paths.waypoint_pose(frame, step.offset, step.orientation)

    def _reference(self, step: Move, names: Dict[str, str]) -> str:
        ref = step.reference or step.to
        if ref == REFERENCE_NEAREST:
            return ""
        if ref == "base" or ref in self.cell.positions:
            return ref
        if ref not in names:
            raise TaskFailed(f"line {step.line}: the robot did not detect {ref} when the "
                             f"demonstration started, so no pose can be saved relative to it")
        return names[ref]

    def move_hand(self, arm: str, goal: paths.Pose, tolerance: float,
                  step: float = 0.01) -> None:
        """Push the relaxed arm's gripper along a straight line to a pose, and wait until it is
        there and still (the pose a person holds while saving it). The next push comes when the
        hand is near the last one: `hand_lead` for ordinary steps, half a step for fine ones
        (a claw slid between two cubes stays within millimetres of the line)."""
        start = self.stack.tool_pose(arm)
        route = paths.straight_path(start, goal, step)
        lead = self.hand_lead if step >= 0.008 else 0.5 * step
        deadline = self.stack.now() + self.timing.move + 0.5 * len(route) * 0.05
        for k, target in enumerate(route):
            last = k == len(route) - 1
            while True:
                self.stack.push(arm, target)
                pos, quat = self.stack.tool_pose(arm)
                d = math.dist(pos, target[0])
                if (not last and d < lead) or \
                        (last and d < tolerance and
                         paths.angle_between(quat, target[1]) < math.radians(3.0)):
                    break
                if self.stack.now() > deadline:
                    raise TaskFailed(
                        f"the {arm} arm did not follow the hand to "
                        f"({', '.join(f'{v:.3f}' for v in goal[0])}): it stopped "
                        f"{d * 100:.1f} cm from the way there (out of reach?)")
                self.stack.sleep(0.02)
        # still: two readings a settle-time apart agree
        prev = self.stack.tool_pose(arm)[0]
        while True:
            self.stack.sleep(self.timing.settle)
            self.stack.push(arm, goal)
            now = self.stack.tool_pose(arm)[0]
            if math.dist(prev, now) < 0.001 or self.stack.now() > deadline:
                break
            prev = now

    def edit(self, e: Edit, tr: TaskResult) -> None:
        svc = e.service
        if svc in ("add_condition", "delete_condition", "negate_condition"):
            r = self._core(svc, tr, target=e.action, section=e.section, text=e.value)
        elif svc == "change_type":
            r = self._core(svc, tr, target=e.action, name=e.value, type=e.type)
        elif svc in ("copy_action", "rename_action"):
            r = self._core(svc, tr, action=e.action, new_name=e.value)
        else:
            r = self._core(svc, tr, action=e.action)
        self.say(f"[demo]   {svc} {e.action}: {r.message}")

    # ---- the problem --------------------------------------------------------------------------
    def pose_problem(self, task: Task, tr: TaskResult) -> None:
        p = task.problem
        existing = [n.lower() for n in self._core("list_problems").names]
        if p.name.lower() in existing:
            self._core("open_problem", tr, problem=p.name)
        else:
            self._core("add_problem", tr, problem=p.name)
        use_model = p.initial == INITIAL_MODEL
        det = self._core("detect_initial_state", tr, timeout=self.timing.detect,
                         problem=p.name, use_model=use_model)
        seen = [_landmark(m) for m in det.problem.objects]
        truth = self.stack.ground_truth()
        names = nearest_names(truth, seen)
        tr.names = dict(names)
        missing = [n for n in task.scene_objects if n not in names]
        if missing:
            where = "the robot's model" if use_model else "perception"
            found = ", ".join(f"{lm.name} ({lm.type}) at "
                              f"({lm.position[0]:.3f}, {lm.position[1]:.3f}, {lm.position[2]:.3f})"
                              for lm in seen if lm.kind == KIND_OBJECT) or "nothing"
            raise TaskFailed(f"{where} shows no object where {', '.join(missing)} is "
                             f"(it has: {found})", list(det.warnings))
        self.say(f"[demo]   {'from the model' if use_model else 'detected'}: " +
                 ", ".join(f"{s} = {r}" for s, r in names.items()))
        perceived = {m.name: m.type for m in det.problem.objects}
        for obj, t in p.types.items():
            if perceived.get(names[obj]) == t:
                tr.log.append(f"change_object_type({names[obj]}, {t}): already a {t}")
                continue
            self._core("change_object_type", tr, target=p.name, name=names[obj], type=t)
        init = {_fact(m) for m in det.problem.init}
        for key, service, wanted in (("delete_facts", "delete_initial_fact", False),
                                     ("add_facts", "add_initial_fact", True)):
            for text in getattr(p, key):
                fact = self._fact(text, task).substitute(names)
                if (fact in init) == wanted:
                    # already as the person wants it (e.g. a state carried over from the model)
                    tr.log.append(f"{service}({fact.pddl()}): already so, nothing to change")
                    continue
                self._core(service, tr, target=p.name, text=fact.pddl())
        for g in list(det.problem.goal):
            self._core("delete_goal", tr, target=p.name, fact=g)
        for text in p.goal:
            self._core("add_goal", tr, target=p.name, text=self._ground(text, names, task))

    def _fact(self, text: str, task: Task) -> Predicate:
        """A fact of the scenario, over its scene's names."""
        types = dict(task.scene_objects)
        types.update(task.problem.types)
        types.update({p: "position" for p in self.cell.positions})
        return self.facts.read(text, types)

    def _ground(self, text: str, names: Dict[str, str], task: Task) -> str:
        """A fact over scene names -> the same fact over the robot's names, in PDDL."""
        return self._fact(text, task).substitute(names).pddl()

    def solve(self, task: Task, tr: TaskResult) -> None:
        p = task.problem
        limit = self.timing.plan_time_limit
        self.say(f"[demo]   solving {p.name}: " + "; ".join(p.goal))
        t0 = self.stack.now()
        r = self._core("solve", tr, timeout=limit + self.timing.solve_margin, problem=p.name,
                       time_limit=limit)
        tr.plan_seconds = self.stack.now() - t0
        res = r.result
        tr.outcome = res.outcome
        tr.planner_seconds = float(res.seconds)
        tr.plan = [s.text or f"{s.action}({', '.join(s.args)})" for s in res.steps]
        tr.planned = res.outcome in (PLAN_FOUND, GOAL_TRUE)
        tr.hints = list(res.hints)
        tr.planner_domain_pddl = getattr(res, "planner_domain_pddl", "")
        tr.planner_problem_pddl = getattr(res, "planner_problem_pddl", "")
        tr.optimal = bool(getattr(res, "optimal", False))
        d = self._core("describe", timeout=self.timing.call, problem=p.name)
        tr.domain_pddl, tr.problem_pddl = d.domain_pddl, d.problem_pddl
        tr.action_text = list(d.description)
        tr.steps = [(s.action, tuple(s.args)) for s in res.steps]
        for i, step in enumerate(tr.plan):
            self.say(f"[demo]     {i + 1}. {step}")
        if tr.planned:
            if task.expect == EXPECT_NO_PLAN:
                raise TaskFailed(f"expected no plan, but the planner found one: "
                                 f"{'; '.join(tr.plan) or res.outcome}")
            broken = self.broken_rules(task, tr)
            if broken:
                raise TaskFailed("the plan is not as the scenario says: " + "; ".join(broken))
            return
        self.say(f"[demo]   {res.outcome}: {res.message}")
        hints = self._core("show_hints", tr, problem=p.name, refuse_ok=True)
        tr.problem_text = list(hints.description)
        tr.hints = list(dict.fromkeys(list(res.hints) + list(hints.result.hints)))
        if task.expect != EXPECT_NO_PLAN:
            raise TaskFailed(f"{res.outcome}: {res.message}", tr.hints)
        if task.hint:
            said = [self.scene_words(h, tr) for h in tr.hints]
            if not any(task.hint.lower() in h.lower() for h in said):
                raise TaskFailed(f"no plan, as expected, but for another reason: no hint says "
                                 f"'{task.hint}' (hints: {' | '.join(said) or 'none'})",
                                 tr.hints)

    def run_plan(self, task: Task, tr: TaskResult) -> None:
        timeout = task.timeout or (self.timing.execution_base + self.timing.step * len(tr.plan))
        self.say(f"[demo]   executing {len(tr.plan)} step{'s' if len(tr.plan) != 1 else ''} "
                 f"(at most {timeout:.0f} s)")
        last = {"step": None, "index": 0}
        shots: List[threading.Thread] = []
        folder = os.path.join(self.report_dir, tr.scenario, tr.name) if self.report_dir else ""
        if folder and self.step_pictures:
            os.makedirs(folder, exist_ok=True)

        def picture(k: int) -> None:
            path = os.path.join(folder, f"step-{k}.png")
            try:
                tr.step_pictures.append((k, self.stack.snapshot(path, f"after step {k}: "
                                                                      f"{tr.plan[k - 1]}")))
            except StackError as exc:
                tr.log.append(f"no picture after step {k}: {exc}")

        def feedback(text: str) -> None:
            step = text.split(" - ")[0]
            if step != last["step"]:
                last["step"] = step
                last["index"] += 1
                self.say(f"[demo]     {step}")
                # the arm is back from the step before: the table as that step left it
                if folder and self.step_pictures and last["index"] > 1:
                    t = threading.Thread(target=picture, args=(last["index"] - 1,), daemon=True)
                    t.start()
                    shots.append(t)
        keep = list(task.rules.unmoved)          # ground truth speaks the scene's names
        before = {lm.name: lm for lm in self.stack.ground_truth()} if keep else {}
        t0, s0 = self.stack.now(), self.stack.sim_time()
        state, result = self.stack.execute(task.problem.name, task.check_perception, timeout,
                                           feedback)
        tr.exec_seconds = self.stack.now() - t0
        tr.exec_sim_seconds = self.stack.sim_time() - s0
        for t in shots:
            t.join(25.0)
        tr.step_pictures.sort()
        tr.log.append(f"execute({task.problem.name}): {state}: {result.message if result else ''}")
        tr.recoveries = list(getattr(result, "recoveries", []) or [])
        for r in tr.recoveries:
            self.say(f"[demo]     recovered: {self.scene_words(r, tr)}")
            tr.log.append(f"recovery: {r}")
        if keep:
            after = {lm.name: lm for lm in self.stack.ground_truth()}
            for o in keep:
                a, b = before.get(o), after.get(o)
                if a is not None and b is not None and math.dist(a.position, b.position) > 0.02:
                    raise TaskFailed(f"{o} moved during execution by "
                                     f"{math.dist(a.position, b.position) * 100:.0f} cm, and "
                                     f"the scenario says it must stay where it is")
        if state != "succeeded" or result is None or not result.success:
            why = result.message if result is not None and result.message else state
            raise TaskFailed(f"execution {state}: {why}")
        tr.executed = True

    # ---- what a plan must look like -----------------------------------------------------------
    @staticmethod
    def scene_words(text: str, tr: TaskResult) -> str:
        """A core text with the robot's object names put back to the scenario's."""
        back = {robot: scene for scene, robot in tr.names.items()}
        for robot in sorted(back, key=len, reverse=True):
            text = _replace_word(text, robot, back[robot])
        return text

    def broken_rules(self, task: Task, tr: TaskResult) -> List[str]:
        """The scenario's plan rules the plan breaks (at most N steps, only these actions or
        arms, objects no step moves), each in a sentence."""
        rules, out = task.rules, []
        if rules.max_steps and len(tr.steps) > rules.max_steps:
            out.append(f"{len(tr.steps)} steps, at most {rules.max_steps} wanted")
        allowed = {a.lower() for a in rules.actions}
        for i, (a, _) in enumerate(tr.steps, 1):
            if allowed and a.lower() not in allowed:
                out.append(f"step {i} uses {a}, not one of {', '.join(rules.actions)}")
            arm = next((v for k, v in task.action_arms.items() if k.lower() == a.lower()), "")
            if rules.arms and arm and arm not in rules.arms:
                out.append(f"step {i} uses the {arm} arm ({a}), not {' or '.join(rules.arms)}")
        if rules.unmoved:
            moved = self.moved_objects(tr)
            for o in rules.unmoved:
                robot = tr.names.get(o, o)
                for i, names in enumerate(moved, 1):
                    if robot in names:
                        out.append(f"step {i} moves {o}, which must stay where it is")
                        break
        return out

    @staticmethod
    def moved_objects(tr: TaskResult) -> List[set]:
        """Per plan step: the objects it moves (the ones its effects put somewhere else, and
        what stands on them), from the PDDL the core describes and the initial state."""
        try:
            dom, _ = pddl.read_domain(tr.domain_pddl, "domain")
            prob, _ = pddl.read_problem(tr.problem_pddl, "problem", dom)
        except pddl.PddlError:
            return [set() for _ in tr.steps]
        state = WorldState(facts=prob.init)
        out = []
        for name, args in tr.steps:
            a = dom.action(name)
            _, eff = a.ground([prob.resolve(x) for x in args])
            moved = {e.args[0] for e in eff if e.name == "on" and not e.negated}
            under = {f.args[0]: f.args[1] for f in state.facts if f.name == "on"}
            grew = True
            while grew:
                riders = {x for x, y in under.items() if y in moved} - moved
                grew = bool(riders)
                moved |= riders
            out.append(moved)
            state.apply(eff)
        return out

    # ---- the table ----------------------------------------------------------------------------
    def _judge(self, task: Task, tr: TaskResult) -> None:
        truth = self.stack.ground_truth()
        judge = GroundTruthJudge(self.cell, truth, task.tolerance)
        types = dict(task.scene_objects)
        types.update(task.problem.types)
        types.update({p: "position" for p in self.cell.positions})
        goal = [self.facts.read(g, types) for g in task.problem.goal]
        extra = [self.facts.read(f, types) for f in task.final]
        tr.checks = []
        for text, fact in zip(task.problem.goal + task.final, goal + extra):
            v = judge.judge(fact)
            tr.checks.append(Check(text, v.holds, v.reason))
        tr.goal_satisfied_in_sim = all(c.holds for c in tr.checks[:len(goal)])


def _replace_word(text: str, word: str, by: str) -> str:
    import re
    return re.sub(rf"(?<![\w-]){re.escape(word)}(?![\w-])", by, text)


def _fact(m) -> Predicate:
    return Predicate(m.name, tuple(m.args), bool(m.negated))


def _needs_world(s: Scenario) -> bool:
    """Does the scenario start from the table (and model) its predecessor left? Its first task
    sets no table of its own."""
    return not s.tasks[0].scene_yaml


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def _landmark(m) -> Landmark:
    """A Landmark message (or anything shaped like one) as an iropro.domain.Landmark."""
    p, o = m.pose.pose.position, m.pose.pose.orientation
    return Landmark(m.name, m.kind, m.type or "unknown", (p.x, p.y, p.z), (o.x, o.y, o.z, o.w),
                    (m.size.x, m.size.y, m.size.z))
