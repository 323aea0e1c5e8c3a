"""The whole teaching cycle through TeachingCore (the operations the services expose), on a
small simulated table: demonstrate, generate, edit as the thesis does, solve the swap, execute,
check the table; plus persistence, refusals, export and import."""
import json
import os

import pytest
from core_helpers import CELL, TableWorld, make_core, tool_above
from test_core_teaching import THESIS_MOVE

from iropro import pddl
from iropro.core import solving as S
from iropro.core.errors import CoreError
from iropro.domain import Predicate

P = Predicate


def teach_move(core, world, arm="right"):
    """The scripted demonstration: the same calls the GUI makes."""
    core.add_action("move", arm)
    start = core.start_demo("move", arm)
    obj = start.state.landmarks["obj1"]
    dest = start.state.landmarks["posC"]
    for pose in (tool_above(obj, 0.10), tool_above(obj, 0.0)):
        world.move_hand(arm, pose)
        core.save_pose(arm)
    core.gripper(arm, "close")
    for pose in (tool_above(obj, 0.15), tool_above(dest, 0.12), tool_above(dest, 0.04)):
        world.move_hand(arm, pose)
        core.save_pose(arm)
    core.gripper(arm, "open")
    world.move_hand(arm, tool_above(dest, 0.14))
    core.save_pose(arm)
    return core.stop_demo()


@pytest.fixture
def setup(tmp_path):
    world = TableWorld([("base", "posA")])
    return make_core(tmp_path / "iropro.db", world), world, tmp_path / "iropro.db"


def test_teach_edit_solve_execute_the_swap(setup):
    core, world, _ = setup
    stop = teach_move(core, world)
    assert world.where()["b0"] == ("base", "posC", 0.0)          # the demo really moved it
    assert "would infer, when: posC is clear; obj1 is on posA" in stop.lines[0]
    gen = core.generate_action("move")
    a = gen.action
    thesis = pddl.read_domain(THESIS_MOVE)[0].action("move")
    ren = {"?o": "?obj", "?A": "?from", "?B": "?to"}
    assert set(a.effects) == {e.substitute(ren) for e in thesis.effects}
    assert "demonstrated with: obj = obj1, from = posA, to = posC" in gen.lines
    # as the thesis: the user adds "obj is clear" and generalises the object's type
    core.edit_condition("move", "precondition", "obj is clear")
    r = core.change_parameter_type("move", "obj", "object")
    assert set(r.action.preconditions) == {p.substitute(ren) for p in thesis.preconditions}
    # the user sets up appendix F's swap: the base back on posA, a second one on posB
    world.boxes["b0"][1:4] = [*CELL.positions["posA"], world.boxes["b0"][3]]
    world.boxes["b1"] = ["base", *CELL.positions["posB"], world.boxes["b0"][3], 0.0]
    core.add_problem("swap")
    det = core.detect_initial_state("swap")
    on = {f.args[1]: f.args[0] for f in det.problem.init if f.name == "on"}
    a_obj, b_obj = on["posA"], on["posB"]
    core.edit_goal("swap", f"{a_obj} is on posB")
    core.edit_goal("swap", f"{b_obj} is on posA")
    sol = core.solve("swap").solution
    assert sol.outcome == S.PLAN_FOUND and len(sol.steps) == 3
    progress = []
    result = core.execute("swap", check_perception=True, feedback=progress.append)
    assert result.success, result.message
    truth = world.where()
    assert truth["b0"][1] == "posB" and truth["b1"][1] == "posA"   # the table is swapped
    assert len(progress) == 3 * 8
    # the world model is where the execution left things: a new problem can start from it
    core.add_problem("again")
    again = core.detect_initial_state("again", use_model=True).problem
    assert P("on", (a_obj, "posB")) in again.init


def test_replay_at_once_on_the_same_scene(setup):
    core, world, _ = setup
    teach_move(core, world)
    # the user puts the base back and replays before generating anything
    world.boxes["b0"][1:3] = CELL.positions["posA"]
    r = core.replay_demo("move")
    assert r.message == "replayed move: 8 keyframes"
    assert world.where()["b0"][1] == "posC"


def test_everything_survives_a_restart(setup):
    core, world, path = setup
    teach_move(core, world)
    core.generate_action("move")
    core.add_problem("p1")
    core.detect_initial_state("p1")
    core.edit_goal("p1", "obj1 is on posB")
    core.solve("p1")
    core.add_action("spare", "left")
    core.start_demo("spare")
    world.move_hand("left", tool_above(core.world.landmarks["posB"], 0.2))
    core.save_pose("left")
    # the process dies here (no close, no save): a new core on the same file
    again = make_core(path, world)
    assert again.list_actions().names == ["move", "spare"]
    assert again.current_action == "spare"
    assert again.recorder.active and len(again.recorder.demo.keyframes) == 1
    assert again.tracker.known["obj1"].perceived_type == "base"
    assert again.open_problem("p1").solution.outcome == S.PLAN_FOUND
    # the interrupted demonstration can be finished
    stop = again.stop_demo()
    assert stop.keyframes == 1
    assert again.store.integrity() == "ok"


def test_a_failed_operation_changes_nothing(setup):
    core, world, _ = setup
    core.add_action("move", "right")
    world.fail_detect = True
    with pytest.raises(CoreError, match="no cloud received"):
        core.start_demo("move")
    assert not core.recorder.active
    world.fail_detect = False
    assert core.start_demo("move").action.name == "move"


@pytest.mark.parametrize("call,message", [
    (lambda c: c.add_action("move vacuum"), "'move vacuum' cannot be an action name: use one "
                                            "word"),
    (lambda c: c.add_action("and"), "'and' is a PDDL keyword"),
    (lambda c: c.add_action("Move"), "there is already an action named 'move'"),
    (lambda c: c.add_action("x", "middle"), "arm must be left or right, got 'middle'"),
    (lambda c: c.open_action("fly"), r"no action named 'fly' \(actions: move\)"),
    (lambda c: c.rename_action("move", "2move"), "'2move' cannot be an action name"),
    (lambda c: c.save_pose(), "no demonstration is running: start one first"),
    (lambda c: c.stop_demo(), "no demonstration is running"),
    (lambda c: c.generate_action("move"), "move has not been demonstrated yet"),
    (lambda c: c.replay_demo("move"), "move has no demonstration to replay"),
    (lambda c: c.detect_conditions("move", "sideways"), "detect conditions for 'precondition' "
                                                        "or 'effect'"),
    (lambda c: c.edit_condition("move", "precondition", "obj is clear", "flip"),
     r"unknown condition operation 'flip' \(add, delete, negate\)"),
    (lambda c: c.edit_condition("move", "precondition", "obj is clear"),
     r"'obj' is not a parameter of move \(its parameters: none\)"),
    (lambda c: c.gripper("", "open"), "say which arm's gripper"),
    (lambda c: c.open_problem("p9"), r"no problem named 'p9' \(problems: none yet\)"),
    (lambda c: c.execute("p9"), "no problem named 'p9'"),
    (lambda c: c.export("/proc/no/such", "pddl"), "cannot create the folder"),
    (lambda c: c.export("x", "yaml"), "export format must be pddl or json"),
    (lambda c: c.import_([]), "no file given to import"),
    (lambda c: c.detect_initial_state("", False), r"no problem given \(and none is open\)"),
])
def test_session_refusals_say_why(setup, call, message):
    core, _, _ = setup
    core.add_action("move", "right")
    with pytest.raises(CoreError, match=message):
        call(core)


def test_ordering_refusals(setup):
    core, world, _ = setup
    with pytest.raises(CoreError, match="teach an action first"):
        core.add_problem("p1")
    core.add_action("move", "right")
    core.start_demo("move")
    with pytest.raises(CoreError, match="a demonstration of 'move' is already running"):
        core.start_demo("move")
    with pytest.raises(CoreError, match="a demonstration of move is running: stop it first"):
        core.quit_action("move")
    with pytest.raises(CoreError, match="a demonstration is running: its start and stop"):
        core.detect_conditions("move", "effect")
    core.add_problem("p1")
    with pytest.raises(CoreError, match="a demonstration is running: stop it before executing"):
        core.execute("p1")
    core.stop_demo()
    with pytest.raises(CoreError, match="p1 has no plan to execute: solve it first"):
        core.execute("p1")
    with pytest.raises(CoreError, match="changed nothing the robot can see"):
        core.generate_action("move")


def test_detect_conditions_then_generate_like_the_original_gui(setup):
    core, world, _ = setup
    core.add_action("move", "right")
    core.detect_conditions("move", "precondition")
    world.boxes["b0"][1:3] = CELL.positions["posM"]        # the user moved it by hand
    r = core.detect_conditions("move", "effect")
    assert r.lines[0] == "would infer, when: posM is clear; obj1 is on posA"
    a = core.generate_action("move").action
    assert P("on", ("?obj", "?to")) in a.effects


def test_action_list_operations(setup):
    core, world, _ = setup
    teach_move(core, world)
    core.generate_action("move")
    core.copy_action("move", "move-grip")
    assert core.replay_demo("move-grip").keyframes == 8         # the copy has the demo too
    core.rename_action("move-grip", "grip")
    assert core.list_actions().names == ["move", "grip"]
    assert core.open_action("grip").action.effects == core.open_action("move").action.effects
    assert core.save_action("grip").warnings == []
    core.delete_action("grip")
    assert core.list_actions().names == ["move"]
    assert core.quit_action("move").message == "closed move"


def test_problem_operations_and_hints(setup):
    core, world, _ = setup
    teach_move(core, world)
    core.generate_action("move")
    core.add_problem("p1")
    core.detect_initial_state("p1")
    core.edit_goal("p1", "obj1 is on posA")
    sol = core.solve("p1").solution
    assert sol.outcome == S.PLAN_FOUND              # obj1 is on posC after the demo
    core.edit_goal("p1", "obj1 is on posA", "delete")
    core.edit_goal("p1", "obj1 is on posB")
    core.edit_initial_state("p1", "posB is not clear")          # a user's correction
    sol = core.solve("p1").solution
    assert sol.outcome == S.NO_PLAN
    hints = core.show_hints("p1")
    assert any("move needs 'to is clear'" in line or "posB" in line for line in hints.lines)
    core.edit_initial_state("p1", "posB is clear")
    assert core.solve("p1").solution.outcome == S.PLAN_FOUND
    core.change_object_type("p1", "obj1", "cube")
    assert P("thin", ("obj1",)) in core.open_problem("p1").problem.init
    # remembered for the next detection
    assert core.detect_world().state.type_of()["obj1"] == "cube"
    core.copy_problem("p1", "p2")
    core.rename_problem("p2", "p3")
    core.delete_problem("p3")
    assert core.list_problems().names == ["p1"]
    assert core.save_problem("p1").warnings == []
    assert core.quit_problem("p1").message == "closed p1"


def test_export_and_import_pddl_and_json(setup, tmp_path):
    core, world, _ = setup
    teach_move(core, world)
    core.generate_action("move")
    core.edit_condition("move", "precondition", "obj is clear")
    core.add_problem("p1")
    core.detect_initial_state("p1")
    core.edit_goal("p1", "obj1 is on posB")
    core.solve("p1")
    files = core.export(str(tmp_path / "out"), "pddl").files
    dom, _ = pddl.read_domain(open(files[0]).read(), files[0])
    assert dom.action("move").preconditions == core.open_action("move").action.preconditions
    bundle = core.export(str(tmp_path / "all.json"), "json").files[0]
    data = json.load(open(bundle))
    assert data["format"] == "iropro-bundle" and data["actions"][0]["keyframes"]
    # into a fresh database: everything comes back, keyframes and plans included
    fresh = make_core(tmp_path / "fresh.db", TableWorld([("base", "posA")]))
    r = fresh.import_([bundle])
    assert r.message == "imported 1 actions, 1 problems, 1 demonstrations, 1 plans"
    assert fresh.open_action("move").action == core.open_action("move").action
    assert fresh.replay_demo("move").keyframes == 8
    with pytest.raises(CoreError, match="already there: move, p1; import with replace"):
        fresh.import_([bundle])
    assert "imported" in fresh.import_([bundle], replace=True).message
    # the thesis's own PDDL: appendix F's side-pp both adds and deletes "fromLoc is clear",
    # which the import refuses, naming it; without side-pp it imports with the swap problem
    thesis = os.path.join(os.path.dirname(__file__), "..", "data", "thesis")
    swap = os.path.join(thesis, "swap.pddl")
    with pytest.raises(CoreError, match="domain.pddl: action 'side-pp': 'fromLoc is clear' and "
                                        "'fromLoc is not clear' cannot both hold"):
        fresh.import_([os.path.join(thesis, "domain.pddl"), swap])
    text = open(os.path.join(thesis, "domain.pddl")).read()
    two = tmp_path / "domain-two-actions.pddl"
    two.write_text(text[:text.index("(:action side-pp")] + ")\n")
    r = fresh.import_([str(two), swap])
    assert "move-vacuum" in r.names and any("no demonstrated motion" in w for w in r.warnings)
    sol = fresh.solve("study-task3-swap").solution
    assert sol.outcome == S.PLAN_FOUND
    with pytest.raises(CoreError, match="has no geometry"):
        fresh.execute("study-task3-swap")


@pytest.mark.parametrize("edit,message", [
    (lambda d: d.update(format="zip"), "all.json:2: format: not an iropro bundle"),
    (lambda d: d["actions"][0]["parameters"][0].update(type="cubee"),
     "actions\\[0\\]: action 'move': parameter \\?obj has unknown type 'cubee'"),
    (lambda d: d["actions"][0]["preconditions"].append("(on ?obj"),
     "actions\\[0\\].preconditions\\[2\\]: not a literal"),
    (lambda d: d["actions"][0].update(name="move it"), "'move it' is not a valid action name"),
    (lambda d: d["problems"][0]["goal"].append("(thin posA)"),
     "problems\\[0\\].goal: 'thin' needs an object"),
    (lambda d: d["demonstrations"][0].update(action="ghost"), "no action 'ghost' in the bundle"),
    (lambda d: d.update(schema_version=99), "reads bundles up to version 1"),
])
def test_a_broken_bundle_is_refused_with_its_line_and_field(setup, tmp_path, edit, message):
    core, world, _ = setup
    teach_move(core, world)
    core.generate_action("move")
    core.add_problem("p1")
    core.detect_initial_state("p1")
    bundle = core.export(str(tmp_path / "all.json"), "json").files[0]
    data = json.load(open(bundle))
    edit(data)
    with open(bundle, "w") as f:
        json.dump(data, f, indent=1)
    fresh = make_core(tmp_path / "fresh.db", TableWorld([]))
    with pytest.raises(Exception, match=message):
        fresh.import_([bundle])
    assert fresh.list_actions().names == []                 # nothing half-imported


def test_closing_on_nothing_is_said_and_not_recorded_as_a_grasp(setup):
    core, world, _ = setup
    core.add_action("move", "right")
    core.start_demo("move")
    world.move_hand("right", tool_above(core.world.landmarks["posC"], 0.10))
    core.save_pose("right")
    r = core.gripper("right", "close")
    assert r.warnings == ["the right gripper closed but holds nothing: put it on the object and "
                          "close it again"]
    assert core.recorder.holding("right") == ""


def test_a_demonstrated_object_keeps_its_name_where_a_remembered_one_stood(tmp_path):
    """The tracker remembers objects of earlier scenes. A base carried to where a remembered
    base was last seen must keep its own name after the demonstration, or the inference reads
    one move as two objects (the demo's user-study task 6 met this with a roof)."""
    world = TableWorld([("base", "posA"), ("base", "posC")])
    core = make_core(tmp_path / "iropro.db", world)
    seen = core.detect_world().state.landmarks
    assert {n for n in seen if n.startswith("obj")} == {"obj1", "obj2"}
    assert seen["obj2"].position[1] == pytest.approx(CELL.positions["posC"][1])
    del world.boxes["b1"]                 # the base at posC taken away: obj2 is remembered there
    stop = teach_move(core, world)
    after = stop.state.landmarks
    assert "obj1" in after and "obj2" not in after
    assert after["obj1"].position[1] == pytest.approx(CELL.positions["posC"][1], abs=0.01)
    gen = core.generate_action("move")
    assert sorted(p.name.lstrip("?") for p in gen.action.parameters) == ["from", "obj", "to"]


def test_a_position_the_user_kept_out_is_not_a_perception_mismatch(setup):
    """The user deletes 'posM is clear' (keeps posM out of plans, as the claw's scenarios did for
    posA): perception, which sees posM clear, does not stop the plan; a real change still does."""
    core, world, _ = setup
    teach_move(core, world)
    core.generate_action("move")
    core.edit_condition("move", "precondition", "obj is clear")
    world.boxes["b0"][1:4] = [*CELL.positions["posA"], world.boxes["b0"][3]]
    core.add_problem("keep-out")
    det = core.detect_initial_state("keep-out")
    obj = [f.args[0] for f in det.problem.init if f.name == "on" and f.args[1] == "posA"][0]
    core.edit_initial_state("keep-out", "posM is clear", op="delete")
    core.edit_goal("keep-out", f"{obj} is on posB")
    sol = core.solve("keep-out").solution
    assert sol.outcome == S.PLAN_FOUND and all("posM" not in s.args for s in sol.steps)
    result = core.execute("keep-out", check_perception=True)
    assert result.success, result.message
    assert world.where()["b0"][1] == "posB"
    assert P("clear", ("posM",)) not in result.model.facts       # still the user's
    # a real change of the scene is still seen: a second base appears on posC
    core.add_problem("back")
    core.detect_initial_state("back")
    core.edit_initial_state("back", "posM is clear", op="delete")
    core.edit_goal("back", f"{obj} is on posA")
    assert core.solve("back").solution.outcome == S.PLAN_FOUND
    world.boxes["b9"] = ["base", *CELL.positions["posC"], world.boxes["b0"][3], 0.0]
    result = core.execute("back", check_perception=True, on_failure="stop")
    assert not result.success and "before step 1" in result.message
    assert "posC is clear" in result.message, result.message


def test_an_execution_check_names_detections_after_the_plans_own_objects(setup):
    """An object remembered from an earlier scene, last seen exactly where the plan has just put
    one of its own, does not take the detection: the plan's object keeps its name."""
    from core_helpers import perceived
    from iropro.core.tracking import TrackedObject
    core, world, _ = setup
    x, y = CELL.positions["posB"]
    world.boxes = {"b0": ["base", x, y, world.boxes["b0"][3], 0.0]}
    size = CELL.object_types["base"].size
    seen = perceived(x, y, size)
    core.tracker.known["obj50"] = TrackedObject("obj50", "base", seen.position, size=size,
                                                present=False)
    # the model's estimate of where its base is: 1 cm off what the camera will see
    mine = perceived(x + 0.01, y, size, name="obj1")
    mine.type = "base"
    state = core._perceive_following([mine])
    objects = [n for n, lm in state.landmarks.items() if lm.kind == "object"]
    assert objects == ["obj1"], objects
