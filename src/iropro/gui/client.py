"""What the GUI needs from the core, without ROS: a call per service and plan execution.

The node's implementation (ros_client.RosCoreClient) makes these ROS service calls and the
execute action's goal; unit tests use stand-ins or the real TeachingCore in-process. Replies are
plain Python (iropro.domain objects), so the controller never touches a message.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional

from ..domain import ActionModel, Problem, WorldState
from .view import PlanView, ShelfView


@dataclass
class Reply:
    success: bool
    message: str
    warnings: List[str] = field(default_factory=list)
    description: List[str] = field(default_factory=list)
    names: List[str] = field(default_factory=list)
    action: Optional[ActionModel] = None        # None: the reply names no action
    problem: Optional[Problem] = None
    state: Optional[WorldState] = None
    notes: List[str] = field(default_factory=list)
    plan: Optional[PlanView] = None
    shelf: Optional[ShelfView] = None
    report: List[str] = field(default_factory=list)     # learn_demo: what the recording gave


class CoreClient:
    """The core's services by their names in docs/CORE_API.md (add_action, solve, ...), the
    simulator-facing relax_arm and stop, the shelf node's select/specify/confirm as
    shelf/<name>, and the execute action."""

    def call(self, service: str, **request) -> Reply:
        raise NotImplementedError

    def execute(self, problem: str, check_perception: bool,
                done: Callable[[bool, str], None], on_failure: str = "replan") -> Reply:
        """Send the execute goal and return at once (accepted or not); done(success, message)
        is called when the core finishes. Progress is read from the action's topics.
        on_failure: what the core does when a step fails (ExecutePlan.on_failure); with
        "ask" it waits for call("execution_choice", choice=...)."""
        raise NotImplementedError

    def cancel_execution(self) -> None:
        raise NotImplementedError
