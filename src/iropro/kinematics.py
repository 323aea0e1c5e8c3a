"""Forward and inverse kinematics of one Baxter arm, from our URDF (urdf/baxter.urdf).

Shared by the simulator (kinesthetic teaching, start poses) and the teaching core (execution):
both must agree on where a joint vector puts the gripper, so both read the same model through
pybullet. Each ArmKinematics owns a private pybullet DIRECT client, so instances are
independent of each other and of any simulation running in the same process (one instance is
not thread-safe; use one per thread).

IK is damped least squares on the full pose, started from the seed and then from a fixed list
of other starts, every step clamped to the joint limits; an answer is only returned after a
forward-kinematics check, so callers can trust it without re-checking.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np
import pybullet

from . import package_path
from .bullet import PhysicsClient, quiet_stdout

DEFAULT_URDF = package_path("urdf", "baxter.urdf")
JOINT_SUFFIXES = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

# Extra starting configurations tried after the seed (s0 s1 e0 e1 w0 w1 w2 of the left arm; the
# right arm mirrors s0, e0, w0, w2). Chosen to cover the front workspace: neutral, gripper
# pointing down in front, reaching far, reaching low and close.
_STARTS_LEFT = (
    (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0),
    (-0.35, -0.7, -0.3, 1.6, 0.2, 0.75, 0.0),
    (-0.6, -0.3, 0.0, 1.2, 0.0, 0.7, 0.0),
    (0.3, -0.9, 0.0, 2.0, 0.0, 0.5, 0.0),
    (-0.9, 0.0, 0.6, 0.6, -0.6, 1.0, 0.4),
    (0.0, -1.0, -1.2, 1.9, 0.7, 1.0, -0.5),
    (-0.5, -0.2, 1.0, 1.5, -1.0, 1.2, 1.0),
)
_MIRROR = np.array([-1, 1, -1, 1, -1, 1, -1], dtype=float)


class IKError(RuntimeError):
    """No joint vector within the limits puts the tool frame at the target; the message says why."""


def quat_angle(q1, q2) -> float:
    """Angle (rad) of the rotation between two xyzw quaternions."""
    d = abs(float(np.dot(np.asarray(q1, float), np.asarray(q2, float))))
    return 2.0 * math.acos(min(1.0, d))


def rotation_matrix(q) -> np.ndarray:
    """3x3 rotation of an xyzw quaternion."""
    return np.array(pybullet.getMatrixFromQuaternion(q), dtype=float).reshape(3, 3)


class ArmKinematics:
    """FK and IK of the left or right arm's tool frame in `base`."""

    def __init__(self, arm: str, urdf_path: Optional[str] = None):
        if arm not in ("left", "right"):
            raise ValueError(f"arm must be 'left' or 'right', got {arm!r}")
        self.arm = arm
        self.urdf_path = urdf_path or DEFAULT_URDF
        self.joint_names = [f"{arm}_{s}" for s in JOINT_SUFFIXES]
        self.tool_frame = f"{arm}_gripper"
        try:
            with quiet_stdout():
                self._p = PhysicsClient(pybullet.DIRECT)
                self._body = self._p.loadURDF(self.urdf_path, useFixedBase=True,
                                              flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        except pybullet.error as exc:
            self.close()
            raise ValueError(f"{self.urdf_path}: cannot load the robot model ({exc})") from None
        by_joint, by_link = {}, {}
        for j in range(self._p.getNumJoints(self._body)):
            info = self._p.getJointInfo(self._body, j)
            by_joint[info[1].decode()] = (j, info)
            by_link[info[12].decode()] = j
        missing = [n for n in self.joint_names if n not in by_joint]
        if missing or self.tool_frame not in by_link:
            self.close()
            raise ValueError(f"{self.urdf_path}: no {missing or self.tool_frame} in the model")
        self._joints = [by_joint[n][0] for n in self.joint_names]
        infos = [by_joint[n][1] for n in self.joint_names]
        self.lower = np.array([i[8] for i in infos], dtype=float)
        self.upper = np.array([i[9] for i in infos], dtype=float)
        self.max_velocity = np.array([i[11] for i in infos], dtype=float)
        self._tool = by_link[self.tool_frame]
        self._links = by_link
        starts = np.array(_STARTS_LEFT, dtype=float)
        if arm == "right":
            starts = starts * _MIRROR
        self._starts = [np.clip(s, self.lower, self.upper) for s in starts]

    # -- lifetime ---------------------------------------------------------------------------
    def close(self):
        p, self._p = getattr(self, "_p", None), None
        if p is not None:
            p.disconnect()

    def __del__(self):
        self.close()

    # -- forward kinematics ---------------------------------------------------------------------
    def _set(self, q):
        for j, v in zip(self._joints, q):
            self._p.resetJointState(self._body, j, float(v))

    def fk(self, joints) -> Tuple[np.ndarray, np.ndarray]:
        """Tool frame (position, quaternion xyzw) in `base` for the 7 joints (s0 .. w2)."""
        q = self._vector(joints, "joints")
        self._set(q)
        return self._tool_pose()

    def link_pose(self, joints, link: str) -> Tuple[np.ndarray, np.ndarray]:
        """Any link's frame in `base` for the 7 joints of this arm (others at zero)."""
        q = self._vector(joints, "joints")
        index = self._links.get(link)
        if index is None:
            raise ValueError(f"no link '{link}' in {self.urdf_path}")
        self._set(q)
        s = self._p.getLinkState(self._body, index, computeForwardKinematics=True)
        return np.array(s[4]), np.array(s[5])

    def _tool_pose(self):
        s = self._p.getLinkState(self._body, self._tool, computeForwardKinematics=True)
        return np.array(s[4], dtype=float), np.array(s[5], dtype=float)

    def _jacobian(self, tool_pos):
        """Geometric Jacobian (6 x 7) of the tool frame: each joint turns about its child
        link's z axis, which passes through the child frame's origin."""
        states = self._p.getLinkStates(self._body, self._joints, computeForwardKinematics=True)
        J = np.empty((6, 7))
        for k, s in enumerate(states):
            axis = rotation_matrix(s[5])[:, 2]
            J[:3, k] = np.cross(axis, tool_pos - np.asarray(s[4]))
            J[3:, k] = axis
        return J

    # -- inverse kinematics ---------------------------------------------------------------------
    def ik(self, position, orientation_xyzw, seed=None, pos_tol=0.002, rot_tol=0.02) -> np.ndarray:
        """Joints (7) within the limits that put the tool frame at the pose, checked by FK.

        Deterministic for a given seed (default: the neutral pose). Raises IKError saying
        whether the pose is out of reach or reachable only past a named joint limit.
        """
        target_p = self._vector(position, "position", 3)
        target_q = self._vector(orientation_xyzw, "orientation_xyzw", 4)
        norm = float(np.linalg.norm(target_q))
        if norm < 1e-9:
            raise ValueError("orientation_xyzw: the zero quaternion is not a rotation")
        target_q = target_q / norm
        starts = list(self._starts)
        if seed is not None:
            starts.insert(0, np.clip(self._vector(seed, "seed"), self.lower, self.upper))
        best = None
        for start in starts:
            q, dp, dr = self._solve(start, target_p, target_q, pos_tol, rot_tol, clamp=True)
            if dp <= pos_tol and dr <= rot_tol:
                return q
            if best is None or dp + 0.1 * dr < best[1] + 0.1 * best[2]:
                best = (q, dp, dr)
        # Why not? Try again without the limits: if that succeeds, name the joint it breaks.
        for start in starts[:3]:
            q, dp, dr = self._solve(start, target_p, target_q, pos_tol, rot_tol, clamp=False)
            if dp <= pos_tol and dr <= rot_tol:
                over = np.maximum(self.lower - q, q - self.upper)
                k = int(np.argmax(over))
                side = "lower" if q[k] < self.lower[k] else "upper"
                limit = self.lower[k] if side == "lower" else self.upper[k]
                raise IKError(f"{self.arm} arm: the pose would break joint limit "
                              f"{self.joint_names[k]} ({q[k]:.3f} rad past its {side} limit "
                              f"{limit:.3f})")
        raise IKError(f"{self.arm} arm: the pose is unreachable (the closest solution within "
                      f"the joint limits is {best[1] * 1000:.0f} mm and "
                      f"{math.degrees(best[2]):.1f} deg away)")

    def _solve(self, start, target_p, target_q, pos_tol, rot_tol, clamp, iterations=150):
        q = np.array(start, dtype=float)
        R_t = rotation_matrix(target_q)
        dp = dr = float("inf")
        damping = 0.05
        for _ in range(iterations):
            self._set(q)
            p, quat = self._tool_pose()
            e_p = target_p - p
            R = rotation_matrix(quat)
            E = R_t @ R.T                       # rotation still to do, in base
            angle_axis = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
            dp = float(np.linalg.norm(e_p))
            dr = quat_angle(quat, target_q)
            if dp <= 0.2 * pos_tol and dr <= 0.2 * rot_tol:
                break
            # sin(angle) axis is a poor direction near 180 deg; fall back to a big fixed step
            s = float(np.linalg.norm(angle_axis))
            e_r = angle_axis / s * dr if s > 1e-9 else np.array([0.0, 0.0, dr])
            e = np.concatenate([np.clip(e_p, -0.1, 0.1), np.clip(e_r, -0.5, 0.5)])
            J = self._jacobian(p)
            JJt = J @ J.T + (damping ** 2) * np.eye(6)
            dq = J.T @ np.linalg.solve(JJt, e)
            step = float(np.max(np.abs(dq)))
            if step > 0.3:
                dq *= 0.3 / step
            q = q + dq
            if clamp:
                q = np.clip(q, self.lower, self.upper)
        self._set(q)
        p, quat = self._tool_pose()
        return q, float(np.linalg.norm(target_p - p)), quat_angle(quat, target_q)

    # -- helpers --------------------------------------------------------------------------------
    def within_limits(self, joints, margin=0.0) -> bool:
        q = self._vector(joints, "joints")
        return bool(np.all(q >= self.lower - margin) and np.all(q <= self.upper + margin))

    @staticmethod
    def _vector(values, what, n=7) -> np.ndarray:
        try:
            v = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: expected {n} numbers, got {values!r}") from None
        if v.shape != (n,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{what}: expected {n} finite numbers, got {values!r}")
        return v
