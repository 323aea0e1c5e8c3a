"""Breadth-first search over the taught actions and the arms' reach: the shortest plan, by brute
force, to measure the planner's plans against (tests on small problems, bench/reach.py).

It shares nothing with the PDDL the core writes (iropro.core.planning_task): states are the
user's facts only, every binding of every action is tried, and reach is decided from where the
'on' facts put each object (its column and level, found by walking down its stack), through
the reach relations of iropro.core.reach. A plan the planner finds must be at least as long as
the one found here, and equal when the planner proves it optimal.
"""
from __future__ import annotations

import itertools
from collections import deque
from typing import Dict, FrozenSet, List, Optional, Sequence, Tuple

from ..domain import Domain, Predicate, Problem, WorldState

Step = Tuple[str, Tuple[str, ...]]


def _place(facts: FrozenSet[Predicate], columns: Sequence[str], name: str):
    """(column, level) of an element in a state: a position is level 0 of its own column."""
    if name in columns:
        return name, 0
    under = {f.args[0]: f.args[1] for f in facts if f.name == "on" and len(f.args) == 2}
    level, x, seen = 1, under.get(name), {name}
    while x is not None and x not in columns and x not in seen:
        seen.add(x)
        level += 1
        x = under.get(x)
    return (x, level) if x in columns else (None, 0)


def shortest_plan(domain: Domain, problem: Problem, reach=None, analysis=None,
                  max_states: int = 200000) -> Tuple[Optional[List[Step]], int]:
    """(the shortest plan or None when there is none, states seen). Raises RuntimeError when
    the state budget runs out. reach: a ProblemReach of the problem (None: symbols only)."""
    objs = problem.objects
    types = domain.types
    columns = reach.columns if reach is not None else []
    ground = []
    for a in domain.actions:
        r = reach.actions.get(a.name) if reach is not None else None
        if r is not None and r.error:
            continue
        choices = [[o for o, t in objs.items() if t in types and p.type in types and
                    types.is_a(t, p.type)] for p in a.parameters]
        for args in itertools.product(*choices):
            pre, eff = a.ground(args)
            ground.append((a, r, args, dict(zip([p.name for p in a.parameters], args)), pre,
                           eff))

    def reachable(r, binding, facts) -> bool:
        if r is None:
            return True
        for g in r.groups:
            key = [binding[v] for v in g.identities]
            for anchor in g.situations:
                col, lvl = _place(facts, columns, binding[anchor])
                if col is None:
                    return False
                key += [col, lvl]
            if tuple(key) not in r.holds.get(g.number, ()):
                return False
        return True

    def holds(facts, lit):
        return (lit.positive() in facts) != lit.negated

    start = frozenset(problem.init)
    if all(holds(start, g) for g in problem.goal):
        return [], 1
    seen: Dict[FrozenSet[Predicate], Optional[tuple]] = {start: None}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        for a, r, args, binding, pre, eff in ground:
            if not all(holds(s, p) for p in pre) or not reachable(r, binding, s):
                continue
            w = WorldState(facts=s)
            w.apply(eff)
            n = frozenset(w.facts)
            if n in seen:
                continue
            seen[n] = (s, (a.name, tuple(args)))
            if len(seen) > max_states:
                raise RuntimeError(f"more than {max_states} states: too big for brute force")
            if all(holds(n, g) for g in problem.goal):
                steps = []
                while seen[n] is not None:
                    n, step = seen[n]
                    steps.append(step)
                return list(reversed(steps)), len(seen)
            queue.append(n)
    return None, len(seen)


def check_plan(domain: Domain, problem: Problem, reach, steps: Sequence[Step]) -> None:
    """Replay a plan on the user's facts, each step's reach decided from where the 'on' facts
    put the objects then (not from any PDDL): raises ValueError naming the first step that
    does not apply or is out of reach, and when the plan does not reach the goal."""
    state = WorldState(facts=problem.init)
    columns = reach.columns if reach is not None else []
    for i, (name, args) in enumerate(steps, 1):
        a = domain.action(name)
        binding = dict(zip([p.name for p in a.parameters], args))
        pre, eff = a.ground(args)
        missing = [p for p in pre if not state.holds(p)]
        if missing:
            raise ValueError(f"step {i} ({name} {' '.join(args)}) does not apply: "
                             f"{', '.join(m.pddl() for m in missing)}")
        r = reach.actions.get(a.name) if reach is not None else None
        facts = frozenset(state.facts)
        for g in (r.groups if r is not None else []):
            key = [binding[v] for v in g.identities]
            for anchor in g.situations:
                key += list(_place(facts, columns, binding[anchor]))
            if tuple(key) not in r.holds.get(g.number, ()):
                raise ValueError(f"step {i} ({name} {' '.join(args)}) is out of reach: "
                                 f"keyframes {[k + 1 for k in g.keyframes]} at {tuple(key)}")
        state.apply(eff)
    if not problem.goal_holds(state):
        raise ValueError("the plan does not reach the goal")


def edge_steps(domain: Domain, problem: Problem, reach, steps: Sequence[Step]) -> List[int]:
    """The steps (1-based) whose reach tuples hold only at the edge of the workspace, i.e. are
    not in reach's own (well inside) relations."""
    state = WorldState(facts=problem.init)
    out = []
    for i, (name, args) in enumerate(steps, 1):
        a = domain.action(name)
        binding = dict(zip([p.name for p in a.parameters], args))
        r = reach.actions.get(a.name)
        facts = frozenset(state.facts)
        for g in (r.groups if r is not None else []):
            key = [binding[v] for v in g.identities]
            for anchor in g.situations:
                key += list(_place(facts, reach.columns, binding[anchor]))
            if tuple(key) not in r.holds.get(g.number, ()):
                out.append(i)
                break
        state.apply(a.ground(args)[1])
    return out
