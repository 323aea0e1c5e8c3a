"""From a click to the core: what each menu command does, and what the user is told.

GuiController runs one Command at a time against a CoreClient and leaves the outcome in the
Display's status line (green done, orange done with warnings, red refused, yellow busy). It
changes the CoreView only with what the core answered (name lists, English descriptions,
hints); the open action, problem, plan and world come from the core's latched topics (the node
feeds them in through the on_* methods), so a click that the core refuses changes nothing here
either. The few checks made before calling (solve with no actions, execute with no plan, drag a
held arm) only spare the user a call that would store a useless result or move nothing.
"""
from __future__ import annotations

import threading
from typing import Callable, Optional

from ..domain import ActionModel, Problem, WorldState
from .client import CoreClient, Reply
from .menu import ON_FAILURE, Command
from .view import CoreView, Display, PlanView, Progress, ShelfView, Status, VIEWS

# Core services whose reply describes a detection (facts with their reasons)
DETECTING = ("detect_world", "detect_conditions", "start_demo", "stop_demo",
             "detect_initial_state")
DEMONSTRATING = ("detect_conditions", "start_demo", "stop_demo")
# what takes long enough that the user should see "busy" (the node runs them in its worker)
SLOW = ("replay", "solve", "start_demo", "stop_demo", "detect_conditions",
        "detect_initial_state", "detect_world", "replay_demo", "learn")


def is_slow(cmd: Command) -> bool:
    return cmd.kind in SLOW or cmd.service in SLOW


class GuiController:
    def __init__(self, client: CoreClient, view: Optional[CoreView] = None,
                 display: Optional[Display] = None, check_perception: bool = True,
                 refresher: Callable[[], None] = lambda: None,
                 changed: Callable[[], None] = lambda: None):
        self.client = client
        self.changed = changed               # something changed outside run(): redraw
        self.view = view or CoreView()
        self.display = display or Display()
        self.check_perception = check_perception
        self.refresher = refresher           # the node re-reads the core's latched topics
        self.on_status: Callable[[Status], None] = lambda s: None
        self._ctx = threading.local()        # the click being handled, per thread

    # ---- the status line ----------------------------------------------------------------------
    def say(self, text: str, level: str = "info", details=(), source: Optional[str] = None) -> None:
        if source is None:
            source = getattr(self._ctx, "source", "")
        self.display.status = Status(text, level, list(details), source)
        self.on_status(self.display.status)

    def _said(self, reply: Reply, done: str = "") -> None:
        if reply.success:
            text = reply.message + (f" - {done}" if done else "")
            self.say(text, "warning" if reply.warnings else "ok", reply.warnings)
        else:
            self.say(f"not done: {reply.message} (nothing was changed)", "refused",
                     reply.warnings)

    # ---- what the core publishes (fed by the node) --------------------------------------------
    def on_action(self, action: Optional[ActionModel]) -> None:
        self.view.action = action if action is not None and action.name else None
        if self.view.action is None:
            self.view.action_lines = []

    def on_problem(self, problem: Optional[Problem]) -> None:
        self.view.problem = problem if problem is not None and problem.name else None

    def on_plan(self, plan: Optional[PlanView]) -> None:
        self.view.plan = plan if plan is not None and plan.problem else None

    def on_world(self, world: Optional[WorldState]) -> None:
        self.view.world = world

    def on_shelf(self, shelf: Optional[ShelfView]) -> None:
        self.view.shelf = shelf

    def on_progress(self, progress: Progress) -> None:
        self.view.progress = progress

    def refresh_names(self) -> None:
        for service, attr in (("list_actions", "action_names"), ("list_problems", "problem_names")):
            r = self.client.call(service)
            if r.success:
                setattr(self.view, attr, list(r.names))

    def refresh_recordings(self) -> None:
        """The recordings the core can learn from (its folders; read at start and Refresh)."""
        r = self.client.call("list_recordings")
        if r.success:
            self.view.recordings = list(r.names)

    # ---- commands -----------------------------------------------------------------------------
    def run(self, cmd: Command, source: str = "") -> None:
        """Do one command; source (what was clicked) goes with every status it causes."""
        self._ctx.source = source
        try:
            handler = getattr(self, "_" + cmd.kind, None)
            if handler is None:
                self.say(f"the GUI does not know the command '{cmd.kind}' (nothing was "
                         f"changed)", "refused")
                return
            handler(cmd)
        finally:
            self._ctx.source = ""

    def _core(self, cmd: Command) -> None:
        service = cmd.service
        reply = self.client.call(service, **cmd.request())
        done = ""
        if reply.success:
            self._absorb(service, cmd, reply)
            done = self._named(service, cmd)
        self._said(reply, done)
        self.refresh_names()

    def _named(self, service: str, cmd: Command) -> str:
        """Generated names are said, with how to choose another."""
        if service == "add_action":
            n = cmd.get("action")
            return (f"the GUI named it {n}; rename it with Actions > Rename, or "
                    f"rosrun iropro iropro_cli rename-action {n} NAME")
        if service == "copy_action":
            n = cmd.get("new_name")
            return f"the GUI named the copy {n}; Actions > Rename {n} renames it"
        if service == "add_problem":
            n = cmd.get("problem")
            return (f"the GUI named it {n}; rename it with Problems > Rename, or "
                    f"rosrun iropro iropro_cli rename-problem {n} NAME")
        if service == "copy_problem":
            return f"the GUI named the copy {cmd.get('new_name')}"
        return ""

    def _absorb(self, service: str, cmd: Command, reply: Reply) -> None:
        v = self.view
        if reply.action is not None and reply.action.name and reply.description:
            v.action_lines = list(reply.description)
        if service in DETECTING and reply.notes:
            v.world_notes = list(reply.notes)
        if service in DEMONSTRATING and reply.description:
            v.demo_lines = list(reply.description)
        if service == "show_hints":
            # the hints themselves (the reply's description goes on with the whole model)
            v.hint_lines = list(reply.plan.hints) if reply.plan is not None else \
                list(reply.description)
            v.hints_for = cmd.get("problem", "")
            self.display.focus = "plan"
        if service in ("detect_conditions", "start_demo", "stop_demo", "detect_world"):
            self.display.focus = "demonstration" if service in ("start_demo", "stop_demo") \
                else "perception"
        if service == "detect_initial_state":
            self.display.focus = "problem"
        if service in ("generate_action", "open_action", "add_action", "copy_action"):
            self.display.focus = "action model"

    # solving and execution: checked first, so nothing useless is stored or sent
    def _solve(self, cmd: Command) -> None:
        problem = cmd.get("problem")
        names = self.client.call("list_actions")
        if names.success and not names.names:
            self.say(f"cannot solve {problem}: the robot knows no actions yet; teach one "
                     f"first (Actions > New action). Nothing was solved", "refused")
            return
        reply = self.client.call("solve", problem=problem)
        if not reply.success:
            self._said(reply)
            return
        plan = reply.plan
        if plan is not None:
            self.view.plan = plan
            self.display.focus = "plan"
            good = plan.outcome in ("plan found", "goal already true")
            level = "ok" if good else "refused"
            n = len(plan.steps)
            text = {"plan found": f"plan found for {problem}: {n} step{'s' if n != 1 else ''}"
                                  f" (Problems > Execute plan runs it)",
                    "goal already true": f"the goal of {problem} is already true"}.get(
                plan.outcome, f"{plan.outcome} for {problem}: {plan.message} "
                              f"(Problems > Show hints says why)")
            self.say(text, level, plan.hints[:3] if not good else plan.warnings)
        else:
            self._said(reply)
        self.refresh_names()

    def _show_plan(self, cmd: Command) -> None:
        reply = self.client.call("open_problem", problem=cmd.get("problem"))
        if not reply.success:
            self._said(reply)
            return
        self.display.focus = "plan"
        if reply.plan is not None and reply.plan.problem:
            self.view.plan = reply.plan
            self.say(f"the last plan of {cmd.get('problem')}: {reply.plan.outcome}",
                     "ok" if reply.plan.executable else "warning")
        else:
            self.say(f"{cmd.get('problem')} has not been solved yet: Problems > Solve", "warning")

    def _execute(self, cmd: Command) -> None:
        problem = cmd.get("problem")
        plan = self.view.plan_for(problem)
        if plan is None or not plan.executable:
            why = "it has not been solved" if plan is None else f"its last solve gave " \
                                                                 f"'{plan.outcome}'"
            self.say(f"no plan to execute for {problem}: {why}. Solve it first (Problems > "
                     f"Solve); nothing moved", "refused")
            return
        if self.view.progress.active:
            self.say("a plan is already executing: wait for it or stop it", "refused")
            return

        source = getattr(self._ctx, "source", "")

        def done(success: bool, message: str) -> None:
            self.display.busy = ""
            self.say(("executed: " if success else "execution stopped: ") + message,
                     "ok" if success else "refused", source=source)
            self.changed()

        before = (self.display.busy, self.view.progress)
        self.display.busy = f"executing the plan of {problem}"
        self.view.progress = Progress(problem=problem, state="running",
                                      steps_total=len(plan.steps))
        self.say(f"executing {problem}: {len(plan.steps)} steps", "busy")
        reply = self.client.execute(problem, self.check_perception, done,
                                    self.display.on_failure)
        if reply.success:
            # the core holds both arms before the robot moves
            self.display.relaxed = {arm: False for arm in self.display.relaxed}
        else:
            self.display.busy, self.view.progress = before
            self._said(reply)

    def _execution_choice(self, cmd: Command) -> None:
        choice = cmd.get("choice", "")
        if self.view.progress.state != "waiting_for_choice":
            self.say(f"no execution is waiting for a choice ('{choice}' not sent)", "refused")
            return
        reply = self.client.call("execution_choice", choice=choice)
        if reply.success:
            self.view.progress.state = "recovering"
            self.say(f"execution: {choice} (the robot goes on)", "busy")
        else:
            self._said(reply)

    def _on_failure(self, cmd: Command) -> None:
        policy = cmd.get("policy", "")
        words = dict(ON_FAILURE)
        if policy not in words:
            self.say(f"'{policy}' is not a choice for a failed step ({', '.join(words)})",
                     "refused")
            return
        self.display.on_failure = policy
        self.say(f"when a step fails, the robot will {words[policy]}", "ok")

    def _stop(self, cmd: Command) -> None:
        self.client.cancel_execution()
        reply = self.client.call("stop")
        self._said(reply)

    def _learn(self, cmd: Command) -> None:
        """Learn an action from a recording: the core re-enacts it on the table as it is."""
        path = cmd.get("path", "")
        self.display.relaxed = {arm: False for arm in self.display.relaxed}
        reply = self.client.call("learn_demo", path=path, name="")
        if reply.success:
            if reply.description:
                self.view.action_lines = list(reply.description)
            self.view.demo_lines = list(reply.report)
            self.display.focus = "demonstration"
        self._said(reply)
        self.refresh_names()
        self.refresh_recordings()

    def _replay(self, cmd: Command) -> None:
        action = cmd.get("action")
        self.display.relaxed = {arm: False for arm in self.display.relaxed}
        reply = self.client.call("replay_demo", action=action)
        self._said(reply)

    # the teaching arm
    def _relax(self, cmd: Command) -> None:
        arm, relaxed = cmd.get("arm"), bool(cmd.get("relaxed"))
        reply = self.client.call("relax_arm", arm=arm, relaxed=relaxed)
        if reply.success:
            self.display.relaxed[arm] = relaxed
            self.say(f"the {arm} arm is relaxed: drag its gripper marker to move it, then "
                     f"Save pose" if relaxed else f"the {arm} arm is held still", "ok")
        else:
            self._said(reply)

    def drag_refused(self, arm: str) -> bool:
        """A drag of a held arm: said, and nothing is sent (True: refused)."""
        if self.display.relaxed.get(arm, False):
            return False
        self.say(f"the {arm} arm is held, so dragging does not move it: right-click its "
                 f"gripper > Relax arm first (the marker went back to the gripper)", "refused",
                 source=f"drag/{arm}")
        return True

    # GUI-only commands
    def _reference(self, cmd: Command) -> None:
        name = cmd.get("name", "")
        self.display.reference = name
        self.say(f"poses are now saved relative to {name}" if name else
                 "poses are now saved relative to the nearest landmark", "ok")

    def _view(self, cmd: Command) -> None:
        name = cmd.get("view")
        if name not in VIEWS:
            self.say(f"there is no view '{name}' (views: {', '.join(VIEWS)})", "refused")
            return
        self.display.focus = name
        self.say(f"showing the {name}", "info")

    def _refresh(self, cmd: Command) -> None:
        self.refresher()
        self.refresh_names()
        self.refresh_recordings()
        self.say("read everything from the core again", "ok")

    def _explain(self, cmd: Command) -> None:
        self.say(cmd.get("text", ""), "info")

    def _shelf(self, cmd: Command) -> None:
        reply = self.client.call("shelf/" + cmd.service, **cmd.request())
        if reply.success and reply.shelf is not None:
            self.view.shelf = reply.shelf
        self._said(reply)
