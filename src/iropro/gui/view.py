"""What the GUI shows, split by who owns it.

CoreView is a copy of what the core last said (its latched topics and its replies): the open
action and problem, the name lists, the latest plan, the world state, the shelf's proposals. It
can be thrown away and rebuilt at any time from the core ("Refresh"), which is what makes the
GUI hold no work of its own. Display is what only the GUI decides: the status line, which panel
is in front, the chosen reference landmark, the user's name, and what the GUI believes about the
arms (relaxed or held: nothing tells it, see CORE_API gaps in docs/GUI.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from ..domain import ActionModel, PlanStep, Problem, WorldState

OUTCOME_PLAN_FOUND = "plan found"
OUTCOME_GOAL_TRUE = "goal already true"
OUTCOME_NO_PLAN = "no plan"
OUTCOME_PLANNER_ERROR = "planner error"
OUTCOME_TIMEOUT = "timeout"

VIEWS = ("action model", "demonstration", "perception", "problem", "plan")


@dataclass
class PlanView:
    problem: str = ""
    outcome: str = ""
    message: str = ""
    steps: List[PlanStep] = field(default_factory=list)
    hints: List[str] = field(default_factory=list)
    hint_kinds: List[str] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def executable(self) -> bool:
        return self.outcome == OUTCOME_PLAN_FOUND and bool(self.steps)


@dataclass
class Progress:
    """Execution as the execute action's feedback and result tell it."""

    problem: str = ""
    state: str = "idle"             # idle, running, recovering, waiting_for_choice,
    #                                 succeeded, failed, stopped
    step: int = 0                   # 0-based, as in the feedback
    steps_total: int = 0
    keyframe: int = 0
    keyframes_total: int = 0
    text: str = ""
    message: str = ""
    steps_done: int = 0
    failure: str = ""               # what failed, while recovering or waiting for a choice
    choices: List[str] = field(default_factory=list)
    recoveries: List[str] = field(default_factory=list)   # what the core did, at the end

    @property
    def active(self) -> bool:
        return self.state in ("running", "recovering", "waiting_for_choice")


@dataclass
class ShelfProposal:
    rank: int
    text: str
    probability: float


@dataclass
class ShelfView:
    status: str = ""                # ok, empty, bad placement, conflict
    message: str = ""
    proposals: List[ShelfProposal] = field(default_factory=list)
    selected_rank: int = 0          # 0 = none selected
    confirmed: bool = False
    specified: Dict[str, int] = field(default_factory=dict)   # parameter -> value (set ones)


@dataclass
class CoreView:
    action: Optional[ActionModel] = None
    action_lines: List[str] = field(default_factory=list)     # the core's English for it
    action_names: List[str] = field(default_factory=list)
    problem: Optional[Problem] = None
    problem_names: List[str] = field(default_factory=list)
    plan: Optional[PlanView] = None
    hint_lines: List[str] = field(default_factory=list)       # the last Show hints
    hints_for: str = ""                                       # the problem they are about
    world: Optional[WorldState] = None
    world_notes: List[str] = field(default_factory=list)      # "obj1: why its type and place"
    demo_lines: List[str] = field(default_factory=list)       # the last demonstration reply
    recordings: List[str] = field(default_factory=list)       # recordings to learn from (paths)
    shelf: Optional[ShelfView] = None
    progress: Progress = field(default_factory=Progress)

    def plan_for(self, problem: str) -> Optional[PlanView]:
        if self.plan is not None and self.plan.problem.lower() == (problem or "").lower():
            return self.plan
        return None


@dataclass
class Status:
    text: str = "ready: right-click the iRoPro menu beside the robot"
    level: str = "info"             # info, ok, refused, warning, busy
    details: List[str] = field(default_factory=list)
    source: str = ""                # the click that caused it ("<marker>/<entry id>")


@dataclass
class Display:
    user: str = ""
    session: str = ""               # where the core keeps the work (its database), when known
    status: Status = field(default_factory=Status)
    focus: str = "action model"     # one of VIEWS
    reference: str = ""             # landmark for saved poses; "" = the nearest
    relaxed: Dict[str, bool] = field(default_factory=lambda: {"left": False, "right": False})
    busy: str = ""                  # a long operation the GUI is waiting for
    on_failure: str = "ask"         # what execution does when a step fails: ask, replan, stop


def step_label(i: int, step: PlanStep) -> str:
    return f"{i + 1}. {step.text or step.pddl()}"


def parameter_label(name: str) -> str:
    return name[1:] if name.startswith("?") else name


Color = Tuple[float, float, float]
