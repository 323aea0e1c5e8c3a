"""The GUI's menus: what they offer (only well-typed facts, explicit targets, generated names)
and that menu ids keep their meaning when menus change."""
import pytest
from core_helpers import CELL

from iropro.core import transfer
from iropro.domain import ActionModel, Parameter, Predicate, Problem
from iropro.gui import facts, menu, names
from iropro.gui.stable_menu import StableMenuHandler
from iropro.gui.view import CoreView, Display, PlanView, ShelfProposal, ShelfView

P = Predicate
VOCAB = CELL.vocabulary()


def thesis_move(name="move"):
    """The generated move of thesis 3.3 (no 'obj is clear' yet), on the suction arm."""
    return ActionModel(name, [Parameter("?obj", "base"), Parameter("?from", "position"),
                              Parameter("?to", "position")],
                       [P("on", ("?obj", "?from")), P("clear", ("?to",))],
                       [P("on", ("?obj", "?to")), P("on", ("?obj", "?from"), True),
                        P("clear", ("?from",)), P("clear", ("?to",), True)], "right")


def swap_problem():
    objects = {"obj1": "base", "obj2": "base", "obj3": "unknown", "posA": "position",
               "posB": "position", "posC": "position", "posM": "position"}
    return Problem("swap", objects=objects,
                   init=[P("on", ("obj1", "posA")), P("on", ("obj2", "posB")),
                         P("clear", ("obj1",)), P("clear", ("obj2",)), P("clear", ("posC",))],
                   goal=[P("on", ("obj1", "posB"))])


def main(view, display=None):
    return menu.main_menu(view, display or Display(), VOCAB, CELL)


# ---- facts --------------------------------------------------------------------------------
def test_well_typed_atoms_respect_types_and_never_repeat_a_name():
    atoms = facts.well_typed_atoms(VOCAB, {"?obj": "base", "?from": "position",
                                           "?to": "position"})
    assert P("on", ("?obj", "?from")) in atoms and P("thin", ("?obj",)) in atoms
    assert P("on", ("?from", "?obj")) not in atoms           # a position is on nothing
    assert P("thin", ("?from",)) not in atoms
    assert all(len(set(a.args)) == len(a.args) for a in atoms)
    for a in atoms:
        VOCAB.check(a, {"?obj": "base", "?from": "position", "?to": "position"})


def test_unknown_objects_take_part_in_no_fact():
    atoms = facts.well_typed_atoms(VOCAB, {"obj3": "unknown", "posA": "position"})
    assert atoms and all("obj3" not in a.args for a in atoms)


def test_condition_choices_leave_out_present_facts_in_both_polarities():
    a = thesis_move()
    pre = facts.condition_choices(VOCAB, a, "precondition")
    assert P("clear", ("?obj",)) in pre and P("clear", ("?obj",), True) in pre
    assert P("on", ("?obj", "?from")) not in pre
    assert P("on", ("?obj", "?from"), True) not in pre       # negate the existing one instead
    eff = facts.condition_choices(VOCAB, a, "effect")
    assert P("clear", ("?to",)) not in eff and P("on", ("?obj", "?to"), True) not in eff


def test_parameter_types_offered_keep_every_condition_well_typed():
    a = thesis_move()
    assert facts.parameter_type_choices(VOCAB, a, "?obj") == ["object", "cube", "roof"]
    assert facts.parameter_type_choices(VOCAB, a, "?to") == ["element", "object", "cube",
                                                             "base", "roof"]
    a.preconditions.append(P("thin", ("?obj",)))
    assert "position" not in facts.parameter_type_choices(VOCAB, a, "?obj")


# ---- names --------------------------------------------------------------------------------
def test_generated_names_follow_the_logs_and_the_cores_rule():
    assert names.numbered("action", []) == "action1"
    assert names.numbered("action", ["Action1", "action2"]) == "action3"
    assert names.copy_name("move", ["move", "move-copy"]) == "move-copy2"
    s = names.action_name_suggestions(thesis_move(), "suction", ["move", "move-vacuum"])
    assert s[0] == "move-vacuum2" and "move-base-vacuum" in s
    claw = thesis_move()
    claw.arm = "left"
    assert names.action_name_suggestions(claw, "claw", [])[0] == "move-grip"
    stack = thesis_move()
    stack.parameters[2] = Parameter("?to", "cube")
    assert names.action_name_suggestions(stack, "claw", [])[0] == "stack-grip"
    empty = ActionModel("action1", arm="left")
    assert names.action_name_suggestions(empty, "claw", [])[0] == "grip-action"
    ps = names.problem_name_suggestions(swap_problem(), ["obj1-on-posB"])
    assert ps[0] == "obj1-on-posB2"
    for n in s + ps + [names.copy_name("x", [])]:
        assert transfer.NAME_RE.match(n), n


# ---- the main menu ------------------------------------------------------------------------
def test_with_nothing_open_only_new_and_open_are_offered():
    root = main(CoreView(action_names=["move"]))
    acts = [c.title for c in root.find("Actions").children]
    assert acts[:4] == ["New action", "Learn from a recording", "Open", "Delete"]
    assert root.find("Actions", "Conditions") is None
    new = root.find("Actions", "New action").children
    assert [c.command.get("arm") for c in new] == ["left", "right"]
    assert all(c.command.get("action") == "action1" for c in new)
    assert "named action1" in new[0].title


def test_every_leaf_does_something_and_names_its_target():
    v = CoreView(action=thesis_move(), action_names=["move"], problem=swap_problem(),
                 problem_names=["swap"], plan=PlanView("swap", "plan found"),
                 shelf=ShelfView("ok", "3 placed", [ShelfProposal(1, "1 x 3 x 1", 0.4)]))
    root = main(v)
    from iropro.gui.ros_client import service_types
    known = service_types("/iropro_core")
    for path, cmd in root.leaves():
        assert cmd is not None, path
        if cmd.kind == "core":
            assert cmd.service in known, (path, cmd)
            req = cmd.request()
            # never "the open one": edits and action/problem operations name what they act on
            if cmd.service not in ("stop_demo", "list_actions", "list_problems"):
                assert req.get("target") or req.get("action") or req.get("problem"), path


def test_condition_entries_remove_and_negate_the_listed_fact():
    root = main(CoreView(action=thesis_move(), action_names=["move"]))
    node = root.find("Actions", "Conditions", "Effects (then)", "obj is not on from")
    rm, neg = node.children
    assert rm.command == menu.core("delete_condition", target="move", section="effect",
                                   text="(not (on ?obj ?from))")
    assert neg.title == "negate: obj is on from"
    assert neg.command.service == "negate_condition"


def test_add_menus_offer_only_well_typed_new_facts():
    a = thesis_move()
    root = main(CoreView(action=a, action_names=["move"]))
    for section, title in (("precondition", "Add precondition"), ("effect", "Add effect")):
        offered = [Predicate.parse(c.get("text")) for _, c in
                   menu.leaves_with(root.find("Actions", "Conditions", title), "core",
                                    service="add_condition", section=section)]
        assert offered
        present = {lit.positive() for lit in (a.preconditions if section == "precondition"
                                              else a.effects)}
        for lit in offered:
            VOCAB.check(lit, a.type_of())
            assert lit.positive() not in present
    leaf = root.find("Actions", "Conditions", "Add precondition", "… is clear", "obj is clear")
    assert leaf.command == menu.core("add_condition", target="move", section="precondition",
                                     text="(clear ?obj)")


def test_problem_menus_use_its_objects_and_skip_unknown_ones():
    root = main(CoreView(action=thesis_move(), action_names=["move"], problem=swap_problem(),
                         problem_names=["swap"]))
    goals = [Predicate.parse(c.get("text")) for _, c in
             menu.leaves_with(root, "core", service="add_goal")]
    assert P("on", ("obj2", "posA")) in goals and P("on", ("obj1", "posB")) not in goals
    assert all("obj3" not in g.args for g in goals)
    types = root.find("Problems", "Object types", "obj3 (unknown)")
    assert [c.title for c in types.children] == ["object", "cube", "base", "roof"]
    inits = [Predicate.parse(c.get("text")) for _, c in
             menu.leaves_with(root, "core", service="add_initial_fact")]
    assert all(not f.negated for f in inits)
    assert root.find("Problems", "Goal", "obj1 is on posB", "remove").command == \
        menu.core("delete_goal", target="swap", text="(on obj1 posB)")


def test_long_fact_groups_are_split_by_first_argument():
    big = Problem("big", objects={**{f"o{i}": "cube" for i in range(4)},
                                  **{f"p{i}": "position" for i in range(4)}})
    root = main(CoreView(action=thesis_move(), action_names=["move"], problem=big,
                         problem_names=["big"]))
    on = root.find("Problems", "Goal", "Add a goal fact", "… is on …")
    assert [c.title for c in on.children] == ["o0 …", "o1 …", "o2 …", "o3 …"]
    assert len(on.children[0].children) == 2 * 7


def test_shelf_menu_from_the_proposals():
    shelf = ShelfView("ok", "2 objects placed",
                      [ShelfProposal(1, "1 row x 3 columns", 0.41),
                       ShelfProposal(2, "2 rows x 2 columns", 0.2)],
                      selected_rank=2, specified={"stacks": 5})
    root = main(CoreView(shelf=shelf))
    props = root.find("Shelf", "Suggested arrangements").children
    assert props[0].title == "1. 1 row x 3 columns (41 %)"
    assert props[1].title.startswith("[x] 2.")
    assert props[0].command == menu.command("shelf", service="select", rank=1)
    stacks = root.find("Shelf", "Specify", "stacks (now 5 or more)")
    assert stacks.children[-1].command.get("clear") is True
    assert root.find("Shelf", "Confirm").command.service == "confirm"
    off = main(CoreView())
    assert off.find("Shelf").children[0].command.kind == "explain"


def test_gripper_menus_say_suction_or_claw():
    d = Display(relaxed={"left": True, "right": False})
    right = menu.gripper_menu("right", CoreView(), d, CELL)
    titles = [c.title for c in right.children]
    assert "Suction on (grasp)" in titles and "[ ] Relax arm (drag the gripper to teach)" in titles
    left = menu.gripper_menu("left", CoreView(), d, CELL)
    titles = [c.title for c in left.children]
    assert "Close gripper (grasp)" in titles
    assert "[x] Relax arm (drag the gripper to teach)" in titles
    opener = left.find("Open gripper").command
    assert opener.kw == {"service": "gripper", "arm": "left", "gripper_command": "open",
                         "gripper_position": 100.0}


# ---- stable ids ---------------------------------------------------------------------------
class _Feedback:
    def __init__(self, i):
        self.menu_entry_id = i


def test_menu_ids_keep_their_meaning_when_entries_come_and_go():
    got = []
    h = StableMenuHandler(lambda cmd, fb: got.append(cmd))
    v = CoreView(action_names=["move", "grasp"])
    h.rebuild(main(v))
    first = {e.title: e.id for e in h.entries()}
    open_move = [e.id for e in h.entries() if e.title == "move"
                 and h.command_for(e.id).service == "open_action"][0]
    # move is deleted: its entries disappear from what rviz gets, their ids stay theirs
    v.action_names = ["grasp"]
    h.rebuild(main(v))
    assert open_move not in [e.id for e in h.entries()]
    h.processFeedback(_Feedback(open_move))        # a click on the old menu
    assert got[-1] == menu.core("open_action", action="move")
    # a new action gets new ids; an old id is never given to something else
    v.action_names = ["grasp", "place"]
    h.rebuild(main(v))
    ids = [e.id for e in h.entries()]
    assert len(ids) == len(set(ids))
    assert open_move not in ids
    assert {e.title: e.id for e in h.entries()}["Actions"] == first["Actions"]
    # move comes back: its old entry is shown again
    v.action_names = ["grasp", "place", "move"]
    h.rebuild(main(v))
    assert open_move in [e.id for e in h.entries()]
    parents = {e.id: e.parent_id for e in h.entries()}
    assert all(p == 0 or p in parents for p in parents.values())


def test_a_click_on_a_submenu_title_carries_no_command():
    got = []
    h = StableMenuHandler(lambda cmd, fb: got.append(cmd))
    h.rebuild(main(CoreView()))
    actions = [e.id for e in h.entries() if e.title == "Actions"][0]
    h.processFeedback(_Feedback(actions))
    assert got == [None]
    h.processFeedback(_Feedback(99999))            # an id that never existed: ignored
    assert got == [None]


@pytest.mark.parametrize("title", ["[x] action model", "[ ] plan"])
def test_view_menu_marks_the_shown_view(title):
    d = Display(focus="action model")
    root = main(CoreView(), d)
    assert root.find("View", title) is not None


def test_object_menu_changes_type_only_in_an_open_problem_that_has_it():
    from iropro.domain import WorldState
    w = WorldState([], [])
    v = CoreView(world=w)
    root = menu.object_menu("obj1", "base", v, Display(), VOCAB)
    change = root.find("Change type")
    assert change.command.kind == "explain" and not change.children
    v.problem = swap_problem()
    root = menu.object_menu("obj1", "base", v, Display(reference="obj1"), VOCAB)
    types = root.find("Change type in swap")
    assert [c.command for c in types.children] == [
        menu.core("change_object_type", target="swap", name="obj1", type=t)
        for t in ("object", "cube", "roof")]
    assert root.find("[x] Use as reference").command == menu.command("reference", name="obj1")
    assert root.find("Stop using it").command == menu.command("reference", name="")
    pos = menu.position_menu("posA", Display())
    assert pos.find("Use as reference").command == menu.command("reference", name="posA")
