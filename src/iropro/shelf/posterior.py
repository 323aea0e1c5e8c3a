"""The goal inference of thesis 6.2.3-6.2.4: P(tau | tau_M, S) is proportional to
P(tau_M | tau) P(tau).

The likelihood is an indicator: zero for every arrangement that the placements already exceed
(more rows, columns or stacks shown than it has) or contradict (a gap shown touching where it has
them apart, or the reverse), and zero for every arrangement inconsistent with a direct
specification S; one otherwise. So the posterior is the prior restricted to what is still
possible, renormalised, and ranking it is ranking the prior among the survivors, ties going to
smaller values. When nothing survives, the caller is told which input contradicts which, rather
than shown a guess.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional

import numpy as np

from .arrangement import (COLUMN_GAP, COLUMNS, PARAMETERS, ROW_GAP, ROWS, STACKS, SYMBOLS,
                          TOUCHING, Arrangement, Bounds, ObservedArrangement, check_value,
                          parameter_name)
from .prior import ArrangementPrior

TOP_K = 4


class InferenceError(ValueError):
    """The placements and/or the specification leave no arrangement of the model."""


class Specification:
    """Direct user input S: a value for any of the five parameters (thesis 6.2.4)."""

    def __init__(self, values: Optional[Mapping[str, int]] = None,
                 bounds: Optional[Bounds] = None):
        self.bounds = bounds or Bounds()
        self._values: Dict[str, int] = {}
        for k, v in (values or {}).items():
            self.set(k, v)

    def set(self, parameter: str, value) -> "Specification":
        p = parameter_name(parameter)
        self._values[p] = check_value(p, value, self.bounds)
        return self

    def clear(self, parameter: Optional[str] = None) -> "Specification":
        if parameter is None:
            self._values.clear()
        else:
            self._values.pop(parameter_name(parameter), None)
        return self

    def get(self, parameter: str) -> Optional[int]:
        return self._values.get(parameter_name(parameter))

    def items(self):
        return [(p, self._values[p]) for p in PARAMETERS if p in self._values]

    def copy(self) -> "Specification":
        return Specification(dict(self._values), self.bounds)

    def __bool__(self):
        return bool(self._values)

    def __eq__(self, other):
        return isinstance(other, Specification) and self._values == other._values

    def __repr__(self):
        return "Specification(" + ", ".join(f"{p}={v}" for p, v in self.items()) + ")"


@dataclass(frozen=True)
class RankedArrangement:
    rank: int                 # 1 = most likely
    arrangement: Arrangement
    probability: float


class Belief:
    """One posterior: probabilities over the space and their ranking."""

    def __init__(self, posterior: "ArrangementPosterior", probabilities: np.ndarray,
                 observed: ObservedArrangement, specification: Specification):
        self._space = posterior.space
        self.probabilities = probabilities
        self.observed = observed
        self.specification = specification
        # Equal priors must tie exactly; products of the same factors in another order may
        # differ in the last bit, so compare on 12 significant digits.
        rounded = np.round(probabilities / probabilities.max(), 12)
        self.order = np.lexsort((self._space.tie_rank, -rounded))
        self.count = int(np.count_nonzero(probabilities))
        self._rank = np.empty(len(self.order), dtype=np.int32)
        self._rank[self.order] = np.arange(1, len(self.order) + 1)

    def rank_of(self, arrangement: Arrangement) -> Optional[int]:
        """1-based rank, or None if the inputs rule the arrangement out."""
        i = self._space.index(arrangement)
        return int(self._rank[i]) if self.probabilities[i] > 0 else None

    def probability_of(self, arrangement: Arrangement) -> float:
        return float(self.probabilities[self._space.index(arrangement)])

    def top(self, k: int = TOP_K) -> List[RankedArrangement]:
        out = []
        for r, i in enumerate(self.order[:k], start=1):
            if self.probabilities[i] <= 0:
                break
            out.append(RankedArrangement(r, self._space.arrangements[i],
                                         float(self.probabilities[i])))
        return out

    def best(self) -> Arrangement:
        return self._space.arrangements[self.order[0]]

    def forced(self, parameter: str) -> Optional[int]:
        """The value every surviving arrangement shares for `parameter`, if any (None also when
        it is an irrelevant gap for all of them)."""
        col = self._space.column(parameter_name(parameter))
        vals = np.unique(col[self.probabilities > 0])
        return int(vals[0]) if len(vals) == 1 and vals[0] >= 0 else None


class ArrangementPosterior:
    """Computes Beliefs from tau_M and S over a fixed prior. Stateless between calls."""

    def __init__(self, prior: ArrangementPrior):
        self.prior = prior
        self.space = prior.space
        self.bounds = prior.space.bounds
        v = self.space.values
        self._n, self._m, self._s, self._dn, self._dm = (v[:, i] for i in range(5))

    # The two factors, kept apart so a contradiction can be explained.
    def likelihood(self, observed: ObservedArrangement) -> np.ndarray:
        o = observed.capped(self.bounds)
        ok = (self._n >= o.rows) & (self._m >= o.columns) & (self._s >= o.stacks)
        if o.rows >= 2 and o.row_gap is not None:
            ok &= self._dn == o.row_gap
        if o.columns >= 2 and o.column_gap is not None:
            ok &= self._dm == o.column_gap
        return ok

    def consistent(self, specification: Specification) -> np.ndarray:
        ok = np.ones(len(self.space), dtype=bool)
        for p, value in specification.items():
            col = self.space.column(p)
            if p in (ROW_GAP, COLUMN_GAP):
                ok &= (col == value) | (col < 0)     # no gap to specify with one row/column
            else:
                ok &= col == value
        return ok

    def update(self, observed: Optional[ObservedArrangement] = None,
               specification: Optional[Specification] = None) -> Belief:
        observed = observed or ObservedArrangement()
        specification = specification or Specification(bounds=self.bounds)
        mask = self.likelihood(observed) & self.consistent(specification)
        p = np.where(mask, self.prior.probabilities, 0.0)
        total = p.sum()
        if total <= 0:
            raise InferenceError(self.explain(observed, specification))
        return Belief(self, p / total, observed, specification)

    def explain(self, observed: ObservedArrangement, specification: Specification) -> str:
        """Why no arrangement is left, in the user's terms."""
        o = observed
        b = self.bounds
        if o.columns > b.columns:
            return (f"{o.columns} columns are placed; the model allows at most {b.columns} "
                    f"(thesis table 6.2)")
        if not self.likelihood(observed).any():
            return f"the placements {o.short()} fit no arrangement of the model"
        shown = {ROWS: o.rows, COLUMNS: o.columns, STACKS: o.stacks}
        noun = {ROWS: "rows", COLUMNS: "columns", STACKS: "stacks"}
        for p, value in specification.items():
            if p in shown and shown[p] > value and not (p == ROWS and value == 2) \
                    and not (p == STACKS and value == b.stacks):
                return (f"{p} is specified as {value}, but {shown[p]} {noun[p]} are already "
                        f"placed: clear the specification or remove objects")
            gap_shown = {ROW_GAP: (o.rows, o.row_gap, "rows"),
                         COLUMN_GAP: (o.columns, o.column_gap, "columns")}
            if p in gap_shown:
                count, gap, what = gap_shown[p]
                if count >= 2 and gap is not None and gap != value:
                    return (f"{p} is specified as {_gap_word(value)}, but the placed {what} are "
                            f"{_gap_word(gap)}: clear the specification or move the objects")
        # Specifications that only contradict each other (e.g. row_gap with rows = 1 is fine,
        # so this is rare): name them all.
        return ("no arrangement matches both the placements " + o.short() + " and the "
                "specification " + ", ".join(f"{SYMBOLS[p]}={v}" for p, v in specification.items()))


def _gap_word(v: int) -> str:
    return "touching" if v == TOUCHING else "apart"
