"""tau_M from placed boxes (thesis 6.2.3) and the refusal of placements that are no arrangement."""
import math

import pytest

from iropro.shelf import (APART, TOUCHING, ArrangementEstimator, ObservedArrangement, Placement,
                          PlacementError, ShelfBoard)
from iropro.shelf.config import EstimationSettings

C = 0.066          # cube footprint
H = 0.05           # cube height
GAP = 0.03


@pytest.fixture
def board():
    # 0.38 deep (x), 0.24 wide (y), top at z = -0.16, centred at (0.68, 0.45) like config/shelf.yaml
    return ShelfBoard(center=(0.68, 0.45), size=(0.38, 0.24), top=-0.16)


@pytest.fixture
def est(board):
    return ArrangementEstimator(board, EstimationSettings())


def cube(name, row, col, level=1, gap_x=0.0, gap_y=0.0, dx=0.0, dy=0.0, size=(C, C, H)):
    """A cube in grid cell (row, col, level) from the board's front right corner."""
    x = -0.19 + size[0] / 2 + row * (size[0] + gap_x) + dx
    y = -0.12 + size[1] / 2 + col * (size[1] + gap_y) + dy
    return Placement(name, (x, y, (level - 0.5) * size[2]), size)


def test_nothing_placed(est):
    e = est.estimate([])
    assert e.observed == ObservedArrangement(0, 0, 0) and e.anchor is None


def test_one_object_shows_no_gaps(est):
    assert est.estimate([cube("obj1", 0, 0)]).observed == ObservedArrangement(1, 1, 1)


def test_two_rows_touching(est):
    e = est.estimate([cube("obj1", 0, 0), cube("obj2", 1, 0)])
    assert e.observed == ObservedArrangement(2, 1, 1, TOUCHING, None)
    assert e.row_votes == (1, 0)


def test_two_columns_apart_and_the_spacing_is_measured(est):
    e = est.estimate([cube("obj1", 0, 0, gap_y=GAP), cube("obj2", 0, 1, gap_y=GAP)])
    assert e.observed == ObservedArrangement(1, 2, 1, None, APART)
    assert e.column_spacing == pytest.approx(C + GAP)


def test_stack_of_three_is_three_stacks(est):
    e = est.estimate([cube(f"obj{i}", 0, 0, level=i) for i in (1, 2, 3)])
    assert e.observed == ObservedArrangement(1, 1, 3)
    assert e.cells == {"obj1": (0, 0, 1), "obj2": (0, 0, 2), "obj3": (0, 0, 3)}


def test_full_2x2x2_block(est):
    cubes = [cube(f"o{r}{c}{level}", r, c, level)
             for level in (1, 2) for r in (0, 1) for c in (0, 1)]
    e = est.estimate(cubes)
    assert e.observed == ObservedArrangement(2, 2, 2, TOUCHING, TOUCHING)
    assert e.row_votes == (4, 0) and e.column_votes == (4, 0)


def test_alignment_tolerates_small_offsets(est):
    # 1.5 cm off along y is still the same column (align_tolerance 2 cm); 3 rows along x
    e = est.estimate([cube("a", 0, 0), cube("b", 1, 0, dy=0.015), cube("c", 2, 0, dy=-0.005)])
    assert (e.observed.rows, e.observed.columns) == (3, 1)


def test_offset_beyond_tolerance_is_another_column(est):
    e = est.estimate([cube("a", 0, 0), cube("b", 1, 0, dy=0.03)])
    assert e.observed.columns == 2


def test_gap_judged_against_object_size(board):
    # wide boxes 0.10 across with centres 0.10 apart touch; cubes at that spacing would not
    est = ArrangementEstimator(board)
    big = (0.06, 0.10, 0.04)
    e = est.estimate([cube("a", 0, 0, size=big), cube("b", 0, 1, size=big)])
    assert e.observed.column_gap == TOUCHING
    e = est.estimate([cube("a", 0, 0), cube("b", 0, 1, gap_y=0.034)])
    assert e.observed.column_gap == APART


def test_gap_by_majority(est):
    # 3 columns, 2 rows: c0-c1 touch in both rows, c1-c2 touch in row 1 but leave 1.5 cm in
    # row 0 (still aligned with row 1's c2) -> 3 touching pairs against 1
    cubes = [cube("a", 0, 0), cube("b", 0, 1), cube("c", 0, 2, dy=0.015),
             cube("d", 1, 0), cube("e", 1, 1), cube("f", 1, 2)]
    e = est.estimate(cubes)
    assert e.observed.columns == 3
    assert e.column_votes == (3, 1) and e.observed.column_gap == TOUCHING
    # and a true tie leaves the gap open, with a note
    e = est.estimate([cube("a", 0, 0), cube("b", 0, 1), cube("c", 0, 2, dy=GAP)])
    assert e.column_votes == (1, 1) and e.observed.column_gap is None
    assert "no majority" in e.notes[0]


def test_turned_object_measures_its_footprint_along_the_shelf(board):
    est = ArrangementEstimator(board)
    # a 0.04 x 0.11 base turned by 90 degrees is 0.11 deep; two of them 0.11 apart along x touch
    a = board.placement("a", board.to_base((-0.10, 0.0, 0.02)), math.pi / 2, (0.04, 0.11, 0.04))
    b = board.placement("b", board.to_base((0.01, 0.0, 0.02)), math.pi / 2, (0.04, 0.11, 0.04))
    assert a.size[0] == pytest.approx(0.11) and a.size[1] == pytest.approx(0.04)
    assert est.estimate([a, b]).observed.row_gap == TOUCHING


def test_board_frame_with_yaw():
    board = ShelfBoard(center=(0.6, 0.3), size=(0.4, 0.2), top=-0.1, yaw=math.pi / 2)
    # the board's depth axis points along base +y
    assert board.to_shelf((0.6, 0.4, -0.05)) == pytest.approx((0.1, 0.0, 0.05))
    assert board.to_base((0.1, 0.0, 0.05)) == pytest.approx((0.6, 0.4, -0.05))


# -- bad placements -----------------------------------------------------------------------------
def bad(est, placements):
    with pytest.raises(PlacementError) as e:
        est.estimate(placements)
    return e.value


def test_object_off_the_board(est):
    e = bad(est, [cube("obj1", 0, 0), Placement("obj7", (0.5, 0.0, H / 2), (C, C, H))])
    assert e.objects == ("obj7",) and "obj7 is off the shelf board" in str(e)


def test_object_hanging_over_an_edge(est):
    e = bad(est, [cube("obj1", 0, 0), cube("obj2", 1, 0, dy=-0.03)])
    assert e.objects == ("obj2",)
    assert "obj2 is off the shelf board: it hangs" in str(e)
    assert "3.0 cm over the right edge" in str(e)


def test_overlapping_objects_are_both_named(est):
    e = bad(est, [cube("obj1", 0, 0), cube("obj2", 0, 0, dx=0.03)])
    assert set(e.objects) == {"obj1", "obj2"} and "overlap by 3.6 cm" in str(e)


def test_object_floating_above_the_board(est):
    e = bad(est, [cube("obj1", 0, 0), Placement("obj2", cube("x", 1, 0).position[:2] + (0.06,),
                                                (C, C, H))])
    assert e.objects == ("obj2",)
    assert "obj2 floats between levels" in str(e) and "above the board" in str(e)


def test_object_floating_above_another(est):
    e = bad(est, [cube("obj1", 0, 0), Placement("obj2", cube("x", 0, 0).position[:2] +
                                                (H + 0.03 + H / 2,), (C, C, H))])
    assert "obj2 floats between levels: its bottom is 3.0 cm above obj1's top" in str(e)


def test_object_not_square_on_its_support(est):
    e = bad(est, [cube("obj1", 0, 0), cube("obj2", 1, 0, gap_x=0.0),
                  cube("obj3", 0, 0, level=2, dx=C / 2)])
    assert "obj3 is not stacked squarely on one object" in str(e)
    assert "obj1" in e.objects and "obj2" in e.objects


def test_object_below_the_board_top(est):
    e = bad(est, [Placement("obj1", cube("x", 0, 0).position[:2] + (H / 2 - 0.03,), (C, C, H))])
    assert "obj1 is 3.0 cm below the board's top" in str(e)


def test_duplicate_names_and_nonsense_sizes(est):
    assert "two placements are named 'a'" in str(bad(est, [cube("a", 0, 0), cube("a", 1, 0)]))
    assert "not positive" in str(bad(est, [Placement("z", (0, 0, 0.02), (0.05, 0.0, 0.04))]))
    assert "not a number" in str(bad(est, [Placement("n", (float("nan"), 0, 0.02), (C, C, H))]))
