"""The state the shelf node keeps: objects on the board from world states, specify, select,
confirm, and every refusal (no guessing around bad input)."""
import math

import pytest

from iropro.domain import Landmark
from iropro.shelf import Arrangement, load_config
from iropro.shelf.session import (STATUS_BAD_PLACEMENT, STATUS_CONFLICT, STATUS_EMPTY,
                                  STATUS_OK, ShelfRequestError, ShelfSession)

A = Arrangement.of
C, H = 0.066, 0.05


@pytest.fixture
def cfg():
    return load_config()


@pytest.fixture
def s(cfg):
    return ShelfSession(cfg)


def obj(cfg, name, row=0, col=0, level=1, gap=0.0, dx=0.0, dy=0.0, yaw=0.0):
    """A cube on the configured board (x 0.49..0.87, y 0.33..0.57), from its front right corner."""
    b = cfg.board
    x = b.center[0] - b.size[0] / 2 + C / 2 + row * (C + gap) + dx
    y = b.center[1] - b.size[1] / 2 + C / 2 + col * (C + gap) + dy
    q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return Landmark(name, "object", "cube", (x, y, b.top + (level - 0.5) * H), q, (C, C, H))


def test_empty_board_proposes_from_the_prior(s):
    assert s.state.status == STATUS_EMPTY and len(s.state.proposals) == 4
    assert s.state.proposals[0].arrangement == A([1, 1, 1])


def test_objects_elsewhere_are_not_placements(cfg, s):
    supply = Landmark("supply1", "object", "cube", (0.656, 0.25, -0.155), size=(C, C, H))
    pad = Landmark("posC", "position", "position", (0.656, 0.25, -0.1775), size=(0.05, 0.05, 0.005))
    st = s.observe([supply, pad, obj(cfg, "obj1")])
    assert st.status == STATUS_OK and st.placed == ["obj1"]


def test_placement_order_follows_first_appearance(cfg, s):
    s.observe([obj(cfg, "obj10", 1, 0)])
    st = s.observe([obj(cfg, "obj2", 0, 0), obj(cfg, "obj10", 1, 0), obj(cfg, "obj11", 2, 0)])
    assert st.placed == ["obj10", "obj2", "obj11"]
    st = s.observe([obj(cfg, "obj2", 0, 0), obj(cfg, "obj11", 2, 0)])   # obj10 taken away
    assert st.placed == ["obj2", "obj11"]
    # appearing together: natural name order, obj3 before obj12
    s2 = ShelfSession(cfg)
    assert s2.observe([obj(cfg, "obj12", 1, 0), obj(cfg, "obj3", 0, 0)]).placed == ["obj3", "obj12"]


def test_bad_placement_is_reported_by_name_and_blocks_confirm(cfg, s):
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", dx=0.02)])
    assert st.status == STATUS_BAD_PLACEMENT and set(st.bad_objects) == {"obj1", "obj2"}
    assert "obj1 and obj2 overlap" in st.message and st.proposals == []
    with pytest.raises(ShelfRequestError, match="cannot confirm: obj1 and obj2 overlap"):
        s.confirm()
    with pytest.raises(ShelfRequestError, match="nothing to select"):
        s.select(1)


def test_object_hanging_off_the_board_is_reported(cfg, s):
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", col=0, dy=-0.04, row=2)])
    assert st.status == STATUS_BAD_PLACEMENT and st.bad_objects == ("obj2",)
    assert "obj2 is off the shelf board: it hangs 4.0 cm over the right edge" in st.message


def test_floating_object_is_reported(cfg, s):
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1, level=2)])
    assert st.status == STATUS_BAD_PLACEMENT and "obj2 floats between levels" in st.message


def test_specify_narrows_and_bad_values_are_refused(cfg, s):
    s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1)])
    st = s.specify("m", 2)
    assert all(r.arrangement.columns == 2 for r in st.proposals)
    for name, value, msg in (("m", 9, "columns \\(m\\) must be 1..7, got 9"),
                             ("stacks", 0, "must be 1..5"), ("height", 2, "unknown shelf "
                                                                          "parameter")):
        with pytest.raises(ShelfRequestError, match=msg):
            s.specify(name, value)
    assert s.specification.items() == [("columns", 2)]          # unchanged by the refusals


def test_specification_contradicting_the_placements_is_refused(cfg, s):
    s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", col=1), obj(cfg, "obj3", col=2)])
    with pytest.raises(ShelfRequestError, match="cannot specify columns=2: columns is specified "
                                                "as 2, but 3 columns are already placed"):
        s.specify("columns", 2)
    assert not s.specification


def test_placements_that_later_contradict_the_specification_are_a_conflict(cfg, s):
    s.specify("columns", 1)
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", col=1)])
    assert st.status == STATUS_CONFLICT and "columns is specified as 1, but 2 columns" in st.message
    with pytest.raises(ShelfRequestError, match="cannot confirm"):
        s.confirm()
    assert s.clear("m").status == STATUS_OK
    assert s.clear().status == STATUS_OK and not s.specification


def test_select_then_confirm_takes_the_selection(cfg, s):
    s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1, gap=0.03)])
    second = s.state.proposals[1].arrangement
    assert s.select(2) == second and s.goal() == second
    plan = s.confirm()
    assert plan.arrangement == second and s.confirmed is plan
    assert {"obj1", "obj2"} <= {c.occupied_by for c in plan.cells}
    s.specify("s", 1)                  # changing the goal drops the selection and confirmation
    assert s.selected is None and s.confirmed is None


@pytest.mark.parametrize("rank", [0, 5, -1])
def test_selecting_a_proposal_that_does_not_exist(cfg, s, rank):
    s.observe([obj(cfg, "obj1")])
    with pytest.raises(ShelfRequestError, match=f"proposal {rank} does not exist: there are 4"):
        s.select(rank)


def test_confirm_with_nothing_placed_is_refused(s):
    with pytest.raises(ShelfRequestError, match="no objects on the shelf board"):
        s.confirm()


def test_confirm_that_does_not_fit_is_refused(cfg, s):
    s.observe([obj(cfg, "obj1")])
    s.specify("m", 6)
    with pytest.raises(ShelfRequestError, match="6 columns at a pitch"):
        s.confirm()


def test_confirmed_4x1x1_grid_in_the_cell(cfg, s):
    s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1, gap=0.03)])
    plan = s.confirm()
    assert plan.arrangement == A([2, 1, 1, 1]) and (plan.rows, plan.columns, plan.stacks) == \
        (4, 1, 1)
    base = [s.board.to_base(c.position) for c in plan.cells]
    x0 = cfg.board.center[0] - cfg.board.size[0] / 2 + C / 2
    assert sorted(p[0] for p in base) == pytest.approx([x0 + k * (C + 0.03) for k in range(4)])
    assert all(p[2] == pytest.approx(cfg.board.top + H / 2) for p in base)


def test_a_selection_the_placements_rule_out_is_dropped(cfg, s):
    s.observe([obj(cfg, "obj1")])
    s.select(1)                                 # (1,1,1)
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1)])
    assert s.selected is None and "selection dropped" in st.message


def test_turned_cube_still_counts_as_touching(cfg, s):
    st = s.observe([obj(cfg, "obj1"), obj(cfg, "obj2", row=1, yaw=math.pi / 2)])
    assert st.estimate.observed.short() == "(2,1,1,0,-)"
