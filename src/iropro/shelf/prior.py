"""P(tau): the prior over arrangements, from table 6.2 and the choices in config/shelf.yaml.

P(tau) = P(m, s) * P(n) * P(d^n) * P(d^m), with a gap's factor 1 where the gap is irrelevant.
Kept as arrays aligned with ArrangementSpace so one posterior update is a few vector operations.
"""
from __future__ import annotations

from typing import Dict, List, Sequence, Tuple

import numpy as np

from .arrangement import (APART, TOUCHING, Arrangement, Bounds, PARAMETERS,
                          enumerate_arrangements)
from .config import PriorTable


class ArrangementSpace:
    """The bounded set of arrangements as an (N, 5) int array (gap -1 = irrelevant) plus the
    tie-break order (smaller values rank higher, thesis 6.2.3)."""

    def __init__(self, bounds: Bounds = Bounds()):
        self.bounds = bounds
        self.arrangements: List[Arrangement] = list(enumerate_arrangements(bounds))
        self.values = np.array([a.key() for a in self.arrangements], dtype=np.int16)
        order = sorted(range(len(self.arrangements)), key=lambda i: self.arrangements[i].key())
        self.tie_rank = np.empty(len(order), dtype=np.int32)
        self.tie_rank[order] = np.arange(len(order))
        self._index: Dict[Arrangement, int] = {a: i for i, a in enumerate(self.arrangements)}

    def __len__(self):
        return len(self.arrangements)

    def index(self, arrangement: Arrangement) -> int:
        try:
            return self._index[arrangement]
        except KeyError:
            raise KeyError(f"{arrangement.short()} is not in the bounded model") from None

    def column(self, parameter: str) -> np.ndarray:
        return self.values[:, PARAMETERS.index(parameter)]


class ArrangementPrior:
    """Prior probabilities over an ArrangementSpace, normalised to 1."""

    def __init__(self, table: PriorTable, bounds: Bounds = Bounds()):
        self.space = ArrangementSpace(bounds)
        self.table = table
        cells = np.array(table.columns_by_stacks, dtype=float)
        if cells.shape != (bounds.columns, bounds.stacks):
            raise ValueError(f"prior table is {cells.shape[0]}x{cells.shape[1]}, the bounds need "
                             f"{bounds.columns}x{bounds.stacks}")
        cells = np.where(cells > 0, cells, table.zero_cell)
        v = self.space.values
        p = cells[v[:, 1] - 1, v[:, 2] - 1]
        p = p * np.asarray(table.rows)[v[:, 0] - 1]
        for col, probs in ((3, table.row_gap), (4, table.column_gap)):
            factor = np.ones(len(v))
            factor[v[:, col] == TOUCHING] = probs[0]
            factor[v[:, col] == APART] = probs[1]
            p = p * factor
        self.probabilities = p / p.sum()

    def of(self, arrangement: Arrangement) -> float:
        return float(self.probabilities[self.space.index(arrangement)])

    def ranked(self) -> List[Tuple[Arrangement, float]]:
        order = np.lexsort((self.space.tie_rank, -self.probabilities))
        return [(self.space.arrangements[i], float(self.probabilities[i])) for i in order]

    def most_likely(self) -> Arrangement:
        return self.ranked()[0][0]


def dataset_distribution(table: PriorTable, apart_share: float,
                         bounds: Bounds = Bounds()) -> List[Tuple[Arrangement, float]]:
    """The arrangements the strategy study averages over, with their weights (sum 1).

    Every observed cell of table 6.2 as n = 2 (the coders' "as many as possible"), touching; a
    share `apart_share` of each cell leaves space, split evenly between a row gap and, where there
    are columns to separate, a column gap (thesis 6.2.1)."""
    out: List[Tuple[Arrangement, float]] = []
    for m, line in enumerate(table.columns_by_stacks, start=1):
        for s, pct in enumerate(line, start=1):
            if pct <= 0:
                continue
            w = pct / 100.0
            variants: Sequence[Tuple[int, int]] = [(APART, TOUCHING)] + \
                ([(TOUCHING, APART)] if m > 1 else [])
            out.append((Arrangement(2, m, s, TOUCHING, TOUCHING), w * (1.0 - apart_share)))
            if apart_share > 0:
                for dn, dm in variants:
                    out.append((Arrangement(2, m, s, dn, dm), w * apart_share / len(variants)))
    total = sum(w for _, w in out)
    return [(a, w / total) for a, w in out]
