"""Scenes and stand-ins shared by the core's unit tests.

perceived(): a box as tabletop segmentation reports it (kind object, type unknown, centre and
extents in base), standing on the table or on a pad. The stand-in arm/kinematics are a real (if
simple) robot model: a Cartesian gantry whose joints ARE the tool position plus a wrist yaw, so
IK has one exact answer, limits are real limits, and FK of what execution sends can be checked
against where the keyframe should have put the tool.
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
if os.path.join(ROOT, "src") not in sys.path:
    try:
        import iropro  # noqa: F401
    except ImportError:
        sys.path.insert(0, os.path.join(ROOT, "src"))

from iropro import workcell  # noqa: E402
from iropro.core import geometry  # noqa: E402
from iropro.core.execution import ArmDriver, Cancelled, GripperDriver, MotionError  # noqa: E402
from iropro.domain import KIND_OBJECT, UNKNOWN_TYPE, Landmark  # noqa: E402

CELL = workcell.load()
PAD_TOP = CELL.table.height + CELL.pad_size[2]
DOWN = (1.0, 0.0, 0.0, 0.0)     # tool z pointing down (180 deg about x)


def perceived(x, y, size, yaw=0.0, floor=PAD_TOP, name="", color=(0.5, 0.5, 0.5, 1.0)):
    return Landmark(name, KIND_OBJECT, UNKNOWN_TYPE, (x, y, floor + size[2] / 2.0),
                    geometry.yaw_quaternion(yaw), size, color, point_count=500)


def at(pos_name, type_name, yaw=0.0, dx=0.0, dy=0.0, floor=PAD_TOP, swap_xy=False):
    x, y = CELL.positions[pos_name]
    s = CELL.object_types[type_name].size
    if swap_xy:
        s = (s[1], s[0], s[2])
    return perceived(x + dx, y + dy, s, yaw, floor)


class GantryKinematics:
    """joints = (x, y, z, yaw, 0, 0, 0) of the tool, tool pointing down; limits are a box."""

    def __init__(self, lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1),
                 upper=(1.0, 0.9, 0.6, 3.0, 1, 1, 1)):
        self.joint_names = [f"j{i}" for i in range(7)]
        self.lower, self.upper = list(lower), list(upper)
        self.max_velocity = [0.5, 0.5, 0.5, 2.0, 1.0, 1.0, 1.0]
        self.calls = []

    def fk(self, q):
        yaw_q = geometry.yaw_quaternion(q[3])
        # tool orientation = yaw about base z, then pointing down
        from tf import transformations as t
        quat = t.quaternion_multiply(yaw_q, DOWN)
        return (q[0], q[1], q[2]), tuple(quat)

    def ik(self, pos, quat, seed=None):
        self.calls.append((tuple(pos), tuple(quat), tuple(seed or ())))
        from tf import transformations as t
        r = t.quaternion_matrix(quat)
        if r[2, 2] > -0.99:
            raise ValueError("the gantry's tool can only point down")
        yaw = math.atan2(r[1, 0], r[0, 0])
        q = [pos[0], pos[1], pos[2], yaw, 0.0, 0.0, 0.0]
        for i, (lo, hi) in enumerate(zip(self.lower, self.upper)):
            if not lo <= q[i] <= hi:
                raise ValueError(f"joint {i} would be {q[i]:.3f}, outside [{lo}, {hi}]")
        return q


class RecordingArms(ArmDriver):
    """Executes trajectories instantly (the last point becomes the joints) and records them."""

    def __init__(self, start=None, fail_at=None, stop_after=None):
        self.q = {"left": list(start or [0.6, 0.7, 0.1, 0, 0, 0, 0]),
                  "right": list(start or [0.66, -0.7, 0.18, 0, 0, 0, 0])}
        self.trajectories = []
        self.fail_at = fail_at
        self.stop_after = stop_after

    def joints(self, arm):
        return list(self.q[arm])

    def follow(self, arm, joint_names, points, should_stop):
        if self.fail_at is not None and len(self.trajectories) == self.fail_at:
            raise MotionError("path tolerance violated on j2")
        if should_stop():
            raise Cancelled()
        self.trajectories.append((arm, list(joint_names), points))
        self.q[arm] = list(points[-1].positions)
        if self.stop_after is not None and len(self.trajectories) >= self.stop_after:
            self.stop_after = None
            self.stop_flag[0] = True


class RecordingGripper(GripperDriver):
    def __init__(self):
        self.commands = []

    def command(self, arm, command, position):
        self.commands.append((arm, command, position))


def tool_above(lm, height, yaw=0.0):
    """A tool pose `height` above a landmark's top centre, pointing down."""
    from tf import transformations as t
    frame = geometry.landmark_frame(lm)
    top = frame[:3, 3]
    quat = t.quaternion_multiply(geometry.yaw_quaternion(geometry.yaw_of(
        geometry.pose_of(frame)[1]) + yaw), DOWN)
    return (float(top[0]), float(top[1]), float(top[2] + height)), tuple(float(v) for v in quat)
