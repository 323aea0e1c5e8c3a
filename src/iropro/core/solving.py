"""One planning request -> one of five outcomes a user can act on, with the plan in English.

    plan found         steps, each checked by simulating it on the initial state
    goal already true  nothing to do (found here before calling the planner, or by it)
    no plan            the planner proved there is none: hints say why
    planner error      the planner is not running, refused our PDDL, ran out of memory, or
                       returned a plan that does not apply (a bug worth a message, not a crash)
    timeout            the planner (or the call to it) ran out of time

The planner is any callable (domain_pddl, problem_pddl, time_limit) -> PlannerReply, which may
also take optimal= and optimal_time_limit= (the planner's shortest-plan mode); the node passes
one that calls /planner/plan. PDDL text goes in the request, never through files.

What the planner is given is a planning_task: the problem with the arms' reach in it and the
objects renamed canonically; its plan comes back checked and in the user's names. On problems
of the thesis's size (up to optimal_objects objects on optimal_positions positions) the solver
asks for a plan of the fewest steps within optimal_time_limit; when the planner cannot prove one
in time it falls back to its fast search, and the solution says so.
"""
from __future__ import annotations

import copy
import inspect
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

from ..domain import (KIND_OBJECT, KIND_POSITION, Domain, DomainError, PlanStep, Problem,
                      WorldState, simulate_plan)
from . import language, planning_task
from .hints import Hint, HintFinder

PLAN_FOUND = "plan found"
GOAL_TRUE = "goal already true"
NO_PLAN = "no plan"
PLANNER_ERROR = "planner error"
TIMEOUT = "timeout"
OUTCOMES = (PLAN_FOUND, GOAL_TRUE, NO_PLAN, PLANNER_ERROR, TIMEOUT)

# Outcome codes of iropro/Plan.srv, kept here so this module needs no ROS.
REPLY_PLAN_FOUND, REPLY_EMPTY_PLAN, REPLY_UNSOLVABLE, REPLY_TIME_LIMIT, REPLY_MEMORY_LIMIT, \
    REPLY_PARSE_ERROR = range(6)


class PlannerUnavailable(Exception):
    """The planner cannot be reached (service not running, connection lost)."""


class PlannerTimeout(Exception):
    """The call to the planner did not return in time."""


@dataclass
class PlannerReply:
    outcome: int
    steps: List[Tuple[str, Tuple[str, ...]]] = field(default_factory=list)
    message: str = ""
    warnings: List[str] = field(default_factory=list)
    unreachable_goals: List[str] = field(default_factory=list)
    impossible_actions: List[str] = field(default_factory=list)
    seconds: float = 0.0
    expanded_states: int = 0
    optimal: bool = False       # the planner proved the plan shortest (asked for with optimal=True)


@dataclass
class Solution:
    problem: str
    outcome: str
    message: str
    steps: List[PlanStep] = field(default_factory=list)
    hints: List[Hint] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    seconds: float = 0.0
    expanded_states: int = 0
    domain_pddl: str = ""
    problem_pddl: str = ""
    optimal_requested: bool = False
    optimal: bool = False             # proved shortest by the planner
    reach_checked: bool = False       # the planner was given the arms' reach
    reach_seconds: float = 0.0
    at_edge: bool = False             # some step works at the edge of its arm's reach

    @property
    def found(self) -> bool:
        return self.outcome in (PLAN_FOUND, GOAL_TRUE)


def planning_problem(domain: Domain, problem: Problem) -> Tuple[Problem, List[str]]:
    """The problem as the planner sees it: typed objects only, facts over them only."""
    p = copy.deepcopy(problem)
    p.domain = domain.name
    warnings = []
    for n, t in list(p.objects.items()):
        if t not in domain.types:
            warnings.append(f"{n} has type '{t}', which the domain does not know: left out")
            del p.objects[n]
    known = set(p.objects) | set(domain.constants)
    dropped = [f for f in p.init + p.goal if not all(a in known for a in f.args)]
    for f in dropped:
        warnings.append(f"{f.pddl()} mentions an object that is not in the problem: left out")
    p.init = [f for f in p.init if f not in dropped]
    p.goal = [f for f in p.goal if f not in dropped]
    return p, warnings


class Solver:
    def __init__(self, planner: Callable[..., PlannerReply], hints: HintFinder,
                 time_limit: float = 10.0, optimal_objects: int = 6, optimal_positions: int = 4,
                 optimal_time_limit: float = 5.0):
        self.planner = planner
        self.hints = hints
        self.vocabulary = hints.vocabulary
        self.time_limit = time_limit
        self.optimal_objects = optimal_objects
        self.optimal_positions = optimal_positions
        self.optimal_time_limit = optimal_time_limit
        try:
            ps = inspect.signature(planner).parameters
            self._takes_optimal = "optimal" in ps or any(
                p.kind == p.VAR_KEYWORD for p in ps.values())
        except (TypeError, ValueError):
            self._takes_optimal = False

    def wants_optimal(self, problem: Problem) -> bool:
        objs = sum(1 for n in problem.objects if problem.landmarks.get(n) is None or
                   problem.landmarks[n].kind == KIND_OBJECT)
        positions = sum(1 for n in problem.objects if problem.landmarks.get(n) is not None and
                        problem.landmarks[n].kind == KIND_POSITION)
        return self.optimal_time_limit > 0 and objs <= self.optimal_objects and \
            positions <= self.optimal_positions

    def solve(self, domain: Domain, problem: Problem, time_limit: Optional[float] = None,
              reach=None, analysis=None) -> Solution:
        """reach: the problem's iropro.core.reach.ProblemReach (with its analysis), or None to
        plan on the symbols alone (no geometry, no arm models).

        First every step must be well inside its arm's reach (the IK's own tolerance, a
        centimetre to spare); when that leaves no plan, places at the edge of the workspace
        (what execution still accepts) are allowed too, and the solution says which steps use
        them."""
        sol = self._solve(domain, problem, time_limit, reach, analysis)
        if sol.outcome != NO_PLAN or reach is None or not sol.reach_checked or \
                not reach.edge_only:
            return sol
        edge = self._solve(domain, problem, time_limit, reach.at_edge(), analysis)
        if not edge.found:
            edge.message = sol.message
            return edge
        from .brute_force import edge_steps
        prob, _ = planning_problem(domain, problem)
        steps = edge_steps(domain, prob, reach, [(s.action, s.args) for s in edge.steps])
        edge.at_edge = True
        edge.warnings.append(
            "no plan keeps every step well inside the arms' reach; in this one step" +
            ("s " if len(steps) != 1 else " ") + language.and_list([str(i) for i in steps]) +
            (" work" if len(steps) != 1 else " works") +
            " at the edge of the arm's reach (execution accepts up to a centimetre off there)")
        return edge

    def _solve(self, domain: Domain, problem: Problem, time_limit: Optional[float] = None,
               reach=None, analysis=None) -> Solution:
        limit = self.time_limit if not time_limit or time_limit <= 0 else float(time_limit)
        prob, warnings = planning_problem(domain, problem)
        sol = Solution(problem.name, NO_PLAN, "", warnings=warnings)
        task = planning_task.build(domain, prob, reach, analysis)
        sol.reach_checked = task.reach_used
        sol.reach_seconds = reach.seconds if reach is not None else 0.0
        sol.warnings += task.warnings
        sol.domain_pddl = task.domain_pddl
        sol.problem_pddl = task.problem_pddl
        if not prob.goal:
            sol.outcome, sol.message = NO_PLAN, f"{problem.name} has no goal yet: add a goal fact"
            return sol
        if prob.goal_holds(WorldState(facts=prob.init)):
            sol.outcome = GOAL_TRUE
            sol.message = "the goal already holds: nothing to do"
            sol.hints = self.hints.find(domain, prob)
            return sol
        if not domain.actions:
            sol.outcome, sol.message = NO_PLAN, "there are no actions to plan with"
            sol.hints = self.hints.find(domain, prob)
            return sol
        if not task.domain.actions:
            sol.outcome = NO_PLAN
            sol.message = "no action can be planned with: " + "; ".join(
                f"{a} {why}" for a, why in task.left_out.items())
            sol.hints = self.hints.find(domain, prob, reach=reach, analysis=analysis)
            return sol
        options = {}
        sol.optimal_requested = self.wants_optimal(prob)
        if sol.optimal_requested and self._takes_optimal:
            options = {"optimal": True, "optimal_time_limit": min(self.optimal_time_limit, limit)}
        start = time.monotonic()
        try:
            reply = self.planner(sol.domain_pddl, sol.problem_pddl, limit, **options)
        except PlannerTimeout as exc:
            sol.outcome = TIMEOUT
            sol.message = f"the planner did not answer within {limit:.0f} s ({exc})"
            sol.seconds = time.monotonic() - start
            return sol
        except PlannerUnavailable as exc:
            sol.outcome, sol.message = PLANNER_ERROR, f"the planner is not available: {exc}"
            return sol
        except Exception as exc:   # a broken planner must not take the core down with it
            sol.outcome, sol.message = PLANNER_ERROR, f"the planner call failed: {exc}"
            return sol
        sol.seconds, sol.expanded_states = reply.seconds, reply.expanded_states
        sol.optimal = bool(getattr(reply, "optimal", False)) and bool(options)
        # the planner's own word on a fallback is said once, in plain English, below
        sol.warnings += [task.user_text(w) for w in reply.warnings
                         if not (options and not sol.optimal and "optimal" in w.lower())]
        sol.optimal = bool(getattr(reply, "optimal", False)) and bool(options)
        return self._interpret(domain, prob, reply, sol, limit, task, reach, analysis)

    def _interpret(self, domain, prob, reply: PlannerReply, sol: Solution, limit, task,
                   reach=None, analysis=None) -> Solution:
        if reply.outcome == REPLY_PLAN_FOUND:
            try:
                steps = [self._step(domain, prob, a, args)
                         for a, args in task.user_steps(reply.steps)]
                end = simulate_plan(domain, prob, steps)
                if not prob.goal_holds(end):
                    missing = [self.vocabulary.english(g) for g in prob.goal if not end.holds(g)]
                    raise DomainError(f"after the plan, {language.and_list(missing)} still "
                                      f"do not hold")
            except DomainError as exc:
                sol.outcome = PLANNER_ERROR
                sol.message = f"the planner returned a plan that does not work: {exc}"
                return sol
            if not steps:
                sol.outcome, sol.message = GOAL_TRUE, "the goal already holds: nothing to do"
                return sol
            sol.outcome, sol.steps = PLAN_FOUND, steps
            sol.message = f"plan found: {len(steps)} step{'s' if len(steps) != 1 else ''}"
            if sol.optimal:
                sol.message += " (the fewest possible)"
            elif sol.optimal_requested:
                sol.warnings.append(
                    f"the planner could not prove within {min(self.optimal_time_limit, limit):g} "
                    f"s that no shorter plan exists (it used its fast search): the plan may have "
                    f"more steps than needed")
            if not task.reach_used:
                sol.warnings.append("the arms' reach was not checked (no arm models or no "
                                    "geometry for this problem): a step may be out of reach")
            return sol
        if reply.outcome == REPLY_EMPTY_PLAN:
            sol.outcome, sol.message = GOAL_TRUE, "the goal already holds: nothing to do"
            return sol
        if reply.outcome == REPLY_UNSOLVABLE:
            sol.outcome = NO_PLAN
            sol.message = "no plan reaches the goal with the actions taught so far"
            if reply.message:
                sol.message += f" ({task.user_text(reply.message)})"
            # what the planner says of an action the user never saw (a variant carrying a
            # pile) says nothing the user can act on
            impossible = [task.user_text(t) for t in reply.impossible_actions
                          if not task.is_variant(t.split(":")[0].strip())]
            sol.hints = self.hints.find(domain, prob,
                                        [task.user_text(t) for t in reply.unreachable_goals],
                                        impossible, reach=reach, analysis=analysis)
            return sol
        if reply.outcome == REPLY_TIME_LIMIT:
            sol.outcome = TIMEOUT
            sol.message = f"the planner gave up after its time limit ({limit:.0f} s)"
            if reply.message:
                sol.message += f": {reply.message}"
            return sol
        sol.outcome = PLANNER_ERROR
        if reply.outcome == REPLY_MEMORY_LIMIT:
            sol.message = f"the planner ran out of memory: {reply.message}"
        elif reply.outcome == REPLY_PARSE_ERROR:
            sol.message = f"the planner could not read the PDDL the core wrote: {reply.message}"
        else:
            sol.message = f"the planner answered with unknown outcome {reply.outcome}: " \
                          f"{reply.message}"
        return sol

    def _step(self, domain: Domain, prob: Problem, action: str, args: Sequence[str]) -> PlanStep:
        a = domain.action(action)
        resolved = tuple(prob.resolve(x) for x in args)
        return PlanStep(a.name, resolved, language.step_text(self.vocabulary, a, resolved))
