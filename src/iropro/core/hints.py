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
    reach              what the arms cannot do: an action with no motion to run, a goal place
                       no action that could put the object there reaches ("the claw does not
                       reach posA"), an object no action can take from where it stands, or one
                       whose start and goal no chain of moves connects (no position both arms
                       reach for a hand-over); from iropro.core.reach's relations
    planner            the planner's own hint material (relaxed-unreachable goals, actions whose
                       preconditions can never hold), put into English
"""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Set, Tuple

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
REACH = "reach"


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
    def __init__(self, vocabulary: Vocabulary, grippers: Optional[Dict[str, str]] = None):
        """grippers: arm -> what it holds with ("claw", "suction"), to name them in hints."""
        self.vocabulary = vocabulary
        self.types = vocabulary.types
        self.grippers = dict(grippers or {})

    def gripper(self, action) -> str:
        """'the claw (claw-top)': the hand and the action, as a person names them."""
        kind = self.grippers.get(action.arm, "")
        hand = {"suction": "the suction cup", "claw": "the claw"}.get(
            kind, f"the {kind}" if kind else f"the {action.arm} arm")
        return f"{hand} ({action.name})"

    def say(self, lit: Predicate) -> str:
        return self.vocabulary.english(lit)

    def find(self, domain: Domain, problem: Problem, unreachable_goals: Sequence[str] = (),
             impossible_actions: Sequence[str] = (), reach=None, analysis=None) -> List[Hint]:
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
        if domain.actions and reach is not None and analysis is not None:
            hints += ReachHints(self, domain, problem, reach, analysis).find(init)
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


# --------------------------------------------------------------------------------------------
# Reach
# --------------------------------------------------------------------------------------------
class ReachHints:
    """Where the arms cannot take an object, from the reach relations of a problem.

    An action can MOVE object o from column c1 to column c2 when o fits its moved parameter,
    the static preconditions about o hold (thin, flat: what the hand can hold), and its pick
    relations hold for o standing in c1 and its place relations for c2, at some level (a
    relaxation: the levels a plan would need are not followed). Goals whose place is out of
    every fitting action's reach, objects no action can take from where they stand, and
    goals no chain of moves (a hand-over included) can connect become hints."""

    def __init__(self, finder: HintFinder, domain: Domain, problem: Problem, reach, analysis):
        self.f = finder
        self.domain = domain
        self.problem = problem
        self.reach = reach
        self.analysis = analysis
        self.init = WorldState(facts=problem.init)
        changed = {e.name for a in domain.actions for e in a.effects}
        self.static = {p.name for p in finder.vocabulary.predicates.values()} - changed

    def find(self, init: WorldState) -> List[Hint]:
        out = []
        usable = []
        for a in self.domain.actions:
            r = self.reach.actions.get(a.name)
            if r is not None and r.error:
                out.append(Hint(REACH, f"{a.name} {r.error}, so the robot cannot do it: "
                                       f"demonstrate it (start and stop a demonstration)"))
            elif r is not None:
                usable.append((a, r, self.analysis.program(a)))
        if not usable:
            return out
        for g in self.problem.goal:
            if g.negated or g.name != "on" or len(g.args) != 2 or init.holds(g):
                continue
            o, t = g.args
            place = self.reach.places.get(o)
            if place is None or place.column is None:
                continue
            text = self._goal(o, t, place.column, usable)
            if text:
                out.append(Hint(REACH, text))
        return out

    # ---- what one action can do with one object ----------------------------------------------
    def _statics_ok(self, a, bind: Dict[str, str]) -> List[Predicate]:
        """The static preconditions of a, over bound parameters only, that do not hold."""
        bad = []
        for p in a.preconditions:
            if p.name not in self.static or not all(x in bind for x in p.args):
                continue
            if not self.init.holds(p.substitute(bind)):
                bad.append(p)
        return bad

    def _fits(self, a, v: str, name: str) -> bool:
        t = a.type_of().get(v, "")
        ot = self.problem.objects.get(name, "")
        return t in self.f.types and ot in self.f.types and self.f.types.is_a(ot, t)

    def _moves(self, a, r, prog, o: str) -> Tuple[Set[str], Set[str]]:
        """(columns a can take o from, columns a can put o in), at some level."""
        x = next(iter(prog.moved), None)
        if x is None or not self._fits(a, x, o) or self._statics_ok(a, {x: o}):
            return set(), set()
        y = prog.moved.get(x, "")
        takes = {c for c in self.reach.columns
                 if any(self.analysis.can_pick(r, prog, c, lv, o)
                        for lv in range(1, self.reach.levels + 1))}
        puts = set()
        if y:
            for c in self.reach.columns:
                if any(self.analysis.can_place(r, prog, c, lv, y, o)
                       for lv in range(0, self.reach.levels)):
                    puts.add(c)
        return takes, puts

    def _goal(self, o: str, t: str, start: str, usable) -> str:
        say = self.f.gripper
        t_lm = self.problem.landmarks.get(t)
        target_cols = [t] if t in self.reach.columns else \
            ([self.reach.places[t].column] if t in self.reach.places and
             self.reach.places[t].column else [])
        achievers, blocked = [], []
        edges: Dict[str, Set[str]] = {}
        spans = []
        for a, r, prog in usable:
            x = next(iter(prog.moved), None)
            y = prog.moved.get(x, "") if x else ""
            if x is None or not y or not self._fits(a, x, o):
                continue
            if not self._fits(a, y, t) and t_lm is not None:
                continue
            bad = self._statics_ok(a, {x: o})
            if bad:
                blocked.append(f"{say(a)} cannot hold {_a(self.problem.objects.get(o, 'object'))}"
                               f" ('{self.f.say(bad[0].substitute({x: o}))}' is not so)")
                continue
            bad = self._statics_ok(a, {x: o, y: t})
            if bad:
                blocked.append(f"{say(a)} may not put {o} there ('"
                               f"{self.f.say(bad[0].substitute({x: o, y: t}))}' is not so)")
                continue
            takes, puts = self._moves(a, r, prog, o)
            spans.append((a, takes, puts))
            for c1 in takes:
                edges.setdefault(c1, set()).update(puts - {c1} if len(puts) > 1 else puts)
            if target_cols and not (set(target_cols) & puts):
                blocked.append(f"{say(a)} does not reach {language.and_list(target_cols)}")
                continue
            achievers.append(a)
        if not achievers:
            if not blocked:
                return ""
            return f"no action can put {o} on {t}: " + language.and_list(blocked)
        # can any chain of moves get o from where it is to the goal's column?
        if not target_cols:
            return ""
        seen, todo = {start}, [start]
        while todo:
            c = todo.pop()
            for d in edges.get(c, ()):
                if d not in seen:
                    seen.add(d)
                    todo.append(d)
        if set(target_cols) & seen:
            return ""
        if not any(start in takes for _, takes, _ in spans):
            who = [f"{say(a)} does not reach {start}" for a, takes, _ in spans] + \
                [b for b in blocked if "cannot hold" in b]
            return f"no action can take {o} from {start}, where it stands: " + \
                language.and_list(who)
        parts = [f"{say(a)} moves it only between {language.and_list(sorted(takes | puts))}"
                 for a, takes, puts in spans if takes or puts]
        return (f"no chain of moves takes {o} from {start} to {language.and_list(target_cols)}: "
                + language.and_list(parts) + "; a hand-over needs a position both reach")
