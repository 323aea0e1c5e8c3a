"""The teaching-strategy study of thesis 6.3.1-6.3.2: how many user actions each strategy needs
before the goal is the robot's top guess, over the arrangement distribution of table 6.2.

A simulated teacher knows the goal; a simulated learner is the real inference (the estimator on
box placements laid out as the teacher would place them, and the posterior). After every action
the goal's rank is recorded. A strategy's cost is the first action count at which the goal ranks
first; its "+select" variant may instead stop one action after the goal first enters the top four
(the select click), whichever is cheaper, including selecting straight from the prior's proposals.

Five strategies, each with and without select (thesis 6.3.1):
  ND   naive demonstration: place the whole goal, level by level, each column's rows in turn
  OD   optimal demonstration: one row, one column and one stack from the first object
  D&S  demonstrate the gaps (a second row and/or column), specify n, m, s where still open
  NS   naive specification: n, m, s, then the gaps there are
  PaS  prior-aware specification: only the values that differ from the prior's most likely ones
When a strategy's own actions end with the goal not first (a demonstration cannot tell 3 stacks
from "five or more" when the prior prefers the latter), the teacher corrects it the way the GUI
allows: specifying the first parameter in which the top guess is wrong, until it is right. How
often that was needed is reported per strategy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

from .arrangement import APART, COLUMNS, PARAMETERS, ROWS, STACKS, Arrangement
from .config import EstimationSettings
from .estimate import ArrangementEstimator, Placement, ShelfBoard
from .posterior import TOP_K, ArrangementPosterior, Belief, Specification

MAX_ACTIONS = 400


@dataclass(frozen=True)
class Action:
    kind: str                       # "demonstrate" or "specify"
    cell: Tuple[int, int, int] = (0, 0, 0)     # demonstrate: row, column, level (1 = bottom)
    parameter: str = ""             # specify
    value: int = 0
    fallback: bool = False          # a correction after the strategy's own actions

    def __str__(self):
        if self.kind == "demonstrate":
            return "place row %d column %d level %d" % (self.cell[0] + 1, self.cell[1] + 1,
                                                        self.cell[2])
        return f"specify {self.parameter}={self.value}" + (" (correction)" if self.fallback else "")


class Learner:
    """The robot side of a simulated session: placements become boxes on a board big enough for
    any arrangement, the estimator reads tau_M from them, the posterior ranks."""

    def __init__(self, posterior: ArrangementPosterior, goal: Arrangement,
                 object_size=(0.066, 0.066, 0.05), clearance: float = 0.03, rows_fit: int = 2,
                 settings: EstimationSettings = EstimationSettings()):
        self.posterior = posterior
        self.goal = goal
        self.size = tuple(object_size)
        bounds = posterior.bounds
        px = self.size[0] + (clearance if goal.row_gap == APART else 0.0)
        py = self.size[1] + (clearance if goal.column_gap == APART else 0.0)
        self.pitch = (px, py)
        depth = (rows_fit + 1) * (self.size[0] + clearance)
        width = (bounds.columns + 1) * (self.size[1] + clearance)
        self.board = ShelfBoard(center=(0.0, 0.0), size=(depth, width), top=0.0)
        self.estimator = ArrangementEstimator(self.board, settings)
        self.cells: List[Tuple[int, int, int]] = []
        self.specification = Specification(bounds=bounds)
        self.belief = posterior.update()

    def _placement(self, i, cell) -> Placement:
        r, c, level = cell
        x0 = -self.board.half[0] + self.size[0] / 2.0
        y0 = -self.board.half[1] + self.size[1] / 2.0
        return Placement(f"obj{i + 1}", (x0 + r * self.pitch[0], y0 + c * self.pitch[1],
                                         (level - 0.5) * self.size[2]), self.size)

    def apply(self, action: Action) -> Belief:
        if action.kind == "demonstrate":
            self.cells.append(action.cell)
        else:
            self.specification.set(action.parameter, action.value)
        placements = [self._placement(i, c) for i, c in enumerate(self.cells)]
        observed = self.estimator.estimate(placements).observed
        self.belief = self.posterior.update(observed, self.specification)
        return self.belief

    def rank(self) -> Optional[int]:
        return self.belief.rank_of(self.goal)


class Strategy:
    """A teacher's plan: yields actions, may look at the learner (as a user looks at the GUI)."""
    name = ""
    description = ""

    def actions(self, goal: Arrangement, learner: Learner) -> Iterator[Action]:
        raise NotImplementedError


def _rows_shown(goal: Arrangement, rows_fit: int) -> int:
    return 1 if goal.rows == 1 else rows_fit


class NaiveDemonstration(Strategy):
    name = "ND"
    description = "naive demonstration: the whole goal, level by level, column by column"

    def __init__(self, rows_fit: int = 2):
        self.rows_fit = rows_fit

    def actions(self, goal, learner):
        for level in range(1, goal.stacks + 1):
            for c in range(goal.columns):
                for r in range(_rows_shown(goal, self.rows_fit)):
                    yield Action("demonstrate", (r, c, level))


class OptimalDemonstration(Strategy):
    name = "OD"
    description = "optimal demonstration: one row, one column, one stack (n+m+s-2 objects)"

    def actions(self, goal, learner):
        yield Action("demonstrate", (0, 0, 1))
        for r in range(1, goal.rows):
            yield Action("demonstrate", (r, 0, 1))
        for c in range(1, goal.columns):
            yield Action("demonstrate", (0, c, 1))
        for level in range(2, goal.stacks + 1):
            yield Action("demonstrate", (0, 0, level))


class DemonstrateAndSpecify(Strategy):
    name = "D&S"
    description = "demonstrate the gaps, specify n, m, s (those the demonstration left open)"

    def actions(self, goal, learner):
        if goal.rows > 1 or goal.columns > 1:
            yield Action("demonstrate", (0, 0, 1))
            if goal.rows > 1:
                yield Action("demonstrate", (1, 0, 1))
            if goal.columns > 1:
                yield Action("demonstrate", (0, 1, 1))
        for p in (ROWS, COLUMNS, STACKS):
            if learner.belief.forced(p) != goal.value(p):
                yield Action("specify", parameter=p, value=goal.value(p))


class NaiveSpecification(Strategy):
    name = "NS"
    description = "naive specification: n, m, s, d^n, d^m in order"

    def actions(self, goal, learner):
        for p in PARAMETERS:
            if goal.value(p) is not None:
                yield Action("specify", parameter=p, value=goal.value(p))


class PriorAwareSpecification(Strategy):
    name = "PaS"
    description = "prior-aware specification: only values that differ from the prior's most likely"

    def __init__(self, most_likely: Dict[str, int]):
        self.most_likely = dict(most_likely)

    @classmethod
    def from_prior(cls, prior) -> "PriorAwareSpecification":
        """Each parameter's most likely value under the prior (its marginal), ties to smaller."""
        space = prior.space
        modes = {}
        for p in PARAMETERS:
            col = space.column(p)
            best = None
            for v in sorted(set(int(x) for x in col if x >= 0)):
                mass = float(prior.probabilities[col == v].sum())
                if best is None or mass > best[1] + 1e-12:
                    best = (v, mass)
            modes[p] = best[0]
        return cls(modes)

    def actions(self, goal, learner):
        for p in PARAMETERS:
            v = goal.value(p)
            if v is not None and v != self.most_likely[p]:
                yield Action("specify", parameter=p, value=v)


@dataclass
class Trace:
    """One simulated session: the goal's rank before any action (index 0) and after each."""
    strategy: str
    goal: Arrangement
    actions: List[Action] = field(default_factory=list)
    ranks: List[Optional[int]] = field(default_factory=list)

    @property
    def steps(self) -> Optional[int]:
        """Actions until the goal ranks first (None: never, which the correction prevents)."""
        for k, r in enumerate(self.ranks):
            if r == 1:
                return k
        return None

    def _select_stop(self) -> Tuple[Optional[int], Optional[int]]:
        """(cost, state index) of the cheapest stop with select: at rank 1 (cost k, state k) or
        by a select click after state k with the goal in the top four (cost k + 1). On equal
        cost the earlier state wins: the click needs no further teaching."""
        best: Tuple[Optional[int], Optional[int]] = (None, None)
        for k, r in enumerate(self.ranks):
            if r is None or r > TOP_K:
                continue
            cost = k if r == 1 else k + 1
            if best[0] is None or cost < best[0]:
                best = (cost, k)
            if r == 1:
                break
        return best

    @property
    def steps_with_select(self) -> Optional[int]:
        """Stop at rank 1, or select one action after the goal enters the top four."""
        return self._select_stop()[0]

    @property
    def correction_at(self) -> Optional[int]:
        """Index into ranks of the state after the first correction, if any was needed."""
        for k, a in enumerate(self.actions):
            if a.fallback:
                return k + 1
        return None

    def corrected(self, select: bool) -> bool:
        """Did this strategy (or its +select variant) need the correction before it stopped?"""
        at = self.correction_at
        state = self._select_stop()[1] if select else self.steps
        return at is not None and state is not None and state >= at

    def curve(self, select: bool) -> List[int]:
        """Rank after each action, for plotting; with select it drops to 1 at the select click."""
        ranks = [r if r is not None else 0 for r in self.ranks]
        if not select:
            end = self.steps
            return ranks[:end + 1] if end is not None else ranks
        cost, state = self._select_stop()
        if cost is None:
            return ranks
        if cost == state:                 # reached rank 1 without clicking
            return ranks[:state + 1]
        return ranks[:state + 1] + [1]


@dataclass
class StrategyResult:
    name: str
    mean: float
    std: float
    max: int
    corrected_share: float       # share of the distribution that needed a correction
    worst_goal: Arrangement


class StrategyStudy:
    """Runs the ten strategies over a weighted set of goals."""

    def __init__(self, posterior: ArrangementPosterior, rows_fit: int = 2,
                 object_size=(0.066, 0.066, 0.05), clearance: float = 0.03,
                 settings: EstimationSettings = EstimationSettings()):
        self.posterior = posterior
        self.rows_fit = rows_fit
        self.object_size = tuple(object_size)
        self.clearance = clearance
        self.settings = settings
        self.strategies: List[Strategy] = [
            NaiveDemonstration(rows_fit), OptimalDemonstration(), DemonstrateAndSpecify(),
            NaiveSpecification(), PriorAwareSpecification.from_prior(posterior.prior)]

    def names(self) -> List[str]:
        out = []
        for s in self.strategies:
            out += [s.name, s.name + "+select"]
        return out

    def run(self, strategy: Strategy, goal: Arrangement) -> Trace:
        learner = Learner(self.posterior, goal, self.object_size, self.clearance, self.rows_fit,
                          self.settings)
        trace = Trace(strategy.name, goal, [], [learner.rank()])

        def step(action):
            learner.apply(action)
            trace.actions.append(action)
            trace.ranks.append(learner.rank())

        for action in strategy.actions(goal, learner):
            if learner.rank() == 1 or len(trace.actions) >= MAX_ACTIONS:
                break
            step(action)
        while learner.rank() != 1 and len(trace.actions) < MAX_ACTIONS:
            best = learner.belief.best()
            wrong = next(p for p in PARAMETERS if best.value(p) != goal.value(p)
                         and goal.value(p) is not None)
            step(Action("specify", parameter=wrong, value=goal.value(wrong), fallback=True))
        return trace

    def evaluate(self, distribution: Sequence[Tuple[Arrangement, float]]
                 ) -> Tuple[Dict[str, StrategyResult], Dict[str, List[Trace]]]:
        results: Dict[str, StrategyResult] = {}
        traces: Dict[str, List[Trace]] = {}
        for strategy in self.strategies:
            runs = [(self.run(strategy, goal), w) for goal, w in distribution]
            traces[strategy.name] = [t for t, _ in runs]
            for select in (False, True):
                name = strategy.name + ("+select" if select else "")
                values = [((t.steps_with_select if select else t.steps), w, t) for t, w in runs]
                total = sum(w for _, w, _ in values)
                mean = sum(v * w for v, w, _ in values) / total
                var = sum(w * (v - mean) ** 2 for v, w, _ in values) / total
                worst = max(values, key=lambda x: x[0])
                corrected = sum(w for _, w, t in values if t.corrected(select)) / total
                results[name] = StrategyResult(name, mean, math.sqrt(var), int(worst[0]),
                                               corrected, worst[2].goal)
        return results, traces


def study_from_config(config, rows_fit: Optional[int] = None) -> Tuple["StrategyStudy", list]:
    """The study and its weighted goals as config/shelf.yaml describes them."""
    from .prior import ArrangementPrior, dataset_distribution
    prior = ArrangementPrior(config.prior, config.bounds)
    study = StrategyStudy(ArrangementPosterior(prior),
                          rows_fit if rows_fit is not None else config.study.rows_fit,
                          config.study.object_size, config.board.clearance, config.estimation)
    return study, dataset_distribution(config.prior, config.apart_share, config.bounds)


def format_table(results: Dict[str, StrategyResult], goals: int) -> str:
    lines = [f"{'strategy':<12}{'mean steps':>11}{'std':>7}{'max':>6}{'corrected':>11}"
             f"  worst goal",
             "-" * 62]
    for name, r in results.items():
        lines.append(f"{name:<12}{r.mean:>11.2f}{r.std:>7.2f}{r.max:>6d}"
                     f"{r.corrected_share * 100:>10.1f}%  {r.worst_goal.short()}")
    return "\n".join(lines)
