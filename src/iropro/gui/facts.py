"""Which facts a menu may offer: only well-typed ones, over the names the user can mean.

rviz menus cannot take typed text, so every fact a user may add is listed. Listing only facts
the vocabulary accepts (right arity, each argument's type a subtype of the predicate's) keeps the
menus short and means a click never produces an "ill-typed" refusal; facts already present (or
whose negation is present: negate that one instead) are left out too.
"""
from __future__ import annotations

import itertools
from typing import Dict, Iterable, List, Mapping, Sequence

from ..domain import ActionModel, Predicate, UNKNOWN_TYPE, Vocabulary


def well_typed_atoms(vocabulary: Vocabulary, type_of: Mapping[str, str]) -> List[Predicate]:
    """Every positive atom over the given names (name -> type) that the vocabulary accepts.

    Names of an unknown type take part in nothing (the core refuses facts about them until the
    user sets their type). A name never appears twice in one atom: "obj is on obj" is never
    meant, and the core refuses it.
    """
    types = vocabulary.types
    known = {n: t for n, t in type_of.items() if t != UNKNOWN_TYPE and t in types}
    out = []
    for d in vocabulary.predicates.values():
        choices = [[n for n, t in known.items() if types.is_a(t, want)] for want in d.param_types]
        for args in itertools.product(*choices):
            if len(set(args)) == len(args):
                out.append(Predicate(d.name, tuple(args)))
    return out


def addable(candidates: Iterable[Predicate], present: Iterable[Predicate],
            negations: bool = True) -> List[Predicate]:
    """Candidates (and, with negations, their negated forms) not present in either polarity."""
    taken = {p.positive() for p in present}
    out = []
    for atom in candidates:
        if atom in taken:
            continue
        out.append(atom)
        if negations:
            out.append(atom.negate())
    return out


def condition_choices(vocabulary: Vocabulary, action: ActionModel, section: str) -> List[Predicate]:
    """Literals over the action's parameters that can be added to a section (precondition or
    effect): well-typed, not already there in either polarity."""
    present = action.preconditions if section == "precondition" else action.effects
    return addable(well_typed_atoms(vocabulary, action.type_of()), present)


def initial_fact_choices(vocabulary: Vocabulary, objects: Mapping[str, str],
                         init: Sequence[Predicate]) -> List[Predicate]:
    """True facts that can be added to an initial state (closed world: only positive ones)."""
    return addable(well_typed_atoms(vocabulary, objects), init, negations=False)


def goal_choices(vocabulary: Vocabulary, objects: Mapping[str, str],
                 goal: Sequence[Predicate]) -> List[Predicate]:
    return addable(well_typed_atoms(vocabulary, objects), goal)


def by_predicate(literals: Iterable[Predicate]) -> Dict[str, List[Predicate]]:
    """Literals grouped by predicate name, in the order first seen."""
    out: Dict[str, List[Predicate]] = {}
    for lit in literals:
        out.setdefault(lit.name, []).append(lit)
    return out


def parameter_type_choices(vocabulary: Vocabulary, action: ActionModel,
                           parameter: str) -> List[str]:
    """Types a parameter can take with every condition that mentions it still well-typed
    (generalising 'to' from position to element keeps 'to is clear' meaningful; making 'obj' a
    position would not, with 'obj is on from'): what the core would accept, general first."""
    current = action.type_of().get(parameter, "")
    wanted = []
    for lit in list(action.preconditions) + list(action.effects):
        d = vocabulary.predicates.get(lit.name)
        if d is None:
            continue
        wanted += [want for arg, want in zip(lit.args, d.param_types) if arg == parameter]
    return [t for t in vocabulary.types.depth_order()
            if t != current and all(vocabulary.types.is_a(t, w) for w in wanted)]


def retype_choices(vocabulary: Vocabulary, current: str, exclude_root: bool = False) -> List[str]:
    """Types a name may be changed to: every type but its own, general first (the core checks
    that the conditions stay well-typed)."""
    order = vocabulary.types.depth_order()
    if exclude_root:
        order = order[1:]
    return [t for t in order if t != current]
