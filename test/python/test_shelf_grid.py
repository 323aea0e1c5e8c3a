"""Grid poses for a confirmed arrangement: anchored at the first object, growing the way the
demonstration grew, stacks from the bottom, spacing from the inferred gaps."""
import pytest

from iropro.shelf import (Arrangement, ArrangementEstimator, GridError, GridPlanner, Placement,
                          ShelfBoard)

A = Arrangement.of
C, H = 0.066, 0.05
X0, Y0 = -0.19 + C / 2, -0.12 + C / 2       # the front right cell of the 0.38 x 0.24 board


@pytest.fixture
def board():
    return ShelfBoard(center=(0.68, 0.45), size=(0.38, 0.24), top=-0.16)


def at(name, x, y, level=1):
    return Placement(name, (x, y, (level - 0.5) * H), (C, C, H))


def plan(board, arrangement, placements, **kw):
    est = ArrangementEstimator(board).estimate(placements)
    opts = {k: kw.pop(k) for k in ("rows", "check_fit") if k in kw}
    return GridPlanner(board, **kw).plan(arrangement, est, **opts), est


def test_four_rows_with_gaps_fill_the_board_depth(board):
    p, est = plan(board, A([2, 1, 1, 1]), [at("obj1", X0, Y0), at("obj2", X0 + C + 0.03, Y0)])
    assert est.observed.short() == "(2,1,1,1,-)"
    assert (p.rows, p.columns, p.stacks) == (4, 1, 1)       # a fifth row would need 0.446 m
    xs = [c.position[0] for c in p.cells]
    assert xs == pytest.approx([X0 + k * 0.096 for k in (3, 2, 1, 0)])   # far rows first
    assert [c.occupied_by for c in p.cells] == ["", "", "obj2", "obj1"]
    assert all(c.position[1] == pytest.approx(Y0) and c.position[2] == pytest.approx(H / 2)
               for c in p.cells)
    assert len(p.to_place) == 2


def test_2x2x2_touching_with_two_rows_asked_for(board):
    p, _ = plan(board, A([2, 2, 2, 0, 0]), [at("obj1", X0, Y0), at("obj2", X0, Y0 + C)], rows=2)
    assert (p.rows, p.columns, p.stacks) == (2, 2, 2)
    assert [c.level for c in p.cells] == [1, 1, 1, 1, 2, 2, 2, 2]         # bottom level first
    cells = {(c.row, c.column, c.level): c.position for c in p.cells}
    assert cells[(1, 1, 2)] == pytest.approx((X0 + C, Y0 + C, 1.5 * H))
    assert sum(1 for c in p.cells if c.occupied_by) == 2


def test_one_row_of_three_touching_grows_the_way_it_was_shown(board):
    # second object to the left of the first (+y): the row continues to the left
    p, _ = plan(board, A([1, 3, 1, None, 0]), [at("obj1", X0, Y0), at("obj2", X0, Y0 + C)])
    assert [c.position[1] for c in p.cells] == pytest.approx([Y0, Y0 + C, Y0 + 2 * C])
    # shown to the right of a first object at the left edge: it continues to the right
    y_left = 0.12 - C / 2
    p, _ = plan(board, A([1, 3, 1, None, 0]), [at("obj1", X0, y_left), at("obj2", X0, y_left - C)])
    assert sorted(c.position[1] for c in p.cells) == pytest.approx([y_left - 2 * C, y_left - C,
                                                                    y_left])


def test_a_single_object_grows_towards_the_roomier_side(board):
    p, _ = plan(board, A([1, 2, 1, None, 0]), [at("obj1", X0, 0.12 - C / 2)])
    assert sorted(c.column for c in p.cells) == [-1, 0]


def test_2x3_touching_grid(board):
    p, _ = plan(board, A([2, 3, 1, 0, 0]),
                [at("obj1", X0, Y0), at("obj2", X0 + C, Y0), at("obj3", X0, Y0 + C)], rows=2)
    assert (p.rows, p.columns, p.stacks) == (2, 3, 1) and len(p.cells) == 6
    assert {c.occupied_by for c in p.cells} == {"", "obj1", "obj2", "obj3"}


def test_five_or_more_stacks_build_many_stacks_levels(board):
    p, _ = plan(board, A([1, 1, 5]), [at("obj1", X0, Y0)], many_stacks=6)
    assert p.stacks == 6 and [c.level for c in p.cells] == [1, 2, 3, 4, 5, 6]


def test_demonstrated_spacing_or_configured_clearance(board):
    shown = [at("obj1", X0, Y0), at("obj2", X0, Y0 + C + 0.04)]
    p, _ = plan(board, A([1, 2, 1, None, 1]), shown)
    assert p.pitch[1] == pytest.approx(C + 0.04)
    p, _ = plan(board, A([1, 2, 1, None, 1]), shown, use_demonstrated_spacing=False,
                clearance=0.03)
    assert p.pitch[1] == pytest.approx(C + 0.03)
    # nothing shown along the rows: the clearance sets the row pitch
    p, _ = plan(board, A([2, 2, 1, 1, 1]), shown, clearance=0.025)
    assert p.pitch[0] == pytest.approx(C + 0.025)


def test_arrangement_that_does_not_fit_is_refused(board):
    with pytest.raises(GridError) as e:
        plan(board, A([1, 7, 1, None, 0]), [at("obj1", X0, Y0)])
    assert "7 columns at a pitch of 6.6 cm need 46.2 cm" in str(e.value)
    p, _ = plan(board, A([1, 7, 1, None, 0]), [at("obj1", X0, Y0)], check_fit=False)
    assert not p.fits and "7 columns" in p.problems[0] and len(p.cells) == 7


def test_objects_off_the_grid_spacing_are_refused(board):
    shown = [at("obj1", X0, Y0), at("obj2", X0 + C + 0.06, Y0)]
    with pytest.raises(GridError) as e:
        plan(board, A([2, 1, 1, 1]), shown, use_demonstrated_spacing=False, clearance=0.03)
    assert "obj2 is 3.0 cm from its grid cell" in str(e.value)


def test_a_hole_in_the_demonstration_is_refused(board):
    shown = [at("obj1", X0, Y0), at("obj2", X0, Y0 + 2 * C)]      # touching pitch, one missing
    with pytest.raises(GridError) as e:
        plan(board, A([1, 2, 1, None, 0]), shown, use_demonstrated_spacing=False)
    assert "span 3 columns but the arrangement has 2" in str(e.value)


def test_preview_without_placements_starts_in_the_front_right_corner(board):
    p = GridPlanner(board).plan(A([1, 2, 2, None, 0]), None, nominal_size=(C, C, H))
    assert min(c.position[0] for c in p.cells) == pytest.approx(X0)
    assert min(c.position[1] for c in p.cells) == pytest.approx(Y0)
    assert len(p.cells) == 4


def test_explicit_rows_below_what_is_shown_is_refused(board):
    shown = [at("a", X0, Y0), at("b", X0 + C, Y0), at("c", X0 + 2 * C, Y0)]
    with pytest.raises(GridError) as e:
        plan(board, A([2, 1, 1, 0]), shown, rows=2)
    assert "at least 3" in str(e.value)
