"""The torso-mounted Kinect: an RGB-D pinhole camera rendered by pybullet, giving organized
XYZRGB points in the optical frame (z forward, x right, y down), like openni's
depth_registered cloud. Intrinsics come from the workcell file and scale with the resolution.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet

from ..kinematics import rotation_matrix

OPTICAL_RPY = (-math.pi / 2, 0.0, -math.pi / 2)     # camera_link -> camera_rgb_optical_frame
NEAR = 0.4            # m: the Kinect sees nothing closer (and the robot's own head is closer)
LIGHT = (0.0, 0.0, 1.0)   # straight down: no arm shadows across the table, even colours
FAR = 4.5             # m: nor farther; such pixels become NaN, as on the real sensor


@dataclass(frozen=True)
class Intrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def scaled(self, width, height) -> "Intrinsics":
        """The same lens at another resolution (pixel centres stay pixel centres)."""
        sx, sy = width / self.width, height / self.height
        if abs(sx - sy) > 1e-9:
            raise ValueError(f"camera resolution {width}x{height} changes the aspect ratio of "
                             f"{self.width}x{self.height}")
        return Intrinsics(int(width), int(height), self.fx * sx, self.fy * sy,
                          (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5)

    def matrix(self):
        return [self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0]


@dataclass
class Frame:
    """One capture: rgb (h, w, 3) uint8, xyz (h, w, 3) float32 in the optical frame, NaN where
    the sensor sees nothing; depth (h, w) float32 = xyz z."""
    time: float
    rgb: np.ndarray
    xyz: np.ndarray

    @property
    def depth(self):
        return self.xyz[:, :, 2]


def _matrix(position, quat):
    T = np.eye(4)
    T[:3, :3] = rotation_matrix(quat)
    T[:3, 3] = position
    return T


def mount_pose(camera_cfg):
    """(base -> camera_link, camera_link -> optical) as ((xyz), (quat xyzw)) pairs."""
    yaw, pitch, roll = camera_cfg["ypr"]
    link = (tuple(camera_cfg["xyz"]), tuple(pybullet.getQuaternionFromEuler((roll, pitch, yaw))))
    optical = ((0.0, 0.0, 0.0), tuple(pybullet.getQuaternionFromEuler(OPTICAL_RPY)))
    return link, optical


class Kinect:
    """Renders the world from the optical frame's pose in `base`."""

    def __init__(self, p, camera_cfg, width=None, height=None, hardware_gl=True):
        self.p = p
        full = Intrinsics(int(camera_cfg["width"]), int(camera_cfg["height"]), camera_cfg["fx"],
                          camera_cfg["fy"], camera_cfg["cx"], camera_cfg["cy"])
        self.intrinsics = full.scaled(width or full.width, height or full.height)
        link, optical = mount_pose(camera_cfg)
        self.T_base_optical = _matrix(*link) @ _matrix(*optical)
        self.renderer = (pybullet.ER_BULLET_HARDWARE_OPENGL if hardware_gl
                         else pybullet.ER_TINY_RENDERER)
        # OpenGL's eye looks down its -z with y up: flip the optical frame's y and z.
        T_gl = self.T_base_optical @ np.diag([1.0, -1.0, -1.0, 1.0])
        self._view = np.linalg.inv(T_gl).T.reshape(-1).tolist()          # column-major
        self._proj = self._projection().T.reshape(-1).tolist()
        k = self.intrinsics
        u = np.arange(k.width, dtype=np.float32)
        v = np.arange(k.height, dtype=np.float32)
        self._rx = ((u - k.cx) / k.fx)[None, :]
        self._ry = ((v - k.cy) / k.fy)[:, None]

    def _projection(self):
        k = self.intrinsics
        n, f = NEAR, FAR
        P = np.zeros((4, 4))
        P[0, 0] = 2.0 * k.fx / k.width
        P[0, 2] = 1.0 - 2.0 * (k.cx + 0.5) / k.width
        P[1, 1] = 2.0 * k.fy / k.height
        P[1, 2] = 2.0 * (k.cy + 0.5) / k.height - 1.0
        P[2, 2] = -(f + n) / (f - n)
        P[2, 3] = -2.0 * f * n / (f - n)
        P[3, 2] = -1.0
        return P

    def render(self):
        """(rgb (h, w, 3) uint8, z (h, w) float32 metres along the optical axis, NaN = none)."""
        k = self.intrinsics
        _, _, rgba, zbuf, _ = self.p.getCameraImage(
            k.width, k.height, self._view, self._proj, renderer=self.renderer,
            flags=pybullet.ER_NO_SEGMENTATION_MASK, shadow=0, lightDirection=LIGHT)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(k.height, k.width, 4)
        zbuf = np.asarray(zbuf, dtype=np.float32).reshape(k.height, k.width)
        z = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuf)).astype(np.float32)
        z[zbuf >= 1.0 - 1e-7] = np.nan
        z[z > FAR * 0.999] = np.nan
        return rgba[:, :, :3].copy(), z

    def capture(self, time=0.0) -> Frame:
        rgb, z = self.render()
        xyz = np.empty(z.shape + (3,), dtype=np.float32)
        xyz[:, :, 0] = self._rx * z
        xyz[:, :, 1] = self._ry * z
        xyz[:, :, 2] = z
        return Frame(time, rgb, xyz)

    def to_base(self, xyz):
        """Points (..., 3) from the optical frame to `base`."""
        R, t = self.T_base_optical[:3, :3], self.T_base_optical[:3, 3]
        return xyz @ R.T.astype(xyz.dtype) + t.astype(xyz.dtype)

    def project(self, point_base):
        """Pixel (u, v) of a point in `base` (for tests and overlays)."""
        inv = np.linalg.inv(self.T_base_optical)
        x, y, z = inv[:3, :3] @ np.asarray(point_base, float) + inv[:3, 3]
        k = self.intrinsics
        return k.fx * x / z + k.cx, k.fy * y / z + k.cy
