"""One planning request -> one of five outcomes a user can act on, with the plan in English.

    plan found         steps, each checked by simulating it on the initial state
    goal already true  nothing to do (found here before calling the planner, or by it)
    no plan            the planner proved there is none: hints say why
    planner error      the planner is not running, refused our PDDL, ran out of memory, or
                       returned a plan that does not apply (a bug worth a message, not a crash)
    timeout            the planner (or the call to it) ran out of time

The planner is any callable (domain_pddl, problem_pddl, time_limit) -> PlannerReply; the node
passes one that calls /planner/plan. PDDL text goes in the request, never through files.
"""
from __future__ import annotations

import copy
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

from .. import pddl
from ..domain import Domain, DomainError, PlanStep, Problem, WorldState, simulate_plan
from . import language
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
    def __init__(self, planner: Callable[[str, str, float], PlannerReply], hints: HintFinder,
                 time_limit: float = 10.0):
        self.planner = planner
        self.hints = hints
        self.vocabulary = hints.vocabulary
        self.time_limit = time_limit

    def solve(self, domain: Domain, problem: Problem,
              time_limit: Optional[float] = None) -> Solution:
        limit = self.time_limit if not time_limit or time_limit <= 0 else float(time_limit)
        prob, warnings = planning_problem(domain, problem)
        sol = Solution(problem.name, NO_PLAN, "", warnings=warnings)
        sol.domain_pddl = pddl.write_domain(domain)
        sol.problem_pddl = pddl.write_problem(prob)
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
        start = time.monotonic()
        try:
            reply = self.planner(sol.domain_pddl, sol.problem_pddl, limit)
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
        sol.warnings += list(reply.warnings)
        return self._interpret(domain, prob, reply, sol, limit)

    def _interpret(self, domain, prob, reply: PlannerReply, sol: Solution, limit) -> Solution:
        if reply.outcome == REPLY_PLAN_FOUND:
            try:
                steps = [self._step(domain, prob, a, args) for a, args in reply.steps]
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
            return sol
        if reply.outcome == REPLY_EMPTY_PLAN:
            sol.outcome, sol.message = GOAL_TRUE, "the goal already holds: nothing to do"
            return sol
        if reply.outcome == REPLY_UNSOLVABLE:
            sol.outcome = NO_PLAN
            sol.message = "no plan reaches the goal with the actions taught so far"
            if reply.message:
                sol.message += f" ({reply.message})"
            sol.hints = self.hints.find(domain, prob, reply.unreachable_goals,
                                        reply.impossible_actions)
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
