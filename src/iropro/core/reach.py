"""What each taught action can do where: reach over the table's columns and stack levels.

A plan step re-targets its action's keyframes onto the landmarks bound to its parameters
(execution.PlanExecutor.plan_step). Whether the arm can follow depends on WHERE those landmarks
are when the step runs, and objects move during a plan. So reach is not decided for an object
where it was detected, but for every place it can stand: a column (the table position whose
stack it is in) and a level in that stack (1 = on the table; a position is level 0).

For each action the keyframes are split into groups by what their targets depend on, found by
moving and resizing each parameter's box in a dry run and watching which targets change:

    identity  the box of a bound landmark (its size and turn: a roof is gripped differently)
    situation the column and level of a stack of parameters linked by the action's own 'on'
              preconditions (?obj on ?from: one stack, one situation)

An ordinary pick-and-place has three groups: approach and grasp (relative to ?obj), lift
(relative to ?from) and carry, place and retreat (relative to ?to). A group's reach is a
relation over its identities and situations: (rch claw-top 1: obj1 in column posC at level 2).
It holds when every keyframe of the group has an IK solution within the joint limits, at every
height that level can have with this problem's objects (a base is lower than a cube), at every
turn the object can have by then, and at the object's detected pose while it is still there.
planning_task turns these relations into static facts of the PDDL, so the planner never binds
an action to a place its arm cannot reach.

IK runs batched (iropro.kinematics.ArmKinematics.solve_batch) from the starts execution uses, so
what is found reachable here execution reaches too; the solutions are kept (a cache over target
poses, shared by every problem of the session) and seed execution. Only new targets cost time
when a scene is detected again or edited.
"""
from __future__ import annotations

import copy
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from ..domain import (GRIPPER_CLOSE, KEYFRAME_POSE, KIND_OBJECT, KIND_POSITION, ActionModel,
                      Landmark, Predicate, Problem, TypeHierarchy)
from . import geometry, language
from .demonstration import BASE

SQUARE = geometry.SQUARE_TOLERANCE
POS_ROUND = 0.002            # metres: targets this close share one IK answer
ROT_ROUND = 0.01             # rotation matrix entries (about 0.6 deg)
HEIGHT_ROUND = 0.005         # metres: stack heights this close count as one
YAW_ROUND = math.radians(2)  # object turns this close count as one
PATIENCE = 6                  # iterations without a 5 % gain before a start is given up
MIN_GAIN = 0.05
# iterations for: a target from its keyframe's joints; from the other starts; a margin target
# from its nominal one's solution. A target not solved within them counts as out of reach.
ITERATIONS = (60, 100, 30)
# a target whose first attempt ends this far (metres) from it, turned within this (radians),
# is given up without trying the other starts
HOPELESS = (0.008, 0.012)
# what execution still accepts at the edge of the workspace (PlanExecutor's tolerances)
EDGE = (0.01, 0.1)


# --------------------------------------------------------------------------------------------
# Boxes as arrays (one row per hypothetical scene, "combo")
# --------------------------------------------------------------------------------------------
def _canonical_yaw(yaw, sx, sy):
    """geometry.canonical_yaw, element-wise."""
    yaw, sx, sy = np.broadcast_arrays(np.asarray(yaw, float), np.asarray(sx, float),
                                      np.asarray(sy, float))
    square = np.abs(sx - sy) < SQUARE
    period = np.where(square, math.pi / 2, math.pi)
    y = np.where(~square & (sx > sy), yaw + math.pi / 2, yaw)
    k = np.floor((y + period / 2) / period)
    out = y - k * period
    return np.where(out <= -period / 2 + 1e-12, out + period, out)


def P_STACKABLE(args) -> Predicate:
    """(stackable ?x ?y) over an effect's (on ?x ?y) arguments."""
    return Predicate("stackable", tuple(args))


def _rz(yaw) -> np.ndarray:
    yaw = np.asarray(yaw, float)
    m = np.zeros(yaw.shape + (4, 4))
    c, s = np.cos(yaw), np.sin(yaw)
    m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1] = c, -s, s, c
    m[..., 2, 2] = m[..., 3, 3] = 1.0
    return m


@dataclass
class Boxes:
    """Upright boxes, one per combo: centre (C, 3), yaw (C,), size (C, 3)."""

    centre: np.ndarray
    yaw: np.ndarray
    size: np.ndarray

    @staticmethod
    def of(lm: Landmark, n: int) -> "Boxes":
        return Boxes(np.tile(np.asarray(lm.position, float), (n, 1)),
                     np.full(n, geometry.yaw_of(lm.orientation)),
                     np.tile(np.asarray(lm.size, float), (n, 1)))

    def copy(self) -> "Boxes":
        return Boxes(self.centre.copy(), self.yaw.copy(), self.size.copy())

    def top_frame(self) -> np.ndarray:
        """Top-centre frames (C, 4, 4), as geometry.landmark_frame."""
        m = _rz(_canonical_yaw(self.yaw, self.size[:, 0], self.size[:, 1]))
        m[:, :3, 3] = self.centre
        m[:, 2, 3] += self.size[:, 2] / 2.0
        return m

    def matrix(self) -> np.ndarray:
        m = _rz(self.yaw)
        m[:, :3, 3] = self.centre
        return m


def _upright(m: np.ndarray):
    """(centre, yaw) of poses (C, 4, 4), turned upright (MentalModel.carry)."""
    return m[:, :3, 3].copy(), np.arctan2(m[:, 1, 0], m[:, 0, 0])


def _point_to_box(point, centre, yaw, size) -> float:
    d = np.asarray(point, float) - centre
    c, s = math.cos(-yaw), math.sin(-yaw)
    local = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]])
    out = np.maximum(np.abs(local) - np.asarray(size) / 2.0, 0.0)
    return float(np.linalg.norm(out))


# --------------------------------------------------------------------------------------------
# An action's keyframes as a vectorised dry run
# --------------------------------------------------------------------------------------------
@dataclass
class PoseKeyframe:
    index: int                 # in action.keyframes
    arm: str
    ref: str                   # a parameter (?obj), a fixed landmark name, or BASE
    rel: np.ndarray            # 4x4 in the reference's top-centre frame
    seed: Tuple[float, ...]


class KeyframeProgram:
    """The geometry of PlanExecutor.plan_step for one action, run on many scenes at once.

    A pose keyframe's target is its reference's top-centre frame times its relative pose; a
    held parameter follows the hand (upright); a released one settles on what the action's
    effects put it on. Which parameter a close takes is decided once, on a reference scene,
    by the mental model's rule (the nearest box within grasp_distance, moved ones first)."""

    def __init__(self, action: ActionModel, grasp_distance: float = 0.03):
        self.action = action
        self.params = [p.name for p in action.parameters]
        self.types = action.type_of()
        self.grasp_distance = grasp_distance
        self.moved = {}            # moved parameter -> the parameter it is put on
        taken = set()
        for e in action.effects:
            if e.name == "on" and len(e.args) == 2:
                if e.negated:
                    taken.add(e.args[0])
                elif e.args[0] in self.params:
                    self.moved[e.args[0]] = e.args[1]
        for x in taken:
            if x in self.params and x not in self.moved:
                self.moved[x] = ""
        # stacks of parameters the preconditions link: below[x] = y for (on ?x ?y)
        self.below: Dict[str, str] = {}
        for p in action.preconditions:
            if p.name == "on" and not p.negated and len(p.args) == 2 and \
                    all(a in self.params for a in p.args) and p.args[0] != p.args[1]:
                self.below.setdefault(p.args[0], p.args[1])
        self._break_cycles()
        above = {y: x for x, y in self.below.items()}
        self.anchor = {}           # parameter -> the top of its stack
        for v in self.params:
            top, seen = v, {v}
            while top in above and above[top] not in seen:
                top = above[top]
                seen.add(top)
            self.anchor[v] = top
        self.depth = {}            # parameter -> levels below its anchor
        for v in self.params:
            d, x = 0, self.anchor[v]
            while x != v and x in self.below:
                x, d = self.below[x], d + 1
            self.depth[v] = d
        self.poses: List[PoseKeyframe] = []
        self.events: List[Tuple[str, object]] = []     # ("pose", PoseKeyframe) / ("grip", kf)
        for i, kf in enumerate(action.keyframes):
            if kf.kind == KEYFRAME_POSE:
                ref = kf.reference or BASE
                pk = PoseKeyframe(i, kf.arm, ref, geometry.matrix(kf.position, kf.orientation),
                                  tuple(kf.joint_seed))
                self.poses.append(pk)
                self.events.append(("pose", pk))
            else:
                self.events.append(("grip", kf))
        self.grasped: Dict[int, str] = {}    # event index of a close -> the parameter taken

    def _break_cycles(self):
        for x in list(self.below):
            seen, y = {x}, self.below.get(x)
            while y is not None:
                if y in seen:
                    del self.below[x]
                    break
                seen.add(y)
                y = self.below.get(y)

    def chain(self, anchor: str) -> List[str]:
        """The parameters of a stack, top first."""
        out, x = [anchor], anchor
        while x in self.below and self.below[x] not in out:
            x = self.below[x]
            out.append(x)
        return out

    def decide_grasps(self, boxes: Dict[str, Boxes], statics: Dict[str, Landmark],
                      positions: Iterable[str] = ()) -> None:
        """Which parameter each close takes, in a reference scene (one row)."""
        self.grasped = {}
        positions = set(positions)
        last: Dict[str, np.ndarray] = {}
        held: Dict[str, str] = {}
        for i, (kind, item) in enumerate(self.events):
            if kind == "pose":
                last[item.arm] = self._frame(item.ref, boxes, statics, 1)[0] @ item.rel
                continue
            kf = item
            if kf.arm not in last:
                continue
            if kf.gripper_command == GRIPPER_CLOSE:
                point = last[kf.arm][:3, 3]
                cands = []
                for v in self.params:
                    if v in held.values() or v not in boxes or v in positions:
                        continue
                    b = boxes[v]
                    d = _point_to_box(point, b.centre[0], b.yaw[0], b.size[0])
                    if d <= self.grasp_distance:
                        cands.append((d, v not in self.moved, v))
                if cands:
                    moved = [c for c in cands if not c[1]]
                    v = min(moved or cands)[2]
                    self.grasped[i] = v
                    held[kf.arm] = v
            else:
                held.pop(kf.arm, None)

    @staticmethod
    def _frame(ref: str, boxes: Dict[str, Boxes], statics: Dict[str, Landmark], n: int):
        if ref == BASE or not ref:
            return np.broadcast_to(np.eye(4), (n, 4, 4))
        if ref in boxes:
            return boxes[ref].top_frame()
        return np.broadcast_to(geometry.landmark_frame(statics[ref]), (n, 4, 4))

    def run(self, boxes: Dict[str, Boxes], statics: Dict[str, Landmark], n: int,
            final: Optional[Dict[str, Boxes]] = None) -> np.ndarray:
        """Targets (pose keyframes, scenes, 4, 4) of every pose keyframe in every scene; the
        boxes as the step leaves them go into `final` when given."""
        boxes = {k: v.copy() for k, v in boxes.items()}
        last: Dict[str, np.ndarray] = {}
        held: Dict[str, Tuple[str, np.ndarray]] = {}
        targets = []

        def carry(arm, tool):
            if arm in held:
                v, offset = held[arm]
                boxes[v].centre, boxes[v].yaw = _upright(tool @ offset)

        for i, (kind, item) in enumerate(self.events):
            if kind == "pose":
                t = self._frame(item.ref, boxes, statics, n) @ item.rel
                targets.append(t)
                last[item.arm] = t
                carry(item.arm, t)
                continue
            kf = item
            if kf.arm not in last:
                continue
            tool = last[kf.arm]
            if kf.gripper_command == GRIPPER_CLOSE:
                v = self.grasped.get(i)
                if v is not None and v in boxes:
                    held[kf.arm] = (v, np.linalg.inv(tool) @ boxes[v].matrix())
            elif kf.arm in held:
                carry(kf.arm, tool)
                v, _ = held.pop(kf.arm)
                support = self.moved.get(v, "")
                if support in boxes:       # it settles on what the effects put it on
                    s = boxes[support]
                    boxes[v].centre[:, 2] = s.centre[:, 2] + s.size[:, 2] / 2.0 + \
                        boxes[v].size[:, 2] / 2.0
        if final is not None:
            final.update(boxes)
        return np.stack(targets) if targets else np.zeros((0, n, 4, 4))


# --------------------------------------------------------------------------------------------
# Reach relations of one problem
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Group:
    """Keyframes of one action whose targets depend on the same things."""

    action: str
    number: int                       # 1, 2, ... within the action
    keyframes: Tuple[int, ...]        # indices into action.keyframes
    identities: Tuple[str, ...]       # parameters whose box matters
    situations: Tuple[str, ...]       # stack anchors whose column and level matter
    arm: str

    @property
    def predicate(self) -> str:
        return f"reach-{self.action}-{self.number}"

    def args(self) -> Tuple[str, ...]:
        """The parameters of the relation: identities, then (column, level) per situation."""
        return self.identities + tuple(x for a in self.situations
                                       for x in (column_var(a), level_var(a)))


def column_var(param: str) -> str:
    return f"?col-{param.lstrip('?')}"


def level_var(param: str) -> str:
    return f"?lvl-{param.lstrip('?')}"


def level_name(k: int) -> str:
    return f"level{k}"


@dataclass
class ActionReach:
    action: str
    arm: str
    groups: List[Group] = field(default_factory=list)
    # per group: the tuples (identity names..., column, level number, ...) that are reachable
    holds: Dict[int, set] = field(default_factory=dict)
    # per group: every tuple checked (so "not reachable" is known, not just "not listed")
    checked: Dict[int, set] = field(default_factory=dict)
    why: Dict[int, Dict[tuple, str]] = field(default_factory=dict)
    error: str = ""           # why the action cannot be analysed (no motion, ...)
    # the tuples that hold only at the edge of the workspace too (what execution accepts,
    # without the margin); a superset of holds
    holds_edge: Dict[int, set] = field(default_factory=dict)

    def at_edge(self) -> "ActionReach":
        """The same relations, counting the edge of the workspace as reachable."""
        out = copy.copy(self)
        out.holds = {g: set(self.holds.get(g, ())) | set(t) for g, t in self.holds_edge.items()}
        return out

    def facts(self) -> List[Predicate]:
        out = []
        for g in self.groups:
            for t in sorted(self.holds.get(g.number, ())):
                out.append(Predicate(g.predicate, _fact_args(g, t)))
        return out


def _fact_args(g: Group, t: tuple) -> Tuple[str, ...]:
    n = len(g.identities)
    out = list(t[:n])
    for k in range(len(g.situations)):
        out += [t[n + 2 * k], level_name(t[n + 2 * k + 1])]
    return tuple(out)


@dataclass
class Place:
    """Where an object stands when the problem starts: column and level (None: off the pads)."""

    column: Optional[str]
    level: int


@dataclass
class ProblemReach:
    """The reach of every action over one problem's landmarks."""

    actions: Dict[str, ActionReach]
    columns: List[str]
    levels: int                           # the highest level an object can have
    places: Dict[str, Place]              # object -> initial place
    seconds: float = 0.0
    targets: int = 0                      # distinct IK targets the problem needed
    solved: int = 0                       # of them, solved now (not from the cache)
    warnings: List[str] = field(default_factory=list)
    edge: bool = False                    # the relations count the workspace's edge in

    def facts(self) -> List[Predicate]:
        return [f for r in self.actions.values() for f in r.facts()]

    @property
    def edge_only(self) -> bool:
        """Is anything reachable at the edge of the workspace and not well inside it?"""
        return any(set(t) - r.holds.get(g, set()) for r in self.actions.values()
                   for g, t in r.holds_edge.items())

    def at_edge(self) -> "ProblemReach":
        out = copy.copy(self)
        out.actions = {n: r.at_edge() for n, r in self.actions.items()}
        out.edge = True
        return out

    def can(self, action: str, group: int, *values) -> bool:
        r = self.actions.get(action)
        return r is not None and tuple(values) in r.holds.get(group, set())


class IKCache:
    """IK answers per arm and target pose (rounded), shared by every problem of a session."""

    NEAR = (0.01, 0.1)      # metres, radians: a target this close to a solved one is "the same"

    def __init__(self):
        self.solved: Dict[tuple, Optional[np.ndarray]] = {}
        self.levels: Dict[tuple, int] = {}
        self.poses: Dict[tuple, np.ndarray] = {}
        self.vetoed: set = set()

    @staticmethod
    def key(arm: str, m: np.ndarray) -> tuple:
        return IKCache.keys(arm, m[None])[0]

    @staticmethod
    def keys(arm: str, ms: np.ndarray) -> List[tuple]:
        """Cache keys of target poses (N, 4, 4): position and rotation matrix, rounded."""
        p = np.round(ms[:, :3, 3] / POS_ROUND).astype(np.int64)
        r = np.round(ms[:, :3, :3].reshape(-1, 9) / ROT_ROUND).astype(np.int64)
        rows = np.ascontiguousarray(np.concatenate([p, r], axis=1))
        return [(arm, b) for b in map(bytes, rows)]

    def put(self, key, pose: np.ndarray, joints: Optional[np.ndarray], level: int = 2) -> None:
        """level 2: solved to the IK's own tolerance; 1: only to execution's (the edge of the
        workspace: a centimetre, 0.1 rad); 0 (joints None): not at all."""
        self.solved[key] = joints if level > 0 else None
        self.levels[key] = level if joints is not None else 0
        self.poses[key] = pose

    def level(self, key) -> int:
        if key in self.vetoed:
            return 0
        return self.levels.get(key, 0)

    def get(self, key):
        """(reachable to the IK's tolerance?, joints); (None, None) when never solved."""
        if key in self.vetoed:
            return False, None
        if key not in self.solved:
            return None, None
        return self.levels.get(key, 0) >= 2, self.solved[key]

    def _near(self, arm: str, target: geometry.Pose):
        m = geometry.matrix(*target)
        out = []
        for k, pose in self.poses.items():
            if k[0] != arm:
                continue
            dp = float(np.linalg.norm(pose[:3, 3] - m[:3, 3]))
            if dp > self.NEAR[0]:
                continue
            c = (np.trace(pose[:3, :3].T @ m[:3, :3]) - 1.0) / 2.0
            if math.acos(max(-1.0, min(1.0, c))) <= self.NEAR[1]:
                out.append((dp, k))
        return sorted(out)

    def veto(self, arm: str, target: geometry.Pose) -> None:
        """Execution found no solution here after all: the targets around it are unreachable
        from now on (a problem analysed again avoids them)."""
        for _, k in self._near(arm, target):
            self.vetoed.add(k)

    def seed_for(self, arm: str, target: geometry.Pose) -> Optional[List[float]]:
        """The joints of the nearest solved target (to start execution's IK from)."""
        for _, k in self._near(arm, target):
            q = self.solved.get(k)
            if q is not None and k not in self.vetoed:
                return [float(v) for v in q]
        return None


@dataclass
class Scene:
    """Boxes (centre, yaw, size) of some parameters in one hypothetical scene."""

    boxes: Dict[str, Tuple[Tuple[float, float, float], float, Tuple[float, float, float]]]


@dataclass
class Check:
    """One tuple of one group's relation, and the scenes it must hold in."""

    group: Group
    key: tuple
    scenes: List[Scene]
    targets: List[List[tuple]] = field(default_factory=list)    # per scene: IK cache keys


@dataclass
class _Context:
    problem: Problem
    types: TypeHierarchy
    columns: List[str]
    objects: List[str]
    places: Dict[str, Place]
    levels: int
    heights: Dict[int, List[float]]
    yaws: Dict[str, List[float]]
    statics: Dict[str, Landmark]
    static: frozenset = frozenset()       # predicates no action changes
    max_level: Dict[str, int] = field(default_factory=dict)   # object -> highest level it can have
    boxes: Dict[str, tuple] = field(default_factory=dict)     # landmark -> (centre, yaw, size)

    def box(self, name: str) -> tuple:
        """The landmark as a box (centre, yaw, size); worked out once per analysis, as every
        scene of every check asks again."""
        hit = self.boxes.get(name)
        if hit is None:
            lm = self.statics[name] if name in self.statics else self.problem.landmarks[name]
            hit = (tuple(lm.position), geometry.yaw_of(lm.orientation), tuple(lm.size))
            self.boxes[name] = hit
        return hit


class ReachAnalysis:
    """Reach relations for problems; see the module docstring.

    kinematics: arm -> iropro.kinematics.ArmKinematics (or anything with ik(); then each target
    is solved on its own, for stand-ins in tests). The tolerances are the IK's own: a keyframe is
    reachable when the arm gets the gripper to it, not near it (execution still accepts a
    centimetre at the edge of the workspace, for a scene that is not quite where planned)."""

    def __init__(self, cell, kinematics: Dict[str, object], position_tolerance: float = 0.002,
                 orientation_tolerance: float = 0.02, grasp_distance: float = 0.03,
                 margin: float = 0.01):
        self.cell = cell
        self.kinematics = kinematics
        # a target counts as reachable when it is also reachable `margin` farther from the
        # arm's shoulder: objects are never set down exactly where planned, and a plan must not
        # rest on a pose the arm only just reaches
        self.margin = margin
        self._shoulders = {}
        for arm, kin in kinematics.items():
            chain = getattr(kin, "chain", None)
            if chain is not None:
                _, _, origins, _ = chain.frames(np.zeros((1, len(kin.joint_names))))
                self._shoulders[arm] = origins[0, 0, :2].copy()
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self.grasp_distance = grasp_distance
        self.cache = IKCache()
        self._programs: Dict[tuple, Tuple[KeyframeProgram, List[Group]]] = {}
        self._last: Tuple[tuple, Optional[ProblemReach]] = ((), None)
        self.pad_top = cell.table.height + cell.pad_size[2]
        self.default_size = tuple(next(iter(cell.object_types.values())).size) \
            if cell.object_types else (0.06, 0.06, 0.05)

    # ---- the public entry points ------------------------------------------------------------
    def analyse(self, actions: Sequence[ActionModel], problem: Problem,
                types: TypeHierarchy) -> ProblemReach:
        """Reach of every action over the problem's landmarks. The IK answers are cached over
        target poses, so a problem detected again costs only its new targets."""
        key = (self._problem_key(actions, problem), len(self.cache.vetoed))
        if self._last[0] == key:
            return self._last[1]
        start = time.perf_counter()
        columns = sorted(n for n, lm in problem.landmarks.items() if lm.kind == KIND_POSITION
                         and n in problem.objects)
        objects = sorted(n for n, lm in problem.landmarks.items() if lm.kind == KIND_OBJECT
                         and n in problem.objects)
        places, warnings = initial_places(problem, columns)
        levels = max(1, len(objects))
        statics = {lm.name: lm for lm in self.cell.position_landmarks()}
        statics.update(problem.landmarks)
        changed = {e.name for a in actions for e in a.effects}
        static = frozenset({f.name for f in problem.init} - changed)
        ctx = _Context(problem, types, columns, objects, places, levels,
                       self._heights(problem, objects, levels),
                       self._yaws(actions, problem, types, objects),
                       statics, static,
                       self._max_levels(actions, problem, objects, places, levels))
        out = ProblemReach({}, columns, levels, places, warnings=warnings)
        todo: Dict[tuple, tuple] = {}
        work = []
        for a in actions:
            r, checks = self._prepare(a, ctx)
            out.actions[a.name] = r
            if checks:
                prog, _ = self._program(a)
                for g in r.groups:
                    mine = [c for c in checks if c.group.number == g.number]
                    self._targets(prog, g, mine, ctx, todo)
                work.append((r, checks))
        out.targets = len({k for _, cs in work for c in cs for ks in c.targets for k, _ in ks})
        out.solved = self._ik(todo)
        level = self.cache.level
        for r, checks in work:
            for c in checks:
                r.checked.setdefault(c.group.number, set()).add(c.key)
                if not c.targets:
                    continue
                # well inside: every target (and its margin twin) to the IK's own tolerance;
                # at the edge: every target as execution would still accept it
                if all(level(k) >= 2 for ks in c.targets for k, _ in ks):
                    r.holds.setdefault(c.group.number, set()).add(c.key)
                if all(level(k) >= 1 for ks in c.targets for k, margin in ks if not margin):
                    r.holds_edge.setdefault(c.group.number, set()).add(c.key)
        out.seconds = time.perf_counter() - start
        self._last = (key, out)
        return out

    def describe(self, action: ActionModel, sample: Optional[Landmark], types: TypeHierarchy,
                 gripper: str = "") -> List[str]:
        """The action's reach in English over the cell's positions, for an object like the
        one it was demonstrated on: "reach: the claw (claw-top) reaches posM, posC and posB;
        not posA". Levels 1 to 3 are looked at: an object on the table, or on one or two others."""
        if not action.keyframes:
            return []
        prog, _ = self._program(action)
        obj = next(iter(prog.moved), None)
        if obj is None:
            return []
        to = prog.moved.get(obj, "")
        positions = {lm.name: lm for lm in self.cell.position_landmarks()}
        want = prog.types.get(obj, "object")
        if sample is not None and sample.type in types and want in types and \
                types.is_a(sample.type, want):
            otype, size = sample.type, tuple(sample.size)
        else:            # an object type the parameter takes, of the cell's sizes
            kinds = [t for t in self.cell.object_types
                     if t in types and want in types and types.is_a(t, want)]
            otype = kinds[0] if kinds else want
            size = tuple(self.cell.object_types[otype].size) if kinds else self.default_size
        prob = Problem("reach-of-" + action.name)
        for n, lm in positions.items():
            prob.landmarks[n] = lm
            prob.objects[n] = lm.type
        col = sorted(positions)[0]
        x, y = self.cell.positions[col]
        below = col
        for k in range(3):
            name = f"sample{k + 1}"
            prob.landmarks[name] = Landmark(name, KIND_OBJECT, otype,
                                            (x, y, self.pad_top + size[2] * (k + 0.5)),
                                            size=size)
            prob.objects[name] = otype
            prob.init.append(Predicate("on", (name, below)))
            below = name
        r = self.analyse([action], prob, types).actions[action.name]
        who = gripper or f"the {action.arm} arm"
        if r.error:
            return [f"reach: {who} ({action.name}) {r.error}"]
        # the levels the action's types allow: from a position only = from the table
        frm = prog.below.get(obj)
        takes = {1} if frm and not self._admits_kind(prog, frm, KIND_OBJECT, types) else \
            ({2, 3} if frm and not self._admits_kind(prog, frm, KIND_POSITION, types)
             else {1, 2, 3})
        puts = {0} if not self._admits_kind(prog, to, KIND_OBJECT, types) else \
            ({1, 2} if not self._admits_kind(prog, to, KIND_POSITION, types) else {0, 1, 2})
        ok, partial, edge, never = [], [], [], []
        wide = r.at_edge()
        for p in sorted(positions):
            pick = {lv for lv in takes if self.can_pick(r, prog, p, lv)}
            place = {lv for lv in puts if self.can_place(r, prog, p, lv, to)}
            if pick == takes and place == puts:
                ok.append(p)
            elif not pick and not place:
                if {lv for lv in takes if self.can_pick(wide, prog, p, lv)} == takes and \
                        {lv for lv in puts if self.can_place(wide, prog, p, lv, to)} == puts:
                    edge.append(p)
                else:
                    never.append(p)
            else:
                partial.append(_partial_text(p, pick, place))
        parts = []
        if ok:
            parts.append(f"reaches {language.and_list(ok)}")
        parts += partial
        if edge:
            parts.append(f"{language.and_list(edge)} only at the edge of its reach (used when "
                         f"no plan does without)")
        if never:
            parts.append(f"not {language.and_list(never)}")
        return [f"reach: {who} ({action.name}) " + "; ".join(parts)] if parts else []

    # ---- questions about one action's relations ------------------------------------------------
    def relevant(self, prog: KeyframeProgram, r: ActionReach, anchor: str) -> List[Group]:
        return [g for g in r.groups if anchor in g.situations]

    def can_pick(self, r: ActionReach, prog: KeyframeProgram, column: str, level: int,
                 obj_name: Optional[str] = None) -> bool:
        """Every checked tuple that puts the moved object at (column, level) before the step
        holds (for that object when given)."""
        obj = next(iter(prog.moved), None)
        if obj is None:
            return False
        return self._all_hold(r, prog, prog.anchor[obj], column,
                              level + prog.depth.get(obj, 0), {obj: obj_name} if obj_name
                              else {})

    def can_place(self, r: ActionReach, prog: KeyframeProgram, column: str, level: int,
                  to: str, obj_name: Optional[str] = None) -> bool:
        """... that puts the destination's top at (column, level)."""
        if not to:
            return False
        want = {}
        if obj_name:
            want[next(iter(prog.moved))] = obj_name
        if level == 0:
            want[to] = column
        return self._all_hold(r, prog, prog.anchor[to], column, level + prog.depth.get(to, 0),
                              want)

    def _all_hold(self, r, prog, anchor, column, level, want) -> bool:
        groups = self.relevant(prog, r, anchor)
        if not groups:
            return not r.error
        for g in groups:
            n = len(g.identities)
            k = g.situations.index(anchor)
            keys = [key for key in r.checked.get(g.number, ())
                    if key[n + 2 * k] == column and key[n + 2 * k + 1] == level and
                    all(key[g.identities.index(v)] == name for v, name in want.items()
                        if v in g.identities)]
            if not keys or not all(key in r.holds.get(g.number, ()) for key in keys):
                return False
        return True

    # ---- one action ---------------------------------------------------------------------------
    def _program(self, action: ActionModel) -> Tuple[KeyframeProgram, List[Group]]:
        key = _action_key(action)
        hit = self._programs.get(key)
        if hit is None:
            prog = KeyframeProgram(action, self.grasp_distance)
            hit = (prog, self._groups(prog))
            self._programs[key] = hit
        return hit

    def program(self, action: ActionModel) -> KeyframeProgram:
        return self._program(action)[0]

    def _reference_boxes(self, prog: KeyframeProgram) -> Dict[str, Tuple]:
        """A scene with a box for every parameter: each stack in its own column, objects
        cube-sized, a position parameter at the bottom of its stack a pad."""
        cols = sorted(self.cell.positions)
        out = {}
        pad = tuple(self.cell.pad_size)
        s = self.default_size
        for i, a in enumerate(sorted(set(prog.anchor.values()))):
            x, y = self.cell.positions[cols[(i + 1) % len(cols)]]
            chain = prog.chain(a)
            z = self.pad_top
            for v in reversed(chain):
                if v == chain[-1] and prog.types.get(v) == "position":
                    out[v] = ((x, y, self.pad_top - pad[2] / 2.0), 0.0, pad)
                else:
                    out[v] = ((x, y, z + s[2] / 2.0), 0.0, tuple(s))
                    z += s[2]
        return out

    @staticmethod
    def _batch(ref: Dict[str, Tuple], n: int) -> Dict[str, Boxes]:
        return {v: Boxes(np.tile(np.asarray(c, float), (n, 1)), np.full(n, float(y)),
                         np.tile(np.asarray(sz, float), (n, 1))) for v, (c, y, sz) in ref.items()}

    def _groups(self, prog: KeyframeProgram) -> List[Group]:
        """Keyframes grouped by what their targets depend on (found by perturbation)."""
        if not prog.poses:
            return []
        statics = {lm.name: lm for lm in self.cell.position_landmarks()}
        anchors = sorted(set(prog.anchor[v] for v in prog.params))
        variables = [("id", v) for v in prog.params] + [("sit", a) for a in anchors]
        n = 1 + len(variables)
        ref = self._reference_boxes(prog)
        positions = {v for v in ref if prog.types.get(v) == "position"}
        prog.decide_grasps(self._batch(ref, 1), statics, positions)
        boxes = self._batch(ref, n)
        for i, (kind, v) in enumerate(variables, start=1):
            if kind == "id":
                b = boxes[v]
                b.yaw[i] += 0.3
                b.size[i] += (0.01, 0.012, 0.01)
                b.centre[i, 2] += 0.005          # its bottom stays where it was
            else:
                for m in prog.chain(v):
                    boxes[m].centre[i] += (0.03, -0.02, 0.04)
        try:
            targets = prog.run(boxes, statics, n)
        except KeyError:                 # a reference to a landmark of no scene: none
            return []
        deps = []
        for k in range(len(prog.poses)):
            d = np.abs(targets[k, 1:] - targets[k, :1]).reshape(n - 1, -1).max(axis=1)
            deps.append(frozenset(variables[i] for i in range(n - 1) if d[i] > 1e-7))
        order: Dict[tuple, List[int]] = {}
        for k, d in enumerate(deps):
            order.setdefault((prog.poses[k].arm, d), []).append(k)
        groups = []
        for number, ((arm, d), ks) in enumerate(sorted(order.items(), key=lambda kv: kv[1][0]),
                                                start=1):
            ids = tuple(sorted(v for kind, v in d if kind == "id"))
            sits = tuple(sorted(v for kind, v in d if kind == "sit"))
            groups.append(Group(prog.action.name, number, tuple(ks), ids, sits, arm))
        return groups

    def _prepare(self, action: ActionModel, ctx: _Context) -> Tuple[ActionReach, List[Check]]:
        r = ActionReach(action.name, action.arm)
        if not any(k.kind == KEYFRAME_POSE for k in action.keyframes):
            r.error = "has no demonstrated motion"
            return r, []
        arms = sorted({k.arm for k in action.keyframes if k.kind == KEYFRAME_POSE})
        missing = [a for a in arms if a not in self.kinematics]
        if missing:
            r.error = f"has no arm model for the {' and '.join(missing)} arm"
            return r, []
        prog, groups = self._program(action)
        for k in prog.poses:
            if k.ref not in prog.params and k.ref not in (BASE, "") and k.ref not in ctx.statics:
                r.error = f"refers to {k.ref} (keyframe {k.index + 1}), which is not in the scene"
                return r, []
        r.groups = groups
        checks = []
        for g in groups:
            checks += self._checks(prog, g, ctx)
        return r, checks

    # ---- the scenes a group is checked in ---------------------------------------------------
    def _candidates(self, prog: KeyframeProgram, v: str, ctx: _Context) -> List[str]:
        """The landmarks v can be bound to: of its type, and with every fact the action needs
        of v alone and no action changes (obj is thin: the claw) true of them."""
        t = prog.types.get(v, "")
        needs = [p for p in prog.action.preconditions
                 if p.args == (v,) and p.name in ctx.static]
        init = set(ctx.problem.init)
        return [n for n, ot in ctx.problem.objects.items()
                if n in ctx.problem.landmarks and t in ctx.types and ot in ctx.types and
                ctx.types.is_a(ot, t) and
                all((p.substitute({v: n}).positive() in init) != p.negated for p in needs)]

    def _checks(self, prog: KeyframeProgram, g: Group, ctx: _Context) -> List[Check]:
        """Every assignment of the group's identities and situations that can occur."""
        id_choices = [self._candidates(prog, v, ctx) for v in g.identities]
        sit_choices = [[(c, lv) for c in ctx.columns for lv in range(ctx.levels + 1)]
                       for _ in g.situations]
        out = []
        for ids in itertools.product(*id_choices):
            bound = dict(zip(g.identities, ids))
            for sits in itertools.product(*sit_choices):
                # an object never stands higher than what may stand under it allows
                if any(bound.get(a) in ctx.max_level and lv > ctx.max_level[bound[a]]
                       for a, (_, lv) in zip(g.situations, sits)):
                    continue
                scenes = self._scenes(prog, g, bound, dict(zip(g.situations, sits)), ctx)
                if scenes:
                    out.append(Check(g, ids + tuple(x for s in sits for x in s), scenes))
        return out

    def _scenes(self, prog, g: Group, bound: Dict[str, str], sits, ctx: _Context) -> List[Scene]:
        """The scenes an assignment must hold in: each height the levels below can have, each
        turn the objects can have, and the detected scene while everything is still there.
        Empty when the assignment cannot occur (a position up in a stack, a stack too low)."""
        lms = ctx.problem.landmarks
        per_stack = []                 # per situation: the scene variants of that stack
        for a, (col, top) in sits.items():
            chain = prog.chain(a)      # top first
            names = [bound.get(v) for v in chain]
            low = top - (len(chain) - 1)               # the level of the stack's bottom
            if low < 0:
                return []
            pos_bottom = low == 0
            for i, (v, n) in enumerate(zip(chain, names)):
                is_pos = pos_bottom and i == len(chain) - 1
                kind = KIND_POSITION if is_pos else KIND_OBJECT
                if n is not None:
                    if lms[n].kind != kind or (is_pos and n != col):
                        return []
                elif not self._admits(prog, v, kind, ctx):
                    return []
            first = 1 if pos_bottom else low          # level of the stack's lowest object
            variants = []
            for hb in ctx.heights.get(first - 1, [0.0]):
                boxes = {}
                z = self.pad_top + hb
                x, y = self._xy(col, ctx)
                for v, n in zip(reversed(chain), reversed(names)):
                    if v == chain[-1] and pos_bottom:
                        boxes[v] = ctx.box(col)
                        continue
                    if n is not None:
                        _, yaw, size = ctx.box(n)
                    else:
                        yaw, size = 0.0, self.default_size
                    boxes[v] = ((x, y, z + size[2] / 2.0), yaw, size)
                    z += size[2]
                variants.append(boxes)
            objs = [(i, v, n) for i, (v, n) in enumerate(zip(chain, names))
                    if n is not None and lms[n].kind == KIND_OBJECT]
            if objs and variants and all(
                    ctx.places.get(n) is not None and ctx.places[n].column == col and
                    ctx.places[n].level == top - i for i, _, n in objs):
                detected = dict(variants[0])          # the bound objects where they were seen
                for _, v, n in objs:
                    detected[v] = ctx.box(n)
                variants.append(detected)
            per_stack.append(variants)
        fixed = {}
        for v, n in bound.items():          # identities outside the situations: as detected
            if not any(v in prog.chain(a) for a in sits):
                fixed[v] = ctx.box(n)
        turns = [[(v, y) for y in ctx.yaws.get(n, [])] for v, n in bound.items()
                 if n in ctx.yaws]
        scenes = []
        for combo in itertools.product(*per_stack):
            base = dict(fixed)
            for part in combo:
                base.update(part)
            for turn in itertools.product(*turns):
                boxes = dict(base)
                for v, yaw in turn:
                    if v in boxes:
                        c, _, sz = boxes[v]
                        boxes[v] = (c, yaw, sz)
                scenes.append(Scene(boxes))
                if not turn:
                    break
        return scenes

    @staticmethod
    def _admits(prog: KeyframeProgram, v: str, kind: str, ctx: _Context) -> bool:
        return ReachAnalysis._admits_kind(prog, v, kind, ctx.types)

    @staticmethod
    def _admits_kind(prog: KeyframeProgram, v: str, kind: str, types: TypeHierarchy) -> bool:
        """Can parameter v be bound to a landmark of this kind (position / object)?"""
        t = prog.types.get(v, "")
        if t not in types:
            return False
        want = "position" if kind == KIND_POSITION else "object"
        if want in types:
            return types.is_a(want, t) or types.is_a(t, want)
        return True

    @staticmethod
    def _xy(col: str, ctx: _Context) -> Tuple[float, float]:
        lm = ctx.statics[col]
        return float(lm.position[0]), float(lm.position[1])

    @staticmethod
    def _max_levels(actions, problem: Problem, objects: List[str], places, levels: int):
        """object -> the highest level it can reach during a plan. When every action that puts
        an object on another needs 'obj is stackable on to' (the house's rules), an object
        stands at most one above the highest thing it may stand on; otherwise anything can be
        piled up to the number of objects. Never below where it stands now."""
        needs = True
        for a in actions:
            types = a.type_of()
            for e in a.effects:
                onto = types.get(e.args[1], "") if len(e.args) == 2 else ""
                if e.name == "on" and not e.negated and len(e.args) == 2 and \
                        onto != "position" and P_STACKABLE(e.args) not in a.preconditions:
                    needs = False
        out = {n: levels for n in objects}
        if not needs:
            return out
        may = {}
        for f in problem.init:
            if f.name == "stackable" and not f.negated and len(f.args) == 2:
                may.setdefault(f.args[0], set()).add(f.args[1])
        memo: Dict[str, int] = {}

        def top(n, seen):
            if n not in objects:
                return 0                          # a position, or nothing known: the table
            if n in memo:
                return memo[n]
            if n in seen:                         # may stand on each other: no bound
                return levels
            best = max([top(s, seen | {n}) for s in may.get(n, ())] or [-1]) + 1
            memo[n] = min(levels, best)
            return memo[n]
        for n in objects:
            here = places[n].level if n in places else 0
            out[n] = max(top(n, frozenset()), here)
        return out

    def _heights(self, problem: Problem, objects: List[str], levels: int) -> Dict[int, list]:
        """k -> the heights k objects of this problem can stack to (rounded)."""
        hs = sorted(problem.landmarks[n].size[2] for n in objects)
        out = {0: [0.0]}
        for k in range(1, levels + 1):
            sums = {round(sum(c) / HEIGHT_ROUND) * HEIGHT_ROUND
                    for c in itertools.combinations(hs, k)}
            out[k] = sorted(sums) if sums else out[k - 1]
        return out

    def _yaws(self, actions: Sequence[ActionModel], problem: Problem, types: TypeHierarchy,
              objects: List[str]) -> Dict[str, list]:
        """The turns each object can have during a plan: as detected, and every turn a taught
        action leaves it in when it puts it down (on a position, or on an object in any turn
        that object can have), until no new one appears. A turn is the landmark frame's
        (canonical_yaw), rounded."""
        def canon(yaw, lm):
            c = float(_canonical_yaw(yaw, lm.size[0], lm.size[1]))
            return round(c / YAW_ROUND) * YAW_ROUND
        lms = problem.landmarks
        out = {n: {canon(geometry.yaw_of(lms[n].orientation), lms[n])} for n in objects}
        movers = []
        for a in actions:
            if not any(k.kind == KEYFRAME_POSE for k in a.keyframes):
                continue
            prog = self.program(a)
            x = next(iter(prog.moved), None)
            y = prog.moved.get(x, "") if x else ""
            if x and y and x in prog.params:
                movers.append((prog, x, y))
        pad = tuple(self.cell.pad_size)
        tried: Dict[tuple, set] = {}      # (mover, object) -> the (turn, support turn) run
        for _ in range(3):
            grew = False
            supports = {0.0} | {v for n in objects for v in out[n]}
            for j, (prog, x, y) in enumerate(movers):
                t = prog.types.get(x, "")
                for n in objects:
                    ot = problem.objects.get(n, "")
                    if t not in types or ot not in types or not types.is_a(ot, t):
                        continue
                    # a row's outcome depends on the row alone: each round runs only new ones
                    done = tried.setdefault((j, n), set())
                    rows = [(y0, ys) for y0 in sorted(out[n]) for ys in sorted(supports)
                            if (y0, ys) not in done]
                    if not rows:
                        continue
                    done.update(rows)
                    ref = self._reference_boxes(prog)
                    boxes = self._batch(ref, len(rows))
                    for i, (y0, ys) in enumerate(rows):
                        boxes[x].yaw[i], boxes[x].size[i] = y0, lms[n].size
                        boxes[y].yaw[i] = ys
                        if prog.types.get(y) == "position" or y not in boxes:
                            continue
                    if y in boxes and prog.types.get(y) == "position":
                        boxes[y].size[:] = pad
                    final: Dict[str, Boxes] = {}
                    prog.run(boxes, {lm.name: lm for lm in self.cell.position_landmarks()},
                             len(rows), final)
                    sx, sy = lms[n].size[0], lms[n].size[1]
                    for c in np.round(_canonical_yaw(final[x].yaw, sx, sy) / YAW_ROUND):
                        c = float(c) * YAW_ROUND
                        if c not in out[n]:
                            out[n].add(c)
                            grew = True
            if not grew:
                break
        return {n: sorted(v) for n, v in out.items()}

    # ---- targets and IK ---------------------------------------------------------------------
    def _targets(self, prog: KeyframeProgram, g: Group, checks: List[Check], ctx: _Context,
                 todo: Dict[tuple, tuple]) -> None:
        rows = [(c, s) for c in checks for s in c.scenes]
        n = len(rows)
        if n == 0:
            return
        boxes = self._batch(self._reference_boxes(prog), n)
        for i, (_, scene) in enumerate(rows):
            for v, (c, yaw, size) in scene.boxes.items():
                b = boxes[v]
                b.centre[i], b.yaw[i], b.size[i] = c, yaw, size
        targets = prog.run(boxes, ctx.statics, n)
        for c in checks:
            c.targets = []
        per_kf = []
        for k in g.keyframes:
            pk = prog.poses[k]
            parents = None
            for ms in self._with_margin(pk.arm, targets[k]):
                ks = self.cache.keys(pk.arm, ms)
                for i, ck in enumerate(ks):
                    if ck not in self.cache.solved and ck not in todo:
                        todo[ck] = (pk.arm, ms[i].copy(), pk.seed,
                                    parents[i] if parents is not None else None)
                per_kf.append([(ck, parents is not None) for ck in ks])
                parents = ks          # the margin's targets follow their nominal ones
        for i, (c, _) in enumerate(rows):
            c.targets.append([ks[i] for ks in per_kf])

    def _with_margin(self, arm: str, ms: np.ndarray) -> List[np.ndarray]:
        """The targets, and the same moved `margin` away from the arm's shoulder (level)."""
        shoulder = self._shoulders.get(arm)
        if shoulder is None or self.margin <= 0:
            return [ms]
        d = ms[:, :2, 3] - shoulder
        n = np.linalg.norm(d, axis=1, keepdims=True)
        far = ms.copy()
        far[:, :2, 3] += self.margin * d / np.maximum(n, 1e-9)
        return [ms, far]

    def _ik(self, todo) -> int:
        """The nominal targets first; then each margin target from its nominal one's joints
        (a centimetre away: a few iterations), and not at all when the nominal one failed."""
        for margin_round in (False, True):
            by_arm: Dict[str, List[tuple]] = {}
            for ck, (arm, m, seed, parent) in todo.items():
                if (parent is not None) != margin_round:
                    continue
                if parent is not None:
                    good, q = self.cache.get(parent)
                    if not good:
                        self.cache.put(ck, m, None)
                        continue
                    seed = tuple(q)
                by_arm.setdefault(arm, []).append((ck, m, seed))
            for arm, items in by_arm.items():
                kin = self.kinematics[arm]
                if hasattr(kin, "solve_batch") and hasattr(kin, "starts"):
                    self._ik_batch(kin, items, search=not margin_round)
                else:
                    self._ik_each(kin, items)
        return len(todo)

    def _ik_batch(self, kin, items, search: bool = True) -> None:
        """First each target from its keyframe's demonstrated joints; the rest from the joints
        of the nearest target solved (the arm bent the right way already) and from each of
        ik()'s fixed starts. Execution starts from the solution found here (IKCache.seed_for), so
        it reaches what is found reachable without searching again."""
        tol = (self.position_tolerance, self.orientation_tolerance)
        ms = np.array([m for _, m, _ in items])
        lower, upper = np.asarray(kin.lower, float), np.asarray(kin.upper, float)
        neutral = np.asarray(kin.starts()[0], float)
        n = len(kin.joint_names)
        first = np.array([seed if len(seed) == n else neutral for _, _, seed in items],
                         dtype=float)
        first = np.minimum(np.maximum(first, lower), upper)
        res = kin.solve_batch(ms[:, :3, 3], None, first, *tol, patience=PATIENCE,
                              min_gain=MIN_GAIN, rotations=ms[:, :3, :3],
                              iterations=ITERATIONS[0] if search else ITERATIONS[2])
        left = []
        edge = {}
        for i, ((ck, m, _), r) in enumerate(zip(items, res)):
            if r.within(*tol):
                self.cache.put(ck, m, r.joints)
                continue
            if r.within(*EDGE):
                edge[ck] = r.joints               # as execution would accept it: keep that
            if search and r.rotation_error <= HOPELESS[1] and r.position_error >= HOPELESS[0]:
                # turned right but stopped short: the arm's length, not a bend to undo; other
                # starts did not help such a target in any demonstrated session (bench/reach.py)
                self.cache.put(ck, m, edge.get(ck), 1)
            else:
                left.append(i)
        if not search:
            for i in left:
                ck, m, _ = items[i]
                self.cache.put(ck, m, edge.get(ck), 1)
            return
        if not left:
            return
        arm = items[0][0][0]
        known = [(k, q) for k, q in self.cache.solved.items()
                 if q is not None and k[0] == arm and k not in self.cache.vetoed]
        starts = [np.repeat(np.asarray(s, float)[None], len(left), 0) for s in kin.starts()]
        if known:
            kp = np.array([self.cache.poses[k][:3, 3] for k, _ in known])
            lp = ms[left, :3, 3]
            nearest = np.argmin(((lp[:, None, :] - kp[None, :, :]) ** 2).sum(axis=2), axis=1)
            starts.insert(0, np.array([known[j][1] for j in nearest]))
        S = np.concatenate(starts)
        idx = np.tile(np.array(left), len(starts))
        found: Dict[tuple, np.ndarray] = {}
        # the first start (in this order) that solves a target is taken: the starts after it
        # stop as soon as it has (group: the target's place in `left`)
        groups = np.tile(np.arange(len(left)), len(starts))
        for i, r in zip(idx, kin.solve_batch(ms[idx, :3, 3], None, S, *tol, patience=PATIENCE,
                                             min_gain=MIN_GAIN, rotations=ms[idx, :3, :3],
                                             iterations=ITERATIONS[1], groups=groups)):
            ck = items[i][0]
            if ck not in found and r.within(*tol):
                found[ck] = r.joints
            elif ck not in edge and r.within(*EDGE):
                edge[ck] = r.joints
        for i in left:
            ck, m, _ = items[i]
            if ck in found:
                self.cache.put(ck, m, found[ck])
            else:
                self.cache.put(ck, m, edge.get(ck), 1)

    def _ik_each(self, kin, items) -> None:
        """Each target on its own with ik(): to its own tolerance, else (level 1) to what
        execution accepts at the edge of the workspace."""
        import inspect
        tolerances = [{}]
        try:
            ps = inspect.signature(kin.ik).parameters
            if "pos_tol" in ps and "rot_tol" in ps:
                tolerances = [{"pos_tol": self.position_tolerance,
                               "rot_tol": self.orientation_tolerance},
                              {"pos_tol": EDGE[0], "rot_tol": EDGE[1]}]
        except (TypeError, ValueError):
            pass
        for ck, m, seed in items:
            pos, quat = geometry.pose_of(m)
            q, level = None, 0
            for lv, kwargs in zip((2, 1), tolerances):
                try:
                    q = np.asarray(kin.ik(pos, quat, seed=list(seed) or None, **kwargs), float)
                except Exception:      # noqa: BLE001 - a stand-in's refusal: unreachable
                    q = None
                    continue
                if np.any(q < np.asarray(kin.lower) - 1e-6) or \
                        np.any(q > np.asarray(kin.upper) + 1e-6):
                    q = None
                    continue
                level = lv
                break
            self.cache.put(ck, m, q, level)

    # ---- keys ---------------------------------------------------------------------------------
    @staticmethod
    def _problem_key(actions, problem: Problem) -> tuple:
        lms = tuple(sorted((n, lm.kind, tuple(np.round(lm.position, 4)),
                            round(geometry.yaw_of(lm.orientation), 3),
                            tuple(np.round(lm.size, 4)))
                           for n, lm in problem.landmarks.items() if n in problem.objects))
        ons = tuple(sorted(f.args for f in problem.init if f.name == "on"))
        return (tuple(_action_key(a) for a in actions), lms, ons,
                tuple(sorted(problem.objects.items())))


def _partial_text(p: str, pick: set, place: set) -> str:
    """"posC only from higher up (takes from on top of 1 or 2 objects, puts on top of 1 or 2
    objects)": pick levels (1 = on the table), place levels (0 = the table)."""
    def on(levels, base):
        out = []
        if base in levels:
            out.append("the table")
        ups = sorted(x - base for x in levels if x > base)
        if ups:
            out.append(f"on top of {' or '.join(str(x) for x in ups)} "
                       f"object{'s' if ups[-1] > 1 else ''}")
        return " or ".join(out)
    bits = [f"takes {'from ' + on(pick, 1) if pick else 'nothing there'}",
            f"puts {('on ' if 0 in place else '') + on(place, 0) if place else 'nothing there'}"]
    low = 1 not in pick and 0 not in place
    return f"{p} {'only higher up' if low else 'in part'} ({', '.join(bits)})"


def initial_places(problem: Problem,
                   columns: Sequence[str]) -> Tuple[Dict[str, Place], List[str]]:
    """Each object's column and level, from the problem's 'on' facts."""
    under = {}
    for f in problem.init:
        if f.name == "on" and not f.negated and len(f.args) == 2:
            under.setdefault(f.args[0], f.args[1])
    out, warnings = {}, []
    for n, lm in problem.landmarks.items():
        if lm.kind != KIND_OBJECT or n not in problem.objects:
            continue
        level, x, seen = 1, under.get(n), {n}
        while x is not None and x not in columns and x not in seen:
            seen.add(x)
            level += 1
            x = under.get(x)
        if x in columns:
            out[n] = Place(x, level)
        else:
            out[n] = Place(None, 0)
            warnings.append(f"{n} stands on no table position (directly or in a stack): no action "
                            f"can take it or put anything on it")
    return out, warnings


def _action_key(a: ActionModel) -> tuple:
    return (a.name, a.arm, tuple((p.name, p.type) for p in a.parameters),
            tuple(sorted(str(p) for p in a.preconditions)),
            tuple(sorted(str(e) for e in a.effects)),
            tuple((k.arm, k.kind, k.reference, tuple(np.round(k.position, 5)),
                   tuple(np.round(k.orientation, 5)), k.gripper_command)
                  for k in a.keyframes))
