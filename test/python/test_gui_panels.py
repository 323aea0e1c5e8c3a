"""Text panels (English, coloured by outcome) and the marker messages that carry them."""
import math

from core_helpers import CELL
from test_gui_menu import swap_problem, thesis_move

from iropro.domain import Landmark, PlanStep
from iropro.gui import markers, panels
from iropro.gui.view import CoreView, Display, PlanView, Progress, Status
from visualization_msgs.msg import InteractiveMarkerControl as C
from visualization_msgs.msg import Marker

VOCAB = CELL.vocabulary()
STEPS = [PlanStep("move", ("obj1", "posA", "posC"), "move obj1 from posA to posC"),
         PlanStep("move", ("obj2", "posB", "posA"), "move obj2 from posB to posA"),
         PlanStep("move", ("obj1", "posC", "posB"), "move obj1 from posC to posB")]


def view(plan=None, progress=None):
    return CoreView(action=thesis_move(), action_names=["move"], problem=swap_problem(),
                    problem_names=["swap"], plan=plan, progress=progress or Progress())


def test_the_action_panel_reads_as_english():
    p = panels.action_panel(view(), Display(), VOCAB, CELL)
    text = p.text
    assert p.lines[0].text == "Action move  (right arm, suction)"
    assert "works on: obj (base), from (position), to (position)" in text
    assert "  obj is on from" in text and "  to is not clear" in text
    deleted = [line for line in p.lines if line.text.strip() == "obj is not on from"][0]
    added = [line for line in p.lines if line.text.strip() == "obj is on to"][0]
    assert deleted.color == panels.BAD and added.color == panels.GOOD


def test_the_action_panel_says_where_the_arm_reaches_as_the_core_says_it():
    v = view()
    v.action_lines = ["demonstrated with: obj = obj1, from = posA, to = posC",
                      "reach: the suction cup (move) reaches posA, posB and posM; not posC"]
    text = panels.action_panel(v, Display(), VOCAB, CELL).text.replace("\n  ", " ")
    assert "WHERE: the suction cup (move) reaches posA, posB and posM; not posC" in text


def test_a_failed_step_waiting_for_a_choice_says_where_to_give_it():
    waiting = Progress("swap", "waiting_for_choice", 1, 3, 0, 0, "", "", 1,
                       "the right gripper closed on nothing", ["retry", "stop"])
    p = panels.plan_panel(view(PlanView("swap", "plan found", steps=STEPS), waiting), Display())
    lines = {ln.text: ln.color for ln in p.lines}
    assert lines["2. move obj2 from posB to posA   - failed"] == panels.BAD
    assert lines["step 2 failed: the right gripper closed on nothing"] == panels.BAD
    assert any("Execution waits" in t for t in lines)
    done = Progress("swap", "succeeded", 2, 3, 7, 8, "", "done: 3 steps", 3,
                    recoveries=["step 2/3: closed on nothing: planned again"])
    p = panels.plan_panel(view(PlanView("swap", "plan found", steps=STEPS), done), Display())
    assert "  recovered: step 2/3: closed on nothing: planned again" in \
        p.text.replace("\n    ", " ")


def test_plan_colours_by_outcome():
    found = panels.plan_panel(view(PlanView("swap", "plan found", steps=STEPS)), Display())
    assert found.lines[0].color == panels.GOOD
    assert found.lines[0].text == "Plan for swap: plan found, 3 steps"
    assert [line.text for line in found.lines[1:4]] == ["1. move obj1 from posA to posC",
                                                        "2. move obj2 from posB to posA",
                                                        "3. move obj1 from posC to posB"]
    none = panels.plan_panel(view(PlanView("swap", "no plan", "goal unreachable",
                                           hints=["generalise to"])), Display())
    assert none.lines[0].color == panels.BAD and "no plan" in none.lines[0].text
    assert any(line.text == "  generalise to" and line.color == panels.WARN for line in none.lines)
    true = panels.plan_panel(view(PlanView("swap", "goal already true")), Display())
    assert true.lines[0].color == panels.TITLE
    other = panels.plan_panel(view(PlanView("other", "plan found", steps=STEPS)), Display())
    assert other.lines[0].text.startswith("Plan: none yet for swap")


def test_execution_progress_step_by_step():
    prog = Progress("swap", "running", 1, 3, 3, 8, "step 2/3 (move obj2 from posB to posA) - "
                                                   "keyframe 4/8", "", 1)
    p = panels.plan_panel(view(PlanView("swap", "plan found", steps=STEPS), prog), Display())
    lines = {line.text: line.color for line in p.lines}
    assert lines["1. move obj1 from posA to posC   - done"] == panels.GOOD
    assert lines[">> 2. move obj2 from posB to posA   (keyframe 4/8)"] == panels.BUSY
    assert lines["3. move obj1 from posC to posB"] == panels.TEXT
    failed = Progress("swap", "failed", 1, 3, 7, 8, "", "after step 2/3: obj2 is not on posA",
                      1)
    p = panels.plan_panel(view(PlanView("swap", "plan found", steps=STEPS), failed), Display())
    lines = {line.text: line.color for line in p.lines}
    assert lines["2. move obj2 from posB to posA   - failed"] == panels.BAD
    assert any(t.startswith("execution failed: after step 2/3") for t in lines)


def test_status_panel_shows_user_outcome_and_warnings():
    d = Display(user="User6", status=Status("not done: no action named 'move'", "refused",
                                            ["a warning"]))
    p = panels.status_panel(CoreView(), d)
    assert p.lines[0].text == "user User6"
    bad = [line for line in p.lines if line.text.startswith("not done")][0]
    assert bad.color == panels.BAD
    good = panels.status_panel(CoreView(), Display(status=Status("saved", "ok")))
    assert [line.color for line in good.lines if line.text == "saved"] == [panels.GOOD]


def test_long_panels_wrap_and_clip():
    p = panels.Panel("hints")
    p.add("word " * 60)
    assert len(p.lines) > 1 and all(len(line.text) <= panels.WIDTH + 2 for line in p.lines)
    for i in range(40):
        p.add(f"line {i}")
    p.clip(10)
    assert len(p.lines) == 10 and p.lines[-1].text.startswith("... and")


def test_show_hints_replace_the_solves_hints_and_perception_says_why():
    v = view(PlanView("swap", "no plan", hints=["from the solve"]))
    assert "from the solve" in panels.plan_panel(v, Display()).text
    v.hint_lines, v.hints_for = ["no action makes 'obj1 is on obj2' true"], "swap"
    text = panels.plan_panel(v, Display()).text
    assert "obj1 is on obj2" in text and "from the solve" not in text
    assert "nothing detected" in panels.perception_panel(v, Display(), VOCAB).text
    from iropro.domain import Predicate, WorldState
    lm = Landmark("obj1", "object", "base", (0.66, -0.33, -0.15))
    pad = Landmark("posA", "position", "position", (0.66, -0.33, -0.18))
    on = Predicate("on", ("obj1", "posA"))
    v.world = WorldState([lm, pad], [on, Predicate("clear", ("obj1",))],
                         {on: "its centre is 0.004 m from posA"})
    v.world_notes = ["obj1: box 0.040 x 0.040 x 0.110 m is within 0.002 m of a base"]
    p = panels.perception_panel(v, Display(focus="perception"), VOCAB)
    assert "obj1 is on posA (its centre is 0.004 m from posA)" in p.text
    assert "obj1: box 0.040 x 0.040 x 0.110 m is within 0.002 m of a base" in \
        " ".join(p.text.split())
    names = [x.name for x in panels.all_panels(v, Display(focus="perception"), VOCAB, CELL)]
    assert names == ["status", "perception", "problem", "plan"]


def test_columns_stack_panels_so_they_never_overlap():
    long_problem = swap_problem()
    long_problem.goal = [long_problem.init[0]] * 12
    v = CoreView(action=thesis_move(), problem=long_problem,
                 plan=PlanView("swap", "plan found", steps=STEPS))
    ps = panels.all_panels(v, Display(), VOCAB, CELL)
    arr = markers.panel_markers(ps, markers.PanelLayout())
    prob = [m.pose.position.z for m in arr.markers if m.ns == "problem"]
    plan = [m.pose.position.z for m in arr.markers if m.ns == "plan"]
    assert max(plan) < min(prob) - 0.05


# ---- marker messages ----------------------------------------------------------------------
def _unit(q):
    return abs(math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2) - 1.0) < 1e-9


def test_gripper_marker_is_a_6dof_handle_with_a_menu_body():
    im = markers.gripper_marker("right", "suction", (0.6, -0.3, 0.1), (1, 0, 0, 0))
    assert im.name == "gripper_right" and im.header.frame_id == "base"
    modes = sorted((c.name, c.interaction_mode) for c in im.controls)
    assert ("body", C.MENU) in modes
    assert sum(1 for _, m in modes if m == C.MOVE_AXIS) == 3
    assert sum(1 for _, m in modes if m == C.ROTATE_AXIS) == 3
    assert all(_unit(c.orientation) for c in im.controls if c.name != "body")
    assert _unit(im.pose.orientation)


def test_object_marker_in_its_type_colour_with_name_and_type():
    lm = Landmark("obj1", "object", "cube", (0.66, -0.33, -0.15), (0, 0, 0.38, 0.92),
                  (0.066, 0.066, 0.05))
    im = markers.object_marker(lm, CELL.object_types["cube"].color)
    box, label = im.controls[0].markers
    assert box.type == Marker.CUBE and (box.color.r, box.color.g, box.color.b) == \
        CELL.object_types["cube"].color
    assert label.type == Marker.TEXT_VIEW_FACING and label.text == "obj1 (cube)"
    assert _unit(im.pose.orientation)
    assert markers.marker_kind(im.name) == ("object", "obj1")
    assert markers.marker_kind("gripper_left") == ("gripper", "left")
    assert markers.marker_kind("main_menu") == ("main", "")


def test_panel_markers_one_per_line_after_a_deleteall():
    ps = panels.all_panels(view(PlanView("swap", "plan found", steps=STEPS)), Display(), VOCAB,
                           CELL)
    arr = markers.panel_markers(ps, markers.PanelLayout())
    assert arr.markers[0].action == Marker.DELETEALL
    lines = arr.markers[1:]
    assert len(lines) == sum(len(p.lines) for p in ps)
    assert all(m.type == Marker.TEXT_VIEW_FACING and m.header.frame_id == "base" for m in lines)
    plan = [m for m in lines if m.ns == "plan"]
    assert plan[0].text == "Plan for swap: plan found, 3 steps"
    assert (plan[0].color.r, plan[0].color.g, plan[0].color.b) == panels.GOOD
    assert all(a.pose.position.z > b.pose.position.z for a, b in zip(plan, plan[1:]))
    assert len({(m.ns, m.id) for m in lines}) == len(lines)
