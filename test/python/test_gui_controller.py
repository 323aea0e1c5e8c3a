"""The GUI's clicks through the real teaching core (in-process): the whole loop of the thesis,
and the bad interactions, each checked in the core's store and on the simulated table."""
from core_helpers import CELL, tool_above
import gui_helpers
from gui_helpers import VOCAB, click, main_menu

from iropro.domain import Predicate
from iropro.gui import menu, panels

gui = gui_helpers.gui   # the fixture: a GUI on an in-process core (the tests take it by name)
P = Predicate


def drag(controller, client, arm, pose):
    """What the node does with a POSE_UPDATE: refused when held, else the hand pushes."""
    if controller.drag_refused(arm):
        return False
    client.push(arm, pose)
    return True


def gripper_click(controller, arm, *path):
    root = menu.gripper_menu(arm, controller.view, controller.display, CELL)
    return click(controller, *path, root=root)


def ok(controller):
    s = controller.display.status
    assert s.level in ("ok", "warning", "info", "busy"), s.text
    return s


def teach_by_dragging(controller, client, world, arm="right"):
    click(controller, "Actions", "New action", f"on the {arm} arm")
    ok(controller)
    click(controller, "Actions", "Demonstration", f"Start demonstration on the {arm} arm")
    ok(controller)
    w = controller.view.world
    obj, dest = w.landmarks["obj1"], w.landmarks["posC"]
    gripper_click(controller, arm, "[ ] Relax arm")
    assert controller.display.relaxed[arm]
    for pose in (tool_above(obj, 0.10), tool_above(obj, 0.0)):
        assert drag(controller, client, arm, pose)
        gripper_click(controller, arm, "Save pose (relative to")
        ok(controller)
    gripper_click(controller, arm, "Suction on")
    assert not controller.display.status.details, controller.display.status.details
    for pose in (tool_above(obj, 0.15), tool_above(dest, 0.12), tool_above(dest, 0.04)):
        drag(controller, client, arm, pose)
        gripper_click(controller, arm, "Save pose (relative to")
    gripper_click(controller, arm, "Suction off")
    drag(controller, client, arm, tool_above(dest, 0.14))
    gripper_click(controller, arm, "Save pose (relative to")
    gripper_click(controller, arm, "[x] Relax arm")      # still relaxed: stays so
    gripper_click(controller, arm, "[ ] Freeze arm")
    assert not controller.display.relaxed[arm]
    click(controller, "Actions", "Demonstration", "Stop demonstration")
    ok(controller)


def test_the_whole_loop_by_menu_and_drag(gui):
    controller, client, world = gui
    teach_by_dragging(controller, client, world)
    core = client.core
    assert core.store.action_names("iropro") == ["action1"]
    assert world.where()["b0"] == ("base", "posC", 0.0)          # the demonstration moved it
    click(controller, "Actions", "Demonstration", "Generate")
    ok(controller)
    a = controller.view.action
    assert a.name == "action1" and len(a.keyframes) == 8
    assert P("clear", ("?obj",)) not in a.preconditions
    # fix the conditions as the thesis does: obj is clear, obj generalised to object
    click(controller, "Actions", "Conditions", "Add precondition", "… is clear", "obj is clear")
    ok(controller)
    click(controller, "Actions", "Parameters", "obj (base)", "object")
    ok(controller)
    a = core._action("action1")
    assert P("clear", ("?obj",)) in a.preconditions
    assert a.type_of()["?obj"] == "object"
    # the action panel says it in English
    text = panels.action_panel(controller.view, controller.display, VOCAB, CELL).text
    assert "obj is clear" in text and "obj (object)" in text
    # rename it to what it does (no typing in rviz)
    click(controller, "Actions", "Rename action1", "to move-vacuum")
    assert core.store.action_names("iropro") == ["move-vacuum"]
    # a problem: the base (now on posC) to posB
    click(controller, "Problems", "New problem")
    ok(controller)
    assert "the GUI named it problem1" in controller.display.status.text
    click(controller, "Problems", "Detect initial state", "with the camera")
    ok(controller)
    assert P("on", ("obj1", "posC")) in controller.view.problem.init
    click(controller, "Problems", "Goal", "Add a goal fact", "...", "obj1 is on posB")
    ok(controller)
    assert core._problem("problem1").goal == [P("on", ("obj1", "posB"))]
    click(controller, "Problems", "Solve problem1")
    s = ok(controller)
    assert "plan found" in s.text
    plan = controller.view.plan
    assert plan.outcome == "plan found" and len(plan.steps) == 1
    assert plan.steps[0].text == "move-vacuum obj1 from posC to posB"
    title = panels.plan_panel(controller.view, controller.display).lines[0]
    assert title.color == panels.GOOD and "1 step" in title.text
    click(controller, "Problems", "Execute plan")
    assert controller.display.status.level == "ok", controller.display.status.text
    assert world.where()["b0"] == ("base", "posB", 0.0)
    assert controller.view.progress.state == "succeeded"
    lines = panels.plan_panel(controller.view, controller.display).text
    assert "1. move-vacuum obj1 from posC to posB   - done" in lines
    assert client.progress and client.progress[-1].keyframes_total == 8


def test_drag_while_held_is_refused_and_moves_nothing(gui):
    controller, client, world = gui
    before = list(world.hand["left"])
    assert not drag(controller, client, "left", ((0.6, 0.3, 0.1), (1, 0, 0, 0)))
    s = controller.display.status
    assert s.level == "refused" and "Relax arm first" in s.text
    assert world.hand["left"] == before


def test_a_stale_menu_entry_for_a_deleted_action_changes_nothing(gui):
    controller, client, world = gui
    click(controller, "Actions", "New action", "on the left arm")
    click(controller, "Actions", "New action", "on the left arm")
    assert client.core.store.action_names("iropro") == ["action1", "action2"]
    stale = main_menu(controller)          # what rviz still shows
    click(controller, "Actions", "Delete", "delete action1")
    assert client.core.store.action_names("iropro") == ["action2"]
    open_old = stale.find("Actions", "Open", "action1").command
    cond_old = stale.find("Actions", "Conditions", "Add precondition")
    assert open_old.get("action") == "action1"
    controller.run(open_old)
    s = controller.display.status
    assert s.level == "refused" and "no action named 'action1'" in s.text
    assert "nothing was changed" in s.text
    assert client.core.store.action_names("iropro") == ["action2"]
    assert controller.view.action is None or controller.view.action.name == "action2"
    assert cond_old is not None


def test_solving_with_no_actions_is_refused_before_the_planner(gui):
    controller, client, world = gui
    click(controller, "Actions", "New action", "on the left arm")
    click(controller, "Problems", "New problem")
    click(controller, "Actions", "Delete", "delete action1")
    click(controller, "Problems", "Solve problem1")
    s = controller.display.status
    assert s.level == "refused" and "knows no actions" in s.text
    assert "solve" not in [c for c, _ in client.calls]
    assert client.core.store.latest_plan("iropro", "problem1") is None


def test_a_problem_needs_an_action_first(gui):
    controller, client, world = gui
    click(controller, "Problems", "New problem")
    s = controller.display.status
    assert s.level == "refused" and "teach an action first" in s.text
    assert client.core.store.problem_names("iropro") == []


def test_executing_with_no_plan_is_refused_and_nothing_moves(gui):
    controller, client, world = gui
    click(controller, "Actions", "New action", "on the left arm")
    click(controller, "Problems", "New problem")
    before = world.where()
    click(controller, "Problems", "Execute plan")
    s = controller.display.status
    assert s.level == "refused" and "no plan to execute for problem1" in s.text
    assert "execute" not in [c for c, _ in client.calls]
    assert world.where() == before


def test_a_core_that_does_not_answer_is_said(gui):
    controller, client, world = gui
    client.table["add_action"] = lambda r: (_ for _ in ()).throw(
        __import__("iropro.core.errors", fromlist=["CoreError"]).CoreError(
            "the teaching core does not answer"))
    click(controller, "Actions", "New action", "on the left arm")
    s = controller.display.status
    assert s.level == "refused" and "does not answer" in s.text


def test_views_references_and_unknown_commands(gui):
    controller, client, world = gui
    click(controller, "View", "[ ] perception")
    assert controller.display.focus == "perception"
    controller.run(menu.command("view", view="kitchen"))
    assert controller.display.status.level == "refused"
    assert controller.display.focus == "perception"
    controller.run(menu.command("reference", name="posB"))
    assert controller.display.reference == "posB"
    root = menu.gripper_menu("left", controller.view, controller.display, CELL)
    assert root.children[0].title == "Save pose (relative to posB)"
    assert root.children[0].command.get("reference") == "posB"
    controller.run(menu.command("teleport"))
    assert controller.display.status.level == "refused"
    assert "teleport" in controller.display.status.text


def test_show_hints_and_no_plan_in_red(gui):
    controller, client, world = gui
    teach_by_dragging(controller, client, world)
    click(controller, "Actions", "Demonstration", "Generate")
    click(controller, "Problems", "New problem")
    click(controller, "Problems", "Detect initial state", "with the camera")
    # back to posA, but with 'to' specialised to roof no action can put anything on a position
    click(controller, "Problems", "Goal", "Add a goal fact", "...", "obj1 is on posA")
    click(controller, "Actions", "Parameters", "to (position)", "roof")
    click(controller, "Problems", "Solve problem1")
    assert controller.view.plan.outcome == "no plan", controller.display.status.text
    assert controller.display.status.level == "refused"
    title = panels.plan_panel(controller.view, controller.display).lines[0]
    assert title.color == panels.BAD and "no plan" in title.text
    click(controller, "Problems", "Show hints")
    assert controller.view.hint_lines and controller.view.hints_for == "problem1"
    text = panels.plan_panel(controller.view, controller.display).text
    assert "to's type" in " ".join(text.split()) and "WHY (hints):" in text


def test_replay_runs_the_demonstration_on_the_scene_as_it_is_now(gui):
    controller, client, world = gui
    teach_by_dragging(controller, client, world)
    world.boxes["b0"][1:3] = list(CELL.positions["posA"])     # the user puts the base back
    controller.display.relaxed["right"] = True
    click(controller, "Actions", "Demonstration", "Replay action1")
    assert controller.display.status.level == "ok", controller.display.status.text
    assert world.where()["b0"] == ("base", "posC", 0.0)
    assert controller.display.relaxed == {"left": False, "right": False}   # the core held them
    assert ("replay_demo", {"action": "action1"}) in client.calls


def test_a_failed_step_waits_in_the_menu_for_the_persons_choice(gui):
    import threading
    import time
    controller, client, world = gui
    teach_by_dragging(controller, client, world)
    click(controller, "Actions", "Demonstration", "Generate")
    click(controller, "Actions", "Conditions", "Add precondition", "… is clear", "obj is clear")
    click(controller, "Problems", "New problem")
    click(controller, "Problems", "Detect initial state", "with the camera")
    click(controller, "Problems", "Goal", "Add a goal fact", "...", "obj1 is on posB")
    click(controller, "Problems", "Solve problem1")
    assert controller.display.on_failure == "ask"          # the GUI's default: a person is there
    click(controller, "Problems", "When a step fails", "(*) ask me")
    world.boxes["b0"][1:3] = CELL.positions["posM"]         # someone moved it meanwhile
    seen = {}

    def person():
        end = time.monotonic() + 20
        while time.monotonic() < end:
            root = main_menu(controller)
            node = root.find("Execution waits: step 1 failed")
            if node is not None:
                seen["entries"] = [p[-1] for p, _ in node.leaves()]
                seen["panel"] = panels.plan_panel(controller.view, controller.display).text
                click(controller, "Execution waits: step 1 failed",
                      "Re-plan from what the camera sees", root=root)
                return
            time.sleep(0.02)
    t = threading.Thread(target=person, daemon=True)
    t.start()
    click(controller, "Problems", "Execute plan")
    t.join(25)
    assert seen["entries"][1:] == ["Retry the step (after setting things right)",
                                   "Continue: the step is done (I did it by hand)",
                                   "Re-plan from what the camera sees", "Stop here"]
    assert seen["entries"][0].startswith("(why: before step 1: ")
    assert "the robot waits: iRoPro menu > Execution waits" in seen["panel"]
    assert world.where()["b0"][1] == "posB"
    assert controller.view.progress.state == "succeeded"
    assert ("execute", {"problem": "problem1", "on_failure": "ask"}) in client.calls
    assert "recovered: before step 1" in panels.plan_panel(controller.view,
                                                           controller.display).text
    # no execution waits any more: a stale click changes nothing
    controller.run(menu.Command("execution_choice", (("choice", "retry"),)))
    assert controller.display.status.level == "refused"
    click(controller, "Problems", "When a step fails", "( ) detect the scene and plan again")
    assert controller.display.on_failure == "replan"
