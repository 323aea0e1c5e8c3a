"""Checking and following joint trajectories of one arm, the way control_msgs users expect.

A goal is refused before anything moves when a point is past a joint's position limit, when a
given or implied velocity is past its velocity limit, or when the joints are not this arm's;
the message names the joint. While following, setpoints never move faster than the velocity
limits (so a trajectory can end late, never fast). Time is the caller's: sim seconds.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

# error codes, as in control_msgs/FollowJointTrajectoryResult (and iropro's mirror of it)
SUCCESSFUL = 0
INVALID_GOAL = -1
INVALID_JOINTS = -2
OLD_HEADER_TIMESTAMP = -3
PATH_TOLERANCE_VIOLATED = -4
GOAL_TOLERANCE_VIOLATED = -5

POSITION_SLACK = 1e-6          # rad: rounding room at the limits
VELOCITY_SLACK = 1.01          # a point pair may imply 1 % over the limit (rounded timestamps)
START_SLACK = 0.01             # rad: point 0 this close to the arm's position is "where it is"
DEFAULT_GOAL_TOLERANCE = 0.02  # rad, when the goal gives none
DEFAULT_GOAL_TIME = 1.0        # s after the last point to settle, when the goal gives none


@dataclass
class TrajectoryPoint:
    time: float                            # seconds from start
    positions: np.ndarray
    velocities: Optional[np.ndarray] = None


@dataclass
class Goal:
    """A trajectory in this arm's joint order (as from JointTrajectory), plus tolerances."""
    joint_names: List[str]
    points: List[TrajectoryPoint]
    start_time: float = 0.0                # sim time of time_from_start 0; 0 = "now"
    path_tolerance: dict = field(default_factory=dict)    # joint -> rad (0 = unchecked)
    goal_tolerance: dict = field(default_factory=dict)    # joint -> rad
    goal_time_tolerance: float = 0.0


class GoalRejected(Exception):
    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


@dataclass
class Feedback:
    joint_names: List[str]
    desired: np.ndarray
    actual: np.ndarray
    error: np.ndarray
    desired_velocity: np.ndarray
    actual_velocity: np.ndarray


class TrajectoryFollower:
    """One arm: validate goals, produce rate-limited setpoints, report outcome and feedback."""

    IDLE, ACTIVE, SUCCEEDED, ABORTED, CANCELLED = (
        "idle", "active", "succeeded", "aborted", "cancelled")

    def __init__(self, joint_names, lower, upper, max_velocity):
        self.joint_names = list(joint_names)
        self.lower = np.asarray(lower, float)
        self.upper = np.asarray(upper, float)
        self.max_velocity = np.asarray(max_velocity, float)
        self.state = self.IDLE
        self.error_code = SUCCESSFUL
        self.message = ""
        self._goal: Optional[Goal] = None
        self._setpoint: Optional[np.ndarray] = None
        self._desired = None
        self._desired_v = None

    # -- validation --------------------------------------------------------------------------
    def check(self, goal: Goal, current: Sequence[float], now: float) -> Goal:
        """Return the goal re-ordered into this arm's joint order (missing joints held at their
        current position), or raise GoalRejected saying what is wrong and with which joint."""
        current = np.asarray(current, float)
        names = list(goal.joint_names)
        if not names:
            raise GoalRejected(INVALID_JOINTS, "the trajectory names no joints")
        unknown = [n for n in names if n not in self.joint_names]
        if unknown:
            raise GoalRejected(INVALID_JOINTS, f"joint {unknown[0]} is not a joint of this arm "
                                               f"(expected some of {', '.join(self.joint_names)})")
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise GoalRejected(INVALID_JOINTS, f"joint {dup} is named twice")
        if not goal.points:
            raise GoalRejected(INVALID_GOAL, "the trajectory has no points")
        index = [self.joint_names.index(n) for n in names]
        points: List[TrajectoryPoint] = []
        last_t = -1.0
        for k, pt in enumerate(goal.points):
            pos = np.asarray(pt.positions, float)
            if pos.shape != (len(names),) or not np.all(np.isfinite(pos)):
                raise GoalRejected(INVALID_GOAL, f"point {k}: {len(pt.positions)} positions for "
                                                 f"{len(names)} joints (or not finite)")
            vel = None
            if pt.velocities is not None and len(pt.velocities):
                vel = np.asarray(pt.velocities, float)
                if vel.shape != (len(names),) or not np.all(np.isfinite(vel)):
                    raise GoalRejected(INVALID_GOAL, f"point {k}: {len(pt.velocities)} velocities "
                                                     f"for {len(names)} joints (or not finite)")
            if not np.isfinite(pt.time) or pt.time < 0 or pt.time <= last_t:
                raise GoalRejected(INVALID_GOAL, f"point {k}: time_from_start {pt.time:.3f} s must "
                                                 f"be later than the previous point's")
            last_t = pt.time
            full = current.copy()
            full[index] = pos
            full_v = None
            if vel is not None:
                full_v = np.zeros(len(self.joint_names))
                full_v[index] = vel
            points.append(TrajectoryPoint(float(pt.time), full, full_v))

        for k, pt in enumerate(points):
            for j, name in enumerate(self.joint_names):
                q = pt.positions[j]
                if q < self.lower[j] - POSITION_SLACK or q > self.upper[j] + POSITION_SLACK:
                    raise GoalRejected(INVALID_GOAL,
                                       f"point {k}: {name} = {q:.4f} rad is outside its limits "
                                       f"[{self.lower[j]:.4f}, {self.upper[j]:.4f}]")
                if (pt.velocities is not None
                        and abs(pt.velocities[j]) > self.max_velocity[j] * VELOCITY_SLACK):
                    raise GoalRejected(INVALID_GOAL,
                                       f"point {k}: {name} velocity {pt.velocities[j]:.3f} rad/s "
                                       f"exceeds its limit {self.max_velocity[j]:.3f}")
        prev_q, prev_t = current, 0.0
        for k, pt in enumerate(points):
            dt = pt.time - prev_t
            dq = np.abs(pt.positions - prev_q)
            for j, name in enumerate(self.joint_names):
                if dq[j] <= (START_SLACK if k == 0 else 1e-9):
                    continue          # point 0 may restate the current position at t = 0
                if dt <= 0 or dq[j] / dt > self.max_velocity[j] * VELOCITY_SLACK:
                    what = "the current position" if k == 0 else f"point {k - 1}"
                    speed = "an instant jump" if dt <= 0 else f"{dq[j] / dt:.3f} rad/s"
                    raise GoalRejected(INVALID_GOAL, f"point {k}: {name} would move from {what} at "
                                                     f"{speed}, over its velocity limit "
                                                     f"{self.max_velocity[j]:.3f} rad/s")
            prev_q, prev_t = pt.positions, pt.time
        start = goal.start_time if goal.start_time > 0 else now
        if start + points[-1].time < now - 1e-6:
            raise GoalRejected(OLD_HEADER_TIMESTAMP,
                               f"the trajectory ended {now - start - points[-1].time:.3f} s "
                               "ago (header stamp too old)")
        tol_names = list(goal.path_tolerance) + list(goal.goal_tolerance)
        for n in tol_names:
            if n not in self.joint_names:
                raise GoalRejected(INVALID_JOINTS,
                                   f"tolerance for joint {n}, which is not a joint of this arm")
        return Goal(list(self.joint_names), points, start, dict(goal.path_tolerance),
                    dict(goal.goal_tolerance), goal.goal_time_tolerance)

    # -- execution ---------------------------------------------------------------------------
    def start(self, goal: Goal, current: Sequence[float], now: float):
        """Check and start a goal (replacing any active one); raises GoalRejected."""
        checked = self.check(goal, current, now)
        # The trajectory starts where the arm is: point 0 at t=0 is the current position.
        self._goal = checked
        self._t0_q = np.asarray(current, float).copy()
        self._setpoint = self._t0_q.copy()
        self.state = self.ACTIVE
        self.error_code = SUCCESSFUL
        self.message = ""

    @property
    def active(self):
        return self.state == self.ACTIVE

    def cancel(self, actual: Sequence[float]):
        """Stop where the arm is now."""
        if self.state == self.ACTIVE:
            self.state = self.CANCELLED
            self.message = "cancelled"
        self._setpoint = np.asarray(actual, float).copy()

    def _desired_at(self, t):
        """Desired position and velocity at trajectory time t (cubic where velocities are
        known at both ends, linear otherwise)."""
        g = self._goal
        prev = TrajectoryPoint(0.0, self._t0_q, np.zeros(len(self.joint_names)))
        for pt in g.points:
            if t <= pt.time:
                h = pt.time - prev.time
                s = (t - prev.time) / h if h > 0 else 1.0
                s = min(max(s, 0.0), 1.0)
                if prev.velocities is not None and pt.velocities is not None:
                    p0, p1 = prev.positions, pt.positions
                    v0, v1 = prev.velocities * h, pt.velocities * h
                    h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
                    h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
                    q = h00 * p0 + h10 * v0 + h01 * p1 + h11 * v1
                    dq = ((6 * s ** 2 - 6 * s) * p0 + (3 * s ** 2 - 4 * s + 1) * v0
                          + (-6 * s ** 2 + 6 * s) * p1 + (3 * s ** 2 - 2 * s) * v1) / h
                    return q, dq
                q = prev.positions + s * (pt.positions - prev.positions)
                dq = (pt.positions - prev.positions) / h if h > 0 else np.zeros_like(q)
                return q, dq
            prev = pt
        last = g.points[-1]
        return last.positions.copy(), np.zeros(len(self.joint_names))

    def step(self, now: float, dt: float, actual: Sequence[float]):
        """Advance to sim time `now`; returns (setpoint position, setpoint velocity) to command,
        or None when idle (the caller holds its last command)."""
        if self._setpoint is None:
            return None
        actual = np.asarray(actual, float)
        if self.state != self.ACTIVE:
            return self._setpoint, np.zeros(len(self.joint_names))
        g = self._goal
        t = now - g.start_time
        if t < 0:
            return self._setpoint, np.zeros(len(self.joint_names))
        desired, desired_v = self._desired_at(t)
        step_max = self.max_velocity * dt
        move = np.clip(desired - self._setpoint, -step_max, step_max)
        self._setpoint = np.clip(self._setpoint + move, self.lower, self.upper)
        self._desired, self._desired_v = desired, desired_v
        v = np.clip(desired_v, -self.max_velocity, self.max_velocity)
        err = np.abs(desired - actual)
        for j, name in enumerate(self.joint_names):
            tol = g.path_tolerance.get(name, 0.0)
            if tol > 0 and err[j] > tol:
                self.state = self.ABORTED
                self.error_code = PATH_TOLERANCE_VIOLATED
                self.message = f"{name} is {err[j]:.4f} rad from the path (tolerance {tol:.4f})"
                self._setpoint = actual.copy()
                return self._setpoint, np.zeros(len(self.joint_names))
        end = g.points[-1].time
        if t >= end:
            final = g.points[-1].positions
            errs = np.abs(final - actual)
            ok = all(errs[j] <= (g.goal_tolerance.get(n, 0.0) or DEFAULT_GOAL_TOLERANCE)
                     for j, n in enumerate(self.joint_names))
            if ok and np.allclose(self._setpoint, final, atol=1e-9):
                self.state = self.SUCCEEDED
                self.message = "reached the goal"
            elif t > (end + (g.goal_time_tolerance or DEFAULT_GOAL_TIME)
                      + self._catch_up_time(actual)):
                j = int(np.argmax(errs))
                self.state = self.ABORTED
                self.error_code = GOAL_TOLERANCE_VIOLATED
                self.message = (f"{self.joint_names[j]} is {errs[j]:.4f} rad from the goal "
                                f"{(g.goal_time_tolerance or DEFAULT_GOAL_TIME):.2f} s "
                                "after the end")
            v = np.zeros(len(self.joint_names))
        return self._setpoint, v

    def _catch_up_time(self, actual):
        """Extra time the rate limit needs when the trajectory asked for more than it allows."""
        final = self._goal.points[-1].positions
        return float(np.max(np.abs(final - self._setpoint) / self.max_velocity))

    def feedback(self, actual, actual_velocity) -> Optional[Feedback]:
        if self._desired is None or self._goal is None:
            return None
        actual = np.asarray(actual, float)
        return Feedback(list(self.joint_names), self._desired.copy(), actual,
                        self._desired - actual, self._desired_v.copy(),
                        np.asarray(actual_velocity, float))

    def hold(self, position):
        """Hold a position (e.g. after teaching moved the arm) with no goal active."""
        if self.state == self.ACTIVE:
            self.cancel(position)
        self._setpoint = np.asarray(position, float).copy()
