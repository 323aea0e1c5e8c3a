"""Random table scenes for the perception benchmark and tests: 1 to 6 objects, piles of 2 to 4,
each object turned and shifted a little on the one below, all in the camera's view.

A scene is a pure function of its seed (numpy's PCG64), so a benchmark run, a test and a person
looking at one failure all see the same table. Piles follow physics and the work cell's shapes:
a roof is only ever on top (it has no flat top), a base only at the bottom (it is 11 cm long:
on a cube it would overhang by more than its own weight can hold). Objects are placed by
PlacedObject directly, because the scene file format centres a stacked object on its support;
the simulator then lets the scene settle and its ground truth is what counts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .scene import DROP_GAP, PlacedObject, Scene

# Where piles stand: the part of the table the torso camera sees with the arms at their start
# pose, a little inside the table's edges (x forward, y left, in base).
REGION_X = (0.56, 0.86)
REGION_Y = (-0.42, 0.38)
# m between the footprints of two piles (touching piles of one colour are one object to any
# camera: docs/PERCEPTION.md)
GAP = 0.02
MAX_TURN = math.radians(20.0)   # an object's yaw on the one below: up to this either way
MAX_SHIFT = 0.015           # m: an object's centre off the centre of the one below


@dataclass(frozen=True)
class SceneSpec:
    """What a random scene asks for (kept with the scene, for reports)."""
    seed: int
    piles: Tuple[Tuple[str, ...], ...]      # bottom first


def _pile_types(rng: np.random.Generator, height: int) -> Tuple[str, ...]:
    if height == 1:
        return (str(rng.choice(["cube", "base", "roof"])),)
    bottom = str(rng.choice(["cube", "base"], p=[0.6, 0.4]))
    top = str(rng.choice(["cube", "roof"]))
    middle = ["cube"] * (height - 2)
    return tuple([bottom] + middle + [top])


def _footprint(x: float, y: float, yaw: float, size: Sequence[float]) -> List[Tuple[float, float]]:
    c, s = math.cos(yaw), math.sin(yaw)
    hx, hy = size[0] / 2.0, size[1] / 2.0
    return [(x + c * dx - s * dy, y + s * dx + c * dy)
            for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]


def _radius(objects: Sequence[PlacedObject]) -> float:
    """Half-diagonal reach of a pile's footprints from the bottom object's centre."""
    x0, y0 = objects[0].position[0], objects[0].position[1]
    return max(math.hypot(cx - x0, cy - y0) for o in objects for cx, cy in o.corners())


def random_scene(cell, seed: int, min_objects: int = 1, max_objects: int = 6,
                 stack_probability: float = 0.6, attempts: int = 200) -> Tuple[Scene, SceneSpec]:
    """A scene of min..max objects; piles of 2..4 with probability stack_probability each."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(min_objects, max_objects + 1))
    heights: List[int] = []
    left = n
    while left > 0:
        if left >= 2 and rng.random() < stack_probability:
            h = int(rng.integers(2, min(4, left) + 1))
        else:
            h = 1
        heights.append(h)
        left -= h
    piles = [_pile_types(rng, h) for h in heights]
    placed: List[PlacedObject] = []
    circles: List[Tuple[float, float, float]] = []
    count = 0
    floor = cell.table.height
    for types in piles:
        for _ in range(attempts):
            x = float(rng.uniform(*REGION_X))
            y = float(rng.uniform(*REGION_Y))
            yaw = float(rng.choice([0.0, math.pi / 2.0]) + rng.uniform(-MAX_TURN, MAX_TURN))
            pile: List[PlacedObject] = []
            z = floor
            px, py, pyaw = x, y, yaw
            for level, t in enumerate(types):
                size = tuple(cell.object_types[t].size)
                if level > 0:
                    r = MAX_SHIFT * math.sqrt(float(rng.random()))
                    a = float(rng.uniform(-math.pi, math.pi))
                    px, py = pile[-1].position[0] + r * math.cos(a), \
                        pile[-1].position[1] + r * math.sin(a)
                    pyaw = pile[-1].yaw + float(rng.uniform(-MAX_TURN, MAX_TURN))
                name = f"{t}{count + len(pile) + 1}"
                support = "table" if level == 0 else pile[-1].name
                pile.append(PlacedObject(name, t, (px, py, z + DROP_GAP + size[2] / 2.0), pyaw,
                                         size, support))
                z += DROP_GAP + size[2]
            rad = _radius(pile)
            inside = all(REGION_X[0] - 0.02 <= cx <= REGION_X[1] + 0.02 and
                         REGION_Y[0] - 0.02 <= cy <= REGION_Y[1] + 0.02
                         for o in pile for cx, cy in o.corners())
            apart = all(math.hypot(x - cx, y - cy) >= rad + cr + GAP for cx, cy, cr in circles)
            if inside and apart:
                break
        else:
            break                       # the table is full: fewer piles than asked
        circles.append((x, y, rad))
        placed += pile
        count += len(pile)
    spec = SceneSpec(seed, tuple(tuple(o.type for o in placed if _pile_of(placed, o) == k)
                                 for k in range(len(circles))))
    return Scene(placed, source=f"<random scene {seed}>"), spec


def _pile_of(objects: Sequence[PlacedObject], obj: PlacedObject) -> int:
    """Index of the pile an object belongs to (piles are numbered by their bottom's order)."""
    by_name = {o.name: o for o in objects}
    while obj.support in by_name:
        obj = by_name[obj.support]
    bottoms = [o.name for o in objects if o.support not in by_name]
    return bottoms.index(obj.name)


def settled(sim, scene: Scene, max_tilt_deg: float = 3.0,
            max_shift: float = 0.004) -> Optional[str]:
    """None when every object of the loaded scene stands upright within max_shift of where it
    was put; else what moved (a pile that toppled is no scene to score perception on)."""
    truth = {lm.name: lm for lm in sim.ground_truth()}
    for o in scene:
        lm = truth.get(o.name)
        if lm is None:
            return f"{o.name} is missing"
        x, y, z, w = lm.orientation
        tilt = math.degrees(2.0 * math.asin(min(1.0, math.hypot(x, y))))
        if tilt > max_tilt_deg:
            return f"{o.name} tilted {tilt:.1f} deg"
        d = math.dist(lm.position, o.position)
        if d > max_shift:
            return f"{o.name} moved {d * 1000:.1f} mm"
    return None
