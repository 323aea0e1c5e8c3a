"""Where the person's hand pushes the gripper during a demonstration.

A waypoint is written relative to a landmark, the way a person thinks of it ("10 cm above the
cube", "beside the bottom cube of the pile"): an offset in the landmark's top-centre frame
(origin at the centre of its top face, x and y turned with its yaw) and a gripper orientation,
named (GRASPS) or given as a quaternion in that frame. `base` as the landmark means the offset
is a point in `base`.

Between waypoints the hand moves along a straight line, in small steps, turning evenly
(straight_path): a relaxed arm goes where it is pushed, so pushing it along the line is what
keeps a claw from sweeping through the object it is about to grasp.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
from tf import transformations as tft

Position = Tuple[float, float, float]
Quaternion = Tuple[float, float, float, float]
Pose = Tuple[Position, Quaternion]


def _axes(x, y, z) -> Quaternion:
    """The rotation whose columns are the tool's x, y, z axes (a proper rotation)."""
    m = np.eye(4)
    m[:3, :3] = np.array([x, y, z], float).T
    if abs(np.linalg.det(m[:3, :3]) - 1.0) > 1e-9:
        raise ValueError("not a right-handed set of axes")
    q = tft.quaternion_from_matrix(m)
    return tuple(float(v) for v in (q if q[3] >= 0 else -q))


def side_grasp(tilt_deg: float = 40.0) -> Quaternion:
    """Pointing along -y (the left arm reaching across from its side), tilted down by tilt_deg,
    the jaw closing along x. Tilted, because the claw's hand (a 4 cm cylinder behind the
    fingers) would hit the table if the fingers were level with the bottom of a cube; from the
    left, because the left arm reaches there with its joints far from their limits."""
    a = math.radians(tilt_deg)
    z = np.array([0.0, -math.cos(a), -math.sin(a)])
    y = np.array([1.0, 0.0, 0.0])
    return _axes(np.cross(y, z), y, z)


# Gripper orientations in the landmark's frame. The tool frame's z points out of the gripper,
# its y is the axis the claw's jaw closes along (config/workcell.yaml, docs/SIMULATOR.md).
GRASPS = {
    # pointing down, the jaw closing along y: the cell's start orientation
    "top": _axes((-1, 0, 0), (0, 1, 0), (0, 0, -1)),
    # pointing down, the jaw closing along x (a roof is then held across its 4 cm)
    "top-turned": _axes((0, 1, 0), (1, 0, 0), (0, 0, -1)),
    # from the side: grips the bottom cube of a pile and carries the pile
    "side": side_grasp(40.0),
}


def yaw_of(orientation: Sequence[float]) -> float:
    m = tft.quaternion_matrix(orientation)
    return math.atan2(m[1, 0], m[0, 0])


def landmark_frame(position: Sequence[float], orientation: Sequence[float],
                   size: Sequence[float]) -> np.ndarray:
    """base <- the top-centre frame of an upright box (yaw only)."""
    m = tft.rotation_matrix(yaw_of(orientation), (0, 0, 1))
    m[:3, 3] = (position[0], position[1], position[2] + size[2] / 2.0)
    return m


def waypoint_pose(frame: Optional[np.ndarray], offset: Sequence[float],
                  orientation: Sequence[float]) -> Pose:
    """The gripper pose in base for an offset and orientation in a landmark frame (None: base)."""
    rel = tft.quaternion_matrix(orientation)
    rel[:3, 3] = offset
    m = rel if frame is None else frame @ rel
    q = tft.quaternion_from_matrix(m)
    if q[3] < 0:
        q = -q
    return tuple(float(v) for v in m[:3, 3]), tuple(float(v) for v in q)


def angle_between(qa: Sequence[float], qb: Sequence[float]) -> float:
    d = abs(float(np.dot(np.asarray(qa, float) / np.linalg.norm(qa),
                         np.asarray(qb, float) / np.linalg.norm(qb))))
    return 2.0 * math.acos(min(1.0, d))


def straight_path(start: Pose, goal: Pose, step: float = 0.01,
                  angle_step: float = math.radians(6.0)) -> List[Pose]:
    """Poses from start (excluded) to goal (included) along a line, at most `step` metres and
    `angle_step` radians apart, the orientation turning evenly (slerp)."""
    p0, q0 = np.asarray(start[0], float), start[1]
    p1, q1 = np.asarray(goal[0], float), goal[1]
    n = max(1, int(math.ceil(float(np.linalg.norm(p1 - p0)) / step)),
            int(math.ceil(angle_between(q0, q1) / angle_step)))
    out = []
    for k in range(1, n + 1):
        u = k / n
        q = tft.quaternion_slerp(q0, q1, u)
        out.append((tuple(float(v) for v in p0 + u * (p1 - p0)), tuple(float(v) for v in q)))
    return out
