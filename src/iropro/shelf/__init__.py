"""Shelf-arrangement goals (thesis chapter 6): infer the grid a user means from a few placed
objects and direct specifications, and lay out the poses that complete it.

arrangement  the model tau = (n, m, s, d^n, d^m) and its bounds
config       config/shelf.yaml (priors of table 6.2, tolerances, board, study settings)
prior        P(tau) over the bounded set; the study's arrangement distribution
estimate     tau_M from placed objects; bad placements refused by name
posterior    P(tau | tau_M, S), ranking, the top four
grid         grid poses for a confirmed arrangement, in execution order
strategies   the teaching-strategy study of thesis 6.3 (ND, OD, D&S, NS, PaS, +select)
session      the state a shelf node keeps (placements, specification, selection, confirmation)
"""
from .arrangement import (APART, COLUMN_GAP, COLUMNS, PARAMETERS, ROW_GAP, ROWS, STACKS,
                          TOUCHING, Arrangement, ArrangementError, Bounds, ObservedArrangement,
                          enumerate_arrangements)
from .config import ShelfConfig, load as load_config
from .estimate import (ArrangementEstimator, Placement, PlacementError, ShelfBoard,
                       ShelfEstimate)
from .grid import GridCell, GridError, GridPlan, GridPlanner
from .posterior import (ArrangementPosterior, Belief, InferenceError, RankedArrangement,
                        Specification, TOP_K)
from .prior import ArrangementPrior, ArrangementSpace, dataset_distribution

# The package's public names (re-exported from its modules; the tests, benches and nodes import
# them from iropro.shelf).
__all__ = [
    'APART', 'COLUMN_GAP', 'COLUMNS', 'PARAMETERS', 'ROW_GAP', 'ROWS', 'STACKS', 'TOUCHING',
    'Arrangement', 'ArrangementError', 'Bounds', 'ObservedArrangement', 'enumerate_arrangements',
    'ShelfConfig', 'load_config',
    'ArrangementEstimator', 'Placement', 'PlacementError', 'ShelfBoard', 'ShelfEstimate',
    'GridCell', 'GridError', 'GridPlan', 'GridPlanner',
    'ArrangementPosterior', 'Belief', 'InferenceError', 'RankedArrangement', 'Specification',
    'TOP_K',
    'ArrangementPrior', 'ArrangementSpace', 'dataset_distribution',
]
