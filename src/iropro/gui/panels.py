"""The text panels: the open action, the problem, the plan, hints and status, in plain English.

Each panel is a list of lines, each with a colour that says how things went (plan found green,
no plan red, refused red, warnings orange, running yellow), so a user sees the outcome before
reading it. markers.py turns panels into TEXT_VIEW_FACING markers; nothing here needs ROS.
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass, field
from typing import List, Tuple

from ..domain import ActionModel, KEYFRAME_POSE, Vocabulary
from .view import (OUTCOME_GOAL_TRUE, OUTCOME_NO_PLAN, OUTCOME_PLAN_FOUND, CoreView, Display,
                   parameter_label, step_label)

Color = Tuple[float, float, float]
TITLE: Color = (0.55, 0.85, 1.0)
TEXT: Color = (0.95, 0.95, 0.95)
DIM: Color = (0.72, 0.72, 0.72)
GOOD: Color = (0.35, 0.95, 0.4)
BAD: Color = (1.0, 0.38, 0.32)
WARN: Color = (1.0, 0.72, 0.25)
BUSY: Color = (1.0, 0.93, 0.3)

OUTCOME_COLORS = {OUTCOME_PLAN_FOUND: GOOD, OUTCOME_GOAL_TRUE: TITLE, OUTCOME_NO_PLAN: BAD}
LEVEL_COLORS = {"info": TEXT, "ok": GOOD, "refused": BAD, "warning": WARN, "busy": BUSY}
WIDTH = 52              # characters per line before wrapping
MAX_LINES = 16          # per panel; the rest is summarised in one line


@dataclass
class Line:
    text: str
    color: Color = TEXT
    scale: float = 1.0          # relative text height (titles are larger)


@dataclass
class Panel:
    name: str                   # status, action, problem, plan, hints, detail
    lines: List[Line] = field(default_factory=list)
    focused: bool = False

    def add(self, text: str, color: Color = TEXT, scale: float = 1.0, indent: str = "") -> None:
        for i, part in enumerate(textwrap.wrap(text, WIDTH - len(indent)) or [""]):
            self.lines.append(Line((indent if i == 0 else indent + "  ") + part, color, scale))

    def title(self, text: str, color: Color = TITLE) -> None:
        self.lines.append(Line(text, color, 1.3))

    def clip(self, limit: int = MAX_LINES) -> "Panel":
        if len(self.lines) > limit:
            hidden = len(self.lines) - (limit - 1)
            self.lines = self.lines[:limit - 1] + [Line(f"... and {hidden} more lines "
                                                        f"(View > {self.name})", DIM)]
        return self

    @property
    def text(self) -> str:
        return "\n".join(line.text for line in self.lines)


# --------------------------------------------------------------------------------------------
def status_panel(view: CoreView, display: Display) -> Panel:
    p = Panel("status")
    who = f"user {display.user}" if display.user else "iRoPro"
    p.title(who + (f"  -  session {display.session}" if display.session else ""))
    a = view.action.name if view.action and view.action.name else "none"
    pr = view.problem.name if view.problem and view.problem.name else "none"
    ref = display.reference or "nearest landmark"
    arms = ", ".join(f"{arm} {'relaxed' if r else 'held'}" for arm, r in
                     sorted(display.relaxed.items()))
    p.add(f"open: action {a}, problem {pr}", DIM)
    p.add(f"poses saved relative to {ref}; arms: {arms}", DIM)
    s = display.status
    p.add(s.text, LEVEL_COLORS.get(s.level, TEXT), 1.1)
    for d in s.details[:4]:
        p.add(d, WARN if s.level in ("ok", "warning", "info") else LEVEL_COLORS.get(s.level, TEXT),
              indent="  ")
    if len(s.details) > 4:
        p.add(f"... {len(s.details) - 4} more", DIM, indent="  ")
    if display.busy:
        p.add(f"busy: {display.busy} (Problems > Stop the robot halts it)", BUSY)
    return p


def action_panel(view: CoreView, display: Display, vocabulary: Vocabulary, cell=None) -> Panel:
    p = Panel("action model", focused=display.focus in ("action model", "demonstration"))
    a = view.action
    if a is None or not a.name:
        p.title("Action: none open")
        p.add("Actions > New action, or Actions > Open", DIM)
        return p
    gripper = cell.arms[a.arm].gripper if cell is not None and a.arm in cell.arms else ""
    p.title(f"Action {a.name}  ({a.arm} arm" + (f", {gripper})" if gripper else ")"))
    params = ", ".join(f"{parameter_label(x.name)} ({x.type})" for x in a.parameters)
    p.add("works on: " + (params or "nothing yet (demonstrate, then generate)"))
    p.add("WHEN (preconditions):", TITLE)
    if not a.preconditions:
        p.add("always (no preconditions)", DIM, indent="  ")
    for lit in a.preconditions:
        p.add(vocabulary.english(lit), indent="  ")
    p.add("THEN (effects):", TITLE)
    if not a.effects:
        p.add("nothing changes (no effects): the planner will never use it", WARN, indent="  ")
    for lit in a.effects:
        p.add(vocabulary.english(lit), BAD if lit.negated else GOOD, indent="  ")
    poses = sum(1 for k in a.keyframes if k.kind == KEYFRAME_POSE)
    p.add(f"motion: {poses} poses, {len(a.keyframes) - poses} gripper steps", DIM)
    bound = [line for line in view.action_lines if line.startswith("demonstrated with")]
    if bound:
        p.add(bound[0], DIM)
    for line in view.action_lines:          # where its arm gets to, as the core worked it out
        if line.startswith("reach: "):
            p.add("WHERE: " + line[len("reach: "):], TEXT)
    if display.focus == "demonstration":
        demonstration_lines(p, a, view)
    return p.clip(24 if p.focused else MAX_LINES)


def demonstration_lines(p: Panel, a: ActionModel, view: CoreView) -> None:
    p.add("DEMONSTRATION:", TITLE)
    for line in view.demo_lines:
        p.add(line, indent="  ")
    for i, k in enumerate(a.keyframes, 1):
        if k.kind == KEYFRAME_POSE:
            p.add(f"{i}. pose relative to {parameter_label(k.reference)}", DIM, indent="  ")
        else:
            p.add(f"{i}. gripper {k.gripper_command}", DIM, indent="  ")


def problem_panel(view: CoreView, display: Display, vocabulary: Vocabulary) -> Panel:
    p = Panel("problem", focused=display.focus == "problem")
    pr = view.problem
    if pr is None or not pr.name:
        p.title("Problem: none open")
        p.add("Problems > New problem, or Problems > Open", DIM)
        return p
    p.title(f"Problem {pr.name}")
    objs = ", ".join(f"{n} ({t})" for n, t in pr.objects.items() if t != "position")
    p.add("objects: " + (objs or "none: Problems > Detect initial state"))
    p.add("INITIALLY:", TITLE)
    for line in state_summary(vocabulary, pr.init, full=p.focused):
        p.add(line, indent="  ")
    p.add("GOAL:", TITLE)
    if not pr.goal:
        p.add("no goal yet: Problems > Goal > Add a goal fact", WARN, indent="  ")
    for g in pr.goal:
        p.add(vocabulary.english(g), indent="  ")
    return p.clip(24 if p.focused else MAX_LINES)


def state_summary(vocabulary: Vocabulary, facts, full: bool = False) -> List[str]:
    """A state in a few lines: what is on what one per line, then who is clear / flat / thin;
    the many "stackable" facts are counted unless full."""
    facts = list(facts)
    out = [vocabulary.english(f) for f in facts if f.name == "on"]
    by_name: dict = {}
    for f in facts:
        if f.name != "on" and len(f.args) == 1:
            by_name.setdefault(f.name, []).append(f.args[0])
    for name, args in by_name.items():
        words = args[0] if len(args) == 1 else ", ".join(args[:-1]) + " and " + args[-1]
        out.append(f"{words} {'is' if len(args) == 1 else 'are'} {name}")
    stack = [f for f in facts if f.name not in ("on",) and len(f.args) != 1]
    if stack and full:
        out += [vocabulary.english(f) for f in stack]
    elif stack:
        out.append(f"and {len(stack)} facts about what may stand on what (View > problem)")
    return out or ["nothing"]


def plan_panel(view: CoreView, display: Display) -> Panel:
    """The last plan of the open problem, its execution step by step, and why there is no
    plan (the hints of the last Show hints, else those the solve gave)."""
    p = Panel("plan", focused=display.focus == "plan")
    pr = view.problem.name if view.problem and view.problem.name else ""
    plan = view.plan_for(pr) if pr else view.plan
    prog = view.progress
    if plan is None:
        p.title("Plan: none yet" + (f" for {pr}" if pr else ""), DIM)
        p.add("Problems > Solve", DIM)
        return p
    n = len(plan.steps)
    color = OUTCOME_COLORS.get(plan.outcome, BAD)
    head = plan.outcome or "not solved"
    if plan.outcome == OUTCOME_PLAN_FOUND:
        head += f", {n} step{'s' if n != 1 else ''}"
    p.title(f"Plan for {plan.problem}: {head}", color)
    if plan.message and plan.outcome != OUTCOME_PLAN_FOUND:
        p.add(plan.message, color)
    running = prog.problem.lower() == plan.problem.lower() and prog.state != "idle"
    for i, s in enumerate(plan.steps):
        label = step_label(i, s)
        if running and (i < prog.steps_done or (prog.state == "succeeded")):
            p.add(label + "   - done", GOOD)
        elif running and prog.state == "running" and i == prog.step:
            p.add(">> " + label + f"   (keyframe {prog.keyframe + 1}/{prog.keyframes_total})",
                  BUSY)
        elif running and prog.state in ("failed", "stopped") and i == prog.steps_done:
            p.add(label + f"   - {prog.state}", BAD)
        elif running and prog.state in ("recovering", "waiting_for_choice") and i == prog.step:
            p.add(label + "   - failed", BAD)
        else:
            p.add(label)
    if running:
        if prog.state == "running":
            p.add(f"executing: {prog.text}", BUSY)
        elif prog.state == "recovering":
            p.add(f"recovering: {prog.failure}", WARN)
            p.add(prog.text, BUSY, indent="  ")
        elif prog.state == "waiting_for_choice":
            p.add(f"step {prog.step + 1} failed: {prog.failure}", BAD)
            p.add("the robot waits: iRoPro menu > Execution waits > retry the step, continue "
                  "(it is done), re-plan, or stop", WARN, indent="  ")
        elif prog.state == "succeeded":
            p.add(f"executed: {prog.message}", GOOD)
        else:
            p.add(f"execution {prog.state}: {prog.message}", BAD)
        for r in prog.recoveries:
            p.add(f"recovered: {r}", WARN, indent="  ")
    hints = view.hint_lines if view.hints_for.lower() == plan.problem.lower() else plan.hints
    if hints:
        p.add("WHY (hints):" if plan.outcome != OUTCOME_PLAN_FOUND else "HINTS:", WARN)
        for h in hints:
            p.add(h, WARN, indent="  ")
    elif plan.outcome not in (OUTCOME_PLAN_FOUND, OUTCOME_GOAL_TRUE, ""):
        p.add("Problems > Show hints says why", DIM)
    return p.clip(24 if p.focused else 13)


def perception_panel(view: CoreView, display: Display, vocabulary: Vocabulary) -> Panel:
    """What the last detection saw, and why: each object's type and place, in English."""
    p = Panel("perception", focused=True)
    p.title("What the robot sees")
    if view.world is None:
        p.add("nothing detected yet: Actions > Demonstration > Detect, or Problems > Detect",
              DIM)
        return p
    w = view.world
    objs = [lm for lm in w.landmarks.values() if lm.kind == "object"]
    p.add(", ".join(f"{lm.name} ({lm.type})" for lm in objs) or "no objects")
    notes = {n.split(":", 1)[0]: n.split(":", 1)[1].strip() for n in view.world_notes if ":" in n}
    for lm in objs:
        if lm.name in notes:
            p.add(f"{lm.name}: {notes[lm.name]}", DIM, indent="  ")
    for f in w.facts:
        if f.name == "on":
            r = w.reason(f)
            p.add(vocabulary.english(f) + (f" ({r})" if r else ""), indent="  ")
    for line in state_summary(vocabulary, [f for f in w.facts if f.name != "on"]):
        p.add(line, DIM, indent="  ")
    return p.clip(15)


def all_panels(view: CoreView, display: Display, vocabulary: Vocabulary, cell=None) -> List[Panel]:
    """Status on top; the action side (action model, or what perception saw) on the left; the
    problem and its plan on the right (markers.PanelLayout stacks each column)."""
    left = perception_panel(view, display, vocabulary) if display.focus == "perception" \
        else action_panel(view, display, vocabulary, cell)
    return [status_panel(view, display), left, problem_panel(view, display, vocabulary),
            plan_panel(view, display)]
