"""Why there is no plan: hints computed from the model, each pointing at the fix.

The thesis's debug menu helped users most when it said what to change (7.3.1). Each hint here is
found by a check over the domain and the problem, not picked from a list of sentences:

    goal_true          every goal fact already holds initially
    contradictory_goal two goal facts cannot hold together
    unknown_object     a detected object has no type, so it is not in the problem
    unusable_object    an object whose type no parameter of any action accepts
    unreachable_goal   a goal fact that no action's effect can make true (and that is not
                       already so); with the parameter type that blocks it, or the effect to add
    impossible_precondition
                       a precondition never true initially that no action makes true
    planner            the planner's own hint material (relaxed-unreachable goals, actions whose
                       preconditions can never hold), put into English
"""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from typing import List, Sequence

from ..domain import (UNKNOWN_TYPE, Domain, DomainError, Predicate, Problem, TypeHierarchy,
                      Vocabulary, WorldState)
from . import language
from .editing import contradictions

GOAL_TRUE = "goal_true"
CONTRADICTORY_GOAL = "contradictory_goal"
UNKNOWN_OBJECT = "unknown_object"
UNUSABLE_OBJECT = "unusable_object"
UNREACHABLE_GOAL = "unreachable_goal"
IMPOSSIBLE_PRECONDITION = "impossible_precondition"
PLANNER = "planner"
NO_ACTIONS = "no_actions"


@dataclass(frozen=True)
class Hint:
    kind: str
    text: str


def common_ancestor(types: TypeHierarchy, a: str, b: str) -> str:
    up = types.ancestors(b)
    for t in types.ancestors(a):
        if t in up:
            return t
    return types.root


def _accepts(types: TypeHierarchy, param_type: str, object_type: str) -> bool:
    return object_type in types and param_type in types and types.is_a(object_type, param_type)


def _overlap(types: TypeHierarchy, a: str, b: str) -> bool:
    """Can one thing be both an a and a b? (one type under the other)"""
    return types.is_a(a, b) or types.is_a(b, a)


class HintFinder:
    def __init__(self, vocabulary: Vocabulary):
        self.vocabulary = vocabulary
        self.types = vocabulary.types

    def say(self, lit: Predicate) -> str:
        return self.vocabulary.english(lit)

    def find(self, domain: Domain, problem: Problem, unreachable_goals: Sequence[str] = (),
             impossible_actions: Sequence[str] = ()) -> List[Hint]:
        hints: List[Hint] = []
        init = WorldState(facts=problem.init)
        if not domain.actions:
            hints.append(Hint(NO_ACTIONS, "no action has been taught yet: add an action and "
                                          "demonstrate it"))
        if problem.goal and all(init.holds(g) for g in problem.goal):
            hints.append(Hint(GOAL_TRUE, "the goal is already true: "
                              + language.and_list([f"'{self.say(g)}'" for g in problem.goal])
                              + " hold initially, so there is nothing to do. Change the goal, or "
                                "detect the initial state again if the objects have moved"))
        for why in contradictions(self.vocabulary, problem.goal, ground=True):
            hints.append(Hint(CONTRADICTORY_GOAL, f"the goal contradicts itself: {why}. Delete "
                                                  f"one of those goal facts"))
        for name, lm in problem.landmarks.items():
            if name not in problem.objects and lm.type == UNKNOWN_TYPE:
                hints.append(Hint(UNKNOWN_OBJECT, f"{name}'s type is unknown, so the planner does "
                                                  f"not know it exists: set its type"))
        if domain.actions:
            hints += self._unusable_objects(domain, problem)
            hints += self._unreachable_goals(domain, problem, init)
            hints += self._impossible_preconditions(domain, problem)
        hints += self._planner_material(unreachable_goals, impossible_actions, hints)
        return hints

    # ---- objects ------------------------------------------------------------------------------
    def _unusable_objects(self, domain: Domain, problem: Problem) -> List[Hint]:
        out = []
        params = [(a, p) for a in domain.actions for p in a.parameters]
        in_goal = {x for g in problem.goal for x in g.args}
        for name in sorted(problem.objects, key=lambda n: (n not in in_goal, n)):
            t = problem.objects[name]
            if t not in self.types or any(_accepts(self.types, p.type, t) for _, p in params):
                continue
            if not params:
                # no action takes parameters (none taught yet, or one whose demonstration
                # failed): there is nothing to generalise, only something to teach
                out.append(Hint(UNUSABLE_OBJECT,
                                f"no action can use {name} ({_a(t)}): no action has parameters "
                                f"yet. Teach an action for {t}s (demonstrate it and generate "
                                f"its conditions)"))
                continue
            # the parameter whose generalisation costs least: the deepest common ancestor
            best = max(params, key=lambda ap: len(self.types.ancestors(
                common_ancestor(self.types, ap[1].type, t))))
            a, p = best
            up = common_ancestor(self.types, p.type, t)
            accepted = sorted({p.type for _, p in params})
            out.append(Hint(UNUSABLE_OBJECT,
                            f"no action can use {name} ({_a(t)}): the actions' parameters accept "
                            f"{language.and_list(accepted)}. Generalise a parameter's type, e.g. "
                            f"{language.strip(p.name)} of {a.name} from {p.type} to {up}, or "
                            f"teach an action for {t}s"))
        return out

    # ---- goals --------------------------------------------------------------------------------
    def _achievers(self, domain: Domain, lit: Predicate, problem: Problem):
        """(action, effect) pairs that can make a ground literal true, by predicate and types."""
        out, blocked = [], []
        for a in domain.actions:
            types = a.type_of()
            for e in a.effects:
                if e.name != lit.name or e.negated != lit.negated or len(e.args) != len(lit.args):
                    continue
                mismatch = [(v, types.get(v, UNKNOWN_TYPE), problem.objects.get(x, UNKNOWN_TYPE))
                            for v, x in zip(e.args, lit.args)
                            if not _accepts(self.types, types.get(v, ""),
                                            problem.objects.get(x, UNKNOWN_TYPE))]
                # one variable used twice must name the same object twice
                same = all(x == y for (v, x), (w, y) in itertools.combinations(
                    zip(e.args, lit.args), 2) if v == w)
                if not mismatch and same:
                    out.append((a, e))
                elif same:
                    blocked.append((a, e, mismatch))
        return out, blocked

    def _unreachable_goals(self, domain: Domain, problem: Problem,
                           init: WorldState) -> List[Hint]:
        out = []
        for g in problem.goal:
            if init.holds(g):
                continue
            achievers, blocked = self._achievers(domain, g, problem)
            if achievers:
                continue
            fact = self.say(g)
            if blocked:
                fixes = []
                for a, e, mismatch in blocked:
                    changes = [f"{language.strip(v)}'s type from {pt} to "
                               f"{common_ancestor(self.types, pt, ot)}"
                               for v, pt, ot in mismatch if ot in self.types and pt in self.types]
                    if changes:
                        fixes.append(f"generalise {language.and_list(changes)} in {a.name}")
                how = " or ".join(dict.fromkeys(fixes)) or "check the objects' types"
                e_text = self.say(blocked[0][1])
                out.append(Hint(UNREACHABLE_GOAL,
                                f"no action makes '{fact}' true: '{e_text}' is an effect of "
                                f"{blocked[0][0].name}, but its parameter types do not accept "
                                f"these objects; {how}"))
            else:
                example = self._effect_example(domain, g, problem)
                verb = "make" if not g.negated else "delete"
                out.append(Hint(UNREACHABLE_GOAL,
                                f"no action makes '{fact}' true: add the effect '{example}' to an "
                                f"action (or teach one that does it), so something can {verb} "
                                f"it"))
        return out

    def _effect_example(self, domain: Domain, g: Predicate, problem: Problem) -> str:
        """The effect to add, in the words of the action that fits best (its own variables)."""
        best = None
        for a in domain.actions:
            chosen = []
            for x in g.args:
                ot = problem.objects.get(x, UNKNOWN_TYPE)
                fits = [p for p in a.parameters if _accepts(self.types, p.type, ot)
                        and p.name not in chosen]
                # prefer the parameter whose name says its role in the demonstration
                fits.sort(key=lambda p: (not _role_match(p.name, len(chosen)), p.name))
                if not fits:
                    break
                chosen.append(fits[0].name)
            else:
                best = Predicate(g.name, tuple(chosen), g.negated)
                break
        if best is None:
            # no action has fitting parameters: name them by role (?obj, ?to) if one has them
            for a in domain.actions:
                names = []
                for i in range(len(g.args)):
                    role = [p.name for p in a.parameters if _role_match(p.name, i)
                            and p.name not in names]
                    if not role:
                        break
                    names.append(sorted(role, key=lambda v: (not v.startswith("?to"), v))[0])
                else:
                    best = Predicate(g.name, tuple(names), g.negated)
                    break
        if best is None:
            try:
                d = self.vocabulary.definition(g.name)
                best = Predicate(g.name, tuple(d.param_types), g.negated)
            except DomainError:
                best = g
        return self.say(best)

    # ---- preconditions ------------------------------------------------------------------------
    def _impossible_preconditions(self, domain: Domain, problem: Problem) -> List[Hint]:
        out = []
        by_type = {}
        for t in self.types:
            by_type[t] = [n for n, ot in problem.objects.items() if _accepts(self.types, t, ot)]
        for a in domain.actions:
            types = a.type_of()
            for p in a.preconditions:
                arg_types = [types.get(v, UNKNOWN_TYPE) for v in p.args]
                if any(t not in self.types for t in arg_types):
                    continue
                made = any(e.name == p.name and e.negated == p.negated and all(
                    _overlap(self.types, b.type_of().get(v, self.types.root), t)
                    for v, t in zip(e.args, arg_types)) for b in domain.actions for e in b.effects)
                if made:
                    continue
                fitting = [f for f in problem.init if f.name == p.name and len(f.args) == len(
                    p.args) and all(_accepts(self.types, t, problem.objects.get(x, UNKNOWN_TYPE))
                                    for x, t in zip(f.args, arg_types))]
                if not p.negated:
                    if fitting:
                        continue
                    what = self.say(p)
                    kinds = language.and_list(sorted(set(arg_types)))
                    out.append(Hint(IMPOSSIBLE_PRECONDITION,
                                    f"{a.name} needs '{what}', but that is true of no "
                                    f"{kinds} initially and no action makes it true: remove the "
                                    f"precondition from {a.name}, or correct the initial state"))
                else:
                    tuples = 1
                    for t in arg_types:
                        tuples *= len(by_type.get(t, []))
                    if tuples == 0 or len(fitting) < tuples:
                        continue
                    out.append(Hint(IMPOSSIBLE_PRECONDITION,
                                    f"{a.name} needs '{self.say(p)}', but "
                                    f"'{self.say(p.positive())}' holds for every possible "
                                    f"choice initially and no action makes it false: remove "
                                    f"the precondition from {a.name}"))
        return out

    # ---- the planner's material ---------------------------------------------------------------
    def _planner_material(self, unreachable: Sequence[str], impossible: Sequence[str],
                          already: List[Hint]) -> List[Hint]:
        out = []
        said = " ".join(h.text for h in already)
        for text in unreachable:
            english = self.english_pddl(text)
            if f"'{english}'" in said:
                continue
            out.append(Hint(PLANNER, f"the planner found that '{english}' can never be reached "
                                     f"from the initial state with these actions"))
        for text in impossible:
            out.append(Hint(PLANNER, f"the planner found an action that can never be used: "
                                     f"{self.english_pddl(text)}"))
        return out

    def english_pddl(self, text: str) -> str:
        """Replace every '(pred a b)' / '(not (pred a b))' in a text by its English."""
        def repl(m):
            try:
                return self.say(Predicate.parse(m.group(0)))
            except DomainError:
                return m.group(0)
        return re.sub(r"\(not\s*\([^()]*\)\s*\)|\([^()]*\)", repl, text)


def _role_match(var: str, position: int) -> bool:
    roles = [("?obj",), ("?to", "?from")]
    return position < len(roles) and any(var.startswith(r) for r in roles[position])


def _a(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word
