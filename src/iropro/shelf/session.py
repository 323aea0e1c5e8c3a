"""What the shelf node keeps between messages: the objects on the board and the order they came,
the user's specification and selection, and the confirmed goal. Plain Python, so every request the
node serves (and every way it can be refused) is unit-tested without a master.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Tuple

from iropro.domain import KIND_OBJECT, Landmark

from .arrangement import Arrangement, ArrangementError, parameter_name
from .config import ShelfConfig
from .estimate import ArrangementEstimator, PlacementError, ShelfBoard, ShelfEstimate
from .grid import GridError, GridPlan, GridPlanner
from .posterior import (TOP_K, ArrangementPosterior, Belief, InferenceError, RankedArrangement,
                        Specification)
from .prior import ArrangementPrior

STATUS_OK, STATUS_EMPTY, STATUS_BAD_PLACEMENT, STATUS_CONFLICT = 0, 1, 2, 3


class ShelfRequestError(ValueError):
    """A request the session refuses (the node answers success=false with this message)."""


@dataclass
class ShelfState:
    status: int = STATUS_EMPTY
    message: str = ""
    placed: List[str] = field(default_factory=list)          # placement order
    placements: list = field(default_factory=list)           # the same, as shelf Placements
    estimate: Optional[ShelfEstimate] = None
    belief: Optional[Belief] = None
    proposals: List[RankedArrangement] = field(default_factory=list)
    bad_objects: Tuple[str, ...] = ()


def _natural(name: str):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def _yaw(q) -> float:
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class ShelfSession:
    def __init__(self, config: ShelfConfig, board: Optional[ShelfBoard] = None):
        self.config = config
        self.board = board or ShelfBoard.from_settings(config.board)
        b = config.board
        self.estimator = ArrangementEstimator(self.board, config.estimation)
        self.posterior = ArrangementPosterior(ArrangementPrior(config.prior, config.bounds))
        self.planner = GridPlanner(self.board, b.clearance, b.use_demonstrated_spacing,
                                   b.many_stacks, config.bounds, config.estimation.edge_tolerance,
                                   config.estimation.align_tolerance)
        self.specification = Specification(bounds=config.bounds)
        self.selected: Optional[Arrangement] = None
        self.confirmed: Optional[GridPlan] = None
        self._order: Dict[str, int] = {}
        self._next = 0
        self._landmarks: List[Landmark] = []
        self.notes: List[str] = []
        self.state = ShelfState()
        self._recompute()

    # -- inputs ----------------------------------------------------------------------------------
    def on_board(self, lm: Landmark) -> bool:
        """Objects whose footprint reaches over the board by more than the edge tolerance are the
        shelf's business (so one hanging off the edge is reported, not ignored); the supply spot
        and everything else on the table are not."""
        if lm.kind != KIND_OBJECT:
            return False
        p = self.board.placement(lm.name, lm.position, _yaw(lm.orientation), lm.size)
        hx, hy = self.board.half
        tol = self.config.estimation.edge_tolerance
        ox = min(p.interval(0)[1], hx) - max(p.interval(0)[0], -hx)
        oy = min(p.interval(1)[1], hy) - max(p.interval(1)[0], -hy)
        return ox > tol and oy > tol

    def observe(self, landmarks: Iterable[Landmark]) -> ShelfState:
        """A new world state: keep the objects on the board, in the order they first appeared
        (objects that appear together are ordered by name: obj2 before obj10)."""
        on = [lm for lm in landmarks if self.on_board(lm)]
        names = {lm.name for lm in on}
        for gone in [n for n in self._order if n not in names]:
            del self._order[gone]
        for lm in sorted(on, key=lambda landmark: _natural(landmark.name)):
            if lm.name not in self._order:
                self._order[lm.name] = self._next
                self._next += 1
        self._landmarks = sorted(on, key=lambda landmark: self._order[landmark.name])
        return self._recompute()

    def specify(self, parameter: str, value) -> ShelfState:
        try:
            p = parameter_name(parameter)
            trial = self.specification.copy().set(p, value)
        except (ArrangementError, TypeError, ValueError) as exc:
            raise ShelfRequestError(str(exc)) from None
        if self.state.estimate is not None and self.state.status != STATUS_BAD_PLACEMENT:
            try:
                self.posterior.update(self.state.estimate.observed, trial)
            except InferenceError as exc:
                raise ShelfRequestError(f"cannot specify {p}={value}: {exc}") from None
        self.specification = trial
        self._changed_goal()
        return self._recompute()

    def clear(self, parameter: Optional[str] = None) -> ShelfState:
        """Forget one parameter's specification, or all of them (parameter None or "")."""
        if parameter:
            try:
                parameter = parameter_name(parameter)
            except ArrangementError as exc:
                raise ShelfRequestError(str(exc)) from None
        self.specification.clear(parameter or None)
        self._changed_goal()
        return self._recompute()

    def select(self, rank: int) -> Arrangement:
        proposals = self.state.proposals
        if self.state.status in (STATUS_BAD_PLACEMENT, STATUS_CONFLICT):
            raise ShelfRequestError(f"nothing to select: {self.state.message}")
        if not 1 <= int(rank) <= len(proposals):
            raise ShelfRequestError(f"proposal {rank} does not exist: there are {len(proposals)} "
                                    f"proposals (1..{len(proposals)})")
        self.selected = proposals[int(rank) - 1].arrangement
        self.confirmed = None
        self._recompute()
        return self.selected

    def confirm(self, rows: Optional[int] = None) -> GridPlan:
        """Confirm the selected proposal (or the most likely one) and lay out its grid poses."""
        st = self.state
        if st.status == STATUS_EMPTY:
            raise ShelfRequestError("no objects on the shelf board: place at least one object "
                                    "first (the grid starts at the first placed object)")
        if st.status != STATUS_OK:
            raise ShelfRequestError(f"cannot confirm: {st.message}")
        goal = self.selected or st.proposals[0].arrangement
        try:
            plan = self.planner.plan(goal, st.estimate, rows=rows)
        except GridError as exc:
            raise ShelfRequestError(f"cannot confirm {goal.short()}: {exc}") from None
        self.confirmed = plan
        self._recompute()
        return plan

    # -- derived ---------------------------------------------------------------------------------
    def goal(self) -> Optional[Arrangement]:
        """What confirm would take now."""
        if self.selected is not None:
            return self.selected
        return self.state.proposals[0].arrangement if self.state.proposals else None

    def preview(self, arrangement: Arrangement) -> GridPlan:
        """A grid to draw, even when it does not fit (plan.fits / plan.problems say so)."""
        est = self.state.estimate if self.state.status == STATUS_OK else None
        if est is not None and not est.placements:
            est = None
        return self.planner.plan(arrangement, est, check_fit=False,
                                 nominal_size=self.config.board.preview_object_size)

    def _changed_goal(self):
        self.selected = None
        self.confirmed = None

    def _recompute(self) -> ShelfState:
        placements = [self.board.placement(lm.name, lm.position, _yaw(lm.orientation), lm.size)
                      for lm in self._landmarks]
        st = ShelfState(placed=[lm.name for lm in self._landmarks], placements=placements)
        try:
            st.estimate = self.estimator.estimate(placements)
        except PlacementError as exc:
            st.status, st.message, st.bad_objects = STATUS_BAD_PLACEMENT, str(exc), exc.objects
            self.state = st
            return st
        try:
            st.belief = self.posterior.update(st.estimate.observed, self.specification)
        except InferenceError as exc:
            st.status, st.message = STATUS_CONFLICT, str(exc)
            self.state = st
            return st
        st.proposals = st.belief.top(TOP_K)
        notes = list(st.estimate.notes)
        if self.selected is not None and st.belief.rank_of(self.selected) is None:
            notes.append(f"the selected {self.selected.short()} no longer fits the placements; "
                         f"selection dropped")
            self.selected = None
            self.confirmed = None
        if placements:
            st.status = STATUS_OK
            o = st.estimate.observed
            st.message = (f"{len(placements)} object(s) on the shelf show {o.short()}; most "
                          f"likely {st.proposals[0].arrangement.describe(self.config.bounds)} "
                          f"({st.proposals[0].probability:.0%})")
        else:
            st.status = STATUS_EMPTY
            st.message = "no objects on the shelf board yet; proposals from the prior" + \
                (" and the specification" if self.specification else "")
        if notes:
            st.message += " (" + "; ".join(notes) + ")"
        self.state = st
        return st
