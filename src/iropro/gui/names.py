"""Names for new, copied and renamed actions and problems, made up because rviz cannot take text.

The original GUI numbered new things (action1, problem1, ...: the activity logs show it); the
study's participants then renamed actions after what they did and with which gripper
(move-vacuum, move-grip, roofgrip). New things are numbered the same way, copies are "X-copy",
and renaming offers names built from what the action does, so the user picks instead of types.
Every name follows the core's rule: one word of letters, digits, '-' and '_', starting with a
letter. Names compare ignoring case, as the core does.
"""
from __future__ import annotations

import re
from typing import Iterable, List, Optional, Sequence

from ..domain import ActionModel, Problem

NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
GRIPPER_WORDS = {"claw": "grip", "suction": "vacuum"}


def _taken(existing: Iterable[str]):
    return {n.lower() for n in existing}


def numbered(prefix: str, existing: Iterable[str]) -> str:
    """prefix1, prefix2, ...: the first one not taken."""
    taken = _taken(existing)
    k = 1
    while f"{prefix}{k}".lower() in taken:
        k += 1
    return f"{prefix}{k}"


def unique(name: str, existing: Iterable[str]) -> str:
    """name, or name2, name3, ... when it is taken."""
    taken = _taken(existing)
    if name.lower() not in taken:
        return name
    k = 2
    while f"{name}{k}".lower() in taken:
        k += 1
    return f"{name}{k}"


def copy_name(name: str, existing: Iterable[str]) -> str:
    """'move' -> 'move-copy' (then move-copy2, ...)."""
    return unique(f"{name}-copy", existing)


def _word(text: str) -> str:
    w = re.sub(r"[^A-Za-z0-9_-]+", "-", text).strip("-")
    return w if w and w[0].isalpha() else ("x" + w if w else "")


def action_verb(action: ActionModel) -> Optional[str]:
    """What the action does, from its effects: move (off one element onto another), stack
    (onto something that is an object parameter), place, pick; None when it changes nothing."""
    types = action.type_of()
    put = [e for e in action.effects if e.name == "on" and not e.negated and len(e.args) == 2]
    taken = [e for e in action.effects if e.name == "on" and e.negated and len(e.args) == 2]
    if put:
        dest_type = types.get(put[0].args[1], "")
        if dest_type not in ("position", "element", ""):
            return "stack"
        return "move" if taken else "place"
    if taken:
        return "pick"
    return None


def action_name_suggestions(action: ActionModel, gripper: str, existing: Sequence[str],
                            limit: int = 4) -> List[str]:
    """Names after what the action does, how and on what, e.g. move-vacuum, move-base-vacuum.

    gripper is the arm's kind (claw or suction). Names already taken (other than the action's
    own) are made unique with a number; the action's current name is never suggested.
    """
    others = [n for n in existing if n.lower() != action.name.lower()]
    tool = GRIPPER_WORDS.get(gripper, gripper or "arm")
    verb = action_verb(action)
    moved = None
    if verb:
        put = [e for e in action.effects if e.name == "on" and len(e.args) == 2]
        if put:
            t = action.type_of().get(put[0].args[0], "")
            moved = t if t not in ("object", "element", "") else None
    raw = []
    if verb:
        raw += [f"{verb}-{tool}"]
        if moved:
            raw += [f"{verb}-{moved}-{tool}", f"{verb}-{moved}"]
        raw += [f"{verb}-{action.arm}"]
    else:
        raw += [f"{tool}-action", f"{action.arm}-{tool}"]
    out: List[str] = []
    for r in raw:
        name = unique(_word(r), others + out)
        if name and NAME_RE.match(name) and name.lower() != action.name.lower() \
                and name not in out:
            out.append(name)
        if len(out) >= limit:
            break
    return out


def problem_name_suggestions(problem: Problem, existing: Sequence[str],
                             limit: int = 3) -> List[str]:
    """Names after the goal ('obj1-on-posB', 'obj1-on-posB-and-more'), then a number."""
    others = [n for n in existing if n.lower() != problem.name.lower()]
    raw = []
    if problem.goal:
        g = problem.goal[0]
        words = ([] if not g.negated else ["not"]) + [g.args[0], g.name] + list(g.args[1:])
        first = "-".join(_word(w) for w in words if w)
        raw.append(first if len(problem.goal) == 1 else f"{first}-and-more")
        if len(problem.goal) > 1:
            raw.append(f"goal-{len(problem.goal)}-facts")
    raw.append(numbered("task", others))
    out: List[str] = []
    for r in raw:
        name = unique(_word(r), others + out)
        if name and NAME_RE.match(name) and name.lower() != problem.name.lower():
            out.append(name)
        if len(out) >= limit:
            break
    return out


def recording_group(path: str) -> str:
    """The action a recording's file name says (the study's names: move-vacuum-base)."""
    from ..core.keyframe_extraction import action_name_for
    return action_name_for(path)


def recording_title(path: str) -> str:
    """A recording's menu title: its file name, the study's long ids shortened."""
    import os
    stem = os.path.splitext(os.path.basename(path))[0]
    stem = re.sub(r"-interop-traj", "", stem)
    stem = re.sub(r"-[0-9a-f]{24}", "", stem)
    folder = os.path.basename(os.path.dirname(path))
    return f"{stem} ({folder})" if folder else stem
