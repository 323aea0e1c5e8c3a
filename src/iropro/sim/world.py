"""The pybullet world: one physics client holding the robot, the work cell and the objects.

Everything that touches pybullet for the simulation goes through World (one client, no module
globals), so two simulators can live in one process (tests do that) and none of them interferes
with the private clients of iropro.kinematics.
"""
from __future__ import annotations

import logging
import os
import shutil
import tempfile
from dataclasses import dataclass
from typing import Dict, Optional, Tuple

import numpy as np
import pybullet

from .. import package_path
from ..bullet import PhysicsClient, quiet_stdout
from ..kinematics import JOINT_SUFFIXES
from . import model

ROBOT_URDF = package_path("urdf", "baxter.urdf")
log = logging.getLogger("iropro.sim")

# Friction of everything that touches objects (wood on wood, rubber tips).
OBJECT_FRICTION = 0.6
TABLE_FRICTION = 0.6
FINGER_FRICTION = 1.0
# The arm servos stand in for Baxter's own gravity-compensated joint controller: stiff position
# control, with this many times the URDF effort so the (true) link masses do not sag the arm.
ARM_FORCE_FACTOR = 4.0
OBJECT_MARGIN = 0.0005            # m, see add_object
FINGER_FORCE = 20.0               # N, the URDF effort of the claw fingers
BOARD_COLOR = (0.72, 0.58, 0.40)  # light wood
FINGER_SPEED = 0.05               # m/s per finger: 0 -> 100 % in about 0.4 s


@dataclass
class SimObject:
    name: str
    type: str
    body: int
    size: Tuple[float, float, float]
    color: Tuple[float, float, float]


class Robot:
    """Joint and link bookkeeping of the Baxter body, and its joint servos.

    The body is loaded with its fixed links merged into their moving parents (17 links instead
    of 41: the physics runs about 40 % faster). Frames that merged away (tool frames, gripper
    bases, sensor frames) are still addressable by name: their pose is their surviving
    parent's pose times the fixed offset read from the URDF.
    """

    def __init__(self, p, urdf_path: str):
        self.p = p
        with quiet_stdout():
            self.body = p.loadURDF(urdf_path, useFixedBase=True,
                                   flags=pybullet.URDF_USE_INERTIA_FROM_FILE
                                   | pybullet.URDF_MERGE_FIXED_LINKS)
        self.joint_index: Dict[str, int] = {}
        self.link_index: Dict[str, int] = {}
        self.joint_info = {}
        for j in range(p.getNumJoints(self.body)):
            info = p.getJointInfo(self.body, j)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
            self.joint_info[info[1].decode()] = info
        self.frames = _fixed_frames(urdf_path, set(self.link_index))
        self.link_index[self.frames.root] = -1
        self.arm_joints = {arm: [f"{arm}_{s}" for s in JOINT_SUFFIXES] for arm in ("left", "right")}
        self.arm_index = {arm: [self.joint_index[n] for n in names]
                          for arm, names in self.arm_joints.items()}
        self.finger_joints = model.claw_finger_joint_names("left")
        self.finger_index = [self.joint_index[n] for n in self.finger_joints]
        # /robot/joint_states order of the real robot: alphabetical per group.
        self.published_joints = (["head_pan"] + sorted(self.arm_joints["left"])
                                 + sorted(self.arm_joints["right"]) + self.finger_joints)
        self._published_idx = [self.joint_index[n] for n in self.published_joints]
        self.limits = {}
        for arm, names in self.arm_joints.items():
            infos = [self.joint_info[n] for n in names]
            self.limits[arm] = (np.array([i[8] for i in infos]), np.array([i[9] for i in infos]),
                                np.array([i[11] for i in infos]), np.array([i[10] for i in infos]))
        self._last_command = {}
        for name, info in self.joint_info.items():
            if info[2] != pybullet.JOINT_FIXED:
                # Replace pybullet's default velocity motor by our position servo (below).
                p.setJointMotorControl2(self.body, self.joint_index[name],
                                        pybullet.VELOCITY_CONTROL, force=0)
        for j in self.finger_index:
            p.changeDynamics(self.body, j, lateralFriction=FINGER_FRICTION)
        self.hold_all()

    # -- arms ---------------------------------------------------------------------------------
    def arm_state(self, arm):
        states = self.p.getJointStates(self.body, self.arm_index[arm])
        return (np.array([s[0] for s in states]), np.array([s[1] for s in states]),
                np.array([s[3] for s in states]))

    def reset_arm(self, arm, q):
        for j, v in zip(self.arm_index[arm], q):
            self.p.resetJointState(self.body, j, float(v), 0.0)
        self.command_arm(arm, q, np.zeros(7))

    def command_arm(self, arm, q, qd):
        """Servo targets; each joint's servo is capped at its URDF velocity limit."""
        command = (tuple(float(v) for v in q), tuple(float(v) for v in qd))
        if self._last_command.get(arm) == command:
            return                      # pybullet keeps the last targets
        self._last_command[arm] = command
        lower, upper, vmax, effort = self.limits[arm]
        for k, j in enumerate(self.arm_index[arm]):
            self.p.setJointMotorControl2(
                self.body, j, pybullet.POSITION_CONTROL, targetPosition=command[0][k],
                targetVelocity=command[1][k], force=float(effort[k]) * ARM_FORCE_FACTOR,
                maxVelocity=float(vmax[k]), positionGain=0.3, velocityGain=1.0)

    def hold_all(self):
        for arm in self.arm_joints:
            q, _, _ = self.arm_state(arm)
            self.command_arm(arm, q, np.zeros(7))
        self.p.setJointMotorControl2(self.body, self.joint_index["head_pan"],
                                     pybullet.POSITION_CONTROL, targetPosition=0.0, force=10.0)

    # -- fingers ------------------------------------------------------------------------------
    def finger_state(self):
        s = self.p.getJointStates(self.body, self.finger_index)
        return np.array([s[0][0], s[1][0]])

    def command_fingers(self, left_q):
        """Left finger to +left_q, right finger to -left_q (the URDF's mimic, done by hand)."""
        left_q = float(left_q)
        if self._last_command.get("fingers") == left_q:
            return
        self._last_command["fingers"] = left_q
        for j, target in zip(self.finger_index, (left_q, -left_q)):
            self.p.setJointMotorControl2(self.body, j, pybullet.POSITION_CONTROL,
                                         targetPosition=target, force=FINGER_FORCE,
                                         maxVelocity=FINGER_SPEED, positionGain=0.5)

    def reset_fingers(self, left_q):
        for j, v in zip(self.finger_index, (left_q, -left_q)):
            self.p.resetJointState(self.body, j, float(v), 0.0)
        self.command_fingers(left_q)

    # -- everything ---------------------------------------------------------------------------
    def joint_state(self):
        """(names, positions, velocities, efforts) in /robot/joint_states order."""
        s = self.p.getJointStates(self.body, self._published_idx)
        return (list(self.published_joints), [x[0] for x in s], [x[1] for x in s],
                [x[3] for x in s])

    def body_link(self, link) -> int:
        """pybullet link index of the moving link a URDF link was merged into."""
        return self.link_index[self.frames.parent[link][0]]

    def link_pose(self, link):
        """A URDF link's frame in `base` (the world frame is `base`)."""
        parent, (op, oq) = self.frames.parent[link]
        index = self.link_index[parent]
        if index < 0:
            pp, pq = self.p.getBasePositionAndOrientation(self.body)
        else:
            s = self.p.getLinkState(self.body, index, computeForwardKinematics=True)
            pp, pq = s[4], s[5]
        pos, quat = self.p.multiplyTransforms(pp, pq, op, oq)
        return np.array(pos), np.array(quat)

    def link_com_pose(self, link):
        """The inertial frame of the moving link a URDF link belongs to (constraints attach
        there)."""
        index = self.body_link(link)
        if index < 0:
            pos, quat = self.p.getBasePositionAndOrientation(self.body)
            return np.array(pos), np.array(quat)
        s = self.p.getLinkState(self.body, index, computeForwardKinematics=True)
        return np.array(s[0]), np.array(s[1])


class _Frames:
    def __init__(self, root, parent):
        self.root = root
        self.parent = parent          # URDF link -> (surviving link, (xyz, quat) offset)


def _fixed_frames(urdf_path, moving_links):
    """Every URDF link -> the link it survives in after fixed-link merging, and its offset."""
    import xml.etree.ElementTree as ET
    robot = ET.parse(urdf_path).getroot()
    up = {}
    children = set()
    for joint in robot.findall("joint"):
        child = joint.find("child").get("link")
        parent = joint.find("parent").get("link")
        children.add(child)
        origin = joint.find("origin")
        attrs = origin.attrib if origin is not None else {}
        xyz = [float(v) for v in attrs.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in attrs.get("rpy", "0 0 0").split()]
        up[child] = (parent, joint.get("type") == "fixed", xyz,
                     pybullet.getQuaternionFromEuler(rpy))
    links = [element.get("name") for element in robot.findall("link")]
    root = next(name for name in links if name not in children)
    table = {}
    for link in links:
        pos, quat, at = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), link
        while at != root and at not in moving_links:
            parent, fixed, xyz, q = up[at]
            pos, quat = pybullet.multiplyTransforms(xyz, q, pos, quat)
            at = parent
        table[link] = (at, (tuple(pos), tuple(quat)))
    return _Frames(root, table)


class World:
    """The physics client with the robot, the cell (table, marks, floor) and the objects."""

    def __init__(self, cell, gui=False, physics_rate=240.0, robot_urdf: Optional[str] = None,
                 solver_iterations=60, renderer: Optional[str] = "egl"):
        """renderer: 'egl' (OpenGL off-screen, Mesa's llvmpipe when there is no GPU; several
        times faster than 'tiny', pybullet's CPU rasteriser), 'tiny', or None (no camera)."""
        self.cell = cell
        self.dt = 1.0 / float(physics_rate)
        self.time = 0.0
        self.gui = gui
        with quiet_stdout():
            self.p = PhysicsClient(pybullet.GUI if gui else pybullet.DIRECT)
        if gui:
            self.p.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0)
            self.p.resetDebugVisualizerCamera(1.6, 150, -35, (0.65, 0.0, -0.1))
            renderer = "gui" if renderer else None
        elif renderer == "egl":
            # Must be loaded before the first body, or the renderer never sees the bodies.
            renderer = "egl" if self._load_egl() else "tiny"
        elif renderer not in (None, "tiny"):
            raise ValueError(f"unknown renderer {renderer!r} (egl, tiny)")
        self.renderer = renderer
        self.p.setGravity(0, 0, -9.81)
        self.p.setPhysicsEngineParameter(fixedTimeStep=self.dt,
                                         numSolverIterations=solver_iterations,
                                         deterministicOverlappingPairs=1)
        self._tmp = tempfile.mkdtemp(prefix="iropro-sim-")
        self.robot = Robot(self.p, robot_urdf or ROBOT_URDF)
        cell_path = self._write("workcell.urdf", model.workcell_urdf(cell))
        self.cell_body = self.p.loadURDF(cell_path, useFixedBase=True)
        self.p.changeDynamics(self.cell_body, -1, lateralFriction=TABLE_FRICTION)
        self._object_urdf = {}
        for name, t in cell.object_types.items():
            mesh = None
            if name == "roof":
                mesh = self._write("roof.obj", model.roof_obj(t.size))
            self._object_urdf[name] = self._write(f"{name}.urdf",
                                                  model.object_urdf(name, t.size, t.color, mesh))
        self.objects: Dict[str, SimObject] = {}
        self.boards: Dict[str, int] = {}

    def _load_egl(self):
        import pkgutil
        loader = pkgutil.get_loader("eglRenderer")
        plugin = -1
        if loader is not None:
            with quiet_stdout():
                plugin = self.p.loadPlugin(loader.get_filename(), "_eglRendererPlugin")
        if plugin < 0:
            log.warning("pybullet's EGL renderer did not load (is libegl1/libegl-mesa0 installed?);"
                        " the camera falls back to the slower TinyRenderer")
            return False
        return True

    def _write(self, name, text):
        path = os.path.join(self._tmp, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return path

    def close(self):
        if self.p is not None:
            self.p.disconnect()
            self.p = None
        shutil.rmtree(self._tmp, ignore_errors=True)

    # -- objects ------------------------------------------------------------------------------
    def add_object(self, name, type_name, position, yaw=0.0) -> SimObject:
        t = self.cell.object_types[type_name]
        quat = self.p.getQuaternionFromEuler((0, 0, yaw))
        body = self.p.loadURDF(self._object_urdf[type_name], basePosition=list(position),
                               baseOrientation=quat, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        # A small collision margin: Bullet pads convex meshes (the roof) by ~3 mm by default,
        # and the claw would close on a roof wider than the roof; with no margin at all, ray
        # tests (the suction cup's seal test) pass through the object.
        self.p.changeDynamics(body, -1, lateralFriction=OBJECT_FRICTION, spinningFriction=0.001,
                              rollingFriction=0.0, restitution=0.0, collisionMargin=OBJECT_MARGIN)
        obj = SimObject(name, type_name, body, tuple(t.size), tuple(t.color))
        self.objects[name] = obj
        return obj

    def add_board(self, name, center, size, thickness, yaw, bottom) -> int:
        """A fixed plank (a shelf board) lying on the table: static, so it never slides."""
        half = [size[0] / 2.0, size[1] / 2.0, thickness / 2.0]
        shape = self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        visual = self.p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half,
                                          rgbaColor=list(BOARD_COLOR) + [1.0])
        body = self.p.createMultiBody(0.0, shape, visual,
                                      [center[0], center[1], bottom + thickness / 2.0],
                                      self.p.getQuaternionFromEuler((0, 0, yaw)))
        self.p.changeDynamics(body, -1, lateralFriction=TABLE_FRICTION)
        self.boards[name] = body
        return body

    def remove_boards(self):
        for body in self.boards.values():
            self.p.removeBody(body)
        self.boards = {}

    def remove_objects(self):
        for obj in self.objects.values():
            self.p.removeBody(obj.body)
        self.objects = {}

    def object_pose(self, name):
        pos, quat = self.p.getBasePositionAndOrientation(self.objects[name].body)
        return np.array(pos), np.array(quat)

    def object_by_body(self, body) -> Optional[SimObject]:
        for obj in self.objects.values():
            if obj.body == body:
                return obj
        return None

    def step(self):
        self.p.stepSimulation()
        self.time += self.dt
