"""Condition inference from one demonstration, exactly as the thesis defines it (7.2.3).

    pre(a)   = O_b - O_a                      facts true before and not after
    eff(a)+  = O_a - O_b                      facts true after and not before
    eff(a)-  = not f, for f in O_b - O_a      facts the action made false
    param(a) = the landmarks these facts mention

then lifted: each landmark becomes a typed variable named by its role in the change, ?obj for
the object whose support changed, ?from for what it stood on, ?to for where it went, otherwise
after the landmark (?posM). The action keeps only variables; the demonstration's bindings
(?obj -> obj1, ...) are stored beside it, so two demonstrations of one action agree on its
parameters (the original system named them after detected landmarks and they disagreed).

A demonstration of moving a base from posA to posC gives the thesis's `move` (chapter 3.3):
    pre  on(?obj, ?from), clear(?to)
    eff  on(?obj, ?to), clear(?from), not on(?obj, ?from), not clear(?to)
("obj is clear" is unchanged by the move, so it is not inferred: the user adds it.)
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

from ..domain import (KEYFRAME_POSE, KIND_OBJECT, ActionModel, Keyframe, Parameter, Predicate,
                      Vocabulary, WorldState)
from .demonstration import BASE, Demonstration
from .errors import CoreError


@dataclass
class Inference:
    action: ActionModel                         # lifted: variables only
    bindings: Dict[str, str]                    # ?obj -> obj1, in parameter order
    notes: List[str] = field(default_factory=list)


def changed_facts(before: WorldState, after: WorldState) -> Tuple[List[Predicate],
                                                                  List[Predicate]]:
    """(pre, eff) over landmark names: the set differences of the thesis."""
    b, a = set(before.facts), set(after.facts)
    pre = sorted(b - a)
    eff = sorted(a - b) + sorted(f.negate() for f in b - a)
    return pre, eff


def _variable(name: str) -> str:
    return "?" + re.sub(r"[^A-Za-z0-9_\-]", "_", name)


def role_names(pre: List[Predicate], eff: List[Predicate]) -> Dict[str, str]:
    """landmark -> variable: ?obj / ?from / ?to for moved objects, the landmark's name otherwise.

    Several moved objects are numbered in name order (?obj, ?obj2 with ?from2, ?to2).
    """
    removed = {(f.args[0], f.args[1]) for f in eff if f.negated and f.name == "on"}
    added = {(f.args[0], f.args[1]) for f in eff if not f.negated and f.name == "on"}
    moved = sorted({o for o, _ in removed} | {o for o, _ in added})
    roles: Dict[str, str] = {}
    used = set()

    def give(landmark, var):
        if landmark in roles:
            return
        base, k = var, 2
        while var in used:
            var, k = f"{base}{k}", k + 1
        roles[landmark] = var
        used.add(var)

    for i, o in enumerate(moved):
        suffix = "" if i == 0 else str(i + 1)
        give(o, "?obj" + suffix)
        for src in sorted(s for obj, s in removed if obj == o):
            give(src, "?from" + suffix)
        for dst in sorted(d for obj, d in added if obj == o):
            give(dst, "?to" + suffix)
    for f in pre + eff:
        for a in f.args:
            give(a, _variable(a))
    return roles


def infer_action(name: str, demo: Demonstration, vocabulary: Vocabulary) -> Inference:
    """The lifted action model of a complete demonstration (refused when nothing changed)."""
    if demo.before is None:
        raise CoreError(f"the demonstration of '{name}' has no before-state: start the "
                        f"demonstration (or detect the preconditions) first")
    if demo.after is None:
        raise CoreError(f"the demonstration of '{name}' has no after-state: stop the "
                        f"demonstration (or detect the effects) first")
    pre, eff = changed_facts(demo.before, demo.after)
    if not pre and not eff:
        raise CoreError(
            f"the demonstration of '{name}' changed nothing the robot can see: the facts before "
            f"and after are the same. Did the object end on a table position (within "
            f"the on-position threshold) or on another object? Detect the effects again, or add "
            f"the conditions by hand")
    roles = role_names(pre, eff)
    types = {**demo.before.type_of(), **demo.after.type_of()}
    params = []
    for landmark, var in sorted(roles.items(), key=lambda kv: _param_order(kv[1])):
        params.append(Parameter(var, types.get(landmark, "element")))
    action = ActionModel(name, params, [p.substitute(roles) for p in pre],
                         [e.substitute(roles) for e in eff], demo.arm)
    var_types = action.type_of()
    for lit in action.preconditions + action.effects:
        vocabulary.check(lit, var_types)
    notes: List[str] = []
    action.keyframes = lift_keyframes(demo, roles, notes)
    bindings = {var: landmark for landmark, var in roles.items()}
    bindings = {p.name: bindings[p.name] for p in params}
    return Inference(action, bindings, notes)


def _param_order(var: str):
    for rank, role in enumerate(("?obj", "?from", "?to")):
        if var.startswith(role) and var[len(role):].isdigit() or var == role:
            return (int(var[len(role):] or 1), rank, var)
    return (99, 9, var)


def lift_keyframes(demo: Demonstration, roles: Dict[str, str], notes: List[str]) -> List[Keyframe]:
    """Keyframe references: bound landmarks -> their variable; table positions stay by name
    (they never move); any other object cannot be bound at execution, so its poses become
    absolute (in base)."""
    out = []
    kinds = dict((n, lm.kind) for n, lm in demo.before.landmarks.items())
    for i, k in enumerate(demo.keyframes):
        if k.kind != KEYFRAME_POSE or k.reference == BASE:
            out.append(k)
            continue
        if k.reference in roles:
            out.append(Keyframe(k.arm, k.kind, roles[k.reference], k.position, k.orientation,
                                k.joint_seed))
        elif kinds.get(k.reference) == KIND_OBJECT:
            absolute = demo.tool_poses[i]
            notes.append(f"keyframe {i + 1} was relative to {k.reference}, which the action does "
                         f"not mention: it is replayed at the same place in base")
            out.append(Keyframe(k.arm, k.kind, BASE, absolute[0], absolute[1], k.joint_seed))
        else:
            out.append(k)
    return out
