"""Completing a confirmed shelf arrangement by re-running a demonstrated pick-and-place at every
grid pose that is still empty (thesis 6.2.5-6.2.6), and checking the result against the grid.

A demonstration (iropro.core.demonstration.Demonstration, as the core records it) is a pick from
the supply spot and a place on the board. It is cut into two halves at the grasp:

* the PICK half (every keyframe up to the grasp, and the transport keyframes nearer the pick than
  the place) keeps its references: re-targeted onto the object now at the supply spot (the
  demonstration's picked object is renamed to it) or onto the fixed landmarks it named;
* the PLACE half (transport keyframes nearer the place, the release, the retreat) is expressed
  relative to where the demonstrated object ended up, and re-targeted onto each grid cell: the
  same motion, moved by the offset from the demonstrated placement to the cell. A cell one level
  up moves it up by one object height, so stacks are built from the bottom by the same motion.

The grid itself (where each cell is, in which order: bottom level first, far rows first) comes
from the shelf node's ~confirm (iropro.shelf.grid). With several demonstrations the one whose
placement is nearest the cell is tried first, the others after it when the arm cannot reach the
cell with it (the thesis's "the subset of A_j that is reachable"). Nothing here talks to ROS: the
node (scripts/shelf_completion) feeds in detections and runs the keyframes on the core's
PlanExecutor, so this is unit-tested without a master.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import yamlio
from ..core import geometry, serialize
from ..core.demonstration import Demonstration
from ..domain import (GRIPPER_CLOSE, GRIPPER_OPEN, KEYFRAME_GRIPPER, KEYFRAME_POSE, KIND_OBJECT,
                      KIND_POSITION, Keyframe, Landmark, WorldState)

PICK, PLACE = "pick", "place"
TARGET_PREFIX = "shelf_cell"


class CompletionError(ValueError):
    """Completion cannot start or go on (the message says what and where)."""


# --------------------------------------------------------------------------------------------
# What one demonstration shows
# --------------------------------------------------------------------------------------------
@dataclass
class PlaceDemonstration:
    """A demonstrated pick-from-supply and place-on-the-shelf, ready to be re-targeted."""
    label: str
    arm: str
    keyframes: List[Keyframe]
    phases: List[str]                          # PICK or PLACE per keyframe
    picked: str                                # the object the demonstration moved
    pick_position: Tuple[float, float, float]  # where it was taken (the supply spot)
    placed: Landmark                           # where it ended up (its box, in base)
    landmarks: Dict[str, Landmark]             # the scene as the demonstration started
    tool_poses: List[Optional[geometry.Pose]] = field(default_factory=list)  # in base, per kf

    def place_frame(self) -> np.ndarray:
        return geometry.landmark_frame(self.placed)


def _pose_keyframes(demo: Demonstration):
    return [k for k, kf in enumerate(demo.keyframes) if kf.kind == KEYFRAME_POSE]


def _tool_pose_at(demo: Demonstration, k: int):
    """The absolute tool pose at keyframe k: the last saved pose up to it."""
    for j in range(k, -1, -1):
        if j < len(demo.tool_poses) and demo.tool_poses[j] is not None and \
                demo.keyframes[j].kind == KEYFRAME_POSE:
            return demo.tool_poses[j]
    for j in range(k, -1, -1):
        if j < len(demo.tool_poses) and demo.tool_poses[j] is not None:
            return demo.tool_poses[j]
    return None


def place_demonstration(demo: Demonstration, label: str = "",
                        match_distance: float = 0.05) -> PlaceDemonstration:
    """Read a recorded demonstration as pick + place. Refused (CompletionError) when it does not
    grasp one object and let it go again, or has no saved poses."""
    label = label or demo.action
    if not demo.complete:
        raise CompletionError(f"{label}: the demonstration was not stopped (no after-state)")
    if len(demo.tool_poses) != len(demo.keyframes) or len(demo.held) != len(demo.keyframes):
        raise CompletionError(f"{label}: the demonstration has no tool poses per keyframe "
                              f"(recorded by an older core?)")
    closes = [k for k, kf in enumerate(demo.keyframes)
              if kf.kind == KEYFRAME_GRIPPER and kf.gripper_command == GRIPPER_CLOSE and
              demo.held[k]]
    if not closes:
        raise CompletionError(f"{label}: the gripper never took an object: a shelf placement "
                              f"is a pick from the supply and a place on the board")
    grasp = closes[0]
    picked = demo.held[grasp]
    opens = [k for k, kf in enumerate(demo.keyframes) if k > grasp and
             kf.kind == KEYFRAME_GRIPPER and kf.gripper_command == GRIPPER_OPEN]
    if not opens:
        raise CompletionError(f"{label}: {picked} is never let go: open the gripper over the "
                              f"shelf")
    release = opens[0]
    if demo.arm not in ("left", "right") or any(kf.arm != demo.arm for kf in demo.keyframes):
        raise CompletionError(f"{label}: every keyframe must be on the demonstration's arm")
    before = demo.before.landmarks
    if picked not in before:
        raise CompletionError(f"{label}: the picked object {picked} is not in the scene the "
                              f"demonstration started from")
    obj = before[picked]
    grasp_pose = _tool_pose_at(demo, grasp)
    release_pose = _tool_pose_at(demo, release)
    if grasp_pose is None or release_pose is None:
        raise CompletionError(f"{label}: no pose was saved before the grasp or the release")
    # where the hand let the object go: tool * (tool at grasp)^-1 * object
    offset = np.linalg.inv(geometry.matrix(*grasp_pose)) @ geometry.matrix(obj.position,
                                                                           obj.orientation)
    predicted, _ = geometry.pose_of(geometry.matrix(*release_pose) @ offset)
    # the after-state says where it really came to rest (perception may have renamed it)
    cands = sorted((geometry.xy_distance(lm.position, predicted), n)
                   for n, lm in demo.after.landmarks.items()
                   if lm.kind == KIND_OBJECT and lm.type == obj.type)
    if not cands or cands[0][0] > match_distance:
        raise CompletionError(f"{label}: no {obj.type} was seen where {picked} was let go "
                              f"({predicted[0]:.3f}, {predicted[1]:.3f}): did it fall?")
    rest = demo.after.landmarks[cands[0][1]]
    placed = Landmark(picked, KIND_OBJECT, rest.type, rest.position, rest.orientation, rest.size)
    pick_xy = obj.position
    phases = []
    for k, kf in enumerate(demo.keyframes):
        if k <= grasp:
            phases.append(PICK)
        elif k >= release:
            phases.append(PLACE)
        else:
            p = _tool_pose_at(demo, k)[0]
            near_pick = geometry.xy_distance(p, pick_xy) < geometry.xy_distance(p, placed.position)
            phases.append(PICK if near_pick else PLACE)
    return PlaceDemonstration(label, demo.arm, list(demo.keyframes), phases, picked,
                              tuple(obj.position), placed, dict(before), list(demo.tool_poses))


def latest_demonstrations(bundle_path: str, actions):
    """action -> its latest demonstration, from a core export bundle (errors name file/field)."""
    doc = yamlio.load_file(bundle_path)
    raw = doc.data.get("demonstrations") if isinstance(doc.data, dict) else None
    if not isinstance(raw, list):
        raise doc.error("demonstrations", "the core's export has no list of demonstrations")
    latest = {}
    for i, d in enumerate(raw):
        demo, _ = serialize.demonstration_from(doc, d, f"demonstrations[{i}]")
        latest[demo.action.lower()] = demo         # the export lists them oldest first
    out = []
    for a in actions:
        if a.lower() not in latest:
            raise CompletionError(f"action '{a}' has no demonstration: demonstrate a pick from "
                                  f"the supply and a place on the shelf first")
        out.append(latest[a.lower()])
    return out


# --------------------------------------------------------------------------------------------
# The plan: which cell, in which order, with which demonstration
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TargetCell:
    """One pose of the confirmed grid (an object centre in base) and who is there already."""
    index: int                                # position in the confirmed order
    position: Tuple[float, float, float]
    orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    occupied_by: str = ""


@dataclass
class PlannedPlacement:
    cell: TargetCell
    level: int                                # 1 = on the board
    height: float                             # the object's bottom above the board's top
    candidates: List[int]                     # demonstrations to try, best first
    offset: Tuple[float, float, float]        # cell - placement of candidates[0]

    def describe(self, total: int, number: int) -> str:
        x, y, z = self.cell.position
        return (f"placement {number}/{total}: cell {self.cell.index + 1} at ({x:.3f}, {y:.3f}, "
                f"{z:.3f}), level {self.level}")


@dataclass
class CompletionPlan:
    placements: List[PlannedPlacement] = field(default_factory=list)
    occupied: List[TargetCell] = field(default_factory=list)
    dropped: List[TargetCell] = field(default_factory=list)   # cells left out (unreachable)
    notes: List[str] = field(default_factory=list)


class CompletionPlanner:
    """Grid cells + demonstrations -> the placements to make, in order.

    board_top: z of the board's top in base; object_height: the stacked objects' height (levels
    are counted in it).
    """

    def __init__(self, board_top: float, object_height: float):
        if object_height <= 0:
            raise ValueError(f"object height must be positive, got {object_height}")
        self.board_top = board_top
        self.object_height = object_height

    def level_of(self, cell: TargetCell) -> int:
        bottom = cell.position[2] - self.object_height / 2.0 - self.board_top
        return int(round(bottom / self.object_height)) + 1

    def plan(self, cells: Sequence[TargetCell],
             demos: Sequence[PlaceDemonstration]) -> CompletionPlan:
        if not demos:
            raise CompletionError("no demonstration to re-run: demonstrate one placement (a "
                                  "pick from the supply and a place on the shelf) first")
        if not cells:
            raise CompletionError("the confirmed grid has no cells")
        out = CompletionPlan()
        order = sorted(cells, key=lambda c: (self.level_of(c), c.index))
        if [c.index for c in order] != [c.index for c in cells]:
            out.notes.append("cells reordered so that every level is built before the one "
                             "above it")
        for c in order:
            level = self.level_of(c)
            if level < 1:
                raise CompletionError(f"cell {c.index + 1} at z {c.position[2]:.3f} is below "
                                      f"the board's top ({self.board_top:.3f})")
            if c.occupied_by:
                out.occupied.append(c)
                continue
            ranked = sorted(range(len(demos)), key=lambda j: (
                geometry.distance(demos[j].placed.position, c.position), j))
            best = demos[ranked[0]].placed.position
            out.placements.append(PlannedPlacement(
                c, level, (level - 1) * self.object_height, ranked,
                tuple(float(a - b) for a, b in zip(c.position, best))))
        return out


# --------------------------------------------------------------------------------------------
# Re-targeting one demonstration onto one cell
# --------------------------------------------------------------------------------------------
def cell_landmark(demo: PlaceDemonstration, cell: TargetCell, name: str) -> Landmark:
    """The box the demonstrated object should fill at this cell (a position: never grasped)."""
    yaw = geometry.yaw_of(cell.orientation)
    return Landmark(name, KIND_POSITION, "position", cell.position, geometry.yaw_quaternion(yaw),
                    demo.placed.size)


def retarget(demo: PlaceDemonstration, cell: TargetCell, supply_object: str,
             target_name: str) -> Tuple[List[Keyframe], Landmark]:
    """The demonstration's keyframes for this cell, with the supply's current object in place of
    the demonstrated one, and the place half relative to a landmark `target_name` at the cell
    (returned; add it to the scene the executor sees)."""
    target = cell_landmark(demo, cell, target_name)
    frame = demo.place_frame()
    out = []
    for k, (kf, phase) in enumerate(zip(demo.keyframes, demo.phases)):
        if kf.kind != KEYFRAME_POSE:
            out.append(kf)
            continue
        if phase == PICK:
            ref = supply_object if kf.reference == demo.picked else kf.reference
            out.append(Keyframe(kf.arm, KEYFRAME_POSE, ref, kf.position, kf.orientation,
                                kf.joint_seed))
            continue
        absolute = _absolute(demo, kf, k)
        rel = geometry.relative(frame, absolute)
        out.append(Keyframe(kf.arm, KEYFRAME_POSE, target_name, rel[0], rel[1], kf.joint_seed))
    return out, target


def _absolute(demo: PlaceDemonstration, kf: Keyframe, k: int) -> geometry.Pose:
    """A pose keyframe of the demonstration in base: as recorded, or (older recordings) through
    the landmark it was saved against."""
    if k < len(demo.tool_poses) and demo.tool_poses[k] is not None:
        return demo.tool_poses[k]
    if kf.reference in ("", "base"):
        return kf.position, kf.orientation
    if kf.reference == demo.picked:
        lm = demo.placed
    else:
        lm = demo.landmarks.get(kf.reference)
        if lm is None:
            raise CompletionError(f"{demo.label}: a keyframe refers to {kf.reference}, which is "
                                  f"not in the scene the demonstration started from")
    return geometry.absolute(geometry.landmark_frame(lm), (kf.position, kf.orientation))


def supply_object(demo: PlaceDemonstration, state: WorldState,
                  tolerance: float = 0.03, exclude: Sequence[str] = ()) -> Optional[Landmark]:
    """The object standing where the demonstration picked (None: the supply spot is empty)."""
    picked = demo.landmarks[demo.picked]
    best = None
    for lm in state.landmarks.values():
        if lm.kind != KIND_OBJECT or lm.name in exclude or lm.type != picked.type:
            continue
        d = geometry.xy_distance(lm.position, demo.pick_position)
        if d <= tolerance and abs(lm.position[2] - demo.pick_position[2]) <= tolerance and \
                (best is None or d < best[0]):
            best = (d, lm)
    return None if best is None else best[1]


# --------------------------------------------------------------------------------------------
# Checking the result
# --------------------------------------------------------------------------------------------
@dataclass
class CellCheck:
    cell: TargetCell
    object: str            # nearest object, "" if none
    error: float           # centre distance (m), inf if none

    def ok(self, tolerance: float) -> bool:
        return self.error <= tolerance


@dataclass
class ArrangementCheck:
    cells: List[CellCheck]
    tolerance: float
    unmatched_objects: List[str] = field(default_factory=list)   # on the board, on no cell

    @property
    def max_error(self) -> float:
        return max((c.error for c in self.cells), default=0.0)

    @property
    def ok(self) -> bool:
        return all(c.ok(self.tolerance) for c in self.cells) and not self.unmatched_objects

    def summary(self) -> str:
        bad = [c for c in self.cells if not c.ok(self.tolerance)]
        text = (f"{len(self.cells) - len(bad)}/{len(self.cells)} cells within "
                f"{self.tolerance * 100:.1f} cm (max error {_cm(self.max_error)})")
        for c in bad:
            text += (f"; cell {c.cell.index + 1}: " + (f"{c.object} is {_cm(c.error)} off"
                                                       if c.object else "empty"))
        if self.unmatched_objects:
            text += f"; on the board but on no cell: {', '.join(self.unmatched_objects)}"
        return text


def check_arrangement(cells: Sequence[TargetCell], objects: Sequence[Landmark],
                      tolerance: float = 0.01, on_board=None) -> ArrangementCheck:
    """Each cell against the nearest object centre, one object per cell (greedy by distance).
    on_board(lm) -> bool says which unmatched objects count as extra (default: none)."""
    pairs = sorted((geometry.distance(c.position, o.position), i, j)
                   for i, c in enumerate(cells) for j, o in enumerate(objects))
    cell_of: Dict[int, Tuple[int, float]] = {}
    used = set()
    for d, i, j in pairs:
        if i in cell_of or j in used:
            continue
        cell_of[i] = (j, d)
        used.add(j)
    checks = []
    for i, c in enumerate(cells):
        if i in cell_of:
            j, d = cell_of[i]
            checks.append(CellCheck(c, objects[j].name, d))
        else:
            checks.append(CellCheck(c, "", math.inf))
    extra = [o.name for j, o in enumerate(objects)
             if j not in used and on_board is not None and on_board(o)]
    return ArrangementCheck(checks, tolerance, extra)


def _cm(metres: float) -> str:
    return "none" if not math.isfinite(metres) else f"{metres * 100:.2f} cm"


# --------------------------------------------------------------------------------------------
# Reachability: leave out far rows the arm cannot reach ("as many rows as fit" only)
# --------------------------------------------------------------------------------------------
def row_groups(cells: Sequence[TargetCell], axis: Tuple[float, float] = (1.0, 0.0),
               tolerance: float = 0.01) -> List[List[TargetCell]]:
    """Cells grouped into rows by their depth along `axis` (the board's x in base), nearest
    row first."""
    depth = lambda c: c.position[0] * axis[0] + c.position[1] * axis[1]   # noqa: E731
    rows: List[List[TargetCell]] = []
    for c in sorted(cells, key=depth):
        if rows and abs(depth(c) - depth(rows[-1][0])) <= tolerance:
            rows[-1].append(c)
        else:
            rows.append([c])
    return rows


def drop_unreachable_rows(plan: CompletionPlan, unreachable: Sequence[int],
                          axis: Tuple[float, float] = (1.0, 0.0)) -> CompletionPlan:
    """For "as many rows as fit": the rows from the nearest one holding an unreachable cell
    outwards are left out, so what is built is still a full grid (fewer rows). Refused when
    that would leave out an object already placed or every row."""
    if not unreachable:
        return plan
    bad = set(unreachable)
    cells = [p.cell for p in plan.placements] + list(plan.occupied)
    rows = row_groups(cells, axis)
    first = next(i for i, r in enumerate(rows) if any(c.index in bad for c in r))
    if first == 0:
        raise CompletionError("the arm cannot reach cells in the first row ("
                              + ", ".join(str(i + 1) for i in sorted(bad)) + ")")
    drop = {c.index for r in rows[first:] for c in r}
    placed = [c for c in plan.occupied if c.index in drop]
    if placed:
        raise CompletionError(f"the arm cannot reach row {first + 1}, where "
                              f"{', '.join(c.occupied_by for c in placed)} already stands")
    out = CompletionPlan([p for p in plan.placements if p.cell.index not in drop],
                         list(plan.occupied),
                         list(plan.dropped) + [p.cell for p in plan.placements
                                               if p.cell.index in drop],
                         list(plan.notes))
    out.notes.append(f"the arm cannot reach {len(bad)} cell(s) of row {first + 1}: building "
                     f"{first} row(s) instead of {len(rows)} (the goal says as many rows as "
                     f"fit; these are as many as the arm reaches)")
    return out


# --------------------------------------------------------------------------------------------
# Running it
# --------------------------------------------------------------------------------------------
@dataclass
class CompletionProgress:
    placement: int                 # 0-based
    placements_total: int
    keyframe: int
    keyframes_total: int
    cell: TargetCell
    text: str


@dataclass
class CompletionOutcome:
    success: bool
    message: str
    placed: List[TargetCell] = field(default_factory=list)
    check: Optional[ArrangementCheck] = None
    cancelled: bool = False
    state: Optional[WorldState] = None


class ShelfCompleter:
    """Runs a CompletionPlan: for each placement, detect the scene, find the object at the
    supply spot, re-target the demonstration onto the cell, run it on the executor
    (iropro.core.execution.PlanExecutor: IK, trajectories, gripper), then check the result.

    perceive() -> WorldState (the core's detection); wait(seconds) lets the supply refill.
    """

    def __init__(self, executor, perceive, tolerance: float = 0.01,
                 supply_timeout: float = 5.0, supply_poll: float = 0.5, wait=None,
                 on_board=None):
        import time as _time
        self.executor = executor
        self.perceive = perceive
        self.tolerance = tolerance
        self.supply_timeout = supply_timeout
        self.supply_poll = supply_poll
        self.wait = wait or _time.sleep
        self.on_board = on_board
        self.feedback = lambda p: None
        self.should_stop = lambda: False

    # -- before anything moves ---------------------------------------------------------------
    def unreachable(self, plan: CompletionPlan, demos: Sequence[PlaceDemonstration],
                    state: WorldState) -> Dict[int, str]:
        """Cell index -> why no demonstration reaches it (IK for every keyframe, dry run)."""
        out = {}
        for p in plan.placements:
            why = []
            for j in p.candidates:
                try:
                    self._dry_run(demos[j], p.cell, state)
                    break
                except Exception as exc:       # CoreError from IK, CompletionError
                    why.append(f"{demos[j].label}: {exc}")
            else:
                out[p.cell.index] = "; ".join(why)
        return out

    def _dry_run(self, demo: PlaceDemonstration, cell: TargetCell, state: WorldState):
        from ..core.execution import MentalModel
        from ..domain import ActionModel
        model_state = state.copy()
        stand_in = demo.landmarks[demo.picked]
        probe = Landmark("shelf_supply_probe", KIND_OBJECT, stand_in.type, demo.pick_position,
                         stand_in.orientation, stand_in.size)
        model_state.add_landmark(probe)
        kfs, target = retarget(demo, cell, probe.name, f"{TARGET_PREFIX}{cell.index + 1}")
        model_state.add_landmark(target)
        self._require_references(kfs, model_state, demo)
        action = ActionModel(f"{demo.label}@cell{cell.index + 1}", keyframes=kfs, arm=demo.arm)
        self.executor.plan_step(action, {}, MentalModel(model_state), {}, [])

    @staticmethod
    def _require_references(kfs, state, demo):
        for kf in kfs:
            if kf.kind == KEYFRAME_POSE and kf.reference not in ("", "base") and \
                    kf.reference not in state.landmarks:
                raise CompletionError(f"{demo.label}: the pick refers to {kf.reference}, which "
                                      f"is not in the scene now")

    # -- the run -------------------------------------------------------------------------------
    def run(self, plan: CompletionPlan, demos: Sequence[PlaceDemonstration],
            check_cells: Sequence[TargetCell]) -> CompletionOutcome:
        from ..core.execution import MentalModel
        from ..domain import ActionModel
        total = len(plan.placements)
        done: List[TargetCell] = []
        taken: List[str] = []
        for i, p in enumerate(plan.placements):
            if self.should_stop():
                return CompletionOutcome(False, f"cancelled before placement {i + 1}/{total}",
                                         done, cancelled=True)
            label = p.describe(total, i + 1)
            state = self.perceive()
            supply = None
            waited = 0.0
            while True:
                supply = supply_object(demos[p.candidates[0]], state, exclude=())
                if supply is not None or waited >= self.supply_timeout or self.should_stop():
                    break
                self.wait(self.supply_poll)
                waited += self.supply_poll
                state = self.perceive()
            if supply is None:
                if self.should_stop():
                    return CompletionOutcome(False, f"cancelled before {label}", done,
                                             cancelled=True)
                return CompletionOutcome(False, f"{label}: nothing at the supply spot "
                                                f"after {waited:.0f} s: feed the next object",
                                         done, state=state)
            errors = []
            result = None
            for j in p.candidates:
                demo = demos[j]
                target_name = f"{TARGET_PREFIX}{p.cell.index + 1}"
                try:
                    kfs, target = retarget(demo, p.cell, supply.name, target_name)
                    model_state = state.copy()
                    model_state.add_landmark(target)
                    self._require_references(kfs, model_state, demo)
                    action = ActionModel(f"{demo.label}@cell{p.cell.index + 1}", keyframes=kfs,
                                         arm=demo.arm)
                    self.executor.plan_step(action, {}, MentalModel(model_state), {}, [])
                except Exception as exc:     # unreachable with this demonstration: next one
                    errors.append(f"{demo.label}: {exc}")
                    continue
                self.executor.should_stop = self.should_stop
                self.executor.feedback = lambda pr, i=i, p=p, label=label: self.feedback(
                    CompletionProgress(i, total, pr.keyframe, pr.keyframes_total, p.cell,
                                       f"{label} - keyframe {pr.keyframe + 1}/"
                                       f"{pr.keyframes_total}"))
                result = self.executor.replay(kfs, MentalModel(model_state), action.name)
                break
            if result is None:
                return CompletionOutcome(False, f"{label}: no demonstration reaches it ("
                                                + "; ".join(errors) + ")", done, state=state)
            if not result.success:
                return CompletionOutcome(False, f"{label}: {result.message}", done,
                                         cancelled=result.cancelled, state=result.model)
            done.append(p.cell)
            taken.append(supply.name)
        state = self.perceive()
        objects = [lm for lm in state.landmarks.values() if lm.kind == KIND_OBJECT]
        check = check_arrangement(check_cells, objects, self.tolerance, self.on_board)
        msg = (f"placed {len(done)} object(s); " + check.summary()
               + ("; " + "; ".join(plan.notes) if plan.notes else ""))
        return CompletionOutcome(check.ok, msg, done, check, state=state)
