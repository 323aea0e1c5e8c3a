"""The task the planner gets: the user's domain and problem, made reach-aware and name-free.

Two things are added to what the user taught before the PDDL goes to the planner.

Reach (iropro.core.reach). Every element stands in a column (the table position its stack is
on) at a level (a position is level 0, an object on it level 1, ...):

    (stands ?e - element ?col - position ?lvl - level)     positions: (stands posA posA level0)
    (next ?a ?b - level)                                   level0 -> level1 -> ...

Each action gets, besides its own parameters, the column and levels of the stacks its keyframes
depend on, the preconditions that pin them, and one precondition per keyframe group: the
group's reach relation, given as static facts (reach-claw-top-1 cube1 posC level1). A moved
object's place follows it (its stands fact moves to the column and level above what it is put
on). An action the user allows to take an object with something on it (no 'obj is clear')
comes in variants by the size of the pile it carries: the pile's objects move with it, so their
places move too. Since every stands fact stays true to the geometry, every plan the planner
returns keeps each step where its arm reaches.

Names. The planner breaks ties by the order of objects and facts, so the same scene could give
another plan with other names. Objects are therefore renamed after what they are and where they
stand (cube1 is the cube in the first column, ...), facts are sorted, and the plan is mapped back
to the user's names: the same scene and goal give the same plan whatever the objects are called
and in whatever order they were detected.
"""
from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

from .. import pddl
from ..domain import (KIND_OBJECT, ActionModel, Domain, DomainError, Parameter, PlanStep,
                      Predicate, PredicateDef, Problem, TypeHierarchy, simulate_plan)
from .reach import ProblemReach, ReachAnalysis, column_var, level_name, level_var

STANDS = "stands"
NEXT = "next"
LEVEL_TYPE = "level"
MAX_RIDERS = 5


@dataclass
class CompiledAction:
    name: str                 # in the planning domain
    user: str                 # the taught action it stands for
    arity: int                # the user's parameters come first
    riders: int = 0


@dataclass
class PlanningTask:
    domain: Domain
    problem: Problem
    actions: Dict[str, CompiledAction]
    to_user: Dict[str, str]               # planning name -> the user's name
    reach_used: bool
    left_out: Dict[str, str] = field(default_factory=dict)     # action -> why not planned with
    warnings: List[str] = field(default_factory=list)

    @property
    def domain_pddl(self) -> str:
        return pddl.write_domain(self.domain)

    @property
    def problem_pddl(self) -> str:
        return pddl.write_problem(self.problem)

    def is_variant(self, name: str) -> bool:
        """A planning action that is not a taught action as such (one carrying a pile)."""
        for n, a in self.actions.items():
            if n.lower() == name.lower():
                return a.riders > 0
        return False

    def user_name(self, name: str) -> str:
        for n, u in self.to_user.items():
            if n.lower() == name.lower():
                return u
        return name

    def user_text(self, text: str) -> str:
        """A planner message with the planning names put back (inside PDDL atoms)."""
        names = sorted(self.to_user, key=len, reverse=True)
        if not names:
            return text
        pattern = re.compile(r"(?<![\w\-?])(" + "|".join(re.escape(n) for n in names) +
                             r")(?![\w\-])", re.IGNORECASE)
        return pattern.sub(lambda m: self.user_name(m.group(1)), text)

    def user_steps(self, steps: Sequence[Tuple[str, Sequence[str]]]) -> List[Tuple[str, tuple]]:
        """The planner's steps checked against the planning task (every precondition, the reach
        facts included) and mapped back to the taught actions and the user's names."""
        plan = []
        for name, args in steps:
            a = self._compiled(name)
            plan.append(PlanStep(a.name, tuple(self._resolve(x) for x in args)))
        try:
            simulate_plan(self.domain, self.problem, plan)
        except DomainError as exc:
            raise DomainError(self.user_text(str(exc))) from None
        out = []
        for s in plan:
            c = self.actions[s.action]
            out.append((c.user, tuple(self.to_user.get(x, x) for x in s.args[:c.arity])))
        return out

    def _compiled(self, name: str) -> ActionModel:
        for a in self.domain.actions:
            if a.name.lower() == name.lower():
                return a
        raise DomainError(f"no action named '{name}' in the task the planner was given")

    def _resolve(self, name: str) -> str:
        for n in self.problem.objects:
            if n.lower() == name.lower():
                return n
        raise DomainError(f"no object named '{name}' in the task the planner was given")


def canonical_names(problem: Problem, reach: Optional[ProblemReach]) -> Dict[str, str]:
    """user name -> planning name, from what each object is and where it stands."""
    columns = sorted(n for n, lm in problem.landmarks.items() if lm.kind != KIND_OBJECT)
    positions = set(n for n, lm in problem.landmarks.items() if lm.kind != KIND_OBJECT)
    objects = [n for n in problem.objects if n not in positions]
    places = reach.places if reach is not None else {}

    def key(n):
        lm = problem.landmarks.get(n)
        place = places.get(n)
        col = columns.index(place.column) if place is not None and place.column in columns \
            else len(columns)
        level = place.level if place is not None else 0
        if lm is None:
            return (problem.objects[n], col, level, 0.0, 0.0, n)
        return (problem.objects[n], col, level, round(lm.position[0], 2),
                round(lm.position[1], 2), "")
    taken = {n.lower() for n in problem.objects if n in positions}
    out, counts = {}, {}
    for n in sorted(objects, key=key):
        t = problem.objects[n]
        k = counts.get(t, 0) + 1
        while f"{t}{k}".lower() in taken:
            k += 1
        counts[t] = k
        out[n] = f"{t}{k}"
        taken.add(out[n].lower())
    for n in problem.objects:
        out.setdefault(n, n)
    return out


def build(domain: Domain, problem: Problem, reach: Optional[ProblemReach] = None,
          analysis: Optional[ReachAnalysis] = None) -> PlanningTask:
    """The planning task of a (planner-ready) problem; without reach, only the names change."""
    names = canonical_names(problem, reach)
    to_user = {v: k for k, v in names.items()}
    prob = Problem(problem.name, domain.name)
    for n in sorted(problem.objects, key=lambda x: (problem.objects[x], names[x])):
        prob.objects[names[n]] = problem.objects[n]
    prob.init = sorted(f.substitute(names) for f in problem.init)
    prob.goal = sorted(g.substitute(names) for g in problem.goal)
    if reach is None or analysis is None:
        dom = copy.copy(domain)
        dom.actions = list(domain.actions)
        acts = {a.name: CompiledAction(a.name, a.name, len(a.parameters)) for a in dom.actions}
        return PlanningTask(dom, prob, acts, to_user, False)
    return _with_reach(domain, problem, prob, names, to_user, reach, analysis)


# --------------------------------------------------------------------------------------------
def _fresh(base: str, taken: set) -> str:
    name, k = base, 2
    while name.lower() in taken:
        name, k = f"{base}{k}", k + 1
    taken.add(name.lower())
    return name


def _with_reach(domain: Domain, user_problem: Problem, prob: Problem, names, to_user,
                reach: ProblemReach, analysis: ReachAnalysis) -> PlanningTask:
    types = domain.types
    type_names = {t.lower() for t in types}
    root = _fresh("entity", set(type_names))
    level_type = _fresh(LEVEL_TYPE, set(type_names) | {root.lower()})
    parents = dict(types.parents)
    parents[types.root] = root
    parents[level_type] = root
    parents[root] = None
    new_types = TypeHierarchy(parents)
    pred_names = {p.name.lower() for p in domain.predicates}
    stands = _fresh(STANDS, pred_names)
    nxt = _fresh(NEXT, pred_names)
    position_type = "position" if "position" in types else types.root
    object_type = "object" if "object" in types else types.root
    predicates = list(domain.predicates) + [
        PredicateDef(stands, (("?e", types.root), ("?c", position_type), ("?l", level_type))),
        PredicateDef(nxt, (("?a", level_type), ("?b", level_type)))]
    action_names = {a.name.lower() for a in domain.actions}
    compiled: List[ActionModel] = []
    acts: Dict[str, CompiledAction] = {}
    left_out: Dict[str, str] = {}
    reach_preds: Dict[Tuple[str, int], str] = {}
    max_riders = min(MAX_RIDERS, max(0, len(reach.places) - 1))
    for a in domain.actions:
        r = reach.actions.get(a.name)
        if r is None or r.error:
            left_out[a.name] = r.error if r is not None else "was not analysed"
            continue
        prog = analysis.program(a)
        for g in r.groups:
            pname = _fresh(g.predicate, pred_names | {stands.lower(), nxt.lower()})
            reach_preds[(a.name, g.number)] = pname
            tmap = a.type_of()
            params = tuple((v, tmap[v]) for v in g.identities)
            for anchor in g.situations:
                params += ((column_var(anchor), position_type), (level_var(anchor), level_type))
            predicates.append(PredicateDef(pname, params))
        for act, riders in _variants(a, prog, r, reach_preds, stands, nxt, position_type,
                                     object_type, level_type, max_riders):
            if riders is not None:
                act.name = _fresh(f"{a.name}-carrying-{riders}",
                                  action_names | {x.lower() for x in acts})
            acts[act.name] = CompiledAction(act.name, a.name, len(a.parameters), riders or 0)
            compiled.append(act)
    dom = Domain(domain.name, new_types, predicates, compiled, dict(domain.constants),
                 domain.requirements)
    # levels, places and reach facts
    for k in range(reach.levels + 1):
        prob.objects[level_name(k)] = level_type
        to_user.setdefault(level_name(k), level_name(k))
    init = list(prob.init)
    init += [Predicate(nxt, (level_name(k), level_name(k + 1))) for k in range(reach.levels)]
    for c in reach.columns:
        init.append(Predicate(stands, (c, c, level_name(0))))
    for n, place in reach.places.items():
        if place.column is not None and place.level <= reach.levels:
            init.append(Predicate(stands, (names[n], place.column, level_name(place.level))))
    for a in domain.actions:
        r = reach.actions.get(a.name)
        if r is None or r.error:
            continue
        for g in r.groups:
            pname = reach_preds[(a.name, g.number)]
            for f in r.facts():
                if f.name == g.predicate:
                    init.append(Predicate(pname, tuple(names.get(x, x) for x in f.args)))
    prob.init = sorted(set(init))
    task = PlanningTask(dom, prob, acts, to_user, True, left_out, list(reach.warnings))
    return task


def _variants(a: ActionModel, prog, r, reach_preds, stands, nxt, position_type, object_type,
              level_type, max_riders):
    """The planning versions of one taught action: (action, riders or None)."""
    params = [Parameter(p.name, p.type) for p in a.parameters]
    pre = list(a.preconditions)
    eff = list(a.effects)
    used = {p.name for p in a.parameters}

    def var(base):
        name, k = base, 2
        while name in used:
            name, k = f"{base}{k}", k + 1
        used.add(name)
        return name

    # the stacks that matter: those of moved objects, of what they go on, of reach groups
    needed = set()
    for x, y in prog.moved.items():
        needed.add(prog.anchor[x])
        if y:
            needed.add(prog.anchor[y])
    for g in r.groups:
        needed.update(g.situations)
    col_of, lvl_of = {}, {}
    for anchor in sorted(needed):
        col = var(column_var(anchor))
        params.append(Parameter(col, position_type))
        chain = prog.chain(anchor)
        for v in chain:
            lv = var(level_var(v))
            params.append(Parameter(lv, level_type))
            col_of[v], lvl_of[v] = col, lv
        for below, above in zip(chain[1:], chain[:-1]):
            pre.append(Predicate(nxt, (lvl_of[below], lvl_of[above])))
        for v in chain:
            pre.append(Predicate(stands, (v, col, lvl_of[v])))
    for g in r.groups:
        args = tuple(g.identities) + tuple(x for s in g.situations for x in (col_of[s], lvl_of[s]))
        pre.append(Predicate(reach_preds[(a.name, g.number)], args))
    new_lvl = {}
    for x, y in sorted(prog.moved.items()):
        eff.append(Predicate(stands, (x, col_of[x], lvl_of[x]), True))
        if y:
            nl = var(f"?new-lvl-{x.lstrip('?')}")
            params.append(Parameter(nl, level_type))
            pre.append(Predicate(nxt, (lvl_of[y], nl)))
            eff.append(Predicate(stands, (x, col_of[y], nl)))
            new_lvl[x] = nl
    moved = [x for x, y in prog.moved.items() if y]
    clear_required = {p.args[0] for p in a.preconditions
                      if p.name == "clear" and not p.negated and len(p.args) == 1}
    not_clear = {p.args[0] for p in a.preconditions
                 if p.name == "clear" and p.negated and len(p.args) == 1}
    piles = [x for x in moved if x not in clear_required]
    if not piles:
        yield ActionModel(a.name, params, pre, eff, a.arm, []), None
        return
    if len(piles) > 1:
        # several objects taken at once, each maybe with a pile: only bare ones are planned
        extra = [Predicate("clear", (x,)) for x in piles]
        yield ActionModel(a.name, params, pre + extra, eff, a.arm, []), None
        return
    x = piles[0]
    y = prog.moved[x]
    if x not in not_clear:
        yield ActionModel(a.name, params, pre + [Predicate("clear", (x,))], eff, a.arm,
                          []), None
    for k in range(1, max_riders + 1):
        p2, pre2, eff2 = list(params), list(pre), list(eff)
        saved = set(used)
        below, below_lvl, below_new = x, lvl_of[x], new_lvl[x]
        for i in range(1, k + 1):
            rv, rl, rn = var(f"?rider{i}"), var(f"?lvl-rider{i}"), var(f"?new-lvl-rider{i}")
            p2 += [Parameter(rv, object_type), Parameter(rl, level_type),
                   Parameter(rn, level_type)]
            pre2 += [Predicate("on", (rv, below)), Predicate(nxt, (below_lvl, rl)),
                     Predicate(stands, (rv, col_of[x], rl)), Predicate(nxt, (below_new, rn))]
            eff2 += [Predicate(stands, (rv, col_of[x], rl), True),
                     Predicate(stands, (rv, col_of[y], rn))]
            below, below_lvl, below_new = rv, rl, rn
        pre2.append(Predicate("clear", (below,)))
        used.clear()
        used.update(saved)
        yield ActionModel(a.name, p2, pre2, eff2, a.arm, []), k
