"""Executing a plan: keyframes re-targeted onto the bound landmarks, IK, timed trajectories,
gripper steps, and the robot's mental model of the world, checked against perception.

For each plan step:
  1. bind the action's parameters to the step's landmarks (their poses from the mental model);
  2. dry-run the keyframes on a copy of the mental model: each pose keyframe becomes an absolute
     tool pose through its reference landmark's top-centre frame (a released object has moved,
     so later poses relative to it follow it), then a joint target by IK within the joint limits,
     seeded with the joints saved at demonstration time; a keyframe that no arm configuration
     reaches stops the step BEFORE the arm moves;
  3. run it: a minimum-jerk joint trajectory per pose, timed so no joint exceeds
     speed_fraction x its velocity limit; gripper commands in between;
  4. update the mental model (thesis 7.3.2): the step's symbolic effects, and the landmark poses,
     with a held object carried by the hand and set down on what the effects say it is on;
  5. with check_perception, detect the scene and compare the facts the actions change (on,
     clear) with the model; a difference stops execution naming the fact.
A gripper that closes on nothing (the driver can tell: holds() is False) fails the step too.
What happens after a failure (plan again, ask the person, stop) is the teaching core's
business (session.TeachingCore.execute); the executor says where and why it stopped.

Drivers are injected (ArmDriver, GripperDriver, kinematics per arm, perceive), so this runs the
same against the simulator through ROS, or against plain-Python stand-ins in unit tests.
"""
from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..domain import (GRIPPER_CLOSE, GRIPPER_OPEN, KEYFRAME_POSE, KIND_OBJECT, KIND_POSITION,
                      ActionModel, Domain, DomainError, Keyframe, Landmark, PlanStep, Predicate,
                      Vocabulary, WorldState)
from . import geometry
from .clearance import SweepCheck, box_corners_in as clearance_corners
from .demonstration import BASE, point_to_box_distance
from .errors import CoreError


class MotionError(Exception):
    """An arm or gripper did not do what it was told (the driver's message says what)."""


class Cancelled(Exception):
    """The user stopped execution."""


# --------------------------------------------------------------------------------------------
# Trajectories
# --------------------------------------------------------------------------------------------
@dataclass
class TrajectoryPoint:
    positions: List[float]
    velocities: List[float]
    accelerations: List[float]
    time: float                    # seconds from the start of the trajectory


def min_jerk_trajectory(start: Sequence[float], goal: Sequence[float],
                        max_velocity: Sequence[float], speed_fraction: float,
                        samples: int = 20, min_duration: float = 0.5,
                        min_spacing: float = 0.1) -> List[TrajectoryPoint]:
    """Joint-space minimum-jerk motion whose peak joint speed is speed_fraction x the limit.

    s(u) = 10u^3 - 15u^4 + 6u^5 peaks at 1.875 delta / T, so T = 1.875 max_i |delta_i| / v_i.
    Starts and ends at rest (zero velocity and acceleration), which the arm driver's tolerance
    checks like. Points are at least min_spacing apart: an arm driver that checks the speed
    implied between where the arm really is and the first point must not see a small settling
    error divided by a tiny first interval.
    """
    q0, q1 = np.asarray(start, float), np.asarray(goal, float)
    vmax = np.asarray(max_velocity, float) * float(speed_fraction)
    if q0.shape != q1.shape or q0.shape != vmax.shape:
        raise ValueError("start, goal and velocity limits must have the same number of joints")
    if np.any(vmax <= 0):
        raise ValueError("velocity limits must be positive")
    delta = q1 - q0
    duration = max(min_duration, 1.875 * float(np.max(np.abs(delta) / vmax)))
    if min_spacing > 0:
        samples = max(2, min(samples, int(duration / min_spacing)))
    pts = []
    for k in range(1, samples + 1):
        u = k / samples
        s = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
        ds = (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / duration
        dds = (60 * u - 180 * u ** 2 + 120 * u ** 3) / duration ** 2
        pts.append(TrajectoryPoint(list(q0 + s * delta), list(ds * delta), list(dds * delta),
                                   u * duration))
    return pts


# --------------------------------------------------------------------------------------------
# The mental model
# --------------------------------------------------------------------------------------------
class MentalModel:
    """What the robot believes between detections: a WorldState plus what each hand holds."""

    def __init__(self, state: WorldState, grasp_distance: float = 0.03):
        self.state = state.copy()
        self.grasp_distance = grasp_distance
        self.held: Dict[str, Tuple[str, np.ndarray]] = {}
        # per arm: what stands on the held object (transitively), with its offset to the tool;
        # a side grasp carries a whole pile, and the model must carry it too
        self.riders: Dict[str, List[Tuple[str, np.ndarray]]] = {}
        # how far below (or above) its position's top each object standing on a position was
        # perceived: what is set down on a position rests there, as perception will see it (a
        # position may be a tape mark on the table, not a pad of the cell's nominal thickness,
        # and the keyframes were taught relative to perceived boxes). Without it, an execution
        # that does not check perception after each step believed a cube set down on a
        # position 5 mm higher than it stood, and a suction cup taught on perceived boxes (it
        # seals within 3 mm) closed on nothing
        self.floors: Dict[str, float] = {}
        for lm in self.state.landmarks.values():
            if lm.kind == KIND_OBJECT:
                self.note_floor(lm.name, self.state)

    def note_floor(self, name: str, state: WorldState) -> None:
        """Remember how object `name` stands on the position `state` says it is on, if any."""
        lm = state.landmarks.get(name)
        for f in state.facts:
            if f.name == "on" and not f.negated and len(f.args) == 2 and f.args[0] == name:
                pos = state.landmarks.get(f.args[1])
                if lm is not None and pos is not None and pos.kind == KIND_POSITION:
                    self.floors[name] = (lm.position[2] - lm.size[2] / 2.0) - \
                        (pos.position[2] + pos.size[2] / 2.0)
                return

    def floor(self, name: str, top: float) -> float:
        """The height an object set down on a position whose top is `top` rests at: as far
        from the top as it stood on a position when perceived, else as the others did
        (median), else on the top."""
        if name in self.floors:
            return top + self.floors[name]
        if self.floors:
            return top + float(np.median(list(self.floors.values())))
        return top

    def copy(self) -> "MentalModel":
        m = MentalModel(self.state, self.grasp_distance)
        m.floors = dict(self.floors)
        m.held = {a: (n, o.copy()) for a, (n, o) in self.held.items()}
        m.riders = {a: [(n, o.copy()) for n, o in r] for a, r in self.riders.items()}
        return m

    def _resting_on(self, name: str) -> List[str]:
        """The objects standing on `name`, and on those, and so on (by the model's on facts)."""
        out: List[str] = []
        todo = [name]
        while todo:
            below = todo.pop()
            for lm in self.state.landmarks.values():
                if lm.kind == KIND_OBJECT and lm.name != name and lm.name not in out and \
                        self.state.holds(Predicate("on", (lm.name, below))):
                    out.append(lm.name)
                    todo.append(lm.name)
        return out

    def grasp(self, arm: str, tool_pose: geometry.Pose, prefer: Sequence[str] = ()) -> str:
        """The object at the hand is now held (a preferred one when it is close enough)."""
        taken = {n for n, _ in self.held.values()}
        objs = [lm for lm in self.state.landmarks.values()
                if lm.kind == KIND_OBJECT and lm.name not in taken]
        scored = sorted((point_to_box_distance(tool_pose[0], lm), lm.name not in prefer,
                         lm.name, lm) for lm in objs)
        close = [s for s in scored if s[0] <= self.grasp_distance]
        if not close:
            return ""
        preferred = [s for s in close if not s[1]]
        lm = (preferred or close)[0][3]
        tool_inv = np.linalg.inv(geometry.matrix(*tool_pose))

        def offset(o: Landmark) -> np.ndarray:
            return tool_inv @ geometry.matrix(o.position, o.orientation)
        self.held[arm] = (lm.name, offset(lm))
        self.riders[arm] = [(n, offset(self.state.landmarks[n]))
                            for n in self._resting_on(lm.name)]
        return lm.name

    def carry(self, arm: str, tool_pose: geometry.Pose) -> None:
        if arm in self.held:
            tool = geometry.matrix(*tool_pose)
            for name, offset in [self.held[arm]] + self.riders.get(arm, []):
                lm = self.state.landmarks[name]
                pos, quat = geometry.pose_of(tool @ offset)
                lm.position, lm.orientation = pos, geometry.yaw_quaternion(geometry.yaw_of(quat))

    def release(self, arm: str, tool_pose: geometry.Pose, support: str = "") -> str:
        """Let go: the object settles on `support` (or on whatever is under it)."""
        if arm not in self.held:
            return ""
        self.carry(arm, tool_pose)
        name, _ = self.held.pop(arm)
        riders = [self.state.landmarks[n] for n, _ in self.riders.pop(arm, [])]
        lm = self.state.landmarks[name]
        riding = {id(r) for r in riders}
        below = self.state.landmarks.get(support) if support else self._under(lm, riding)
        if below is not None:
            top = below.position[2] + below.size[2] / 2.0
            if below.kind == KIND_POSITION:
                top = self.floor(name, top)
            dz = top + lm.size[2] / 2.0 - lm.position[2]
            for o in [lm] + riders:       # what rides on it settles by as much as it does
                o.position = (o.position[0], o.position[1], o.position[2] + dz)
        return name

    def _under(self, lm: Landmark, skip=frozenset()) -> Optional[Landmark]:
        bottom = lm.position[2] - lm.size[2] / 2.0
        cands = [o for o in self.state.landmarks.values() if o is not lm and id(o) not in skip and
                 point_to_box_distance((lm.position[0], lm.position[1], o.position[2]), o) == 0.0
                 and o.position[2] + o.size[2] / 2.0 <= bottom + 0.02]
        return max(cands, key=lambda o: o.position[2] + o.size[2] / 2.0, default=None)

    def holding(self, arm: str) -> str:
        return self.held.get(arm, ("", None))[0]


# --------------------------------------------------------------------------------------------
# Drivers (what execution needs from the robot)
# --------------------------------------------------------------------------------------------
class ArmDriver:
    """Interface: the node implements it with FollowJointTrajectory action clients."""

    def joints(self, arm: str) -> List[float]:
        raise NotImplementedError

    def follow(self, arm: str, joint_names: Sequence[str], points: Sequence[TrajectoryPoint],
               should_stop: Callable[[], bool]) -> None:
        """Run a trajectory to its end; raise MotionError on failure, Cancelled when stopped."""
        raise NotImplementedError

    def watch_robot(self, on: bool) -> None:
        """While on (one execution of a plan), a restart of the robot (its driver) fails every
        later motion and gripper command with a MotionError that names it: after a restart
        what the grippers hold, and what the arm did of its last command, are not known to be
        what the plan left. Off: no such check (teaching, dragging)."""

    def robot_restarted(self) -> str:
        """The robot's driver when it restarted since watch_robot(True) (e.g. "/sim"), else
        ""."""
        return ""


class GripperDriver:
    def command(self, arm: str, command: str, position: float) -> None:
        raise NotImplementedError

    def holds(self, arm: str) -> Optional[bool]:
        """Whether the gripper holds something after its last command (None: cannot tell)."""
        return None


# --------------------------------------------------------------------------------------------
# Execution
# --------------------------------------------------------------------------------------------
@dataclass
class Motion:
    keyframe: Keyframe
    target: Optional[geometry.Pose] = None         # absolute tool pose, for pose keyframes
    joints: Optional[List[float]] = None


@dataclass
class Progress:
    step: int
    steps_total: int
    keyframe: int
    keyframes_total: int
    text: str
    state: str = "running"              # running | recovering | waiting_for_choice
    failure: str = ""                   # what failed, in English
    choices: List[str] = field(default_factory=list)
    plan: List[PlanStep] = field(default_factory=list)


@dataclass
class ExecutionResult:
    success: bool
    steps_done: int
    message: str
    mismatches: List[Predicate] = field(default_factory=list)
    model: Optional[WorldState] = None          # the mental model at the end
    perceived: Optional[WorldState] = None      # the last detection, when one was made
    cancelled: bool = False
    recoveries: List[str] = field(default_factory=list)
    replans: int = 0
    failed_step: Optional[PlanStep] = None      # the step that failed (None: before any)
    before_start: bool = False                  # failed before its first step moved the arm


class PlanExecutor:
    """Runs plan steps (or a demonstration replay) on the arms; see the module docstring.

    kinematics: arm -> object with joint_names, lower, upper, max_velocity, ik(pos, quat, seed),
    fk(joints) (iropro.kinematics.ArmKinematics). perceive: (mental model landmarks) ->
    WorldState, used when check_perception is on.
    """

    def __init__(self, domain: Domain, vocabulary: Vocabulary, kinematics: Dict[str, object],
                 arms: ArmDriver, gripper: GripperDriver, speed_fraction: float = 0.7,
                 perceive: Optional[Callable[[List[Landmark]], WorldState]] = None,
                 position_tolerance: float = 0.01, orientation_tolerance: float = 0.1,
                 compared_predicates: Sequence[str] = ("on", "clear"),
                 return_home: bool = True):
        self.domain = domain
        self.vocabulary = vocabulary
        self.kinematics = kinematics
        self.arms = arms
        self.gripper = gripper
        self.speed_fraction = speed_fraction
        self.perceive = perceive
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self.compared = set(compared_predicates)
        # After each step the arms that moved go back to the joints they started from (the
        # thesis's neutral pose), so the camera sees the table and not the arm.
        self.return_home = return_home
        # motion is in joint space: a sweep that passes through an object goes round it from
        # above (iropro.core.clearance); None: straight, as demonstrated
        self.sweep: Optional[SweepCheck] = SweepCheck()
        self.clearance = 0.02               # m between the hand and the tops it goes over
        self._home: Dict[str, List[float]] = {}
        self.notes: List[str] = []          # what was only approximately done
        self._label = ""
        self.feedback: Callable[[Progress], None] = lambda p: None
        self.should_stop: Callable[[], bool] = lambda: False
        self._assumed: Dict[Predicate, bool] = {}
        # from the reach analysis (iropro.core.reach): the joints it solved a target with, tried
        # first; and where a target it thought reachable turned out not to be
        self.seed_for: Callable[[str, geometry.Pose], Optional[List[float]]] = lambda a, t: None
        self.unreachable: Callable[[str, geometry.Pose], None] = lambda a, t: None

    # ---- public -------------------------------------------------------------------------------
    def execute(self, steps: Sequence[PlanStep], model: MentalModel,
                check_perception: bool = True, start: int = 0,
                check_first: bool = True,
                assumed: Optional[Dict[Predicate, bool]] = None) -> ExecutionResult:
        """Run steps[start:]; steps_done counts from the plan's start. check_first: compare
        perception with the model before the first step. assumed: facts the user set in the
        initial state against what was detected (e.g. deleted 'posA is clear' to keep a
        position out of plans), with the value the user gave them; while the model still gives
        them that value, the perception check leaves them alone (the user's decision, not a
        change of the scene)."""
        total = len(steps)
        perceived = None
        self._home = {}
        self.notes = []
        self._assumed = dict(assumed or {})
        if check_perception and check_first and self.perceive is not None and \
                steps[start:]:
            # the scene may have changed since its initial state was detected
            try:
                perceived = self.perceive([lm for lm in model.state.landmarks.values()
                                           if lm.kind == KIND_OBJECT])
            except CoreError as exc:
                return ExecutionResult(False, 0, f"before step 1: cannot check the scene: {exc}",
                                       model=model.state)
            mismatches, text = self.compare(model.state, perceived)
            if mismatches:
                r = ExecutionResult(False, start, f"before step {start + 1}: {text}. The scene "
                                                  f"is not as the problem says: detect the "
                                                  f"initial state and plan again", mismatches,
                                    model.state, perceived)
                r.before_start = True
                return r
            self._adopt_poses(model, perceived)
        for i in range(start, total):
            step = steps[i]
            label = f"step {i + 1}/{total} ({step.text or step.pddl()})"

            def failed(message, **kw):
                r = ExecutionResult(False, i, message, model=model.state, **kw)
                r.failed_step = step
                return r
            try:
                action = self.domain.action(step.action)
                bindings = action.bind(step.args)
            except DomainError as exc:
                return failed(f"{label}: {exc}")
            missing = [p for p in action.ground(step.args)[0] if not model.state.holds(p)]
            if missing:
                facts = ", ".join(f"'{self.vocabulary.english(p)}'" for p in missing)
                return failed(f"{label}: the robot's model says {facts} does not hold, so the "
                              f"step cannot start. Detect the initial state and plan again")
            try:
                self.run_step(action, bindings, model, i, total, label)
                self.go_home(model)
            except Cancelled:
                return failed(f"cancelled during {label}; the arm stopped where it was: detect "
                              f"the scene before planning again", cancelled=True)
            except (CoreError, MotionError) as exc:
                # how the motion differed from the demonstration (a way over a pile) may be why
                went = [n[len(label) + 2:] for n in dict.fromkeys(self.notes)
                        if n.startswith(f"{label}: ")]
                return failed(f"{label}: {exc}" + (f" ({'; '.join(went)})" if went else ""))
            model.state.apply(action.ground(step.args)[1], f"effect of {step.pddl()}")
            if check_perception and self.perceive is not None:
                objects = [lm for lm in model.state.landmarks.values() if lm.kind == KIND_OBJECT]
                try:
                    perceived = self.perceive(objects)
                except CoreError as exc:
                    return ExecutionResult(False, i + 1, f"after {label}: the step was done but "
                                                         f"the scene cannot be checked: {exc}. "
                                                         f"Detect the scene before planning again",
                                           model=model.state)
                mismatches, text = self.compare(model.state, perceived)
                if mismatches:
                    r = ExecutionResult(False, i + 1, f"after {label}: {text}. Detect the "
                                                      f"initial state and plan again from "
                                                      f"what is there",
                                        mismatches, model.state, perceived)
                    r.failed_step = step
                    return r
                self._adopt_poses(model, perceived)
        done = f"done: {total} step{'s' if total != 1 else ''}"
        if self.notes:
            done += "; " + "; ".join(dict.fromkeys(self.notes))
        return ExecutionResult(True, total, done, model=model.state, perceived=perceived)

    def release_and_home(self, model: MentalModel) -> str:
        """After a failed step: open every gripper that may hold something and take the arms
        home (so the camera sees the table). Returns what could not be done ("" when all)."""
        problems = []
        for arm in sorted(set(self._home) | set(model.held)):
            try:
                self.gripper.command(arm, GRIPPER_OPEN, 100.0)
            except (CoreError, MotionError) as exc:
                problems.append(f"the {arm} gripper did not open ({exc})")
            model.held.pop(arm, None)
            model.riders.pop(arm, None)
        try:
            self.go_home(model)
        except Cancelled:
            raise
        except (CoreError, MotionError) as exc:
            problems.append(f"the arms did not go home ({exc})")
        return "; ".join(problems)

    def replay(self, keyframes: Sequence[Keyframe], model: MentalModel,
               name: str = "demonstration") -> ExecutionResult:
        """Run recorded keyframes (references are landmark names) on the current scene."""
        action = ActionModel(name, keyframes=list(keyframes),
                             arm=keyframes[0].arm if keyframes else "left")
        self._home = {}
        try:
            self.run_step(action, {}, model, 0, 1, f"replay of {name}")
            self.go_home(model)
        except Cancelled:
            return ExecutionResult(False, 0, f"replay of {name} cancelled", model=model.state,
                                   cancelled=True)
        except (CoreError, MotionError) as exc:
            return ExecutionResult(False, 0, f"replay of {name}: {exc}", model=model.state)
        return ExecutionResult(True, 1, f"replayed {name}: {len(keyframes)} keyframes",
                               model=model.state)

    # ---- one step -----------------------------------------------------------------------------
    def run_step(self, action: ActionModel, bindings: Dict[str, str], model: MentalModel,
                 index: int, total: int, label: str) -> None:
        if not action.keyframes:
            raise CoreError(f"{action.name} has no demonstrated motion: demonstrate it first")
        self._label = label
        supports = {e.args[0]: e.args[1] for e in
                    (x.substitute(bindings) for x in action.effects)
                    if e.name == "on" and not e.negated}
        moved = [a for a in supports]
        motions = self.plan_step(action, bindings, model.copy(), supports, moved)
        n = len(motions)
        for k, m in enumerate(motions):
            if self.should_stop():
                raise Cancelled()
            self.feedback(Progress(index, total, k, n, f"{label} - keyframe {k + 1}/{n}"))
            kf = m.keyframe
            if kf.kind == KEYFRAME_POSE:
                kin = self.kinematics[kf.arm]
                start = list(self.arms.joints(kf.arm))
                self._home.setdefault(kf.arm, start)
                pts = min_jerk_trajectory(start, m.joints, kin.max_velocity, self.speed_fraction)
                self.arms.follow(kf.arm, kin.joint_names, pts, self.should_stop)
                model.carry(kf.arm, m.target)
            else:
                self.gripper.command(kf.arm, kf.gripper_command, kf.gripper_position)
                if kf.gripper_command == GRIPPER_CLOSE and moved and \
                        self._holds(kf.arm) is False:
                    raise MotionError(f"the {kf.arm} gripper closed on nothing at keyframe "
                                      f"{k + 1}: {' and '.join(moved)} was not where the robot "
                                      f"thought")
                pose = self._tool_pose(kf.arm, motions, k)
                if pose is None:
                    continue
                if kf.gripper_command == GRIPPER_CLOSE:
                    model.grasp(kf.arm, pose, prefer=moved)
                else:
                    held = model.holding(kf.arm)
                    model.release(kf.arm, pose, supports.get(held, ""))

    def _holds(self, arm: str) -> Optional[bool]:
        holds = getattr(self.gripper, "holds", None)
        if holds is None:
            return None
        try:
            return holds(arm)
        except Exception:        # noqa: BLE001 - a driver that cannot tell
            return None

    def go_home(self, model: MentalModel) -> None:
        if not self.return_home:
            return
        for arm, home in self._home.items():
            if self.should_stop():
                raise Cancelled()
            kin = self.kinematics[arm]
            start = list(self.arms.joints(arm))
            if max(abs(a - b) for a, b in zip(start, home)) < 1e-3:
                continue
            for _, q in self.detour(arm, kin, start, home, None, model, -1):
                pts = min_jerk_trajectory(start, q, kin.max_velocity, self.speed_fraction)
                self.arms.follow(arm, kin.joint_names, pts, self.should_stop)
                start = q
            pts = min_jerk_trajectory(start, home, kin.max_velocity, self.speed_fraction)
            self.arms.follow(arm, kin.joint_names, pts, self.should_stop)
            if model.holding(arm):
                model.carry(arm, kin.fk(home))

    def plan_step(self, action: ActionModel, bindings: Dict[str, str], model: MentalModel,
                  supports: Dict[str, str], moved: Sequence[str]) -> List[Motion]:
        """Targets and joint solutions for every keyframe, before anything moves."""
        motions: List[Motion] = []
        last: Dict[str, List[float]] = {}
        for k, kf in enumerate(action.keyframes):
            if kf.kind != KEYFRAME_POSE:
                motions.append(Motion(kf))
                pose = self._tool_pose(kf.arm, motions, k)
                if pose is not None:
                    if kf.gripper_command == GRIPPER_CLOSE:
                        model.grasp(kf.arm, pose, prefer=moved)
                    else:
                        held = model.holding(kf.arm)
                        model.release(kf.arm, pose, supports.get(held, ""))
                continue
            target = self.target(kf, bindings, model.state)
            kin = self.kinematics.get(kf.arm)
            if kin is None:
                raise CoreError(f"keyframe {k + 1}: no kinematics for the {kf.arm} arm")
            seeds = []
            known = self.seed_for(kf.arm, target)
            if known is not None and len(known) == len(kin.joint_names):
                seeds.append(known)
            if len(kf.joint_seed) == len(kin.joint_names):
                seeds.append(list(kf.joint_seed))
            start = list(last[kf.arm]) if kf.arm in last else list(self.arms.joints(kf.arm))
            seeds.append(start)
            try:
                joints = self.solve_ik(kin, target, seeds, k)
            except CoreError:
                self.unreachable(kf.arm, target)
                raise
            for way, way_joints in self.detour(kf.arm, kin, start, joints, target, model, k):
                motions.append(Motion(kf, way, way_joints))
                model.carry(kf.arm, way)
            last[kf.arm] = joints
            motions.append(Motion(kf, target, joints))
            model.carry(kf.arm, target)
        return motions

    def detour(self, arm: str, kin, start: Sequence[float], end: Sequence[float],
               target: Optional[geometry.Pose], model: MentalModel,
               k: int) -> List[Tuple[geometry.Pose, List[float]]]:
        """Waypoints (pose, joints) that take the hand over the objects the straight joint-space
        motion from start to end would sweep it through: up from where it is to above the
        highest of them, across, and down onto the target (target None: only up, then the
        motion goes on to `end`). [] when the motion is clear, or when no waypoint is reachable
        (then it goes straight, as before, and a note says so), or when every way over would
        sweep through something too (then it goes straight, as demonstrated)."""
        if self.sweep is None or not hasattr(kin, "fk"):
            return []
        carried, names = [], set()
        if arm in model.held:
            for name, offset in [model.held[arm]] + model.riders.get(arm, []):
                names.add(name)
                carried.append(clearance_corners(offset, model.state.landmarks[name]))
        boxes = [lm for lm in model.state.landmarks.values()
                 if lm.kind == KIND_OBJECT and lm.name not in names]
        points = self.sweep.hand_points(arm, carried)
        hit = self.sweep.hits(kin.fk, start, end, points, boxes)
        if not hit:
            return []
        top = max(lm.position[2] + lm.size[2] / 2.0 for lm in hit)
        where = f"keyframe {k + 1}" if k >= 0 else "the way home"
        p0 = kin.fk(list(start))
        poses = [(tuple(float(v) for v in p0[0]), tuple(float(v) for v in p0[1]))]
        if target is not None:
            poses.append(target)
        below = max(self.sweep.height_above(points, q) for _, q in poses)
        ways: List[Tuple[geometry.Pose, List[float]]] = []
        clear = False
        for attempt in range(3):        # higher each time the way over still sweeps through
            safe = top + below + self.clearance * (1 + 2 * attempt)
            ways, seed = [], list(start)
            for (x, y, z), quat in poses:
                if z >= safe:
                    continue
                pose = ((x, y, safe), quat)
                try:
                    q = self.solve_ik(kin, pose, [seed, list(end)], k)
                except CoreError:
                    self.notes.append(f"{self._label}: {where} passes close to "
                                      f"{', '.join(lm.name for lm in hit)} (no way over "
                                      f"them within reach)")
                    return []
                ways.append((pose, q))
                seed = q
            legs = [list(start)] + [q for _, q in ways] + [list(end)]
            if not any(self.sweep.hits(kin.fk, a, b, points, boxes)
                       for a, b in zip(legs, legs[1:])):
                clear = True
                break
        if not clear:
            # no way over is clear either (e.g. a side grasp, whose target is beside the pile:
            # coming down on it from above would go through the pile): as demonstrated
            return []
        if ways:
            self.notes.append(f"{self._label}: {where} went over "
                              f"{', '.join(sorted(lm.name for lm in hit))} (the straight "
                              f"motion would have swept the {arm} hand through)")
        return ways

    def target(self, kf: Keyframe, bindings: Dict[str, str], state: WorldState) -> geometry.Pose:
        """The absolute tool pose of a pose keyframe on this scene."""
        ref = kf.reference
        if ref == BASE or not ref:
            return kf.position, kf.orientation
        name = bindings.get(ref, ref)
        if ref.startswith("?") and ref not in bindings:
            raise CoreError(f"keyframe refers to {ref}, which is not a parameter of the action")
        lm = state.landmarks.get(name)
        if lm is None:
            raise CoreError(f"keyframe refers to {name}, which is not in the scene")
        return geometry.absolute(geometry.landmark_frame(lm), (kf.position, kf.orientation))

    def solve_ik(self, kin, target: geometry.Pose, seeds: Sequence[Sequence[float]],
                 k: int) -> List[float]:
        """Joints for a target, within the limits. Tried exactly first; at the edge of the
        workspace, a solution within position_tolerance / orientation_tolerance is accepted
        (and said in self.notes), the way a person accepts a few millimetres."""
        errors = []
        lower, upper = np.asarray(kin.lower, float), np.asarray(kin.upper, float)
        loose = {}
        try:
            params = inspect.signature(kin.ik).parameters
            if "pos_tol" in params and "rot_tol" in params:
                loose = {"pos_tol": self.position_tolerance, "rot_tol": self.orientation_tolerance}
        except (TypeError, ValueError):
            pass
        for options in ({}, loose) if loose else ({},):
            for seed in seeds:
                try:
                    q = np.asarray(kin.ik(target[0], target[1], seed=list(seed), **options),
                                   float)
                except Exception as exc:    # IKError from iropro.kinematics, numerical failure
                    errors.append(str(exc) or type(exc).__name__)
                    continue
                if np.any(q < lower - 1e-6) or np.any(q > upper + 1e-6):
                    errors.append("the solution is outside the joint limits")
                    continue
                pos, quat = kin.fk(list(q))
                dp = geometry.distance(pos, target[0])
                da = geometry.angle_between(quat, target[1])
                if dp > self.position_tolerance or da > self.orientation_tolerance:
                    errors.append(f"closest reach is {dp * 100:.1f} cm and "
                                  f"{math.degrees(da):.0f} deg off")
                    continue
                if options:
                    self.notes.append(f"{self._label}: keyframe {k + 1} reached "
                                      f"{dp * 1000:.0f} mm and {math.degrees(da):.1f} deg from "
                                      f"its target (edge of the arm's reach)")
                return [float(v) for v in np.clip(q, lower, upper)]
        where = ", ".join(f"{v:.3f}" for v in target[0])
        raise CoreError(f"keyframe {k + 1}: no arm configuration reaches ({where}) within the "
                        f"joint limits ({'; '.join(dict.fromkeys(errors))})")

    @staticmethod
    def _tool_pose(arm: str, motions: Sequence[Motion], k: int) -> Optional[geometry.Pose]:
        """Where the hand is at keyframe k: the last pose target of that arm before it."""
        for m in reversed(motions[:k + 1]):
            if m.target is not None and m.keyframe.arm == arm:
                return m.target
        return None

    # ---- checking -----------------------------------------------------------------------------
    def compare(self, model: WorldState, seen: WorldState) -> Tuple[List[Predicate], str]:
        """Facts of the compared predicates that differ. Mismatches are stated as the MODEL
        expects them: a positive literal the model holds and perception does not see, or a
        negated one the model holds false and perception sees true."""
        names = set(model.landmarks)
        assumed = self._assumed

        def relevant(state):
            return {f for f in state.facts if f.name in self.compared and
                    all(a in names for a in f.args) and
                    not (f in assumed and model.holds(f) == assumed[f])}

        expected, got = relevant(model), relevant(seen)
        missing = sorted(expected - got)
        extra = sorted(got - expected)
        say = self.vocabulary.english
        parts = [f"perception does not see {n} any more" for n, lm in model.landmarks.items()
                 if lm.kind == KIND_OBJECT and n not in seen.landmarks]
        parts += [f"perception sees a new object, {n}" for n, lm in seen.landmarks.items()
                  if lm.kind == KIND_OBJECT and n not in model.landmarks]
        parts += [f"the robot expected '{say(f)}' but perception does not see it"
                  for f in missing]
        parts += [f"perception sees '{say(f)}', which the robot did not expect" for f in extra]
        mismatches = missing + [f.negate() for f in extra]
        if not mismatches:
            return [], ""
        return mismatches, "; ".join(parts)

    @staticmethod
    def _adopt_poses(model: MentalModel, seen: WorldState) -> None:
        """After a matching check, take from perception what the camera measures well and keep
        the rest of the model. Taken: where each object is on the table (x, y), how it is turned
        and the height of its top face (the simulator bench: within 1.7 mm at the 95th
        percentile); the centre is put under that top by the model's own height of the object.
        Kept: the sizes (the boxes perception fits to a pile's lower objects are partial, and
        whole perceived boxes made the fourth cube of tower-of-four knock the tower), and
        everything about an object something stands on (its top is hidden). Without the
        measured top, a base let go above its pad stays as high in the model as it was let
        go, and the suction cup no longer reaches it (move-base-anywhere, swap-bases)."""
        covered = {f.args[1] for f in model.state.facts if f.name == "on" and len(f.args) == 2}
        for n, lm in seen.landmarks.items():
            if n not in model.state.landmarks or lm.kind != KIND_OBJECT or n in covered:
                continue
            mine = model.state.landmarks[n]
            if mine.kind != KIND_OBJECT:
                continue
            top = lm.position[2] + lm.size[2] / 2.0
            mine.position = (lm.position[0], lm.position[1], top - mine.size[2] / 2.0)
            mine.orientation = lm.orientation
            model.note_floor(n, seen)
