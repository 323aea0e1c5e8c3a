"""The GUI's logic against the real teaching core, in-process (no ROS): the stand-in for
iropro_core's services that the GUI's unit tests click through.

InProcessCore is a CoreClient over a TeachingCore on core_helpers' TableWorld (a small
simulated table with a hand per arm, the breadth-first test planner and the gantry arms), wired
the way the node wires the ROS client: the core's on_* listeners feed the controller as its
latched topics would. Menu paths are clicked the way a user would: find the entry by its titles,
run its command.
"""
import pytest
from core_helpers import CELL, TableWorld, make_core

from iropro.core.errors import CoreError
from iropro.core.session import TeachingCore
from iropro.domain import DomainError
from iropro.gui import menu
from iropro.gui.client import CoreClient, Reply
from iropro.gui.controller import GuiController
from iropro.gui.view import PlanView, Progress

VOCAB = CELL.vocabulary()


def plan_view(sol):
    if sol is None:
        return None
    return PlanView(sol.problem, sol.outcome, sol.message, list(sol.steps),
                    [h.text for h in sol.hints], [h.kind for h in sol.hints], list(sol.warnings),
                    float(sol.seconds))


class InProcessCore(CoreClient):
    def __init__(self, core: TeachingCore, world: TableWorld):
        self.core, self.world = core, world
        self.calls = []             # (service, request) in order
        self.relaxed = {"left": False, "right": False}
        self.controller = None
        c = core
        self.table = {
            "list_actions": lambda r: c.list_actions(),
            "add_action": lambda r: c.add_action(r["action"], r.get("arm") or "left"),
            "open_action": lambda r: c.open_action(r["action"]),
            "save_action": lambda r: c.save_action(r.get("action", "")),
            "quit_action": lambda r: c.quit_action(r.get("action", "")),
            "rename_action": lambda r: c.rename_action(r["action"], r["new_name"]),
            "copy_action": lambda r: c.copy_action(r["action"], r["new_name"]),
            "delete_action": lambda r: c.delete_action(r["action"]),
            "detect_conditions": lambda r: c.detect_conditions(r["action"], r["which"]),
            "generate_action": lambda r: c.generate_action(r["action"]),
            "start_demo": lambda r: c.start_demo(r.get("action", ""), r.get("arm", "")),
            "save_pose": lambda r: c.save_pose(r.get("arm", ""), r.get("reference", "")),
            "gripper": lambda r: c.gripper(r.get("arm", ""), r["gripper_command"],
                                           r.get("gripper_position", 0.0)),
            "stop_demo": lambda r: c.stop_demo(),
            "replay_demo": lambda r: c.replay_demo(r["action"]),
            "add_condition": lambda r: c.edit_condition(r["target"], r["section"], r["text"],
                                                        "add"),
            "delete_condition": lambda r: c.edit_condition(r["target"], r["section"],
                                                           r["text"], "delete"),
            "negate_condition": lambda r: c.edit_condition(r["target"], r["section"],
                                                           r["text"], "negate"),
            "change_type": lambda r: c.change_parameter_type(r["target"], r["name"], r["type"]),
            "add_initial_fact": lambda r: c.edit_initial_state(r["target"], r["text"], "add"),
            "delete_initial_fact": lambda r: c.edit_initial_state(r["target"], r["text"],
                                                                  "delete"),
            "add_goal": lambda r: c.edit_goal(r["target"], r["text"], "add"),
            "delete_goal": lambda r: c.edit_goal(r["target"], r["text"], "delete"),
            "change_object_type": lambda r: c.change_object_type(r["target"], r["name"],
                                                                 r["type"]),
            "list_problems": lambda r: c.list_problems(),
            "add_problem": lambda r: c.add_problem(r["problem"]),
            "open_problem": lambda r: c.open_problem(r["problem"]),
            "save_problem": lambda r: c.save_problem(r.get("problem", "")),
            "quit_problem": lambda r: c.quit_problem(r.get("problem", "")),
            "rename_problem": lambda r: c.rename_problem(r["problem"], r["new_name"]),
            "copy_problem": lambda r: c.copy_problem(r["problem"], r["new_name"]),
            "delete_problem": lambda r: c.delete_problem(r["problem"]),
            "detect_initial_state": lambda r: c.detect_initial_state(r["problem"],
                                                                     r.get("use_model", False)),
            "solve": lambda r: c.solve(r.get("problem", "")),
            "show_hints": lambda r: c.show_hints(r.get("problem", "")),
            "detect_world": lambda r: c.detect_world(),
            "stop": lambda r: c.stop(),
            "execution_choice": lambda r: c.choose(r["choice"]),
            "list_recordings": lambda r: c.list_recordings(),
            "learn_demo": lambda r: c.learn_recording(r["path"], r.get("name", ""),
                                                      r.get("object_type", "")),
        }

    def attach(self, controller: GuiController):
        """Feed the controller as the node's topic subscribers do."""
        self.controller = controller
        self.core.on_action = controller.on_action
        self.core.on_problem = controller.on_problem
        self.core.on_plan = lambda s: controller.on_plan(plan_view(s))
        self.core.on_world = controller.on_world

    def call(self, service, **request):
        self.calls.append((service, dict(request)))
        if service == "relax_arm":
            self.relaxed[request["arm"]] = bool(request["relaxed"])
            return Reply(True, "relaxed" if request["relaxed"] else "held")
        fn = self.table.get(service)
        if fn is None:
            return Reply(False, f"no service {service}")
        try:
            r = fn(request)
        except (CoreError, DomainError) as exc:
            return Reply(False, str(exc))
        return Reply(True, r.message, list(r.warnings), list(r.lines), list(r.names), r.action,
                     r.problem, r.state, [f"{k}: {v}" for k, v in r.notes.items()],
                     plan_view(r.solution), report=list(r.report))

    def execute(self, problem, check_perception, done, on_failure="replan"):
        """Synchronous here: progress as the execute action's feedback would give it (with
        on_failure "ask", a test answers from another thread)."""
        self.calls.append(("execute", {"problem": problem, "on_failure": on_failure}))
        progress = []

        def feedback(p):
            progress.append(p)
            self.controller.on_progress(Progress(problem, p.state, p.step, p.steps_total,
                                                 p.keyframe, p.keyframes_total, p.text, "",
                                                 p.step, p.failure, list(p.choices)))
        try:
            out = self.core.execute(problem, (), check_perception, feedback,
                                    on_failure=on_failure)
        except (CoreError, DomainError) as exc:
            return Reply(False, str(exc))
        self.progress = progress
        state = "succeeded" if out.success else "failed"
        last = self.controller.view.progress
        self.controller.on_progress(Progress(problem, state, last.step, last.steps_total,
                                             last.keyframe, last.keyframes_total, last.text,
                                             out.message, out.steps_done,
                                             recoveries=list(out.recoveries)))
        self.last_result = out
        done(out.success, out.message)
        return Reply(True, f"sent {problem}'s plan")

    def cancel_execution(self):
        pass

    # the "hand" that drags a relaxed arm (the simulator's teach target, here the TableWorld)
    def push(self, arm, pose):
        if self.relaxed[arm]:
            self.world.move_hand(arm, pose)


@pytest.fixture
def gui(tmp_path):
    """(controller, client, world): a GUI on an in-process core with a base on posA."""
    world = TableWorld([("base", "posA")])
    client = InProcessCore(make_core(tmp_path / "iropro.db", world), world)
    controller = GuiController(client)
    client.attach(controller)
    controller.refresh_names()
    return controller, client, world


def main_menu(controller):
    return menu.main_menu(controller.view, controller.display, VOCAB, CELL)


def click(controller, *path, root=None):
    """Run the command at a menu path (titles or title prefixes); fails when it is not there.
    A path ending in "...", title means: that title anywhere below the path (facts are grouped
    by predicate, and long groups by first argument)."""
    root = root or main_menu(controller)
    if len(path) >= 2 and path[-2] == "...":
        base = root.find(*path[:-2])
        assert base is not None, f"no menu {' > '.join(path[:-2])}"
        hits = [c for p, c in base.leaves() if p[-1] == path[-1]]
        assert hits, f"no entry {path[-1]} under {' > '.join(path[:-2])}: " + \
            "; ".join(" > ".join(p) for p, _ in base.leaves())
        controller.run(hits[0])
        return hits[0]
    node = root.find(*path)
    assert node is not None, f"no menu entry {' > '.join(path)}; the menu has: " + \
        "; ".join(" > ".join(p) for p, _ in root.leaves())
    assert node.command is not None and not node.children, f"{path} is a submenu"
    controller.run(node.command)
    return node.command
