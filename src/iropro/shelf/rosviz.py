"""The shelf session as ROS messages: ShelfProposals, grid poses in base, and the rviz markers that
draw the top four over the board (needs the built messages; no master)."""
from __future__ import annotations

from typing import List

from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from std_msgs.msg import ColorRGBA
from tf.transformations import quaternion_from_euler
from visualization_msgs.msg import Marker, MarkerArray

from iropro import msg as M

from .arrangement import Arrangement, ObservedArrangement
from .grid import GridPlan
from .posterior import Specification
from .session import STATUS_BAD_PLACEMENT, STATUS_CONFLICT, ShelfSession

UNSET = M.ShelfArrangement.UNSET
# rank 1 purple like the thesis's figure 6.4, then orange, teal, grey-blue
RANK_COLOURS = [(0.58, 0.30, 0.85), (0.95, 0.55, 0.10), (0.10, 0.65, 0.60), (0.45, 0.55, 0.75)]
PLACED_COLOUR = (0.20, 0.80, 0.30)
BAD_COLOUR = (0.95, 0.15, 0.10)


def _v(x):
    return UNSET if x is None else int(x)


def arrangement_msg(a: Arrangement, probability: float = 0.0, rank: int = 0,
                    bounds=None) -> M.ShelfArrangement:
    m = M.ShelfArrangement()
    m.rows, m.columns, m.stacks = a.rows, a.columns, a.stacks
    m.row_gap, m.column_gap = _v(a.row_gap), _v(a.column_gap)
    m.probability, m.rank = float(probability), int(rank)
    m.text = a.describe(bounds) if bounds is not None else a.describe()
    return m


def observed_msg(o: ObservedArrangement) -> M.ShelfArrangement:
    m = M.ShelfArrangement()
    m.rows, m.columns, m.stacks = (min(int(v), 127) for v in (o.rows, o.columns, o.stacks))
    m.row_gap, m.column_gap = _v(o.row_gap), _v(o.column_gap)
    m.text = "nothing placed" if o.columns == 0 else \
        f"{o.rows} row(s), {o.columns} column(s), {o.stacks} level(s) placed"
    return m


def specification_msg(s: Specification) -> M.ShelfArrangement:
    m = M.ShelfArrangement(rows=UNSET, columns=UNSET, stacks=UNSET, row_gap=UNSET,
                           column_gap=UNSET)
    for p, v in s.items():
        setattr(m, p, int(v))
    m.text = ", ".join(f"{p}={v}" for p, v in s.items()) or "nothing specified"
    return m


def proposals_msg(session: ShelfSession, stamp=None) -> M.ShelfProposals:
    st = session.state
    out = M.ShelfProposals()
    out.header.frame_id = session.board.frame
    if stamp is not None:
        out.header.stamp = stamp
    out.status, out.message = st.status, st.message
    out.placed = list(st.placed)
    out.bad_objects = list(st.bad_objects)
    out.observed = observed_msg(st.estimate.observed) if st.estimate is not None else \
        observed_msg(ObservedArrangement())
    out.specified = specification_msg(session.specification)
    out.proposals = [arrangement_msg(r.arrangement, r.probability, r.rank, session.config.bounds)
                     for r in st.proposals]
    if session.selected is not None:
        out.has_selection = True
        rank = st.belief.rank_of(session.selected) if st.belief is not None else None
        prob = st.belief.probability_of(session.selected) if st.belief is not None else 0.0
        out.selected = arrangement_msg(session.selected, prob, rank or 0, session.config.bounds)
    out.confirmed = session.confirmed is not None
    return out


def _quat(yaw: float) -> Quaternion:
    q = quaternion_from_euler(0.0, 0.0, yaw)
    return Quaternion(q[0], q[1], q[2], q[3])


def grid_poses(session: ShelfSession, plan: GridPlan, stamp=None) -> List[PoseStamped]:
    out = []
    board = session.board
    for cell in plan.cells:
        ps = PoseStamped()
        ps.header.frame_id = board.frame
        if stamp is not None:
            ps.header.stamp = stamp
        x, y, z = board.to_base(cell.position)
        ps.pose.position = Point(x, y, z)
        ps.pose.orientation = _quat(board.yaw + cell.yaw)
        out.append(ps)
    return out


class ShelfMarkers:
    """Builds the MarkerArray: the board, the placed objects, the four proposals (rank 1 drawn in
    place as the boxes still to be placed, ranks 2-4 as full previews beside the board, each
    labelled with rank, probability and words), and a status line."""

    def __init__(self, session: ShelfSession, alpha: float = 0.35, spacing: float = 0.08):
        self.session = session
        self.alpha = alpha
        self.spacing = spacing

    def build(self, stamp=None) -> MarkerArray:
        s = self.session
        board = s.board
        arr = MarkerArray()
        clear = Marker()
        clear.action = Marker.DELETEALL
        clear.header.frame_id = board.frame
        arr.markers.append(clear)
        ident = [0]

        def marker(ns, kind, colour, alpha):
            m = Marker()
            m.header.frame_id = board.frame
            if stamp is not None:
                m.header.stamp = stamp
            m.ns, m.id, m.type, m.action = ns, ident[0], kind, Marker.ADD
            ident[0] += 1
            m.color = ColorRGBA(colour[0], colour[1], colour[2], alpha)
            m.pose.orientation = Quaternion(0, 0, 0, 1)
            return m

        def board_pose(dy=0.0) -> Pose:
            p = Pose()
            x, y, z = board.to_base((0.0, dy, 0.0))
            p.position = Point(x, y, z)
            p.orientation = _quat(board.yaw)
            return p

        def text(ns, where, words, colour, size=0.022):
            m = marker(ns, Marker.TEXT_VIEW_FACING, colour, 1.0)
            x, y, z = board.to_base(where)
            m.pose.position = Point(x, y, z)
            m.scale.z = size
            m.text = words
            return m

        # the board
        m = marker("shelf_board", Marker.CUBE, (0.76, 0.62, 0.42), 0.55)
        m.pose = board_pose()
        m.pose.position.z -= board.thickness / 2.0
        m.scale.x, m.scale.y, m.scale.z = board.size[0], board.size[1], max(board.thickness, 0.002)
        arr.markers.append(m)

        st = s.state
        # what is on it
        if st.placements:
            for p in st.placements:
                bad = p.name in st.bad_objects
                m = marker("shelf_placed", Marker.CUBE, BAD_COLOUR if bad else PLACED_COLOUR,
                           0.8 if bad else 0.5)
                m.pose = board_pose()
                x, y, z = board.to_base(p.position)
                m.pose.position = Point(x, y, z)
                m.scale.x, m.scale.y, m.scale.z = (v * 1.02 for v in p.size)
                arr.markers.append(m)

        # the proposals
        width = board.size[1] + self.spacing
        confirmed = s.confirmed
        for i, r in enumerate(st.proposals):
            colour = RANK_COLOURS[i % len(RANK_COLOURS)]
            dy = i * width
            plan = confirmed if (confirmed is not None and i == 0) else s.preview(r.arrangement)
            cells = plan.to_place if i == 0 else plan.cells
            m = marker(f"shelf_proposal_{r.rank}", Marker.CUBE_LIST, colour,
                       0.6 if confirmed is not None and i == 0 else self.alpha)
            m.pose = board_pose(dy)
            m.scale.x, m.scale.y, m.scale.z = (v * 0.96 for v in plan.object_size)
            m.points = [Point(c.position[0], c.position[1], c.position[2]) for c in cells]
            if m.points:
                arr.markers.append(m)
            if i > 0:      # an outline of the board under each preview
                o = marker(f"shelf_proposal_{r.rank}", Marker.LINE_STRIP, colour, 0.9)
                o.pose = board_pose(dy)
                o.scale.x = 0.004
                hx, hy = board.half
                o.points = [Point(x, y, 0.0) for x, y in
                            ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy))]
                arr.markers.append(o)
            tag = ""
            if s.selected is not None and s.selected == r.arrangement:
                tag = "selected  "
            if confirmed is not None and i == 0:
                tag = "confirmed  "
            fit = "" if plan.fits else "  (does not fit the board)"
            top = max((c.position[2] for c in plan.cells), default=0.0) + 0.06
            arr.markers.append(text(f"shelf_proposal_{r.rank}", (0.0, dy, top),
                                    f"{tag}#{r.rank}  {r.probability:.0%}\n"
                                    f"{r.arrangement.describe(s.config.bounds)}{fit}", colour))

        bad = st.status in (STATUS_BAD_PLACEMENT, STATUS_CONFLICT)
        arr.markers.append(text("shelf_status", (-board.half[0] - 0.04, 0.0, 0.02),
                                st.message, BAD_COLOUR if bad else (0.95, 0.95, 0.95),
                                size=0.018))
        return arr
