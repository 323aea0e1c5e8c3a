"""Replaying a demonstration recorded on the real Baxter into the simulator.

A recording (shared/data/demos/*.csv) holds time, the seven joints of each arm and both gripper
columns. The replay puts one object of the demonstrated type where the gripper first grasps
(forward kinematics of the recorded joints), streams the joints and gripper columns into the
simulated robot, and reports where the grasps and releases were and where the object ended.

Calibration: the real cell's table height was measured by perception in every session, and
the recordings disagree with any single height by a few centimetres (the claw's fingertips go
down to z -0.19 .. -0.21, while the suction cup touches a 4 cm base at -0.12 .. -0.135, i.e. a
table at -0.16 .. -0.175). So the replay, like the original system, puts the table where the
recording says it was: under the lowest fingertip of the claw's grasps, or 4 cm (a base) below
the cup's lowest rim point when it first took hold. The height used is part of the report.
"""
from __future__ import annotations

import math
import os
import time as _time
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from .. import recording
from .. import workcell as workcell_mod
from ..kinematics import rotation_matrix
from ..recording import CLAW_CLOSED_BELOW, MIN_EVENT_GAP, SUCTION_OFF_AT, Event  # noqa: F401
from ..yamlio import InputError
from . import model, scene as scene_mod

# Where the gripper's lowest point is sought (s, relative to a grasp): the claw closes on an
# object it has been lowered around; the cup must touch the object while the vacuum is on.
CLAW_WINDOW = (-1.5, 0.5)
SUCTION_WINDOW = (0.0, 1.0)
CLAW_TABLE_CLEARANCE = 0.001    # m between the lowest fingertip and the table
SUCTION_PRESS = 0.002           # m the cup's lowest rim point reaches into the object's top
SETTLE_AFTER = 1.0              # s simulated after the last sample
CUP_RADIUS = model.VACUUM_CUP_RADIUS
PINCH_ABOVE_ENDPOINT = 0.015    # m: the claw's soft tips are centred this far up the fingers

ACTIONS = {"move-electric-roof": ("left", "roof"), "move-vacuum-base": ("right", "base")}


@dataclass
class Demo:
    path: str
    times: np.ndarray                   # (N,) seconds from the first sample
    joints: Dict[str, np.ndarray]       # arm -> (N, 7) s0 .. w2
    gripper: Dict[str, np.ndarray]      # arm -> (N,)
    arm: str                            # the demonstrating arm
    object_type: str


def load_demo(path) -> Demo:
    """Read a recording (iropro.recording: bad files raise InputError naming file, line and
    column)."""
    rec = recording.read_csv(path)
    arm, obj = _demonstrated(path, rec.gripper)
    return Demo(path, rec.times, rec.joints, rec.gripper, arm, obj)


def _demonstrated(path, gripper):
    name = os.path.basename(path)
    for action, (arm, obj) in ACTIONS.items():
        if action in name:
            return arm, obj
    # Not named after a known action: the arm whose gripper did something.
    active = [a for a in ("left", "right") if _closed(a, gripper[a]).any()]
    if len(active) != 1:
        raise InputError(path, None, "", "cannot tell which arm demonstrated (the name has no "
                                         f"{' or '.join(ACTIONS)}, and {len(active)} grippers "
                                         "acted)")
    return active[0], ("roof" if active[0] == "left" else "base")


def _closed(arm, column):
    return recording.closed("claw" if arm == "left" else "suction", column)


def gripper_events(demo: Demo, arm: Optional[str] = None) -> List[Event]:
    """Grasps and releases of an arm's gripper column, ignoring flickers shorter than
    MIN_EVENT_GAP."""
    arm = arm or demo.arm
    rec = recording.Recording(demo.path, demo.times, demo.joints, demo.gripper)
    return recording.gripper_events(rec, arm, "claw" if arm == "left" else "suction")


class DemoReplay:
    """One recording replayed into a headless (or GUI) simulator."""

    def __init__(self, demo: Demo, cell=None, gui=False, physics_rate=240.0):
        from .simulator import Simulator          # late: keeps load_demo light
        self.demo = demo
        self.cell = cell or workcell_mod.load()
        self.events = gripper_events(demo)
        if not any(e.kind == "grasp" for e in self.events):
            raise InputError(demo.path, None, f"{demo.arm}_gripper", "the gripper never grasps")
        self.sim = Simulator(self.cell, gui=gui, physics_rate=physics_rate, camera=False)
        self.table_z = self._calibrate_table()
        self._place_table(self.table_z)

    def close(self):
        self.sim.close()

    # -- calibration ----------------------------------------------------------------------------
    def _lowest_points(self, index_range):
        """Lowest point (z) of the demonstrating gripper over samples: the claw's fingertips
        (posing the simulated robot) or the suction cup's rim (from the tool frame)."""
        sim, arm = self.sim, self.demo.arm
        lows = []
        for k in index_range:
            q = self.demo.joints[arm][k]
            if arm == "left":
                sim.robot.reset_arm(arm, q)
                sim.grippers[arm].reset(float(np.clip(self.demo.gripper[arm][k], 0, 100)))
                lows.append(min(sim.world.p.getAABB(sim.robot.body,
                                                    sim.robot.body_link(finger))[0][2]
                                for finger in sim.grippers[arm].fingers))
            else:
                pos, quat = sim.kinematics[arm].fk(q)
                axis_z = rotation_matrix(quat)[2, 2]
                rim_drop = CUP_RADIUS * math.sqrt(max(0.0, 1.0 - axis_z * axis_z))
                lows.append(pos[2] - rim_drop)
        return np.array(lows)

    def _window(self, event, window=CLAW_WINDOW):
        t = self.demo.times
        lo, hi = event.time + window[0], event.time + window[1]
        return np.flatnonzero((t >= lo) & (t <= hi))

    def _calibrate_table(self):
        grasps = [e for e in self.events if e.kind == "grasp"]
        h = self.cell.object_types[self.demo.object_type].size[2]
        if self.demo.arm == "left":
            lows = [self._lowest_points(self._window(e)).min() for e in grasps]
            z = min(lows) - CLAW_TABLE_CLEARANCE
        else:
            lowest = self._lowest_points(self._window(grasps[0], SUCTION_WINDOW)).min()
            z = lowest + SUCTION_PRESS - h
        return float(z)

    def _place_table(self, z):
        """Move the cell (table, marks, floor) so that the table top is at z."""
        dz = z - self.cell.table.height
        p = self.sim.world.p
        pos, quat = p.getBasePositionAndOrientation(self.sim.world.cell_body)
        p.resetBasePositionAndOrientation(self.sim.world.cell_body, (pos[0], pos[1], pos[2] + dz),
                                          quat)

    # -- where the object goes ----------------------------------------------------------------
    def grasp_pose(self, event: Event):
        """(x, y, yaw) for the object at a grasp: under the claw's pinch point or the cup."""
        kin = self.sim.kinematics[self.demo.arm]
        k = event.index
        if self.demo.arm == "right":
            w = self._window(event, SUCTION_WINDOW)
            k = int(w[np.argmin(self._lowest_points(w))])
        pos, quat = kin.fk(self.demo.joints[self.demo.arm][k])
        R = rotation_matrix(quat)
        if self.demo.arm == "left":
            pos = pos - PINCH_ABOVE_ENDPOINT * R[:, 2]
        jaw = R[:, 1]
        yaw = math.atan2(jaw[1], jaw[0])     # the object's x (a roof's 4 cm) across the jaw
        return float(pos[0]), float(pos[1]), yaw

    def tool_xyz(self, index):
        pos, _ = self.sim.kinematics[self.demo.arm].fk(self.demo.joints[self.demo.arm][index])
        return [round(float(v), 4) for v in pos]

    # -- the replay ---------------------------------------------------------------------------
    def run(self, speed=0.0, name="obj"):
        """Replay; speed K paces it at K x real time (0: as fast as possible)."""
        demo, sim = self.demo, self.sim
        first = next(e for e in self.events if e.kind == "grasp")
        x, y, yaw = self.grasp_pose(first)
        size = self.cell.object_types[demo.object_type].size
        z = self.table_z + scene_mod.DROP_GAP + size[2] / 2.0
        for arm in ("left", "right"):
            sim.set_arm_joints(arm, demo.joints[arm][0])
        sim.grippers["left"].reset(float(np.clip(demo.gripper["left"][0], 0, 100)))
        sim.grippers["right"].reset()
        sim.world.remove_objects()
        sim.world.add_object(name, demo.object_type, (x, y, z), yaw)

        # The claw column is where the fingers were (they stall on an object), not what the
        # person asked for: while it reads closed, the person had pressed "close".
        claw_closed = _closed("left", demo.gripper["left"])
        claw_command = np.where(claw_closed, 0.0, np.clip(demo.gripper["left"], 0.0, 100.0))
        suction_on = _closed("right", demo.gripper["right"])
        t, n = demo.times, len(demo.times)
        k = 0
        start_wall = _time.monotonic()
        start_sim = sim.time
        took_hold = 0
        was_holding = False
        end = t[-1] + SETTLE_AFTER
        while True:
            now = sim.time - start_sim
            if now > end:
                break
            while k + 1 < n and t[k + 1] <= now:
                k += 1
            j = min(k + 1, n - 1)
            s = 0.0 if j == k or t[j] <= t[k] else min(1.0, (now - t[k]) / (t[j] - t[k]))
            for arm in ("left", "right"):
                q = demo.joints[arm][k] + s * (demo.joints[arm][j] - demo.joints[arm][k])
                sim.command_arm(arm, q)
            sim.grippers["left"].command(claw_command[k])
            sim.grippers["right"].command(bool(suction_on[k]))
            sim.step()
            holding = sim.grippers[demo.arm].holding
            took_hold += int(holding and not was_holding)
            was_holding = holding
            if speed > 0:
                ahead = (sim.time - start_sim) / speed - (_time.monotonic() - start_wall)
                if ahead > 0.002:
                    _time.sleep(ahead)
        final, _ = sim.world.object_pose(name)
        return {
            "grasps": [{"t": round(e.time, 3), "gripper_xyz": self.tool_xyz(e.index)}
                       for e in self.events if e.kind == "grasp"],
            "releases": [{"t": round(e.time, 3), "gripper_xyz": self.tool_xyz(e.index)}
                         for e in self.events if e.kind == "release"],
            "object_final_xyz": [round(float(v), 4) for v in final],
            "arm": demo.arm,
            "object_type": demo.object_type,
            "table_z": round(self.table_z, 4),
            "sim_grasps": took_hold,
        }
