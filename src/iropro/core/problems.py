"""Checked edits of planning problems: initial state from perception, corrections, goals.

Like editing, every operation returns a NEW Problem or raises CoreError saying why. A problem's
objects are the typed landmarks of a detection (unknown objects are kept as landmarks, so they
stay visible, but left out of the PDDL until the user gives them a type); its initial state is
the detected facts, which the user may correct; its goal is what the user asks for.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Callable, List

from ..domain import (KIND_OBJECT, UNKNOWN_TYPE, DomainError, Predicate, Problem, Vocabulary,
                      WorldState)
from . import language
from .editing import contradictions
from .errors import CoreError

INIT = "init"
GOAL = "goal"


@dataclass
class ProblemEdit:
    problem: Problem
    message: str
    warnings: List[str] = field(default_factory=list)


def problem_from_state(name: str, domain: str, state: WorldState) -> ProblemEdit:
    """A problem whose objects and initial state are a (perceived) world state."""
    prob = Problem(name, domain)
    warnings = []
    for n, lm in state.landmarks.items():
        prob.landmarks[n] = copy.copy(lm)
        if lm.type == UNKNOWN_TYPE:
            warnings.append(f"{n} has an unknown type and is left out of the problem until you "
                            f"set its type")
            continue
        prob.objects[n] = lm.type
    prob.init = [f for f in state.facts if all(a in prob.objects for a in f.args)]
    return ProblemEdit(prob, f"{name}: {len(prob.objects)} objects, {len(prob.init)} initial "
                             f"facts", warnings)


class ProblemEditor:
    """static_facts: (landmarks) -> [(fact, reason)], the workcell's type rules (thin, flat,
    stackable), used to update the facts of an object whose type the user corrects."""

    def __init__(self, vocabulary: Vocabulary, static_facts: Callable, static_predicates=None):
        self.vocabulary = vocabulary
        self.static_facts = static_facts
        self.static_predicates = set(static_predicates or ("thin", "flat", "stackable"))

    # ---- detection ----------------------------------------------------------------------------
    def redetect(self, problem: Problem, state: WorldState) -> ProblemEdit:
        """New objects and initial state from a detection; the goal is kept where it still
        names objects that exist."""
        edit = problem_from_state(problem.name, problem.domain, state)
        new = edit.problem
        for g in problem.goal:
            if all(a in new.objects for a in g.args):
                new.goal.append(g)
            else:
                gone = [a for a in g.args if a not in new.objects]
                edit.warnings.append(f"goal '{self.vocabulary.english(g)}' dropped: "
                                     f"{', '.join(gone)} is no longer detected")
        return edit

    # ---- reading ------------------------------------------------------------------------------
    def literal(self, problem: Problem, given) -> Predicate:
        lit = language.read_literal(self.vocabulary, given)
        lit = language.to_objects(lit, problem.objects, f"problem {problem.name}")
        try:
            self.vocabulary.check(lit, problem.objects)
        except DomainError as exc:
            raise CoreError(f"{problem.name}: {exc}") from None
        return lit

    # ---- initial state ------------------------------------------------------------------------
    def add_init(self, problem: Problem, given) -> ProblemEdit:
        lit = self.literal(problem, given)
        say = self.vocabulary.english
        new = copy.deepcopy(problem)
        if lit.negated:
            # "posB is not clear": under the closed world, that means removing "posB is clear"
            pos = lit.positive()
            if pos not in new.init:
                raise CoreError(f"'{say(lit)}' is already so: '{say(pos)}' is not in the initial "
                                f"state")
            new.init.remove(pos)
            return ProblemEdit(new, f"removed '{say(pos)}' from the initial state, so "
                                    f"'{say(lit)}'")
        if lit in new.init:
            raise CoreError(f"'{say(lit)}' is already in the initial state")
        problems = contradictions(self.vocabulary, new.init + [lit], ground=True)
        if problems:
            raise CoreError(f"refused: the initial state would contradict itself: "
                            f"{'; '.join(problems)}. Delete the fact it contradicts first")
        new.init.append(lit)
        return ProblemEdit(new, f"added '{say(lit)}' to the initial state")

    def remove_init(self, problem: Problem, given) -> ProblemEdit:
        lit = self.literal(problem, given).positive()
        say = self.vocabulary.english
        if lit not in problem.init:
            raise CoreError(f"'{say(lit)}' is not in the initial state of {problem.name}")
        new = copy.deepcopy(problem)
        new.init.remove(lit)
        return ProblemEdit(new, f"removed '{say(lit)}' from the initial state")

    # ---- goal ---------------------------------------------------------------------------------
    def add_goal(self, problem: Problem, given) -> ProblemEdit:
        lit = self.literal(problem, given)
        say = self.vocabulary.english
        if lit in problem.goal:
            raise CoreError(f"'{say(lit)}' is already in the goal")
        problems = contradictions(self.vocabulary, problem.goal + [lit], ground=True)
        if problems:
            raise CoreError(f"refused: the goal would contradict itself: {'; '.join(problems)}")
        new = copy.deepcopy(problem)
        new.goal.append(lit)
        warnings = []
        if WorldState(facts=new.init).holds(lit):
            warnings.append(f"'{say(lit)}' is already true initially")
        return ProblemEdit(new, f"added goal '{say(lit)}'", warnings)

    def remove_goal(self, problem: Problem, given) -> ProblemEdit:
        lit = self.literal(problem, given)
        say = self.vocabulary.english
        if lit not in problem.goal:
            have = "; ".join(say(g) for g in problem.goal) or "none"
            raise CoreError(f"'{say(lit)}' is not in the goal of {problem.name} (goal: {have})")
        new = copy.deepcopy(problem)
        new.goal.remove(lit)
        return ProblemEdit(new, f"removed goal '{say(lit)}'")

    # ---- object types -------------------------------------------------------------------------
    def set_object_type(self, problem: Problem, name: str, new_type: str) -> ProblemEdit:
        types = self.vocabulary.types
        known = {n.lower(): n for n in list(problem.objects) + list(problem.landmarks)}
        obj = known.get(language.strip(name).lower())
        if obj is None:
            raise CoreError(f"'{name}' is not an object of {problem.name} (objects: "
                            f"{', '.join(problem.objects) or 'none'})")
        if new_type not in types:
            raise CoreError(f"unknown type '{new_type}' (known: {', '.join(types.depth_order())})")
        lm = problem.landmarks.get(obj)
        if lm is not None and lm.kind == KIND_OBJECT and not types.is_a(new_type, "object"):
            raise CoreError(f"{obj} is a perceived object: its type must be object or one of its "
                            f"subtypes ({', '.join(types.descendants('object'))}), not {new_type}")
        old = problem.objects.get(obj, UNKNOWN_TYPE)
        if old == new_type:
            raise CoreError(f"{obj} is already {_a(new_type)}")
        new = copy.deepcopy(problem)
        new.objects[obj] = new_type
        if lm is not None:
            new.landmarks[obj].type = new_type
        # facts that came from the old type's rules go; the new type's rules apply
        new.init = [f for f in new.init
                    if not (f.name in self.static_predicates and obj in f.args)]
        landmarks = [l for n, l in new.landmarks.items() if n in new.objects]
        for f, _ in self.static_facts(landmarks):
            if obj in f.args and f not in new.init:
                new.init.append(f)
        bad = []
        for section, lits in ((INIT, new.init), (GOAL, new.goal)):
            for lit in lits:
                if obj in lit.args:
                    try:
                        self.vocabulary.check(lit, new.objects)
                    except DomainError as exc:
                        bad.append(f"{'initial fact' if section == INIT else 'goal'}: {exc}")
        if bad:
            raise CoreError(f"cannot make {obj} {_a(new_type)}: {'; '.join(bad)}. Delete "
                            f"{'that fact' if len(bad) == 1 else 'those facts'} first")
        return ProblemEdit(new, f"{obj} is now {_a(new_type)} (was {old}); its thin/flat/"
                                f"stackable facts follow the {new_type} rules")


def _a(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word
