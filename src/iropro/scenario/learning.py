"""Learning an action from a recording through a stack, and checking it on the simulator.

What `rosrun iropro learn_demo` does, as plain steps over a Stack (ros_stack.RosStack, or a
stand-in in unit tests):

1. set the simulated table as the recording found it: its object where the recording grasps it
   (the keyframes of iropro.core.keyframe_extraction say where), nothing else;
2. ask the core to learn (/iropro_core/learn_demo): it detects the scene, re-enacts the
   keyframes, detects again and infers the action;
3. verify (optional): a fresh table with the object on another position than the recorded one,
   a problem whose goal is the object on yet another position, the planner's plan (which must
   use the learned action), execution, and the simulator's ground truth as the judge.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Tuple

from ..domain import Predicate
from .runner import Stack, StackError

LEARN_TIMEOUT = 600.0           # s: a re-enactment takes about a minute of robot time
EXECUTE_TIMEOUT = 600.0
UPRIGHT_TOLERANCE = 0.01        # m: the object's centre this close to resting height


@dataclass
class Verification:
    frm: str
    to: str
    object_error_m: float = float("nan")
    ok: bool = False
    plan: List[str] = field(default_factory=list)
    message: str = ""
    final_xyz: Tuple[float, float, float] = (float("nan"),) * 3
    execution: str = ""             # what the core said of its execution (its own checks)
    corrections: List[str] = field(default_factory=list)   # what the "user" told the core

    def summary(self) -> dict:
        err = None if math.isnan(self.object_error_m) else round(self.object_error_m, 4)
        return {"from": self.frm, "to": self.to, "object_error_m": err, "ok": self.ok,
                "execution": self.execution}


def recorded_places(ext, cell) -> Tuple[str, str]:
    """The table positions the recording took the object from and put it on."""
    def nearest(x, y):
        return min(cell.positions,
                   key=lambda n: math.hypot(cell.positions[n][0] - x, cell.positions[n][1] - y))
    return nearest(*ext.object_pose[:2]), nearest(*ext.release_point[:2])


def choose_route(cell, arm: str, recorded_from: str, recorded_to: str,
                 frm: str = "", to: str = "") -> Tuple[str, str]:
    """A move the recording did not show: from another position than it took the object from,
    to another one than it put it on. The arm's own side first (the right arm works on y < 0),
    then the far position posB, then the rest."""
    names = list(cell.positions)
    side = sorted(names, key=lambda n: cell.positions[n][1] * (1 if arm == "left" else -1),
                  reverse=True)
    if not frm:
        frm = next((n for n in side if n not in (recorded_from, recorded_to, to)),
                   next(n for n in side if n != recorded_from and n != to))
    if not to:
        far = sorted(names, key=lambda n: -cell.positions[n][0])
        to = next((n for n in far + side if n not in (frm, recorded_to)), "")
    if frm not in cell.positions or to not in cell.positions:
        raise ValueError(f"unknown position (positions: {', '.join(names)})")
    if frm == to:
        raise ValueError(f"the verification moves the object from {frm} to {to}: give two "
                         f"different positions")
    return frm, to


START_JOINTS = {"left": (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0),
                "right": (0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0)}


def reach_check(action, cell, kinematics, object_type: str, frm: str, to: str) -> str:
    """Why the learned action cannot move an object from frm to to (the arm reaches no joint
    solution for one of its keyframes), or "" when it can: the execution's own dry run
    (PlanExecutor.plan_step, the same IK) on the verification table, nothing moves."""
    from ..core import geometry
    from ..core.errors import CoreError
    from ..core.execution import ArmDriver, MentalModel, PlanExecutor
    from ..domain import KIND_OBJECT, Landmark, WorldState

    class Still(ArmDriver):
        def joints(self, arm):
            return list(START_JOINTS[arm])

    x, y = cell.positions[frm]
    size = cell.object_types[object_type].size
    z = cell.table.height + cell.pad_size[2] + size[2] / 2.0
    obj = Landmark("obj", KIND_OBJECT, object_type, (x, y, z), geometry.yaw_quaternion(0.0),
                   size)
    state = WorldState(cell.position_landmarks() + [obj])
    names = [p.name for p in action.parameters]
    bindings = {}
    for n in names:
        bindings[n] = "obj" if n.startswith("?obj") else frm if n.startswith("?from") else \
            to if n.startswith("?to") else n[1:]
    ex = PlanExecutor(None, cell.vocabulary(), kinematics, Still(), None)
    ex._label = f"{frm} -> {to}"
    try:
        ex.plan_step(action, bindings, MentalModel(state), {"obj": to}, ["obj"])
    except CoreError as exc:
        return str(exc)
    return ""


def reachable_route(cell, arm, action, kinematics, object_type, recorded_from, recorded_to):
    """The first move (in choose_route's order of preference) that the recording did not show
    and the arm can do; with what was tried. (None, tried) when none can be done."""
    tried = []
    names = list(cell.positions)
    side = sorted(names, key=lambda n: cell.positions[n][1] * (1 if arm == "left" else -1),
                  reverse=True)
    far = sorted(names, key=lambda n: -cell.positions[n][0])
    routes = []
    for frm in side:
        if frm == recorded_from:
            continue
        for to in far + side:
            if to in (frm, recorded_to) or (frm, to) in routes:
                continue
            routes.append((frm, to))
    for frm, to in routes:
        why = reach_check(action, cell, kinematics, object_type, frm, to)
        tried.append((frm, to, why))
        if not why:
            return (frm, to), tried
    return None, tried


def recorded_scene_yaml(ext, name: str = "") -> str:
    x, y, _, yaw = ext.object_pose
    name = name or f"{ext.object_type}1"
    return (f"objects:\n  - name: {name}\n    type: {ext.object_type}\n    x: {x:.4f}\n"
            f"    y: {y:.4f}\n    yaw: {yaw:.4f}\n")


def verify_scene_yaml(object_type: str, frm: str, name: str = "") -> str:
    return (f"objects:\n  - name: {name or object_type + '1'}\n    type: {object_type}\n"
            f"    at: {frm}\n")


class Learner:
    """The steps above against a stack; say() gets one line per step for a person."""

    def __init__(self, stack: Stack, cell, say: Callable[[str], None] = lambda s: None):
        self.stack = stack
        self.cell = cell
        self.say = say

    def fresh_table(self, scene_yaml: str) -> None:
        """Arms at the start pose, grippers open, then the scene (a simulator only)."""
        reset = getattr(self.stack, "reset_sim", None)
        if reset is not None:
            reset()
        self.stack.load_scene(scene_yaml)

    def set_recorded_scene(self, ext) -> None:
        x, y, _, yaw = ext.object_pose
        self.say(f"setting the table as the recording found it: a {ext.object_type} at "
                 f"({x:.3f}, {y:.3f}), yaw {math.degrees(yaw):.0f} deg")
        self.fresh_table(recorded_scene_yaml(ext))

    def learn(self, path: str, name: str = "", object_type: str = ""):
        self.say(f"learning from {path} (the robot re-enacts the recording)")
        return self.stack.core("learn_demo", timeout=LEARN_TIMEOUT, path=path, name=name,
                               object_type=object_type)

    def verify(self, action: str, object_type: str, frm: str, to: str,
               problem: str = "") -> Verification:
        v = Verification(frm, to)
        problem = problem or f"verify-{action}-{int(time.time())}"
        try:
            self.say(f"verifying {action}: a {object_type} on {frm}, goal: on {to}")
            self.fresh_table(verify_scene_yaml(object_type, frm))
            self._ok(self.stack.core("add_problem", problem=problem), "add_problem")
            r = self._ok(self.stack.core("detect_initial_state", problem=problem, timeout=60.0),
                         "detect_initial_state")
            # what perception saw, typed or not: an object of unknown type is no PDDL object
            # of the problem, but it is on the table and its type can be said (as in the GUI)
            objects = [o for o in r.state.landmarks if o.kind == "object"]
            if len(objects) != 1:
                raise StackError(f"perception sees {len(objects)} objects on the verification "
                                 f"table ({', '.join(o.name for o in objects) or 'none'}), not "
                                 f"the one {object_type}")
            obj = objects[0].name
            if objects[0].type != object_type:
                # the person who put it there knows what it is, and says so (as in the GUI)
                self._ok(self.stack.core("change_object_type", target=problem, name=obj,
                                         type=object_type), "change_object_type")
                v.corrections.append(f"perception saw {obj} as {objects[0].type or 'unknown'}: "
                                     f"its type was set to {object_type}")
                self.say(v.corrections[-1])
            goal = Predicate("on", (obj, to))
            self._ok(self.stack.core("add_goal", target=problem, fact=goal), "add_goal")
            s = self._ok(self.stack.core("solve", problem=problem, timeout=60.0), "solve")
            v.plan = [f"{st.action}({', '.join(st.args)})" for st in s.result.steps]
            if not s.result.steps:
                raise StackError(f"no plan: {s.result.message}; hints: "
                                 f"{'; '.join(s.result.hints) or 'none'}")
            used = {st.action for st in s.result.steps}
            if action not in used:
                raise StackError(f"the plan ({'; '.join(v.plan)}) does not use {action}")
            self.say(f"plan: {'; '.join(v.plan)}")
            state, res = self.stack.execute(problem, True, EXECUTE_TIMEOUT,
                                            lambda text: None)
            truth = self.stack.ground_truth()
            if len(truth) != 1:
                raise StackError(f"the simulator has {len(truth)} objects after execution")
            final = truth[0]
            v.final_xyz = tuple(round(float(c), 4) for c in final.position)
            px, py = self.cell.positions[to]
            v.object_error_m = math.hypot(final.position[0] - px, final.position[1] - py)
            rest = self.cell.table.height + self.cell.object_types[object_type].size[2] / 2.0
            upright = abs(final.position[2] - rest) <= UPRIGHT_TOLERANCE
            near = v.object_error_m <= self.cell.perception["on_position_threshold"]
            # judged on the simulator's ground truth: the object on the goal, upright; what the
            # core said of its own execution (its perception check) is reported beside it
            v.ok = near and upright
            how = getattr(res, "message", "") or state
            v.execution = state if state == "succeeded" else f"{state}: {how}"
            v.message = (f"execution {state}: {how}; the {object_type} ends at "
                         f"({v.final_xyz[0]:.3f}, {v.final_xyz[1]:.3f}, {v.final_xyz[2]:.3f}), "
                         f"{v.object_error_m * 100:.1f} cm from {to}'s centre"
                         f"{'' if upright else ', not upright on the table'}")
        except StackError as exc:
            v.message = str(exc)
        self.say(("verified: " if v.ok else "NOT verified: ") + v.message)
        return v

    @staticmethod
    def _ok(res, what):
        if not getattr(res, "success", False):
            raise StackError(f"{what} refused: {getattr(res, 'message', '')}")
        return res


def keyframes_summary(ext) -> List[Dict]:
    """The learned keyframes as the JSON line lists them (what, when, relative to what)."""
    out = []
    for s in ext.steps:
        if s.candidate is None:
            out.append({"step": s.kind, "t": round(s.time, 2), "line": s.line,
                        "gripper": s.gripper_command})
        else:
            c = s.candidate
            out.append({"step": c.kind, "t": round(c.time, 2), "line": c.line,
                        "relative_to": c.role,
                        "tool_xyz": [round(v, 4) for v in c.tool[0]]})
    return out


def result_json(ext, response=None, verification: Optional[Verification] = None,
                refusal: str = "", message: str = "") -> dict:
    """The last line of learn_demo --json."""
    action = getattr(response, "action", None) if response is not None else None
    learned = response is not None and getattr(response, "success", False)
    out = {
        "action": action.name if learned else None,
        "arm": (action.arm if learned else (ext.arm if ext is not None else None)),
        "keyframes": keyframes_summary(ext) if ext is not None and learned else [],
        "preconditions": [_pddl(p) for p in action.preconditions] if learned else [],
        "effects": [_pddl(p) for p in action.effects] if learned else [],
        "verified": verification.summary() if verification is not None else None,
    }
    if refusal or message:
        out["refusal"] = refusal
        out["message"] = message
    return out


def _pddl(p) -> str:
    inner = f"({' '.join([p.name] + list(p.args))})"
    return f"(not {inner})" if p.negated else inner
