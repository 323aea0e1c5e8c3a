"""JSON-ready dicts for everything the core keeps: the database rows and the export bundle.

Facts are written as PDDL literals ("(on ?obj ?to)"), which a person can read in the bundle.
Readers take a `where` object with .error(field, message) -> Exception (yamlio.YamlDoc gives
file:line: field: message for a bundle; Located gives "source: field: message" for a database
row), so a bad field is reported by its path, never as a KeyError.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional

from ..domain import (KEYFRAME_GRIPPER, KEYFRAME_POSE, ActionModel, DomainError, Keyframe,
                      Landmark, Parameter, PlanStep, Predicate, Problem, WorldState)
from .demonstration import Demonstration
from .errors import CoreError
from .hints import Hint
from .solving import Solution


class Located:
    """A `where` for data without line numbers (a database row)."""

    def __init__(self, source: str):
        self.source = source

    def error(self, field, message):
        return CoreError(f"{self.source}: {field}: {message}" if field else
                         f"{self.source}: {message}")


def _get(where, d, key, path, kind=None, default=None, required=True):
    field = f"{path}.{key}" if path else key
    if not isinstance(d, dict):
        raise where.error(path, "must be a mapping")
    if key not in d:
        if required:
            raise where.error(field, "missing field")
        return default
    v = d[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if kind is not None and (not isinstance(v, kind) or
                             (isinstance(v, bool) and bool not in kinds)):
        names = {str: "string", list: "list", dict: "mapping", (int, float): "number",
                 bool: "true or false"}
        raise where.error(field, f"must be a {names.get(kind, getattr(kind, '__name__', kind))}, "
                                 f"got {type(v).__name__}")
    return v


def _numbers(where, v, path, n):
    if not isinstance(v, list) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
            for x in v):
        raise where.error(path, f"must be a list of {n} numbers, got {v!r}")
    return tuple(float(x) for x in v)


# ---- facts ----------------------------------------------------------------------------------
def literal_from(where, text, path) -> Predicate:
    if not isinstance(text, str):
        raise where.error(path, f"must be a PDDL literal such as \"(on obj1 posA)\", got {text!r}")
    try:
        return Predicate.parse(text)
    except DomainError as exc:
        raise where.error(path, str(exc)) from None


def literals_from(where, d, key, path) -> List[Predicate]:
    items = _get(where, d, key, path, list, [], required=False)
    return [literal_from(where, t, f"{path}.{key}[{i}]" if path else f"{key}[{i}]")
            for i, t in enumerate(items)]


# ---- landmarks and states -------------------------------------------------------------------
def landmark_to(lm: Landmark) -> dict:
    return {"name": lm.name, "kind": lm.kind, "type": lm.type, "position": list(lm.position),
            "orientation": list(lm.orientation), "size": list(lm.size), "color": list(lm.color),
            "frame": lm.frame, "point_count": lm.point_count}


def landmark_from(where, d, path) -> Landmark:
    try:
        return Landmark(_get(where, d, "name", path, str), _get(where, d, "kind", path, str),
                        _get(where, d, "type", path, str),
                        _numbers(where, _get(where, d, "position", path), f"{path}.position", 3),
                        _numbers(where, _get(where, d, "orientation", path, default=[0, 0, 0, 1],
                                             required=False), f"{path}.orientation", 4),
                        _numbers(where, _get(where, d, "size", path), f"{path}.size", 3),
                        _numbers(where, _get(where, d, "color", path, default=[.5, .5, .5, 1],
                                             required=False), f"{path}.color", 4),
                        _get(where, d, "frame", path, str, "base", required=False),
                        int(_get(where, d, "point_count", path, (int, float), 0, required=False)))
    except DomainError as exc:
        raise where.error(path, str(exc)) from None


def state_to(s: Optional[WorldState]) -> Optional[dict]:
    if s is None:
        return None
    return {"landmarks": [landmark_to(lm) for lm in s.landmarks.values()],
            "facts": [{"fact": f.pddl(), "reason": s.reason(f)} for f in s.facts]}


def state_from(where, d, path) -> Optional[WorldState]:
    if d is None:
        return None
    lms = [landmark_from(where, x, f"{path}.landmarks[{i}]")
           for i, x in enumerate(_get(where, d, "landmarks", path, list))]
    s = WorldState()
    for lm in lms:
        try:
            s.add_landmark(lm)
        except DomainError as exc:
            raise where.error(f"{path}.landmarks", str(exc)) from None
    for i, f in enumerate(_get(where, d, "facts", path, list)):
        p = f"{path}.facts[{i}]"
        lit = literal_from(where, _get(where, f, "fact", p), f"{p}.fact")
        if lit.negated:
            raise where.error(f"{p}.fact", "a state lists only true facts")
        s.add(lit, str(_get(where, f, "reason", p, str, "", required=False)))
    return s


# ---- actions --------------------------------------------------------------------------------
def keyframe_to(k: Keyframe) -> dict:
    d = {"arm": k.arm, "kind": k.kind}
    if k.kind == KEYFRAME_POSE:
        d.update(reference=k.reference, position=list(k.position),
                 orientation=list(k.orientation), joint_seed=list(k.joint_seed))
    else:
        d.update(command=k.gripper_command, gripper_position=k.gripper_position)
    return d


def keyframe_from(where, d, path) -> Keyframe:
    arm = _get(where, d, "arm", path, str)
    kind = _get(where, d, "kind", path, str)
    try:
        if kind == KEYFRAME_POSE:
            seed = _get(where, d, "joint_seed", path, list, [], required=False)
            return Keyframe(arm, kind, _get(where, d, "reference", path, str),
                            _numbers(where, _get(where, d, "position", path), f"{path}.position",
                                     3),
                            _numbers(where, _get(where, d, "orientation", path),
                                     f"{path}.orientation", 4),
                            _numbers(where, seed, f"{path}.joint_seed", len(seed)))
        if kind == KEYFRAME_GRIPPER:
            return Keyframe(arm, kind, gripper_command=_get(where, d, "command", path, str),
                            gripper_position=float(_get(where, d, "gripper_position", path,
                                                        (int, float), 0.0, required=False)))
    except DomainError as exc:
        raise where.error(path, str(exc)) from None
    raise where.error(f"{path}.kind", f"must be pose or gripper, got '{kind}'")


def action_to(a: ActionModel) -> dict:
    return {"name": a.name, "arm": a.arm,
            "parameters": [{"name": p.name, "type": p.type} for p in a.parameters],
            "preconditions": [p.pddl() for p in a.preconditions],
            "effects": [e.pddl() for e in a.effects],
            "keyframes": [keyframe_to(k) for k in a.keyframes]}


def action_from(where, d, path) -> ActionModel:
    params = []
    for i, p in enumerate(_get(where, d, "parameters", path, list)):
        pp = f"{path}.parameters[{i}]"
        name = _get(where, p, "name", pp, str)
        if not name.startswith("?"):
            raise where.error(f"{pp}.name", f"a parameter is a variable such as ?obj, got "
                                            f"'{name}'")
        params.append(Parameter(name, _get(where, p, "type", pp, str)))
    arm = _get(where, d, "arm", path, str, "left", required=False)
    if arm not in ("left", "right"):
        raise where.error(f"{path}.arm", f"must be left or right, got '{arm}'")
    return ActionModel(_get(where, d, "name", path, str), params,
                       literals_from(where, d, "preconditions", path),
                       literals_from(where, d, "effects", path), arm,
                       [keyframe_from(where, k, f"{path}.keyframes[{i}]") for i, k in
                        enumerate(_get(where, d, "keyframes", path, list, [], required=False))])


# ---- demonstrations -------------------------------------------------------------------------
def demonstration_to(demo: Demonstration, bindings: Dict[str, str]) -> dict:
    return {"action": demo.action, "arm": demo.arm, "before": state_to(demo.before),
            "after": state_to(demo.after), "keyframes": [keyframe_to(k) for k in demo.keyframes],
            "tool_poses": [None if p is None else [list(p[0]), list(p[1])]
                           for p in demo.tool_poses],
            "held": list(demo.held), "notes": list(demo.notes), "started": demo.started,
            "stopped": demo.stopped, "bindings": dict(bindings)}


def demonstration_from(where, d, path):
    """-> (Demonstration, bindings)"""
    demo = Demonstration(_get(where, d, "action", path, str), _get(where, d, "arm", path, str))
    demo.before = state_from(where, d.get("before"), f"{path}.before")
    demo.after = state_from(where, d.get("after"), f"{path}.after")
    demo.keyframes = [keyframe_from(where, k, f"{path}.keyframes[{i}]")
                      for i, k in enumerate(_get(where, d, "keyframes", path, list))]
    poses = _get(where, d, "tool_poses", path, list, [None] * len(demo.keyframes),
                 required=False)
    if len(poses) != len(demo.keyframes):
        raise where.error(f"{path}.tool_poses", "needs one entry per keyframe")
    demo.tool_poses = [None if p is None else
                       (_numbers(where, p[0], f"{path}.tool_poses[{i}][0]", 3),
                        _numbers(where, p[1], f"{path}.tool_poses[{i}][1]", 4))
                       for i, p in enumerate(poses)]
    demo.held = [str(h) for h in _get(where, d, "held", path, list, [""] * len(demo.keyframes),
                                      required=False)]
    demo.notes = [str(n) for n in _get(where, d, "notes", path, list, [], required=False)]
    demo.started = float(_get(where, d, "started", path, (int, float), 0.0, required=False))
    demo.stopped = float(_get(where, d, "stopped", path, (int, float), 0.0, required=False))
    bindings = _get(where, d, "bindings", path, dict, {}, required=False)
    return demo, {str(k): str(v) for k, v in bindings.items()}


# ---- problems and plans ---------------------------------------------------------------------
def problem_to(p: Problem) -> dict:
    return {"name": p.name, "domain": p.domain,
            "objects": [[n, t] for n, t in p.objects.items()],
            "init": [f.pddl() for f in p.init], "goal": [g.pddl() for g in p.goal],
            "landmarks": [landmark_to(lm) for lm in p.landmarks.values()]}


def problem_from(where, d, path) -> Problem:
    p = Problem(_get(where, d, "name", path, str),
                _get(where, d, "domain", path, str, "iropro", required=False))
    for i, o in enumerate(_get(where, d, "objects", path, list)):
        if not (isinstance(o, list) and len(o) == 2 and all(isinstance(x, str) for x in o)):
            raise where.error(f"{path}.objects[{i}]", f"must be [name, type], got {o!r}")
        if o[0] in p.objects:
            raise where.error(f"{path}.objects[{i}]", f"object '{o[0]}' is declared twice")
        p.objects[o[0]] = o[1]
    p.init = literals_from(where, d, "init", path)
    p.goal = literals_from(where, d, "goal", path)
    for i, x in enumerate(_get(where, d, "landmarks", path, list, [], required=False)):
        lm = landmark_from(where, x, f"{path}.landmarks[{i}]")
        p.landmarks[lm.name] = lm
    return p


def solution_to(s: Solution) -> dict:
    return {"problem": s.problem, "outcome": s.outcome, "message": s.message,
            "steps": [{"action": st.action, "args": list(st.args), "text": st.text}
                      for st in s.steps],
            "hints": [{"kind": h.kind, "text": h.text} for h in s.hints],
            "warnings": list(s.warnings), "seconds": s.seconds,
            "expanded_states": s.expanded_states}


def solution_from(where, d, path) -> Solution:
    s = Solution(_get(where, d, "problem", path, str), _get(where, d, "outcome", path, str),
                 _get(where, d, "message", path, str, "", required=False))
    for i, st in enumerate(_get(where, d, "steps", path, list, [], required=False)):
        sp = f"{path}.steps[{i}]"
        s.steps.append(PlanStep(_get(where, st, "action", sp, str),
                                tuple(str(a) for a in _get(where, st, "args", sp, list)),
                                _get(where, st, "text", sp, str, "", required=False)))
    for i, h in enumerate(_get(where, d, "hints", path, list, [], required=False)):
        hp = f"{path}.hints[{i}]"
        s.hints.append(Hint(_get(where, h, "kind", hp, str), _get(where, h, "text", hp, str)))
    s.warnings = [str(w) for w in _get(where, d, "warnings", path, list, [], required=False)]
    s.seconds = float(_get(where, d, "seconds", path, (int, float), 0.0, required=False))
    s.expanded_states = int(_get(where, d, "expanded_states", path, (int, float), 0,
                                 required=False))
    return s


# ---- a demonstration in progress (so a restart resumes it) ----------------------------------
def recorder_to(recorder) -> Optional[dict]:
    if recorder.demo is None:
        return None
    return {"demo": demonstration_to(recorder.demo, {}),
            "landmarks": [landmark_to(lm) for lm in recorder._landmarks.values()],
            "held": {arm: [name, [list(map(float, row)) for row in offset]]
                     for arm, (name, offset) in recorder._held.items()}}


def recorder_from(recorder, data: Optional[dict], where=None) -> None:
    import numpy as np
    recorder.abort()
    if not data:
        return
    where = where or Located("database: session.recorder")
    demo, _ = demonstration_from(where, data["demo"], "demo")
    recorder.demo = demo
    recorder._landmarks = {lm.name: lm for lm in
                           (landmark_from(where, x, f"landmarks[{i}]")
                            for i, x in enumerate(data.get("landmarks", [])))}
    recorder._held = {arm: (v[0], np.array(v[1], dtype=float))
                      for arm, v in data.get("held", {}).items()}
