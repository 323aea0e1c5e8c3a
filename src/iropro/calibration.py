"""Camera calibration on the real robot: where camera_link is in `base`, from point pairs.

Each pair is one point seen twice: in `base` (where the robot's gripper tip is, from TF) and in
the camera's `camera_link` frame (where that tip is in the point cloud, clicked in rviz). The
rigid transform that maps the camera points onto the base points is the least-squares fit of
Arun, Huang and Blostein (SVD of the cross-covariance, with the reflection fix). With three or
more well-spread pairs it is determined; the residual of each pair says how good it is.

The result is written as the calibration file iropro.launch sim:=false includes: a launch file
holding one tf2_ros static_transform_publisher (config/camera_calibration.launch).
scripts/calibrate_camera is the tool (docs/REAL_ROBOT.md, "Calibrating the camera").
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np

from . import yamlio


class CalibrationError(ValueError):
    """The pairs do not determine a transform; the message says why."""


@dataclass
class Calibration:
    translation: Tuple[float, float, float]        # camera_link origin in base, m
    rotation: Tuple[float, float, float, float]    # camera_link in base, quaternion xyzw
    residuals: List[float]                         # per pair, m
    parent: str = "base"
    child: str = "camera_link"

    @property
    def rms(self) -> float:
        return math.sqrt(sum(r * r for r in self.residuals) / len(self.residuals))


def quaternion_from_matrix(R: np.ndarray) -> Tuple[float, float, float, float]:
    """xyzw of a rotation matrix (Shepperd's method: the largest diagonal term first)."""
    t = np.trace(R)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, \
            (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        w, x, y, z = (R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, \
            (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        w, x, y, z = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, \
            (R[1, 2] + R[2, 1]) / s
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        w, x, y, z = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, \
            (R[1, 2] + R[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    q /= np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    return tuple(float(v) for v in q)


def fit(base_points: Sequence[Sequence[float]], camera_points: Sequence[Sequence[float]],
        min_spread: float = 0.05) -> Calibration:
    """The transform T (camera_link in base) with base ~= T * camera, from >= 3 pairs that
    span a plane at least min_spread (m) across in both directions."""
    b = np.asarray(base_points, float)
    c = np.asarray(camera_points, float)
    if b.ndim != 2 or b.shape[1] != 3 or c.shape != b.shape:
        raise CalibrationError(f"need pairs of 3-D points, got {b.shape} and {c.shape}")
    if len(b) < 3:
        raise CalibrationError(f"need at least 3 point pairs, got {len(b)}")
    if not (np.all(np.isfinite(b)) and np.all(np.isfinite(c))):
        raise CalibrationError("a point is not finite")
    cb, cc = b.mean(axis=0), c.mean(axis=0)
    sv = np.linalg.svd(c - cc, compute_uv=False)
    spread = sv[1] / math.sqrt(len(c))
    if spread < min_spread / 4.0:
        raise CalibrationError(f"the points lie (almost) on a line ({spread * 100:.1f} cm "
                               f"across it): move the gripper to places spread over the table")
    H = (c - cc).T @ (b - cb)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    t = cb - R @ cc
    residuals = np.linalg.norm((c @ R.T + t) - b, axis=1)
    return Calibration(tuple(float(v) for v in t), quaternion_from_matrix(R),
                       [float(r) for r in residuals])


LAUNCH = """<launch>
  <!-- The Kinect's calibration: where {child} is in {parent}, written by calibrate_camera
       from {n} point pairs (RMS residual {rms_mm:.1f} mm, worst {worst_mm:.1f} mm).
       iropro.launch sim:=false includes this file; args: x y z qx qy qz qw parent child. -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="camera_calibration"
        args="{args}"/>
</launch>
"""


def launch_text(cal: Calibration) -> str:
    args = " ".join(f"{v:.5f}" for v in cal.translation + cal.rotation)
    return LAUNCH.format(child=cal.child, parent=cal.parent, n=len(cal.residuals),
                         rms_mm=cal.rms * 1000, worst_mm=max(cal.residuals) * 1000,
                         args=f"{args} {cal.parent} {cal.child}")


ARGS_RE = re.compile(r'args="([^"]*)"')


def read_launch(text: str, source: str = "<calibration>"):
    """(xyz, quat xyzw, parent, child) from a calibration launch file's static transform."""
    def bad(message):
        return yamlio.InputError(source, None, "args", message)
    m = ARGS_RE.search(text)
    if not m:
        raise bad('no static_transform_publisher args="..." found')
    parts = m.group(1).split()
    if len(parts) != 9:
        raise bad(f"must be x y z qx qy qz qw parent child, got {len(parts)} values")
    try:
        nums = [float(v) for v in parts[:7]]
    except ValueError:
        raise bad(f"{parts[:7]} are not all numbers") from None
    q = np.array(nums[3:])
    if not np.all(np.isfinite(nums)) or abs(np.linalg.norm(q) - 1.0) > 1e-3:
        raise bad(f"the quaternion {nums[3:]} is not a unit quaternion")
    return tuple(nums[:3]), tuple(nums[3:]), parts[7], parts[8]


def load_pairs(path: str):
    """A YAML file `pairs: [{base: [x, y, z], camera: [x, y, z]}, ...]` (camera in
    camera_link), as (base points, camera points)."""
    doc = yamlio.load_file(path)
    pairs = doc.data.get("pairs") if isinstance(doc.data, dict) else None
    if not isinstance(pairs, list) or not pairs:
        raise doc.error("pairs", "must be a list of {base: [x, y, z], camera: [x, y, z]}")
    base, cam = [], []
    for i, p in enumerate(pairs):
        field = f"pairs[{i}]"
        try:
            b = [float(v) for v in p["base"]]
            c = [float(v) for v in p["camera"]]
        except (KeyError, TypeError, ValueError):
            raise doc.error(field, f"needs base: [x, y, z] and camera: [x, y, z], "
                                   f"got {p!r}") from None
        if len(b) != 3 or len(c) != 3:
            raise doc.error(field, "points have three coordinates")
        base.append(b)
        cam.append(c)
    return base, cam
