"""Plain English for people who do not read PDDL: facts, actions, plan steps, states; and back.

Plan steps are described from what the action DOES (its effects), not from a canned sentence per
action name: an action that takes ?obj off ?from and puts it on ?to reads "move obj1 from posA
to posB" whatever the user called it; an action with other effects reads as its effects.
"""
from __future__ import annotations

from typing import Iterable, List, Mapping, Optional, Sequence, Union

from ..domain import ActionModel, DomainError, Predicate, Problem, Vocabulary, WorldState
from .errors import CoreError

Literal = Union[Predicate, str]


def strip(name: str) -> str:
    return name[1:] if name.startswith("?") else name


def fact(vocabulary: Vocabulary, literal: Predicate) -> str:
    return vocabulary.english(literal)


def facts(vocabulary: Vocabulary, literals: Iterable[Predicate]) -> List[str]:
    return [vocabulary.english(literal) for literal in literals]


def and_list(items: Sequence[str]) -> str:
    items = list(items)
    if not items:
        return "nothing"
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + " and " + items[-1]


def describe_action(vocabulary: Vocabulary, action: ActionModel) -> List[str]:
    params = ", ".join(f"{strip(p.name)} ({p.type})" for p in action.parameters)
    poses = sum(1 for k in action.keyframes if k.kind == "pose")
    grips = len(action.keyframes) - poses
    lines = [f"{action.name}({params}) on the {action.arm} arm: {poses} poses, "
             f"{grips} gripper steps"]
    lines.append("when: " + ("; ".join(facts(vocabulary, action.preconditions))
                             or "always (no preconditions)"))
    lines.append("then: " + ("; ".join(facts(vocabulary, action.effects))
                             or "nothing changes (no effects)"))
    return lines


def step_text(vocabulary: Vocabulary, action: ActionModel, args: Sequence[str]) -> str:
    """One plan step in English, derived from the action's effects."""
    mapping = action.bind(args)
    effects = [e.substitute(mapping) for e in action.effects]
    taken = {f.args[0]: f.args[1] for f in effects if f.negated and f.name == "on"}
    put = {f.args[0]: f.args[1] for f in effects if not f.negated and f.name == "on"}
    moved = [o for o in put if o in taken] + [o for o in put if o not in taken]
    if moved:
        parts = []
        for o in moved:
            if o in taken:
                parts.append(f"{o} from {taken[o]} to {put[o]}")
            else:
                parts.append(f"{o} onto {put[o]}")
        return f"{action.name} " + " and ".join(parts)
    if effects:
        return f"{action.name} {' '.join(args)}: makes " + and_list(facts(vocabulary, effects))
    return f"{action.name} {' '.join(args)} (changes nothing)"


def describe_state(vocabulary: Vocabulary, state: WorldState,
                   with_reasons: bool = False) -> List[str]:
    out = []
    for f in state.facts:
        line = vocabulary.english(f)
        if with_reasons and state.reason(f):
            line += f"  ({state.reason(f)})"
        out.append(line)
    return out


def describe_problem(vocabulary: Vocabulary, problem: Problem) -> List[str]:
    objs = ", ".join(f"{n} ({t})" for n, t in problem.objects.items())
    lines = [f"problem {problem.name}: {objs or 'no objects'}"]
    lines.append("initially: " + ("; ".join(facts(vocabulary, problem.init)) or "nothing"))
    lines.append("goal: " + ("; ".join(facts(vocabulary, problem.goal)) or "no goal yet"))
    return lines


# --------------------------------------------------------------------------------------------
# Reading literals the user gives (a Predicate or English) against a set of names
# --------------------------------------------------------------------------------------------
def read_literal(vocabulary: Vocabulary, given: Literal) -> Predicate:
    if isinstance(given, Predicate):
        return given
    text = (given or "").strip()
    if not text:
        raise CoreError("no fact given: say it like 'obj is clear' or 'obj1 is on posA'")
    if text.startswith("("):
        try:
            return Predicate.parse(text)
        except DomainError as exc:
            raise CoreError(str(exc)) from None
    try:
        return vocabulary.parse_english(text)
    except DomainError as exc:
        raise CoreError(str(exc)) from None


def to_parameters(literal: Predicate, action: ActionModel,
                  bindings: Optional[Mapping[str, str]] = None) -> Predicate:
    """Map the names in a literal to the action's variables: 'obj' or '?obj' -> ?obj; a landmark
    the demonstration bound ('obj1') -> its variable. Anything else is refused."""
    params = {p.name.lower(): p.name for p in action.parameters}
    by_landmark = {v.lower(): k for k, v in (bindings or {}).items()}
    out = []
    for a in literal.args:
        key = a.lower()
        if key in params:
            out.append(params[key])
        elif "?" + key in params:
            out.append(params["?" + key])
        elif key in by_landmark and by_landmark[key] in {p.name for p in action.parameters}:
            out.append(by_landmark[key])
        else:
            names = ", ".join(strip(p.name) for p in action.parameters) or "none"
            bound = ", ".join(f"{v} is {strip(k)}" for k, v in (bindings or {}).items())
            raise CoreError(f"'{strip(a)}' is not a parameter of {action.name} (its parameters: "
                            f"{names}{'; in its demonstration ' + bound if bound else ''})")
    return Predicate(literal.name, tuple(out), literal.negated)


def to_objects(literal: Predicate, names: Iterable[str], where: str) -> Predicate:
    """Map names in a ground literal to declared object names, whatever their case."""
    known = {n.lower(): n for n in names}
    out = []
    for a in literal.args:
        n = known.get(strip(a).lower())
        if n is None:
            raise CoreError(f"'{strip(a)}' is not an object of {where} (objects: "
                            f"{', '.join(known.values()) or 'none: detect the initial state'})")
        out.append(n)
    return Predicate(literal.name, tuple(out), literal.negated)
