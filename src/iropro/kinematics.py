"""Forward and inverse kinematics of one Baxter arm, from our URDF (urdf/baxter.urdf).

Shared by the simulator (kinesthetic teaching, start poses) and the teaching core (execution):
both must agree on where a joint vector puts the gripper, so both read the same model through
pybullet. Each ArmKinematics owns a private pybullet DIRECT client, so instances are
independent of each other and of any simulation running in the same process (one instance is
not thread-safe; use one per thread).

IK is damped least squares on the full pose, started from the seed and then from a fixed list
of other starts, every step clamped to the joint limits; an answer is only returned after a
forward-kinematics check, so callers can trust it without re-checking.

FK and the IK iterations run on the arm's joint chain read from the URDF into numpy (ArmChain),
vectorised over many joint vectors at once: the reach analysis of the teaching core
(iropro.core.reach) solves hundreds of targets per problem in one batch, with the very
iterations that execution's ik() runs for one, so the two agree on what is reachable. pybullet
stays the reference: the tests compare ArmChain's FK with it, and link_pose() uses it.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np
import pybullet
from tf import transformations as tft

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


def _rpy_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), \
        math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(joint) -> np.ndarray:
    m = np.eye(4)
    o = joint.find("origin")
    if o is not None:
        m[:3, :3] = _rpy_matrix(o.get("rpy", "0 0 0").split())
        m[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
    return m


class ArmChain:
    """The base -> tool chain of one arm as numpy arrays: per revolute joint the fixed transform
    from the previous joint's frame, then a turn about the joint frame's z axis; one fixed
    transform to the tool at the end. Every method takes a batch of joint vectors (B x 7)."""

    def __init__(self, urdf_path: str, joint_names: Sequence[str], tool_link: str):
        try:
            root = ET.parse(urdf_path).getroot()
        except (OSError, ET.ParseError) as exc:
            raise ValueError(f"{urdf_path}: cannot read the robot model ({exc})") from None
        by_child = {j.find("child").get("link"): j for j in root.iter("joint")
                    if j.find("child") is not None}
        path, link = [], tool_link
        while link in by_child:                 # walk up from the tool to the root link
            joint = by_child[link]
            path.append(joint)
            link = joint.find("parent").get("link")
        path.reverse()
        fixed = np.eye(4)
        self._before: List[np.ndarray] = []     # fixed transform ahead of each revolute joint
        names = []
        for joint in path:
            kind = joint.get("type")
            if kind == "fixed":
                fixed = fixed @ _origin(joint)
                continue
            axis = [float(v) for v in (joint.find("axis").get("xyz", "1 0 0")
                                       if joint.find("axis") is not None else "1 0 0").split()]
            if kind != "revolute" or not np.allclose(axis, (0, 0, 1)):
                raise ValueError(f"{urdf_path}: joint {joint.get('name')} is {kind} about {axis};"
                                 f" ArmChain models revolute joints about z only")
            self._before.append(fixed @ _origin(joint))
            fixed = np.eye(4)
            names.append(joint.get("name"))
        if names != list(joint_names):
            raise ValueError(f"{urdf_path}: the chain to {tool_link} has joints {names}, "
                             f"expected {list(joint_names)}")
        self._tool = fixed
        self._before_R = np.array([m[:3, :3] for m in self._before])
        self._before_t = np.array([m[:3, 3] for m in self._before])

    def frames(self, q: np.ndarray):
        """(tool rotations B x 3 x 3, tool positions B x 3, joint origins B x 7 x 3, joint z axes
        B x 7 x 3)."""
        n = len(self._before)
        q = np.asarray(q, dtype=float).reshape(-1, n)
        b = q.shape[0]
        # Per joint its fixed transform's rotation times the turn about z, for every item at
        # once (the turn mixes the first two columns), so the walk down the chain is one matmul
        # and one matvec per joint: the IK loop calls this every iteration and pays numpy's
        # per-call cost, not the maths.
        c, s = np.cos(q.T)[:, :, None], np.sin(q.T)[:, :, None]
        bx, by = self._before_R[:, None, :, 0], self._before_R[:, None, :, 1]
        M = np.empty((n, b, 3, 3))                 # per joint a contiguous B x 3 x 3
        M[:, :, :, 0] = bx * c + by * s
        M[:, :, :, 1] = by * c - bx * s
        M[:, :, :, 2] = self._before_R[:, None, :, 2]
        origins = np.empty((b, n, 3))
        axes = np.empty((b, n, 3))
        origins[:, 0] = self._before_t[0]
        R = M[0]
        t = origins[:, 0]
        axes[:, 0] = R[:, :, 2]
        for k in range(1, n):
            t = t + R @ self._before_t[k]
            origins[:, k] = t
            R = R @ M[k]
            axes[:, k] = R[:, :, 2]                 # a turn about z leaves the z axis
        t = t + R @ self._tool[:3, 3]
        R = R @ self._tool[:3, :3]
        return R, t, origins, axes

    def tool(self, q: np.ndarray):
        """(rotations B x 3 x 3, positions B x 3) of the tool frame."""
        R, t, _, _ = self.frames(q)
        return R, t


def _rotation_errors(R_target: np.ndarray, R: np.ndarray):
    """Per batch item: the rotation still to do (axis * sin(angle), in base) and its angle."""
    E = R_target @ np.swapaxes(R, 1, 2)
    vee = np.empty((len(E), 3))
    np.subtract(E[:, 2, 1], E[:, 1, 2], out=vee[:, 0])
    np.subtract(E[:, 0, 2], E[:, 2, 0], out=vee[:, 1])
    np.subtract(E[:, 1, 0], E[:, 0, 1], out=vee[:, 2])
    vee *= 0.5
    s = np.sqrt((vee * vee).sum(axis=1))
    c = 0.5 * (np.trace(E, axis1=1, axis2=2) - 1.0)
    return vee, s, np.arctan2(s, c)


@dataclass
class SolveResult:
    """One batch item of ArmKinematics.solve_batch."""

    joints: np.ndarray
    position_error: float
    rotation_error: float

    def within(self, pos_tol: float, rot_tol: float) -> bool:
        return self.position_error <= pos_tol and self.rotation_error <= rot_tol


class IKError(RuntimeError):
    """No joint vector within the limits puts the tool frame at the target; the message says why."""


def quat_angle(q1, q2) -> float:
    """Angle (rad) of the rotation between two xyzw quaternions."""
    d = abs(float(np.dot(np.asarray(q1, float), np.asarray(q2, float))))
    return 2.0 * math.acos(min(1.0, d))


def rotation_matrix(q) -> np.ndarray:
    """3x3 rotation of an xyzw quaternion."""
    return np.array(pybullet.getMatrixFromQuaternion(q), dtype=float).reshape(3, 3)


def _quaternion(R: np.ndarray) -> np.ndarray:
    """xyzw quaternion of a 3x3 rotation (w >= 0)."""
    m = np.eye(4)
    m[:3, :3] = R
    q = tft.quaternion_from_matrix(m)
    return np.asarray(q if q[3] >= 0 else -q, dtype=float)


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
        try:
            self.chain = ArmChain(self.urdf_path, self.joint_names, self.tool_frame)
        except ValueError:
            self.close()
            raise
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
        R, t = self.chain.tool(q)
        return t[0].copy(), _quaternion(R[0])

    def link_pose(self, joints, link: str) -> Tuple[np.ndarray, np.ndarray]:
        """Any link's frame in `base` for the 7 joints of this arm (others at zero), by pybullet."""
        q = self._vector(joints, "joints")
        index = self._links.get(link)
        if index is None:
            raise ValueError(f"no link '{link}' in {self.urdf_path}")
        self._set(q)
        s = self._p.getLinkState(self._body, index, computeForwardKinematics=True)
        return np.array(s[4]), np.array(s[5])

    # -- inverse kinematics ---------------------------------------------------------------------
    def starts(self, seed=None) -> List[np.ndarray]:
        """The joint vectors ik() starts from, in order: the seed (clamped), then the fixed ones."""
        out = list(self._starts)
        if seed is not None:
            out.insert(0, np.clip(self._vector(seed, "seed"), self.lower, self.upper))
        return out

    def ik(self, position, orientation_xyzw, seed=None, pos_tol=0.002, rot_tol=0.02) -> np.ndarray:
        """Joints (7) within the limits that put the tool frame at the pose, checked by FK.

        The first start (seed, then the fixed list) whose iterations converge wins, so the
        answer is deterministic for a given seed (default: the neutral pose). Raises IKError
        saying whether the pose is out of reach or reachable only past a named joint limit.
        """
        target_p = self._vector(position, "position", 3)
        target_q = self._unit_quaternion(orientation_xyzw)
        starts = self.starts(seed)
        best = None
        # the seed alone first (it usually converges at once), then the other starts together
        for group in (starts[:1], starts[1:]):
            results = self.solve_batch([target_p] * len(group), [target_q] * len(group), group,
                                       pos_tol, rot_tol)
            for r in results:
                if r.within(pos_tol, rot_tol):
                    return r.joints
                if best is None or r.position_error + 0.1 * r.rotation_error < \
                        best.position_error + 0.1 * best.rotation_error:
                    best = r
        # Why not? Try again without the limits: if that succeeds, name the joint it breaks.
        free = starts[:3]
        for r in self.solve_batch([target_p] * len(free), [target_q] * len(free), free, pos_tol,
                                  rot_tol, clamp=False):
            if r.within(pos_tol, rot_tol):
                q = r.joints
                over = np.maximum(self.lower - q, q - self.upper)
                k = int(np.argmax(over))
                side = "lower" if q[k] < self.lower[k] else "upper"
                limit = self.lower[k] if side == "lower" else self.upper[k]
                raise IKError(f"{self.arm} arm: the pose would break joint limit "
                              f"{self.joint_names[k]} ({q[k]:.3f} rad past its {side} limit "
                              f"{limit:.3f})")
        raise IKError(f"{self.arm} arm: the pose is unreachable (the closest solution within "
                      f"the joint limits is {best.position_error * 1000:.0f} mm and "
                      f"{math.degrees(best.rotation_error):.1f} deg away)")

    def solve_batch(self, positions, orientations, starts, pos_tol=0.002, rot_tol=0.02,
                    clamp=True, iterations=150, patience=0, rotations=None,
                    min_gain=0.01, groups=None) -> List[SolveResult]:
        """Damped least squares for many (target, start) pairs at once; item i solves target i
        from start i. Each item runs exactly the iterations ik() runs for it alone: it stops
        once within a fifth of the tolerances, each step is at most 0.3 rad on any joint and,
        with clamp, kept within the joint limits. patience > 0 also stops an item whose error
        has not shrunk by the fraction min_gain in that many iterations (a local minimum at a
        joint limit; the reach analysis uses it, ik() does not). rotations (N x 3 x 3) may
        stand in for the orientations. groups (N ints) ties items that try one target from
        several starts, in order: once an item stops within the tolerances, the items after it
        in its group stop too (for a caller that takes the first start that solves a target,
        the answer is the same, without iterating the starts that can no longer matter).
        Returns the final joints and errors per item."""
        P = np.asarray(positions, dtype=float).reshape(-1, 3)
        q = np.array(starts, dtype=float).reshape(-1, 7)
        n = len(q)
        if rotations is not None:
            R_t = np.asarray(rotations, dtype=float).reshape(-1, 3, 3)
        else:
            Q = np.asarray(orientations, dtype=float).reshape(-1, 4)
            R_t = np.array([rotation_matrix(x) for x in Q]).reshape(-1, 3, 3)
        if not (len(P) == len(R_t) == n):
            raise ValueError("solve_batch: one target position, orientation and start per item")
        lower, upper = self.lower, self.upper
        damping2 = 0.05 ** 2
        eye = np.eye(6)
        # The items still iterating, packed (their index into the batch in `idx`): an item
        # leaves the packed arrays when it stops and its joints go back to q.
        idx = np.arange(n)
        qa, Pa, Ra = q.copy(), P.copy(), R_t.copy()
        best = np.full(n, np.inf)
        since = np.zeros(n, dtype=int)
        if groups is not None:
            grp = np.asarray(groups, dtype=int).reshape(-1)
            if len(grp) != n:
                raise ValueError("solve_batch: one group per item")
            cut = np.full(int(grp.max()) + 1 if n else 0, n)   # per group: its first solved item
        for _ in range(iterations):
            if idx.size == 0:
                break
            R, p, origins, axes = self.chain.frames(qa)
            e_p = Pa - p
            vee, s, dr = _rotation_errors(Ra, R)
            dp = np.sqrt((e_p * e_p).sum(axis=1))
            done = (dp <= 0.2 * pos_tol) & (dr <= 0.2 * rot_tol)
            if patience:
                err = dp + 0.1 * dr
                better = err < (1.0 - min_gain) * best
                best = np.where(better, err, best)
                since = np.where(better, 0, since + 1)
                done |= since >= patience
            if groups is not None and done.any():
                solved = done & (dp <= pos_tol) & (dr <= rot_tol)
                if solved.any():
                    np.minimum.at(cut, grp[idx[solved]], idx[solved])
                    done |= idx > cut[grp[idx]]
            if done.any():
                q[idx[done]] = qa[done]
                keep = ~done
                if not keep.any():
                    idx = idx[:0]
                    break
                idx, qa, Pa, Ra = idx[keep], qa[keep], Pa[keep], Ra[keep]
                best, since = best[keep], since[keep]
                p, e_p, vee, s, dr = p[keep], e_p[keep], vee[keep], s[keep], dr[keep]
                origins, axes = origins[keep], axes[keep]
            m = len(idx)
            e = np.empty((m, 6, 1))
            # sin(angle) axis is a poor direction near 180 deg; fall back to a big fixed step
            turned = s > 1e-9
            if turned.all():
                e_r = vee * (dr / s)[:, None]
            else:
                safe = np.where(turned, s, 1.0)
                e_r = np.where(turned[:, None], vee * (dr / safe)[:, None],
                               np.stack([np.zeros_like(dr), np.zeros_like(dr), dr], axis=1))
            np.minimum(np.maximum(e_p, -0.1), 0.1, out=e[:, :3, 0])
            np.minimum(np.maximum(e_r, -0.5), 0.5, out=e[:, 3:, 0])
            # Jacobian columns: z axis x (tool - joint origin) over z axis, per joint
            d = p[:, None, :] - origins
            J = np.empty((m, 6, 7))
            ax, ay, az = axes[:, :, 0], axes[:, :, 1], axes[:, :, 2]
            J[:, 0] = ay * d[:, :, 2] - az * d[:, :, 1]
            J[:, 1] = az * d[:, :, 0] - ax * d[:, :, 2]
            J[:, 2] = ax * d[:, :, 1] - ay * d[:, :, 0]
            J[:, 3], J[:, 4], J[:, 5] = ax, ay, az
            Jt = np.swapaxes(J, 1, 2)
            JJt = J @ Jt
            JJt += damping2 * eye
            dq = (Jt @ np.linalg.solve(JJt, e))[:, :, 0]
            step = np.abs(dq).max(axis=1)
            big = step > 0.3
            if big.any():
                dq[big] *= (0.3 / step[big])[:, None]
            qa = qa + dq
            if clamp:
                qa = np.minimum(np.maximum(qa, lower), upper)
        if idx.size:
            q[idx] = qa
        R, t = self.chain.tool(q)
        dp = np.linalg.norm(P - t, axis=1)
        _, _, dr = _rotation_errors(R_t, R)
        return [SolveResult(q[i].copy(), float(dp[i]), float(dr[i])) for i in range(n)]

    def _unit_quaternion(self, orientation_xyzw) -> np.ndarray:
        target_q = self._vector(orientation_xyzw, "orientation_xyzw", 4)
        norm = float(np.linalg.norm(target_q))
        if norm < 1e-9:
            raise ValueError("orientation_xyzw: the zero quaternion is not a rotation")
        return target_q / norm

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
