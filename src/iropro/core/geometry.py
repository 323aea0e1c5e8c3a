"""Landmark frames and relative poses: the low-level half of action generalisation.

A demonstrated gripper pose is stored relative to a landmark, and re-targeted at execution time
onto whatever landmark the plan binds (thesis 7.2.4). The landmark frame used is the TOP-CENTRE
frame: origin at the centre of the box's top face, z up, rotated by the box's yaw only. With that
choice "10 cm above posC's pad" and "10 cm above obj2's top" are the same relative pose, so a
place demonstrated on a table position also places an object on top of another object once the
parameter type is generalised from position to element.

A perceived box's yaw is ambiguous: a 4 x 11 cm box reported with yaw t and size (0.04, 0.11) is
the same box as yaw t + 90 deg with size (0.11, 0.04), and any box is the same after 180 deg.
canonical_yaw() removes the ambiguity (x along the shorter side, yaw in (-90, 90] deg; for a
square footprint yaw in (-45, 45] deg), so a grasp recorded on one detection re-targets onto
another detection of the same object without the gripper spinning round.
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

import numpy as np
from tf import transformations as tft

Position = Tuple[float, float, float]
Quaternion = Tuple[float, float, float, float]   # x, y, z, w (ROS order)
Pose = Tuple[Position, Quaternion]

SQUARE_TOLERANCE = 0.005   # footprint sides closer than this count as a square (metres)


def matrix(position: Sequence[float], orientation: Sequence[float]) -> np.ndarray:
    m = tft.quaternion_matrix(_unit(orientation))
    m[:3, 3] = position
    return m


def pose_of(m: np.ndarray) -> Pose:
    q = tft.quaternion_from_matrix(m)
    if q[3] < 0:          # one canonical sign, so stored poses compare equal
        q = -q
    return tuple(float(v) for v in m[:3, 3]), tuple(float(v) for v in q)


def _unit(q: Sequence[float]) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q)
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"orientation {tuple(q)} is not a rotation "
                         "(zero or non-finite quaternion)")
    return q / n


def yaw_of(orientation: Sequence[float]) -> float:
    """Rotation about z of an orientation (the heading of its x axis projected on the table)."""
    r = tft.quaternion_matrix(_unit(orientation))
    return math.atan2(r[1, 0], r[0, 0])


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def canonical_yaw(yaw: float, size_x: float, size_y: float) -> float:
    """The one yaw that names this footprint's frame (see the module docstring)."""
    if abs(size_x - size_y) < SQUARE_TOLERANCE:
        period = math.pi / 2
    else:
        period = math.pi
        if size_x > size_y:          # put x along the shorter side
            yaw += math.pi / 2
    # fold into (-period/2, period/2]
    k = math.floor((yaw + period / 2) / period)
    out = yaw - k * period
    if out <= -period / 2 + 1e-12:
        out += period
    return out


def canonical_footprint(size_x: float, size_y: float) -> Tuple[float, float]:
    """Footprint sides in the canonical frame: (shorter, longer)."""
    return (min(size_x, size_y), max(size_x, size_y))


def top_centre(position: Sequence[float], orientation: Sequence[float],
               size: Sequence[float]) -> np.ndarray:
    """4x4 transform base <- top-centre frame of an upright box."""
    yaw = canonical_yaw(yaw_of(orientation), size[0], size[1])
    m = tft.rotation_matrix(yaw, (0, 0, 1))
    m[:3, 3] = (position[0], position[1], position[2] + size[2] / 2.0)
    return m


def landmark_frame(lm) -> np.ndarray:
    """Top-centre frame of a Landmark (iropro.domain.Landmark)."""
    return top_centre(lm.position, lm.orientation, lm.size)


def relative(frame: np.ndarray, pose: Pose) -> Pose:
    """The pose expressed in `frame` (frame^-1 * pose)."""
    return pose_of(tft.inverse_matrix(frame) @ matrix(*pose))


def absolute(frame: np.ndarray, rel: Pose) -> Pose:
    """A relative pose placed back in base through `frame` (frame * rel)."""
    return pose_of(frame @ matrix(*rel))


def distance(a: Sequence[float], b: Sequence[float]) -> float:
    return float(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float)))


def xy_distance(a: Sequence[float], b: Sequence[float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def angle_between(qa: Sequence[float], qb: Sequence[float]) -> float:
    """Smallest rotation angle taking one orientation to the other (radians)."""
    d = abs(float(np.dot(_unit(qa), _unit(qb))))
    return 2.0 * math.acos(min(1.0, d))


def yaw_quaternion(yaw: float) -> Quaternion:
    return tuple(float(v) for v in tft.quaternion_from_euler(0.0, 0.0, yaw))
