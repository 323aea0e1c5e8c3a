"""The simulated work cell as one object: robot, grippers, camera, scene, teaching, trajectories.

The ROS node (scripts/sim_node), the demo replay (scripts/replay_demo), the benchmark and the
tests all drive this class; it knows nothing of ROS. Time is simulated seconds and advances only
in step(); callers that share a Simulator between threads must serialise calls themselves.
"""
from __future__ import annotations

import logging
from typing import Dict, List

import numpy as np

from .. import workcell as workcell_mod
from ..domain import KIND_OBJECT, Landmark
from ..kinematics import ArmKinematics, IKError
from . import scene as scene_mod
from .camera import Kinect
from .grippers import Claw, SuctionCup
from .teaching import TeachHandle
from .trajectory import Goal, GoalRejected, INVALID_GOAL, TrajectoryFollower, TrajectoryPoint
from .world import World

log = logging.getLogger("iropro.sim")

ARMS = ("left", "right")
DOWN = (0.0, 1.0, 0.0, 0.0)        # tool z pointing down, jaw closing along base y
NEUTRAL = np.array([0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0])


class Simulator:
    def __init__(self, cell=None, scene=None, gui=False, camera_width=320, camera_height=240,
                 physics_rate=240.0, camera=True, robot_urdf=None, renderer="egl"):
        self.cell = cell or workcell_mod.load()
        self.world = World(self.cell, gui=gui, physics_rate=physics_rate, robot_urdf=robot_urdf,
                           renderer=renderer if camera else None)
        self.robot = self.world.robot
        self.kinematics = {arm: ArmKinematics(arm, robot_urdf) for arm in ARMS}
        self.grippers = {}
        for arm in ARMS:
            kind = self.cell.arms[arm].gripper
            self.grippers[arm] = (Claw(self.world, arm) if kind == "claw"
                                  else SuctionCup(self.world, arm))
        self.followers = {}
        for arm in ARMS:
            lower, upper, vmax, _ = self.robot.limits[arm]
            self.followers[arm] = TrajectoryFollower(self.robot.arm_joints[arm], lower, upper, vmax)
        self.teach = {arm: TeachHandle(self.kinematics[arm]) for arm in ARMS}
        self.camera = Kinect(self.world.p, self.cell.camera, camera_width, camera_height,
                             hardware_gl=self.world.renderer != "tiny") if camera else None
        self.start_joints = {arm: self._start_joints(arm) for arm in ARMS}
        self._setpoint: Dict[str, np.ndarray] = {}
        self._setpoint_v: Dict[str, np.ndarray] = {}
        self.scene = scene_mod.Scene([])
        self.feeder = None
        self.reset_robot()
        if scene is not None:
            self.load_scene(scene)

    def close(self):
        for k in self.kinematics.values():
            k.close()
        self.world.close()

    @property
    def time(self):
        return self.world.time

    @property
    def dt(self):
        return self.world.dt

    # -- set-up ---------------------------------------------------------------------------------
    def _start_joints(self, arm):
        """The workcell's start pose: gripper pointing down at the arm's start position."""
        kin = self.kinematics[arm]
        seed = NEUTRAL if arm == "left" else NEUTRAL * np.array([-1, 1, -1, 1, -1, 1, -1])
        try:
            return kin.ik(self.cell.arms[arm].start_position, DOWN, seed=seed)
        except IKError as exc:
            log.warning("start pose of the %s arm: %s; using the neutral pose", arm, exc)
            return np.clip(seed, kin.lower, kin.upper)

    def reset_robot(self):
        for arm in ARMS:
            self.set_arm_joints(arm, self.start_joints[arm])
            self.teach[arm].set_relaxed(False)
            g = self.grippers[arm]
            g.reset()

    def set_arm_joints(self, arm, joints):
        """Put an arm at joints at once (no motion): set-up, reset, replays."""
        q = np.asarray(joints, float)
        self.followers[arm].hold(q)
        self.robot.reset_arm(arm, q)
        self._setpoint[arm] = q.copy()
        self._setpoint_v[arm] = np.zeros(7)

    def load_scene(self, scene: "scene_mod.Scene"):
        """Replace every object by the scene's (grasps are dropped), then let it settle."""
        for g in self.grippers.values():
            g.forget()
        self.world.remove_objects()
        self.world.remove_boards()
        for b in scene.boards:
            self.world.add_board(b.name, b.center, b.size, b.thickness, b.yaw, b.bottom)
        for obj in scene:
            self.world.add_object(obj.name, obj.type, obj.position, obj.yaw)
        self.scene = scene
        self.feeder = Feeder(self.world, scene.supply) if scene.supply is not None else None
        if self.feeder is not None:
            self.feeder.feed()
        self.advance(0.3)

    def move_object(self, name: str, x: float, y: float, yaw: float = 0.0):
        """Take one object and set it down upright at (x, y) on whatever is there (the table or
        the highest object under it), then let it settle. Refused (ValueError) for an unknown
        object, one a gripper holds, or a place off the table."""
        obj = self.world.objects.get(name)
        if obj is None:
            raise ValueError(f"no object '{name}' in the scene "
                             f"(objects: {', '.join(self.world.objects) or 'none'})")
        held = [arm for arm, g in self.grippers.items() if g.held == name]
        if held:
            raise ValueError(f"{name} is held by the {held[0]} gripper")
        t = self.cell.table
        if abs(x - t.center[0]) > t.size[0] / 2 or abs(y - t.center[1]) > t.size[1] / 2:
            raise ValueError(f"({x:.3f}, {y:.3f}) is not on the table")
        floor = t.height
        carried = {g.held for g in self.grippers.values() if g.held}
        for other, o in self.world.objects.items():
            if other == name or other in carried:      # not onto what a gripper holds up
                continue
            pos, _ = self.world.object_pose(other)
            if abs(pos[0] - x) < (o.size[0] + obj.size[0]) / 2 and \
                    abs(pos[1] - y) < (o.size[1] + obj.size[1]) / 2:
                floor = max(floor, pos[2] + o.size[2] / 2)
        quat = self.world.p.getQuaternionFromEuler((0, 0, yaw))
        self.world.p.resetBasePositionAndOrientation(obj.body, [x, y, floor + obj.size[2] / 2 +
                                                                0.002], quat)
        self.world.p.resetBaseVelocity(obj.body, [0, 0, 0], [0, 0, 0])
        self.advance(0.3)
        return next(lm for lm in self.ground_truth() if lm.name == name)

    def reset(self):
        """Arms to the start pose, grippers open/off, the current scene put back as loaded."""
        self.reset_robot()
        self.load_scene(self.scene)

    # -- time -----------------------------------------------------------------------------------
    def step(self):
        dt = self.world.dt
        for arm in ARMS:
            teach = self.teach[arm]
            follower = self.followers[arm]
            if teach.relaxed:
                self._setpoint[arm] = teach.step(self._setpoint[arm], dt)
                self._setpoint_v[arm] = np.zeros(7)
            elif follower.active:
                q, _, _ = self.robot.arm_state(arm)
                out = follower.step(self.world.time + dt, dt, q)
                if out is not None:
                    self._setpoint[arm], self._setpoint_v[arm] = out
            self.robot.command_arm(arm, self._setpoint[arm], self._setpoint_v[arm])
            self.grippers[arm].step()
        self.world.step()
        if self.feeder is not None:
            self.feeder.step(self.world.time)

    def advance(self, seconds):
        for _ in range(max(0, int(round(seconds / self.world.dt)))):
            self.step()

    # -- arms -----------------------------------------------------------------------------------
    def arm_joints(self, arm):
        return self.robot.arm_state(arm)[0]

    def arm_velocities(self, arm):
        return self.robot.arm_state(arm)[1]

    def command_arm(self, arm, joints, velocities=None):
        """Stream a setpoint (the replay's way of moving); limited to the joint velocity limits."""
        lower, upper, vmax, _ = self.robot.limits[arm]
        # np.minimum/maximum rather than np.clip: this runs every physics step of a replay
        q = np.minimum(np.maximum(np.asarray(joints, float), lower), upper)
        step = vmax * (self.world.dt * 4)    # the setpoint may lead by a few physics steps
        move = np.minimum(np.maximum(q - self._setpoint[arm], -step), step)
        self._setpoint[arm] = self._setpoint[arm] + move
        self._setpoint_v[arm] = (np.zeros(7) if velocities is None else
                                 np.minimum(np.maximum(np.asarray(velocities, float), -vmax), vmax))

    def follow(self, arm, goal: Goal):
        """Start a trajectory goal (raises GoalRejected with the reason)."""
        self._arm(arm)
        if self.teach[arm].relaxed:
            raise GoalRejected(INVALID_GOAL, f"the {arm} arm is relaxed for teaching; hold it "
                                             "(set_relaxed false) before sending a trajectory")
        self.followers[arm].start(goal, self.arm_joints(arm), self.world.time)

    def move_joints(self, arm, joints, speed_ratio=0.3):
        """A position-mode joint command (Baxter's JointCommand POSITION_MODE): go to `joints`
        (clamped to the limits) with the fastest joint at speed_ratio of its limit, then hold
        there. Ends torque (relaxed) mode and replaces a running trajectory."""
        self._arm(arm)
        lower, upper, vmax, _ = self.robot.limits[arm]
        q1 = np.minimum(np.maximum(np.asarray(joints, float), lower), upper)
        if self.teach[arm].relaxed:
            self.set_relaxed(arm, False)
        q0 = self.arm_joints(arm)
        ratio = min(max(float(speed_ratio), 0.01), 1.0)
        duration = max(0.05, float(np.max(np.abs(q1 - q0) / (vmax * ratio))))
        goal = Goal(list(self.robot.arm_joints[arm]), [TrajectoryPoint(duration, q1)])
        self.followers[arm].start(goal, q0, self.world.time)

    def goal_to_pose(self, arm, position, orientation=DOWN, speed_fraction=0.5) -> Goal:
        """A one-point trajectory to a tool pose (IK seeded with the arm's joints), timed so
        the fastest joint runs at speed_fraction of its limit. Raises IKError."""
        q0 = self.arm_joints(arm)
        q1 = self.kinematics[arm].ik(position, orientation, seed=q0)
        vmax = self.robot.limits[arm][2]
        duration = max(0.1, float(np.max(np.abs(q1 - q0) / (vmax * speed_fraction))))
        return Goal(list(self.robot.arm_joints[arm]), [TrajectoryPoint(duration, q1)])

    def run_until_idle(self, arm, timeout=30.0):
        """Step until the arm's trajectory ends (or timeout s of sim time); returns its state."""
        end = self.time + timeout
        while self.followers[arm].active and self.time < end:
            self.step()
        return self.followers[arm].state

    def cancel(self, arm):
        self.followers[arm].cancel(self.arm_joints(arm))
        self._setpoint[arm] = self.arm_joints(arm).copy()
        self._setpoint_v[arm] = np.zeros(7)

    def tool_pose(self, arm):
        return self.robot.link_pose(f"{arm}_gripper")

    def joint_state(self):
        return self.robot.joint_state()

    # -- grippers -------------------------------------------------------------------------------
    def set_gripper(self, arm, command, position=0.0):
        """command: open | close | position (claw, 0..100). Raises ValueError when wrong."""
        g = self.grippers[self._arm(arm)]
        if command not in ("open", "close", "position"):
            raise ValueError(f"unknown gripper command {command!r} (open, close or position)")
        if isinstance(g, Claw):
            g.command({"open": 100.0, "close": 0.0}.get(command, position))
        else:
            if command == "position":
                raise ValueError(f"the {arm} gripper is a suction cup: use open (off) or "
                                 f"close (on)")
            g.command(command == "close")
        return g.state()

    def gripper_state(self, arm):
        return self.grippers[arm].state()

    def gripper_settled(self, arm):
        return self.grippers[self._arm(arm)].settled()

    def is_relaxed(self, arm):
        return self.teach[self._arm(arm)].relaxed

    # -- teaching -------------------------------------------------------------------------------
    def set_relaxed(self, arm, relaxed):
        self._arm(arm)
        if relaxed:
            self.cancel(arm)
        self.teach[arm].set_relaxed(relaxed)
        self._setpoint[arm] = self.arm_joints(arm).copy()
        self.followers[arm].hold(self._setpoint[arm])

    def teach_target(self, arm, position, orientation):
        """Push a relaxed arm's gripper towards a pose: (accepted, why not)."""
        self._arm(arm)
        t = self.teach[arm]
        if not t.relaxed:
            return False, f"the {arm} arm is not relaxed; the target is ignored"
        joints, why = t.solve(position, orientation, self.arm_joints(arm))
        if joints is None:
            return False, why
        t.accept(joints)
        return True, ""

    # -- what is where --------------------------------------------------------------------------
    def ground_truth(self) -> List[Landmark]:
        out = []
        for name, obj in self.world.objects.items():
            pos, quat = self.world.object_pose(name)
            out.append(Landmark(name, KIND_OBJECT, obj.type, tuple(float(v) for v in pos),
                                tuple(float(v) for v in quat), obj.size, obj.color + (1.0,),
                                "base"))
        return out

    def capture(self):
        if self.camera is None:
            raise RuntimeError("this simulator was made without a camera")
        return self.camera.capture(self.world.time)

    @staticmethod
    def _arm(arm):
        if arm not in ARMS:
            raise ValueError(f"unknown arm {arm!r} (left or right)")
        return arm


class Feeder:
    """Feeds a scene's supply spot: the next object appears once the last one has been taken
    (lifted or moved off the spot) and nothing stands over the spot, until `count` are fed.
    Checked every `period` s of simulated time, so it costs nothing per physics step."""

    def __init__(self, world, supply, period: float = 0.1, clear_height: float = 0.08):
        self.world = world
        self.supply = supply
        self.period = period
        self.clear_height = clear_height
        self.fed = 0
        self._next_check = 0.0

    @property
    def left(self) -> int:
        return self.supply.count - self.fed

    def feed(self) -> str:
        self.fed += 1
        name = self.supply.name(self.fed)
        self.world.add_object(name, self.supply.type, self.supply.position, 0.0)
        log.debug("supply: fed %s (%d left)", name, self.left)
        return name

    def spot_free(self) -> bool:
        sx, sy, sz = self.supply.position
        hx, hy, hz = (v / 2.0 for v in self.supply.size)
        for name in self.world.objects:
            pos, _ = self.world.object_pose(name)
            size = self.world.objects[name].size
            reach = max(size[0], size[1]) / 2.0
            if abs(pos[0] - sx) < hx + reach and abs(pos[1] - sy) < hy + reach and \
                    pos[2] - size[2] / 2.0 < sz + hz + self.clear_height:
                return False
        return True

    def step(self, now: float) -> None:
        if now < self._next_check or self.left <= 0:
            return
        self._next_check = now + self.period
        if self.spot_free():
            self.feed()
