"""The shelf session as ROS messages and rviz markers (needs the built messages, no master)."""
import pytest

from iropro.domain import Landmark
from iropro.shelf import load_config
from iropro.shelf.rosviz import ShelfMarkers, grid_poses, proposals_msg
from iropro.shelf.session import ShelfSession
from visualization_msgs.msg import Marker

C, H = 0.066, 0.05


@pytest.fixture
def s():
    return ShelfSession(load_config())


def cube(s, name, row=0, col=0, gap=0.0, level=1):
    b = s.config.board
    return Landmark(name, "object", "cube",
                    (b.center[0] - b.size[0] / 2 + C / 2 + row * (C + gap),
                     b.center[1] - b.size[1] / 2 + C / 2 + col * (C + gap),
                     b.top + (level - 0.5) * H), size=(C, C, H))


def test_proposals_message(s):
    s.observe([cube(s, "obj1"), cube(s, "obj2", col=1, gap=0.03)])
    s.specify("stacks", 2)
    m = proposals_msg(s)
    assert m.status == m.OK and list(m.placed) == ["obj1", "obj2"]
    assert (m.observed.rows, m.observed.columns, m.observed.column_gap) == (1, 2, 1)
    assert m.observed.row_gap == m.observed.UNSET
    assert (m.specified.stacks, m.specified.rows) == (2, -1)
    assert [p.rank for p in m.proposals] == [1, 2, 3, 4]
    assert all(p.stacks == 2 and p.column_gap == 1 for p in m.proposals)
    assert m.proposals[0].probability >= m.proposals[1].probability > 0
    assert m.proposals[0].text.startswith("1 row x 2 columns x 2 stacks")
    assert not m.has_selection and not m.confirmed


def test_markers_show_board_placed_objects_and_four_labelled_proposals(s):
    s.observe([cube(s, "obj1"), cube(s, "obj2", row=1)])
    arr = ShelfMarkers(s).build()
    assert arr.markers[0].action == Marker.DELETEALL
    ns = [m.ns for m in arr.markers]
    assert ns.count("shelf_board") == 1 and ns.count("shelf_placed") == 2
    texts = [m.text for m in arr.markers if m.type == Marker.TEXT_VIEW_FACING]
    assert any(t.startswith("#1  ") and "%" in t for t in texts)
    assert sum(1 for t in texts if t.startswith("#")) == 4
    lists = {m.ns: m for m in arr.markers if m.type == Marker.CUBE_LIST}
    # rank 1 in place shows only what is still to be placed: (2,1,1,0) fills 5 rows, 2 placed
    assert len(lists["shelf_proposal_1"].points) == 3
    assert all(0 < m.color.a < 1 for m in lists.values())
    # previews sit beside the board, one board width (plus spacing) apart
    assert lists["shelf_proposal_2"].pose.position.y == pytest.approx(
        s.board.center[1] + s.board.size[1] + 0.08)
    ids = [(m.ns, m.id) for m in arr.markers[1:]]
    assert len(ids) == len(set(ids))


def test_bad_placement_markers_are_red_with_the_message(s):
    s.observe([cube(s, "obj1"), cube(s, "obj2", level=2, row=1)])
    arr = ShelfMarkers(s).build()
    placed = [m for m in arr.markers if m.ns == "shelf_placed"]
    red = [m for m in placed if m.color.r > 0.9 and m.color.g < 0.2]
    assert len(red) == 1
    status = [m for m in arr.markers if m.ns == "shelf_status"][0]
    assert "obj2 floats between levels" in status.text
    assert not any(m.ns.startswith("shelf_proposal") for m in arr.markers)


def test_grid_poses_are_in_base(s):
    s.observe([cube(s, "obj1")])
    s.specify("n", 1)
    s.specify("m", 2)
    s.specify("dm", 0)
    plan = s.confirm()
    poses = grid_poses(s, plan)
    assert [p.header.frame_id for p in poses] == ["base", "base"]
    ys = sorted(p.pose.position.y for p in poses)
    y0 = s.config.board.center[1] - s.config.board.size[1] / 2 + C / 2
    assert ys == pytest.approx([y0, y0 + C])
    assert all(p.pose.orientation.w == pytest.approx(1.0) for p in poses)
