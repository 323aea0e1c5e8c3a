"""Names that stay: detections matched to the objects the robot already knows.

Perception names objects afresh in every frame (obj1, obj2 ... left to right); the robot's
actions, problems and plans name them for good. ObjectTracker keeps a record of every object
it has named (type, where it was last seen or put, its size, how many objects it stood on) and
matches each new detection to that record as one assignment problem: the cheapest one-to-one
pairing of detections with known objects, or with "new". A pair costs its distance (3-D: what
an object stands on changes its height), plus a penalty when the number of objects under it
differs, and is refused outright beyond the distance a type allows. After the robot moved an
object, the world model says where (follow()), so the object is matched where it was put, not
where it was taken from.

What is left over is reported, with where: a detection that matches nothing known is a new
object; a known object that was on the table at the last detection and matches no detection is
missing. Names are never reused: a new object gets the next number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..domain import KIND_OBJECT, UNKNOWN_TYPE, Landmark

INFEASIBLE = 1e6


@dataclass
class TrackedObject:
    name: str
    perceived_type: str
    position: Tuple[float, float, float]
    type_override: str = ""          # set by the user ("change type to"), kept across detections
    size: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    level: int = 0                   # objects under it (0: on the table or a position)
    support: str = ""                # what it stands on, when known
    present: bool = True             # seen at the last detection (or put there since)


@dataclass(frozen=True)
class Observation:
    """One detection as the tracker sees it."""
    type: str
    position: Tuple[float, float, float]
    size: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    level: int = 0                   # objects under it, as perception reads the pile


@dataclass
class Matching:
    names: List[str]                                  # one per detection, in order
    new: List[int] = field(default_factory=list)      # detections given a new name
    missing: List[str] = field(default_factory=list)  # known objects that no detection took
    moved: Dict[str, float] = field(default_factory=dict)   # name -> metres from its record


def solve_assignment(cost: Sequence[Sequence[float]]) -> List[int]:
    """Minimum-cost assignment of rows to distinct columns (rows <= columns): the column of each
    row. The Hungarian method with potentials (O(n^2 m)); a scene has a few dozen objects."""
    n = len(cost)
    if n == 0:
        return []
    m = len(cost[0])
    if m < n:
        raise ValueError("more rows than columns")
    u = [0.0] * (n + 1)
    v = [0.0] * (m + 1)
    p = [0] * (m + 1)          # p[j]: row assigned to column j (1-based; 0 = none)
    way = [0] * (m + 1)
    for i in range(1, n + 1):
        p[0] = i
        j0 = 0
        minv = [math.inf] * (m + 1)
        used = [False] * (m + 1)
        while True:
            used[j0] = True
            i0 = p[j0]
            delta = math.inf
            j1 = 0
            for j in range(1, m + 1):
                if used[j]:
                    continue
                cur = cost[i0 - 1][j - 1] - u[i0] - v[j]
                if cur < minv[j]:
                    minv[j] = cur
                    way[j] = j0
                if minv[j] < delta:
                    delta = minv[j]
                    j1 = j
            for j in range(m + 1):
                if used[j]:
                    u[p[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while True:
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
            if j0 == 0:
                break
    out = [0] * n
    for j in range(1, m + 1):
        if p[j]:
            out[p[j] - 1] = j - 1
    return out


def supports_from_boxes(objects: Sequence[Landmark], tolerance: float = 0.015) -> Dict[str, str]:
    """object -> the object it stands on, from upright boxes alone: its bottom within tolerance
    of the other's top, its centre over the other's footprint (the nearest such, if several)."""
    out: Dict[str, str] = {}
    for o in objects:
        bottom = o.position[2] - o.size[2] / 2.0
        best = None
        for s in objects:
            if s is o or abs(s.position[2] + s.size[2] / 2.0 - bottom) > tolerance:
                continue
            d = math.hypot(o.position[0] - s.position[0], o.position[1] - s.position[1])
            if d <= 0.5 * max(s.size[0], s.size[1]) and (best is None or d < best[0]):
                best = (d, s.name)
        if best is not None:
            out[o.name] = best[1]
    return out


class ObjectTracker:
    """Keeps object names stable across detections (see the module docstring).

    match_distance: how far (m) a detection may be from where a known object of its type was
    last seen or put and still be it: an object a person moved by hand keeps its name when no
    other object of its type is closer (a cube gone from posA and a cube new on posC are one
    cube moved, reported in Matching.moved). unknown_match_distance: the
    same for detections without a type, whose type says nothing about which object they are.
    retype_distance: a detection of another known type only takes a name this close (a misread
    type, not another object). new_cost: what a new name costs, in metres of distance.
    """

    def __init__(self, prefix: str = "obj", unknown_match_distance: float = 0.05,
                 match_distance: float = 0.6, retype_distance: float = 0.02,
                 level_cost: float = 0.03, new_cost: float = 0.6):
        self.prefix = prefix
        self.unknown_match_distance = unknown_match_distance
        self.match_distance = match_distance
        self.retype_distance = retype_distance
        self.level_cost = level_cost
        self.new_cost = new_cost
        self.known: Dict[str, TrackedObject] = {}
        self.next_index = 1

    # ---- matching -----------------------------------------------------------------------------
    def cost(self, obs: Observation, k: TrackedObject) -> float:
        d = math.dist(obs.position, k.position)
        typed = obs.type != UNKNOWN_TYPE and k.perceived_type != UNKNOWN_TYPE
        if typed and obs.type != k.perceived_type:
            if d > self.retype_distance:
                return INFEASIBLE
            d += 0.5 * self.new_cost
        elif not typed and d > self.unknown_match_distance:
            return INFEASIBLE
        elif d > self.match_distance:
            return INFEASIBLE
        return d + self.level_cost * abs(obs.level - k.level)

    def match(self, detections: Sequence, among: Optional[Iterable[str]] = None) -> Matching:
        """Names for detections (Observation, or (type, position) pairs), in order.

        among: only these known names may be given (the objects known to be on the table, e.g.
        at the start of a demonstration); other remembered objects are left out, so an object
        carried to where a remembered one was last seen keeps its own name."""
        obs = [d if isinstance(d, Observation) else Observation(d[0], tuple(d[1]))
               for d in detections]
        allowed = None if among is None else set(among)
        candidates = [k for n, k in self.known.items() if allowed is None or n in allowed]
        n, m = len(obs), len(candidates)
        # columns: the known objects, then one "new" column per detection
        cost = []
        for i, o in enumerate(obs):
            row = [self.cost(o, k) for k in candidates]
            row += [self.new_cost if j == i else INFEASIBLE for j in range(n)]
            cost.append(row)
        columns = solve_assignment(cost) if n else []
        result = Matching([""] * n)
        taken = set()
        for i, col in enumerate(columns):
            if col < m and cost[i][col] < INFEASIBLE:
                k = candidates[col]
                result.names[i] = k.name
                taken.add(k.name)
                d = math.dist(obs[i].position, k.position)
                if d > 0.03:
                    result.moved[k.name] = d
        for i, o in enumerate(obs):
            if not result.names[i]:
                name = self._new_name()
                self.known[name] = TrackedObject(name, o.type, tuple(o.position))
                result.names[i] = name
                result.new.append(i)
        result.missing = [k.name for k in candidates if k.present and k.name not in taken]
        for k in self.known.values():
            k.present = k.name in result.names
        for name, o in zip(result.names, obs):
            k = self.known[name]
            k.position = tuple(float(v) for v in o.position)
            if o.type != UNKNOWN_TYPE or k.perceived_type == UNKNOWN_TYPE:
                k.perceived_type = o.type
            if o.size:
                k.size = tuple(float(v) for v in o.size)
            k.level = o.level
        return result

    def assign(self, detections: Sequence, among: Optional[Iterable[str]] = None) -> List[str]:
        """The names of match() only."""
        return self.match(detections, among).names

    def _new_name(self) -> str:
        while f"{self.prefix}{self.next_index}" in self.known:
            self.next_index += 1
        name = f"{self.prefix}{self.next_index}"
        self.next_index += 1
        return name

    # ---- what the robot did --------------------------------------------------------------------
    def override_type(self, name: str, type_name: str) -> None:
        if name in self.known:
            self.known[name].type_override = type_name

    def merge(self, keep: str, other: str) -> None:
        """`other` was `keep` seen again (told by a source that knows, e.g. where the robot put
        it): keep's name takes other's perceived type, place and size, other is forgotten."""
        if keep == other or other not in self.known or keep not in self.known:
            return
        seen = self.known.pop(other)
        k = self.known[keep]
        k.perceived_type, k.position, k.size = seen.perceived_type, seen.position, seen.size
        k.level, k.support, k.present = seen.level, seen.support, seen.present

    def follow(self, landmarks: Iterable[Landmark],
               supports: Optional[Dict[str, str]] = None) -> None:
        """Move known objects to where a model (the mental model) says they are now. supports:
        object -> what it stands on in that model; without it, read from the boxes (a box whose
        bottom is on another's top, over it, stands on it)."""
        lms = [lm for lm in landmarks if lm.kind == KIND_OBJECT]
        if supports is None:
            supports = supports_from_boxes(lms)
        for lm in lms:
            if lm.name in self.known:
                k = self.known[lm.name]
                k.position = tuple(lm.position)
                k.present = True
        for lm in lms:
            if lm.name not in self.known:
                continue
            level, below, seen = 0, supports.get(lm.name, ""), {lm.name}
            while below in supports and below not in seen:
                seen.add(below)
                level += 1
                below = supports[below]
            if below in self.known and below not in seen:
                level += 1
            self.known[lm.name].level = level
            self.known[lm.name].support = supports.get(lm.name, "")

    def forget(self) -> None:
        self.known.clear()
        self.next_index = 1

    # ---- persistence (names must survive a restart of the node) --------------------------------
    def to_dict(self) -> dict:
        return {"next_index": self.next_index,
                "known": [{"name": k.name, "perceived_type": k.perceived_type,
                           "position": list(k.position), "type_override": k.type_override,
                           "size": list(k.size), "level": k.level, "support": k.support,
                           "present": k.present}
                          for k in self.known.values()]}

    def load_dict(self, data: dict) -> None:
        self.next_index = int(data.get("next_index", 1))
        self.known = {}
        for k in data.get("known", []):
            self.known[k["name"]] = TrackedObject(
                k["name"], k["perceived_type"], tuple(k["position"]), k.get("type_override", ""),
                tuple(k.get("size", (0.0, 0.0, 0.0))), int(k.get("level", 0)),
                k.get("support", ""), bool(k.get("present", True)))
