"""Does a motion sweep the hand through an object? And a way round it, from above.

Execution moves each arm in joint space (a minimum-jerk trajectory between two joint vectors),
so between two keyframes the hand follows a curve nobody demonstrated. Next to a tall pile that
curve can pass through it: in tower-of-four the claw, on its way to the cube on posM, swept its
open fingers into the three-cube tower on posB as soon as the model had the cube's height right
(5 mm lower than before). The hand is modelled here as a few points in the tool frame (the open
claw's fingers and their tips, the suction cup's rim, the gripper body above them) plus the
corners of what it carries; the sweep is sampled and each sample's points are tested against
the model's boxes. Contact the motion is for (the box the hand is in at either end: the object
it grasps or lets go of, the pile it sets it on) is not an obstacle.

Plain Python (numpy), without ROS: the executor injects the arm's forward kinematics.
"""
from __future__ import annotations

from typing import Callable, Dict, Iterable, List, Sequence, Tuple

import numpy as np

from ..domain import Landmark
from . import geometry

# The hands as points in their tool frame (z points out of the hand, towards what it grasps;
# the tool point is between the fingertips). From urdf/baxter.urdf: the claw's fingers, open
# (each 2.08 cm out), reach 5.3 cm either side along y, 0.8 cm along x, from 0.5 cm beyond the
# tool point to 11 cm behind it, under the gripper body (a 2.9 cm cylinder); the suction cup is a
# 2.4 cm disc at the tool point on a 2 cm stem 8 cm long.


def _hand(half_y: float, half_x: float, tip: float, length: float, body_radius: float,
          body_length: float) -> np.ndarray:
    pts = []
    for z in np.linspace(tip, -length, 4):
        for y in (-half_y, 0.0, half_y):
            for x in (-half_x, half_x):
                pts.append((x, y, z))
    for z in (-length, -body_length):
        for a in np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False):
            pts.append((body_radius * np.cos(a), body_radius * np.sin(a), z))
    return np.asarray(pts, float)


CLAW = _hand(0.053, 0.008, 0.005, 0.11, 0.029, 0.16)
CUP = _hand(0.024, 0.024, 0.0, 0.02, 0.02, 0.08)
BAXTER_HANDS: Dict[str, np.ndarray] = {"left": CLAW, "right": CUP}


def box_corners_in(offset: np.ndarray, lm: Landmark) -> np.ndarray:
    """The 8 corners of lm's box in a frame where lm's pose is `offset` (4 x 4)."""
    h = np.asarray(lm.size, float) / 2.0
    corners = np.array([(sx * h[0], sy * h[1], sz * h[2], 1.0)
                        for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return (offset @ corners.T).T[:, :3]


def points_in_boxes(points: np.ndarray, boxes: Sequence[Landmark],
                    margin: float) -> List[bool]:
    """Per box: does any point lie in it (grown by margin on every side)? Boxes are upright,
    turned about z by their yaw."""
    out = []
    for lm in boxes:
        yaw = geometry.yaw_of(lm.orientation)
        c, s = np.cos(yaw), np.sin(yaw)
        d = points - np.asarray(lm.position, float)
        local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=1)
        half = np.asarray(lm.size, float) / 2.0 + margin
        out.append(bool(np.any(np.all(np.abs(local) <= half, axis=1))))
    return out


class SweepCheck:
    """Which objects a joint-space motion sweeps the hand through.

    hands: arm -> the hand's points in its tool frame. margin: how much closer than touching
    counts as a hit (m). samples: poses tested along the motion, ends included.
    """

    def __init__(self, hands: Dict[str, np.ndarray] = None, margin: float = 0.005,
                 samples: int = 24):
        self.hands = dict(BAXTER_HANDS if hands is None else hands)
        self.margin = margin
        self.samples = samples

    def hand_points(self, arm: str, carried: Iterable[np.ndarray] = ()) -> np.ndarray:
        """The hand's points and those of what it carries (points in the tool frame)."""
        parts = [self.hands.get(arm, CLAW)] + [np.asarray(c, float) for c in carried]
        return np.vstack(parts)

    def hits(self, fk: Callable[[List[float]], Tuple], q0: Sequence[float],
             q1: Sequence[float], points: np.ndarray,
             boxes: Sequence[Landmark]) -> List[Landmark]:
        """The boxes the hand passes through between q0 and q1 but is not in at either end."""
        if not boxes:
            return []
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        homog = np.hstack([points, np.ones((len(points), 1))])

        def world(q):
            pos, quat = fk(list(q))
            return (geometry.matrix(pos, quat) @ homog.T).T[:, :3]
        at_ends = np.array(points_in_boxes(world(q0), boxes, self.margin)) | \
            np.array(points_in_boxes(world(q1), boxes, self.margin))
        candidates = [b for b, end in zip(boxes, at_ends) if not end]
        hit = [False] * len(candidates)
        for t in np.linspace(0.0, 1.0, self.samples)[1:-1]:
            if not candidates:
                break
            inside = points_in_boxes(world(q0 + t * (q1 - q0)), candidates, self.margin)
            hit = [a or b for a, b in zip(hit, inside)]
        return [b for b, h in zip(candidates, hit) if h]

    @staticmethod
    def height_above(points: np.ndarray, orientation: Sequence[float]) -> float:
        """How far below the tool point the hand (and what it carries) reaches, turned so."""
        r = geometry.matrix((0.0, 0.0, 0.0), orientation)[:3, :3]
        return float(max(0.0, -np.min((r @ points.T)[2])))
