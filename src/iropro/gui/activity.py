"""The original GUI's activity logs, event by event, mapped to what does the same in this GUI.

A log line is `date,time,screen,code,text` (shared/data/activity-logs/README.md). For each event
the mapper builds a small session state in which the event makes sense (the action or problem
it names, the condition it removes, a plan to execute), builds THIS GUI's real menus for that
state (menu.py) and looks for the entry that does it: the right core service with the event's
details (section, predicate, object, type, view). Events that were only the old GUI's
bookkeeping map to what the panels show (the solve outcome) or to the status panel (the user).
An event is "supported" only when such an entry or panel line is found; nothing is assumed.
"""
from __future__ import annotations

import collections
from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from .. import yamlio
from ..domain import (ActionModel, DomainError, Parameter, PlanStep, Predicate, Problem,
                      Vocabulary)
from . import menu, panels
from .menu import Command, MenuNode
from .view import CoreView, Display, PlanView

VIEW_NAMES = {"actionModel": "action model", "demonstration": "demonstration",
              "perception": "perception", "problemModel": "problem", "generatedPlan": "plan"}
KIND_SERVICE = {"solve": "solve", "execute": "execute (action)", "replay": "replay_demo",
                "show_plan": "open_problem", "relax": "relax_arm", "stop": "stop"}


@dataclass
class Event:
    line: int
    date: str
    time: str
    screen: str
    code: str
    text: str

    @property
    def kind(self) -> str:
        return self.code

    @property
    def detail(self) -> str:
        """The text after the event's 'label:', e.g. 'obj1 clear' for 'add precondition:obj1
        clear'."""
        return self.text.split(":", 1)[1].strip() if ":" in self.text else ""


@dataclass
class Interaction:
    event: Event
    how: str                 # the menu path or marker action, in words
    service: str             # the core service it reaches ("" for display-only)


def read_log(path: str) -> List[Event]:
    events = parse_log(yamlio.read_text(path), path)
    if not events:
        raise yamlio.InputError(path, None, "", "no events: the log is empty")
    return events


def parse_log(text: str, source: str = "<log>") -> List[Event]:
    out = []
    for i, raw in enumerate(text.splitlines(), 1):
        if not raw.strip():
            continue
        parts = raw.split(",", 4)
        if len(parts) != 5:
            raise yamlio.InputError(source, i, "", f"expected 'date,time,screen,code,text', got "
                                                   f"{len(parts)} field(s): {raw[:80]!r}")
        date, time, screen, code, words = (p.strip() for p in parts)
        if not code or not all(c.isdigit() or c == "." for c in code):
            raise yamlio.InputError(source, i, "code", f"not an event code: {code!r}")
        out.append(Event(i, date, time, screen, code, words))
    return out


# --------------------------------------------------------------------------------------------
def _path(path: Sequence[str]) -> str:
    return " > ".join(path)


def _parse_fact(words: str) -> Tuple[str, str]:
    """'obj1 clear' -> ('clear', 'obj1'): the old GUI logged a condition as its first argument
    and the predicate."""
    parts = words.split()
    if len(parts) != 2:
        raise ValueError(words)
    return parts[1], parts[0]


class ActivityMapper:
    POSITIONS = ("posA", "posB", "posC", "posM")

    def __init__(self, cell):
        self.cell = cell
        self.vocabulary: Vocabulary = cell.vocabulary()

    # ---- scenario states ----------------------------------------------------------------------
    def _action(self, name: str = "action1", conditions=(), effects=(), types=None) -> ActionModel:
        types = types or {}
        params = [Parameter("?obj1", types.get("obj1", "base"))] + \
            [Parameter("?" + p, types.get(p, "position")) for p in self.POSITIONS]
        return ActionModel(name, params, list(conditions), list(effects), "right")

    def _problem(self, goal=(), extra_init=(), drop_init=()) -> Problem:
        objects = {"obj1": "base", "obj2": "cube", "obj3": "roof"}
        objects.update({p: "position" for p in self.POSITIONS})
        init = [Predicate("on", ("obj1", "posA")), Predicate("on", ("obj2", "posB")),
                Predicate("on", ("obj3", "posC")), Predicate("clear", ("posM",))] + \
            [Predicate("clear", (o,)) for o in ("obj1", "obj2", "obj3")]
        init = [f for f in init if f not in drop_init] + [f for f in extra_init if f not in init]
        return Problem("problem1", objects=objects, init=init, goal=list(goal))

    def _menu(self, view: CoreView, display: Optional[Display] = None) -> MenuNode:
        return menu.main_menu(view, display or Display(), self.vocabulary, self.cell)

    def _find(self, root: MenuNode, match) -> Optional[Tuple[Tuple[str, ...], Command]]:
        for path, cmd in root.leaves():
            if cmd is not None and match(cmd):
                return path, cmd
        return None

    def _complete(self, pred: str, name: str, names: Dict[str, str]) -> Optional[Predicate]:
        """A well-typed fact of `pred` that mentions `name`: the old GUI logged a condition as
        one landmark and the predicate ('obj1 on', 'posB stackable'), usually the first
        argument; where that is ill-typed ('posB stackable': stackable takes an object first)
        the landmark is put in the first argument that can take it."""
        d = self.vocabulary.predicates.get(pred)
        if d is None or name not in names:
            return None
        types = self.vocabulary.types
        for slot, want in enumerate(d.param_types):
            if not types.is_a(names[name], want):
                continue
            args = [None] * d.arity
            args[slot] = name
            for i, w in enumerate(d.param_types):
                if args[i] is None:
                    other = [n for n, t in names.items()
                             if n not in args and types.is_a(t, w)]
                    if not other:
                        break
                    args[i] = other[-1]
            else:
                return Predicate(pred, tuple(args))
        return None

    # ---- one event ------------------------------------------------------------------------------
    def interaction(self, e: Event) -> Optional[Interaction]:
        handler = getattr(self, "_e" + e.code.replace(".", "_"), None)
        if handler is None:
            return None
        try:
            found = handler(e)
        except (ValueError, DomainError, KeyError, IndexError):
            return None
        if found is None:
            return None
        how, service = found
        return Interaction(e, how, service)

    def _menu_hit(self, view, match, display=None):
        hit = self._find(self._menu(view, display), match)
        if hit is None:
            return None
        path, cmd = hit
        return "menu: " + _path(path), cmd.service or KIND_SERVICE.get(cmd.kind, "")

    def _action_view(self, action: ActionModel, names: Sequence[str] = ()) -> CoreView:
        return CoreView(action=action, action_names=list(names) or [action.name])

    def _problem_view(self, problem: Problem, plan: Optional[PlanView] = None) -> CoreView:
        a = self._action()
        return CoreView(action=a, action_names=[a.name], problem=problem,
                        problem_names=[problem.name], plan=plan)

    # 0: a study login -> the status panel's user
    def _e0(self, e):
        user = e.text.replace("create user", "").strip() or "user"
        p = panels.status_panel(CoreView(), Display(user=user))
        if user not in p.text:
            return None
        return (f"roslaunch iropro iropro.launch user:={user} (each user a database: "
                f"db_path:=...): the status panel shows 'user {user}'", "")

    # actions
    def _e1_1(self, e):
        return self._menu_hit(CoreView(), lambda c: c.service == "add_action")

    def _e1_2(self, e):
        name = e.detail
        return self._menu_hit(CoreView(action_names=[name]),
                              lambda c: c.service == "open_action" and c.get("action") == name)

    def _e2_0_1(self, e):
        return self._refresh()

    _e4_0_1 = _e2_0_1

    def _refresh(self):
        hit = self._menu_hit(CoreView(), lambda c: c.kind == "refresh")
        return None if hit is None else (hit[0] + " (re-reads the core's latched topics and "
                                                  "redraws every marker and panel)",
                                         "list_actions, list_problems")

    def _named_action(self, e, service):
        name = e.detail or "action1"
        return self._menu_hit(self._action_view(self._action(name)),
                              lambda c: c.service == service and c.get("action") == name)

    def _e2_0_2(self, e):
        return self._named_action(e, "save_action")

    def _e2_0_3(self, e):
        return self._named_action(e, "quit_action")

    def _e2_0_4(self, e):
        new = e.text.replace("renamed action to", "").strip()
        hit = self._menu_hit(self._action_view(self._action()),
                             lambda c: c.service == "rename_action")
        if hit is None:
            return None
        return (hit[0] + f" (a typed name like {new}: rosrun iropro iropro_cli rename-action "
                         f"action1 {new})", hit[1])

    def _switch(self, e):
        name = VIEW_NAMES.get(e.detail)
        if name is None:
            return None
        return self._menu_hit(CoreView(), lambda c: c.kind == "view" and c.get("view") == name)

    _e2_0_5 = _switch
    _e4_0_5 = _switch

    def _e2_1_1(self, e):
        which = {"precondition": "precondition", "effect": "effect"}.get(e.detail.lower())
        if which is None:
            return None
        return self._menu_hit(self._action_view(self._action()),
                              lambda c: c.service == "detect_conditions" and
                              c.get("which") == which)

    def _e2_1_2(self, e):
        new = e.detail
        # a generated move whose 'from' was generalised once: every type has a parameter to go to
        a = self._action(conditions=[Predicate("on", ("?obj1", "?posB")),
                                     Predicate("clear", ("?posM",))],
                         effects=[Predicate("on", ("?obj1", "?posM"))],
                         types={"posB": "element"})
        return self._menu_hit(self._action_view(a), lambda c: c.service == "change_type" and
                              c.get("type") == new)

    def _e2_2_1(self, e):
        return self._menu_hit(self._action_view(self._action()),
                              lambda c: c.service == "start_demo")

    def _e2_2_2(self, e):
        return self._menu_hit(self._action_view(self._action()),
                              lambda c: c.service == "stop_demo")

    def _e2_2_4(self, e):
        return self._menu_hit(self._action_view(self._action()), lambda c: c.kind == "replay")

    def _condition(self, e, op):
        label, words = e.text.split(":", 1)
        section = "precondition" if "precondition" in label else \
            "effect" if "effect" in label else None
        if section is None:
            return None
        pred, first = _parse_fact(words.strip())
        names = {p.name: p.type for p in self._action().parameters}
        lit = self._complete(pred, "?" + first, names)
        if lit is None:
            return None
        if op == "add":
            a = self._action()
            return self._menu_hit(self._action_view(a), lambda c: c.service == "add_condition"
                                  and c.get("section") == section and
                                  _same_shape(_fact_of(c), lit, "?" + first))
        present = [lit]
        a = self._action(conditions=present if section == "precondition" else (),
                         effects=present if section == "effect" else ())
        return self._menu_hit(self._action_view(a), lambda c: c.service == "delete_condition"
                              and c.get("section") == section and _fact_of(c) == lit)

    def _e2_3_1(self, e):
        return self._condition(e, "delete")

    def _e2_3_2(self, e):
        return self._condition(e, "add")

    def _e2_3_3(self, e):
        return self._menu_hit(self._action_view(self._action()),
                              lambda c: c.service == "generate_action")

    # problems
    def _e3_1(self, e):
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "add_problem")

    def _e3_2(self, e):
        name = e.detail
        v = self._problem_view(self._problem())
        v.problem_names = [name]
        return self._menu_hit(v, lambda c: c.service == "open_problem" and
                              c.get("problem") == name)

    def _e4_0_2(self, e):
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "save_problem")

    def _e4_0_3(self, e):
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "quit_problem")

    def _e4_1_1(self, e):
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "detect_initial_state" and
                              not c.get("use_model"))

    def _e4_1_2(self, e):
        new = e.detail
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "change_object_type" and
                              c.get("type") == new)

    def _problem_fact(self, e, service, where):
        pred, first = _parse_fact(e.detail)
        names = self._problem().objects
        lit = self._complete(pred, first, names)
        if lit is None:
            return None
        if service.startswith("add"):
            if where == "init":
                p = self._problem(drop_init=[lit])
            else:
                p = self._problem()
            return self._menu_hit(self._problem_view(p), lambda c: c.service == service and
                                  _same_shape(_fact_of(c), lit, first))
        p = self._problem(goal=[lit]) if where == "goal" else self._problem(extra_init=[lit])
        return self._menu_hit(self._problem_view(p), lambda c: c.service == service and
                              _fact_of(c) == lit)

    def _e4_1_3(self, e):
        return self._problem_fact(e, "delete_initial_fact", "init")

    def _e4_1_4(self, e):
        return self._problem_fact(e, "add_initial_fact", "init")

    def _e4_2_1(self, e):
        return self._problem_fact(e, "add_goal", "goal")

    def _e4_2_2(self, e):
        return self._problem_fact(e, "delete_goal", "goal")

    def _e4_2_3(self, e):
        return self._menu_hit(self._problem_view(self._problem()), lambda c: c.kind == "solve")

    def _e4_3_1(self, e):
        return self._menu_hit(self._problem_view(self._problem()),
                              lambda c: c.service == "show_hints")

    def _plan(self, steps: int, outcome: str) -> PlanView:
        return PlanView("problem1", outcome, "" if steps else "the goal cannot be reached",
                        [PlanStep("action1", ("obj1", "posA", "posM"),
                                  "action1 obj1 from posA to posM")] * steps)

    def _e4_3_0(self, e):
        """'no steps generated': the old GUI logging solve's outcome; here the plan panel."""
        p = panels.plan_panel(self._problem_view(self._problem(), self._plan(0, "no plan")),
                              Display())
        if "no plan" not in p.lines[0].text or p.lines[0].color != panels.BAD:
            return None
        return "Problems > Solve: the plan panel's title says 'no plan', in red", "solve"

    def _e4_3_0_1(self, e):
        n = int(e.text.rsplit(":", 1)[1])
        p = panels.plan_panel(self._problem_view(self._problem(), self._plan(n, "plan found")),
                              Display())
        steps = [line for line in p.lines if line.text.split(".")[0].isdigit()]
        if p.lines[0].color != panels.GOOD or len(steps) != n:
            return None
        return (f"Problems > Solve: the plan panel's title says 'plan found, {n} step"
                f"{'s' if n != 1 else ''}', in green, with the steps numbered", "solve")

    def _e4_3_2(self, e):
        v = self._problem_view(self._problem(), self._plan(1, "plan found"))
        return self._menu_hit(v, lambda c: c.kind == "execute")


def _same_shape(fact: Predicate, like: Predicate, name: str) -> bool:
    """Same predicate and polarity, with `name` where `like` has it."""
    return fact.name == like.name and fact.negated == like.negated and \
        len(fact.args) == len(like.args) and fact.args[like.args.index(name)] == name


def _fact_of(cmd: Command) -> Predicate:
    return Predicate.parse(cmd.get("text", ""))


def summarize(events: Iterable[Event], mapper: ActivityMapper):
    """(the JSON summary, [(event, interaction or None)])."""
    rows = []
    unsupported = []
    for e in events:
        it = mapper.interaction(e)
        rows.append((e, it))
        if it is None:
            # an unknown code is reported as such; a known one with the detail that failed
            known = hasattr(mapper, "_e" + e.code.replace(".", "_"))
            kind = f"{e.code} ({e.text})" if known else e.code
            if kind not in unsupported:
                unsupported.append(kind)
    supported = sum(1 for _, it in rows if it is not None)
    return {"events": len(rows), "supported": supported, "unsupported": unsupported}, rows


def table(rows) -> List[str]:
    """Per event kind: how often, and the interaction (the first one found)."""
    counts = collections.OrderedDict()
    for e, it in rows:
        key = e.code
        if key not in counts:
            counts[key] = [0, e.text, it]
        counts[key][0] += 1
        if counts[key][2] is None and it is not None:
            counts[key][2] = it
    out = []
    for code in sorted(counts, key=lambda c: [int(x) for x in c.split(".")]):
        n, text, it = counts[code]
        how = it.how if it is not None else "UNSUPPORTED"
        svc = f" [{it.service}]" if it is not None and it.service else ""
        out.append(f"{code:8s} {n:5d}  {text[:40]:40s} -> {how}{svc}")
    return out
