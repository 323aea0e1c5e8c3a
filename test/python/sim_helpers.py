"""Shared helpers for the simulator tests: building simulators and moving arms like a user would."""
import numpy as np

from iropro import workcell
from iropro.sim import scene as scene_mod
from iropro.sim.simulator import DOWN, Simulator

CELL = workcell.load()
TABLE = CELL.table.height


def make_sim(**kw):
    kw.setdefault("camera", False)
    return Simulator(CELL, **kw)


def load(sim, text):
    sim.load_scene(scene_mod.load_text(text, CELL))


def move(sim, arm, xyz, quat=DOWN, speed=0.6):
    """Move the tool to a pose through the trajectory follower; returns the follower's outcome."""
    sim.follow(arm, sim.goal_to_pose(arm, xyz, quat, speed_fraction=speed))
    return sim.run_until_idle(arm)


def pose(sim, name):
    for lm in sim.ground_truth():
        if lm.name == name:
            return np.array(lm.position)
    raise KeyError(name)


def pick(sim, arm, x, y, grasp_z, lift_z=TABLE + 0.2):
    """Open, come down over (x, y), grasp at grasp_z, lift. Returns the gripper state."""
    sim.set_gripper(arm, "open")
    move(sim, arm, (x, y, lift_z))
    move(sim, arm, (x, y, grasp_z))
    sim.set_gripper(arm, "close")
    sim.advance(0.8)
    move(sim, arm, (x, y, lift_z))
    return sim.gripper_state(arm)
