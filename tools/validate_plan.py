#!/usr/bin/env python3
"""An independent check of a plan against its PDDL domain and problem.

It shares no code with the planner (src/planner) nor with the core's PDDL writer (iropro.pddl):
its own reader, its own semantics, written from the PDDL definition, so that a bug in the
planner's parser or grounder cannot hide in the check as well. It accepts more PDDL than the
planner does (or, imply, exists, forall, conditional effects), so a plan is checked against what
the text means, not against what the planner understood of it.

Semantics: names are case-insensitive; a step's arguments must be objects or constants of the
parameter's type (or a subtype, `either` allowed); the precondition must hold in the current
state; effects are computed in the current state, then deletes are applied before adds (an atom
both deleted and added ends true); after the last step the goal must hold. Negated facts in
:init say nothing under the closed world and are skipped (the thesis's habit); a goal written as
a bare list of facts is read as their conjunction (also the thesis's habit).

    tools/validate_plan.py DOMAIN PROBLEM PLAN     # exit 0 valid, 1 invalid, 2 unreadable input

A plan file has one step per line, "(action arg ...)", optionally after "N:" (FF's "step N:"
numbering too); ';' starts a comment (Fast Downward's "; cost = ..." line).
"""
from __future__ import annotations

import itertools
import re
import sys
from dataclasses import dataclass, field
from typing import Dict, FrozenSet, List, Optional, Set, Tuple


class InputError(Exception):
    """Unreadable input: says which file, line and column."""


class Token(str):
    """A word of the PDDL text that remembers where it stood."""
    line = 0
    col = 0


class SList(list):
    line = 0
    col = 0


def read_sexprs(text: str, source: str) -> List:
    top: List = []
    stack: List[SList] = []
    for ln, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0]
        # A '?' starts a variable even with no space before it: zenotravel writes "(aircraft?a)"
        # for "(aircraft ?a)", and names cannot contain '?' (Fast Downward and FF read it so).
        for m in re.finditer(r"[()]|\??[^\s()?]+|\?", line):
            t = m.group(0)
            if t == "(":
                lst = SList()
                lst.line, lst.col = ln, m.start() + 1
                (stack[-1] if stack else top).append(lst)
                stack.append(lst)
            elif t == ")":
                if not stack:
                    raise InputError(f"{source}:{ln}:{m.start() + 1}: unbalanced ')'")
                stack.pop()
            else:
                tok = Token(t.lower())
                tok.line, tok.col = ln, m.start() + 1
                if not stack:
                    raise InputError(f"{source}:{ln}:{m.start() + 1}: '{t}' outside of any list")
                stack[-1].append(tok)
    if stack:
        raise InputError(f"{source}:{stack[-1].line}:{stack[-1].col}: '(' never closed")
    return top


def where(x, source):
    return f"{source}:{getattr(x, 'line', 0)}:{getattr(x, 'col', 0)}"


def typed_list(items: List, source: str) -> List[Tuple[str, Tuple[str, ...]]]:
    """'a b - t c - (either u v) d' -> [(a, (t,)), (b, (t,)), (c, (u, v)), (d, ('object',))]."""
    out, pending, i = [], [], 0
    while i < len(items):
        x = items[i]
        if isinstance(x, SList):
            raise InputError(f"{where(x, source)}: a name was expected, not a list")
        if x == "-":
            if i + 1 >= len(items):
                raise InputError(f"{where(x, source)}: '-' without a type after it")
            t = items[i + 1]
            if isinstance(t, SList):
                if not t or t[0] != "either":
                    raise InputError(f"{where(t, source)}: a type or (either ...) was expected")
                types = tuple(str(u) for u in t[1:])
            else:
                types = (str(t),)
            out += [(p, types) for p in pending]
            pending = []
            i += 2
        else:
            pending.append(str(x))
            i += 1
    out += [(p, ("object",)) for p in pending]
    return out


@dataclass
class Action:
    name: str
    params: List[Tuple[str, Tuple[str, ...]]]
    precondition: object
    effect: object


@dataclass
class Task:
    parents: Dict[str, Set[str]] = field(default_factory=dict)   # type -> its direct supertypes
    objects: Dict[str, Tuple[str, ...]] = field(default_factory=dict)
    actions: Dict[str, Action] = field(default_factory=dict)
    init: Set[Tuple[str, ...]] = field(default_factory=set)
    goal: object = None

    def is_a(self, type_name: str, wanted: str) -> bool:
        if wanted == "object" or type_name == wanted:
            return True
        seen, todo = set(), [type_name]
        while todo:
            t = todo.pop()
            if t == wanted:
                return True
            if t not in seen:
                seen.add(t)
                todo += list(self.parents.get(t, ()))
        return False

    def fits(self, obj: str, wanted: Tuple[str, ...]) -> bool:
        return any(self.is_a(t, w) for t in self.objects[obj] for w in wanted)


def sections(define: SList, source: str):
    for sec in define[2:]:
        if not isinstance(sec, SList) or not sec or isinstance(sec[0], SList):
            raise InputError(f"{where(sec, source)}: a (:section ...) was expected")
        yield str(sec[0]), sec


def read_domain(text: str, source: str, task: Task) -> None:
    top = read_sexprs(text, source)
    if len(top) != 1 or len(top[0]) < 2 or top[0][0] != "define" or \
            not isinstance(top[0][1], SList) or top[0][1][0] != "domain":
        raise InputError(f"{source}:1:1: (define (domain NAME) ...) was expected")
    for key, sec in sections(top[0], source):
        if key == ":types":
            for t, sup in typed_list(sec[1:], source):
                task.parents.setdefault(t, set()).update(s for s in sup if s != t)
        elif key == ":constants":
            for c, ts in typed_list(sec[1:], source):
                task.objects[c] = ts
        elif key == ":action":
            if len(sec) < 2 or isinstance(sec[1], SList):
                raise InputError(f"{where(sec, source)}: :action needs a name")
            fields = {}
            for i in range(2, len(sec) - 1, 2):
                fields[str(sec[i])] = sec[i + 1]
            params = typed_list(fields.get(":parameters", SList()), source)
            task.actions[str(sec[1])] = Action(str(sec[1]), params, fields.get(":precondition"),
                                               fields.get(":effect"))
        elif key in (":requirements", ":predicates", ":functions"):
            continue
        else:
            raise InputError(f"{where(sec, source)}: {key} is not something this validator reads")


def read_problem(text: str, source: str, task: Task) -> None:
    top = read_sexprs(text, source)
    if len(top) != 1 or len(top[0]) < 2 or top[0][0] != "define" or \
            not isinstance(top[0][1], SList) or top[0][1][0] != "problem":
        raise InputError(f"{source}:1:1: (define (problem NAME) ...) was expected")
    for key, sec in sections(top[0], source):
        if key == ":objects":
            for o, ts in typed_list(sec[1:], source):
                task.objects[o] = ts
        elif key == ":init":
            for f in sec[1:]:
                if not isinstance(f, SList) or not f:
                    raise InputError(f"{where(f, source)}: a fact (pred args...) was expected")
                if f[0] == "not":
                    continue    # closed world: a negated initial fact says nothing
                task.init.add(tuple(str(x) for x in f))
        elif key == ":goal":
            goals = sec[1:]
            task.goal = goals[0] if len(goals) == 1 else SList([Token("and")] + list(goals))
        elif key in (":domain", ":requirements", ":metric"):
            continue
        else:
            raise InputError(f"{where(sec, source)}: {key} is not something this validator reads")
    if task.goal is None:
        raise InputError(f"{source}:1:1: the problem has no :goal")


def substitute(x, binding: Dict[str, str]) -> str:
    return binding.get(x, x) if isinstance(x, str) else x


def holds(formula, state: Set[Tuple[str, ...]], binding: Dict[str, str], task: Task) -> bool:
    if formula is None or (isinstance(formula, SList) and not formula):
        return True
    head = formula[0]
    if head == "and":
        return all(holds(f, state, binding, task) for f in formula[1:])
    if head == "or":
        return any(holds(f, state, binding, task) for f in formula[1:])
    if head == "not":
        return not holds(formula[1], state, binding, task)
    if head == "imply":
        return (not holds(formula[1], state, binding, task)
                or holds(formula[2], state, binding, task))
    if head in ("exists", "forall"):
        choices = list(bindings(typed_list(formula[1], "formula"), task))
        test = any if head == "exists" else all
        return test(holds(formula[2], state, {**binding, **b}, task) for b in choices)
    if head == "=":
        return substitute(formula[1], binding) == substitute(formula[2], binding)
    return tuple([str(head)] + [substitute(a, binding) for a in formula[1:]]) in state


def bindings(params, task: Task):
    names = [p for p, _ in params]
    domains = [[o for o in task.objects if task.fits(o, ts)] for _, ts in params]
    for combo in itertools.product(*domains):
        yield dict(zip(names, combo))


def effects(eff, state, binding, task, adds: Set, dels: Set) -> None:
    if eff is None or (isinstance(eff, SList) and not eff):
        return
    head = eff[0]
    if head == "and":
        for e in eff[1:]:
            effects(e, state, binding, task, adds, dels)
    elif head == "not":
        a = eff[1]
        dels.add(tuple([str(a[0])] + [substitute(x, binding) for x in a[1:]]))
    elif head == "forall":
        for b in bindings(typed_list(eff[1], "effect"), task):
            effects(eff[2], state, {**binding, **b}, task, adds, dels)
    elif head == "when":
        if holds(eff[1], state, binding, task):
            effects(eff[2], state, binding, task, adds, dels)
    elif head in ("increase", "decrease", "assign"):
        return      # action costs do not change what a plan reaches
    else:
        adds.add(tuple([str(head)] + [substitute(x, binding) for x in eff[1:]]))


def ground_text(formula, binding: Dict[str, str]) -> str:
    if isinstance(formula, SList):
        return "(" + " ".join(ground_text(x, binding) for x in formula) + ")"
    return substitute(formula, binding)


def failing_part(formula, state, binding, task) -> str:
    """The first conjunct that does not hold, ground, for the message."""
    if isinstance(formula, SList) and formula and formula[0] == "and":
        for f in formula[1:]:
            if not holds(f, state, binding, task):
                return failing_part(f, state, binding, task)
    return ground_text(formula, binding)


@dataclass
class Result:
    valid: bool
    steps: int = 0          # steps applied before the verdict
    message: str = ""


STEP = re.compile(r"^\s*(?:step\s+)?(?:\d+\s*:\s*)?\((?P<body>[^()]*)\)\s*$", re.IGNORECASE)


def parse_plan(plan_text: str, source: str = "plan") -> List[Tuple[int, List[str]]]:
    steps = []
    for ln, raw in enumerate(plan_text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        m = STEP.match(line)
        if not m or not m.group("body").split():
            raise InputError(f"{source}:{ln}:1: a step (action args...) was expected, got '{line}'")
        steps.append((ln, m.group("body").lower().split()))
    return steps


def validate(domain_text: str, problem_text: str, plan_text: str, domain_source: str = "domain",
             problem_source: str = "problem", plan_source: str = "plan") -> Result:
    """Raises InputError for unreadable input; otherwise the verdict."""
    task = Task()
    read_domain(domain_text, domain_source, task)
    read_problem(problem_text, problem_source, task)
    state = set(task.init)
    plan = parse_plan(plan_text, plan_source)
    for i, (ln, words) in enumerate(plan):
        step = "(" + " ".join(words) + ")"
        name, args = words[0], words[1:]
        where_ = f"step {i + 1} {step} ({plan_source}:{ln})"
        action = task.actions.get(name)
        if action is None:
            return Result(False, i, f"{where_}: the domain has no action {name}")
        if len(args) != len(action.params):
            return Result(False, i, f"{where_}: {name} takes {len(action.params)} arguments, "
                                    f"not {len(args)}")
        binding = {}
        for (p, types), a in zip(action.params, args):
            if a not in task.objects:
                return Result(False, i, f"{where_}: there is no object {a}")
            if not task.fits(a, types):
                return Result(False, i, f"{where_}: {a} is not a {' or '.join(types)}")
            binding[p] = a
        if not holds(action.precondition, state, binding, task):
            return Result(False, i, f"{where_}: precondition "
                                    f"{failing_part(action.precondition, state, binding, task)} "
                                    f"does not hold")
        adds: Set[Tuple[str, ...]] = set()
        dels: Set[Tuple[str, ...]] = set()
        effects(action.effect, state, binding, task, adds, dels)
        state = (state - dels) | adds
    if not holds(task.goal, state, {}, task):
        return Result(False, len(plan), f"after {len(plan)} steps the goal "
                                        f"{failing_part(task.goal, state, {}, task)} does not hold")
    return Result(True, len(plan), f"valid: {len(plan)} steps reach the goal")


def reached_state(domain_text: str, problem_text: str, plan_text: str) -> FrozenSet:
    """The state after a valid plan (for tests that look at what a plan did)."""
    task = Task()
    read_domain(domain_text, "domain", task)
    read_problem(problem_text, "problem", task)
    state = set(task.init)
    for _, words in parse_plan(plan_text):
        action = task.actions[words[0]]
        binding = {p: a for (p, _), a in zip(action.params, words[1:])}
        adds, dels = set(), set()
        effects(action.effect, state, binding, task, adds, dels)
        state = (state - dels) | adds
    return frozenset(state)


def main(argv: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 3:
        print("usage: validate_plan.py DOMAIN PROBLEM PLAN", file=sys.stderr)
        return 2
    texts = []
    for path in argv:
        try:
            with open(path) as f:
                texts.append(f.read())
        except OSError as exc:
            print(f"input error: cannot read {path}: {exc.strerror}")
            return 2
    try:
        r = validate(*texts, domain_source=argv[0], problem_source=argv[1], plan_source=argv[2])
    except InputError as exc:
        print(f"input error: {exc}")
        return 2
    print(r.message if r.valid else f"invalid: {r.message}")
    return 0 if r.valid else 1


if __name__ == "__main__":
    sys.exit(main())
