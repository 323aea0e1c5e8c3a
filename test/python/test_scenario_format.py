"""Scenario files: the shipped ones read and chain; every mistake is reported as
file:line: field: message (no master, no simulator)."""
import os
import textwrap

import pytest

from iropro import PACKAGE_ROOT, workcell
from iropro.scenario.format import (Demonstrate, Edit, EXPECT_NO_PLAN, Gripper, Home, Move,
                                    SetTable, load_catalog, scenario_files)
from iropro.yamlio import InputError

CELL = workcell.load()
SCENARIOS = os.path.join(PACKAGE_ROOT, "scenarios")

# A small valid scenario; each error case below breaks one thing in it.
BASE = """\
scenario: small
title: a small scenario
tasks:
  - name: one
    scene:
      objects:
        - {name: b1, type: base, at: posB}
    teach:
      - demonstrate: move-vacuum
        arm: right
        path:
          - {to: b1, offset: [0, 0, 0.10]}
          - gripper: close
          - {to: posM, offset: [0, 0, 0.15]}
          - gripper: open
          - home
      - {add_precondition: obj is clear, action: move-vacuum}
    problem:
      name: p
      goal: [b1 is on posM]
"""


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def load(tmp_path, text, name="s.yaml"):
    return load_catalog(CELL, [write(tmp_path, text, name)])


def error_of(tmp_path, text, name="s.yaml"):
    with pytest.raises(InputError) as info:
        load(tmp_path, text, name)
    return info.value


# ---- the shipped scenarios ------------------------------------------------------------------
def test_every_shipped_scenario_reads_and_its_chain_runs_first():
    files = scenario_files(SCENARIOS)
    assert len(files) >= 15
    cat = load_catalog(CELL, [SCENARIOS])
    assert len(cat.wanted) == len(files)
    for name in cat.wanted:
        chain = cat.chain(name)
        assert chain[-1] == name
        for link in chain[:-1]:
            # what a scenario requires comes before it in the folder's order
            assert cat.wanted.index(link) < cat.wanted.index(name)


def test_table_71_uses_three_demonstrated_actions():
    cat = load_catalog(CELL, [SCENARIOS])
    demos = [d.action for n in cat.wanted if n in
             ("tower-of-three", "tower-of-four", "rebuild-tower", "move-tower", "house",
              "rebuild-house")
             for d in cat.get(n).scenario.demonstrations()]
    assert sorted(demos) == ["claw-side", "claw-top", "suction-top"]


def test_the_unreachable_scenario_expects_no_plan():
    cat = load_catalog(CELL, [os.path.join(SCENARIOS, "90-unreachable-goal.yaml")])
    s = cat.get("unreachable-goal").scenario
    assert [t.expect for t in s.tasks] == [EXPECT_NO_PLAN]
    assert not s.tasks[0].execute
    # a file given alone finds what it requires in its folder
    assert cat.chain("unreachable-goal") == ["move-base", "unreachable-goal"]


def test_a_valid_file_reads_into_steps(tmp_path):
    cat = load(tmp_path, BASE)
    s = cat.get("small").scenario
    t = s.tasks[0]
    demo, edit = t.teach
    assert isinstance(demo, Demonstrate) and demo.arm == "right" and demo.line == 9
    assert [type(p) for p in demo.path] == [Move, Gripper, Move, Gripper, Home]
    assert demo.path[0].to == "b1" and demo.path[0].offset == (0, 0, 0.10)
    assert isinstance(edit, Edit) and edit.service == "add_condition" and \
        edit.section == "precondition" and edit.value == "obj is clear"
    assert t.scene_objects == {"b1": "base"}
    # the perception check is on unless a task turns it off
    assert t.problem.goal == ["b1 is on posM"] and t.execute and t.check_perception


def test_a_task_may_turn_the_perception_check_off(tmp_path):
    text = BASE.replace("    problem:\n", "    check_perception: false\n    problem:\n")
    t = load(tmp_path, text).get("small").scenario.tasks[0]
    assert t.execute and not t.check_perception


def test_plan_rules_and_the_hint_of_a_refusal_are_read(tmp_path):
    text = BASE + """\
    plan: {max_steps: 2, actions: [move-vacuum], arms: [right], unmoved: [b1]}
  - name: two
    problem:
      name: p
      goal: [b1 is on posC]
    expect: no plan
    hint: does not reach posC
"""
    s = load(tmp_path, text).get("small").scenario
    one, two = s.tasks
    assert (one.rules.max_steps, one.rules.actions, one.rules.arms, one.rules.unmoved) == \
        (2, ["move-vacuum"], ["right"], ["b1"])
    assert one.action_arms == {"move-vacuum": "right"}
    assert two.hint == "does not reach posC" and two.rules.max_steps == 0


def test_a_scene_step_changes_the_objects_later_facts_may_name(tmp_path):
    text = BASE.replace("    problem:\n      name: p\n      goal: [b1 is on posM]\n",
                        "      - scene:\n          objects:\n"
                        "            - {name: k9, type: cube, at: posC}\n"
                        "    problem:\n      name: p\n      goal: [k9 is on posM]\n")
    t = load(tmp_path, text).get("small").scenario.tasks[0]
    assert isinstance(t.teach[-1], SetTable) and t.scene_objects == {"k9": "cube"}


# ---- every mistake names file, line and field -----------------------------------------------
CASES = [
    # (what to replace in BASE, with what, line, field, words in the message)
    ("title: a small scenario", "title: a small scenario\ncolour: red", 3, "colour",
     ["unknown field"]),
    ("scenario: small", "scenario: 2small", 1, "scenario", ["not a valid scenario name"]),
    ("scenario: small\n", "", 1, "scenario", ["missing"]),
    ("  - name: one\n", "  - name: one\n    speed: fast\n", 5, "tasks[0].speed",
     ["unknown field", "speed"]),
    ("    problem:\n      name: p\n      goal: [b1 is on posM]\n", "", 4, "tasks[0]",
     ["needs a problem"]),
    ("      goal: [b1 is on posM]", "      goal: []", 20, "tasks[0].problem.goal",
     ["needs a goal"]),
    ("goal: [b1 is on posM]", "goal: [b7 is on posM]", 20, "tasks[0].problem.goal[0]",
     ["'b7'", "not an object of the scene"]),
    ("goal: [b1 is on posM]", "goal: [b1 is under posM]", 20, "tasks[0].problem.goal[0]",
     ["b1 is under posM"]),
    ("goal: [b1 is on posM]", "goal: [42]", 20, "tasks[0].problem.goal[0]",
     ["a fact in English"]),
    ("      name: p\n", "      name: p\n      expect: maybe\n", 20, "tasks[0].problem.expect",
     ["unknown field"]),
    ("    problem:\n", "    expect: maybe\n    problem:\n", 18, "tasks[0].expect",
     ["'plan' or 'no plan'", "maybe"]),
    ("    problem:\n", "    expect: no plan\n    execute: true\n    problem:\n", 19,
     "tasks[0].execute", ["nothing to execute"]),
    ("    problem:\n", "    timeout: -3\n    problem:\n", 18, "tasks[0].timeout",
     ["positive"]),
    ("    problem:\n", "    check_perception: yes\n    problem:\n", 18,
     "tasks[0].check_perception", ["true or false"]),
    ("        arm: right", "        arm: middle", 10, "tasks[0].teach[0].arm",
     ["left or right", "middle"]),
    ("      - demonstrate: move-vacuum", "      - demonstrate: move vacuum", 9,
     "tasks[0].teach[0].demonstrate", ["not a valid action name"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, offset: [0, 0.10]}", 12,
     "tasks[0].teach[0].path[0].offset", ["list of 3 numbers"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, offset: [0, zero, 0.10]}", 12,
     "tasks[0].teach[0].path[0].offset[1]", ["must be a number", "zero"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, grasp: sideways}", 12,
     "tasks[0].teach[0].path[0].grasp", ["unknown grasp", "sideways"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, grasp: top, orientation: [0, 0, 0, 1]}", 12,
     "tasks[0].teach[0].path[0]", ["not both"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, orientation: [0, 0, 0, 0]}", 12,
     "tasks[0].teach[0].path[0].orientation", ["cannot be zero"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, step: 0.2}", 12,
     "tasks[0].teach[0].path[0].step", ["at most 0.05"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: b1, save: false, reference: base}", 12,
     "tasks[0].teach[0].path[0].reference", ["not saved has no reference"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{offset: [0, 0, 0.10]}", 12,
     "tasks[0].teach[0].path[0]", ["needs 'to:'"]),
    ("{to: b1, offset: [0, 0, 0.10]}", "{to: k5, offset: [0, 0, 0.10]}", 12,
     "tasks[0].teach[0].path[0].to", ["'k5'", "not an object of the scene"]),
    ("          - gripper: close", "          - gripper: squeeze", 13,
     "tasks[0].teach[0].path[1].gripper", ["open or close", "squeeze"]),
    ("          - gripper: close", "          - {gripper: close, position: 120}", 13,
     "tasks[0].teach[0].path[1].position", ["0..100"]),
    ("          - home", "          - 7", 16, "tasks[0].teach[0].path[4]",
     ["a path step is"]),
    ("          - home", "          - {home: false}", 16, "tasks[0].teach[0].path[4].home",
     ["home: true"]),
    ("          - {to: b1, offset: [0, 0, 0.10]}\n", "", 11, "tasks[0].teach[0].path",
     []),  # still saves posM: not an error -> replaced below
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {add_precondition: obj is clear, action: move-suction}", 17,
     "tasks[0].teach[1].action", ["unknown action 'move-suction'", "move-vacuum"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {add_precondition: obj is purple, action: move-vacuum}", 17,
     "tasks[0].teach[1].add_precondition", ["obj is purple"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {add_precondition: obj is clear}", 17, "tasks[0].teach[1]",
     ["needs 'action:'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {change_type: obj, action: move-vacuum}", 17, "tasks[0].teach[1]",
     ["needs 'type:'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {change_type: obj, action: move-vacuum, type: sphere}", 17,
     "tasks[0].teach[1].type", ["unknown type 'sphere'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {copy_action: move-vacuum}", 17, "tasks[0].teach[1]", ["needs 'as:'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {copy_action: move-vacuum, as: move-vacuum}", 17, "tasks[0].teach[1].as",
     ["already an action named"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {delete_action: pick}", 17, "tasks[0].teach[1].delete_action",
     ["unknown action 'pick'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {fly: away}", 17, "tasks[0].teach[1].fly", ["unknown teaching step 'fly'"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - {add_precondition: obj is clear, add_effect: obj is clear, action: move-vacuum}",
     17, "tasks[0].teach[1]", ["one operation per step"]),
    ("      - {add_precondition: obj is clear, action: move-vacuum}",
     "      - demonstrate: move-vacuum\n        arm: left\n        path: [home]", 19,
     "tasks[0].teach[1].path", ["saves no pose"]),
    ("        - {name: b1, type: base, at: posB}", "        - {name: b1, type: base, at: posQ}",
     7, "tasks[0].scene.objects[0].at", ["posQ"]),
    ("        - {name: b1, type: base, at: posB}", "        - {name: b1, type: blob, at: posB}",
     7, "tasks[0].scene.objects[0].type", ["unknown type"]),
    ("    problem:\n", "    problem:\n      initial: model\n", 19, "tasks[0].problem.initial",
     ["after which task"]),
    ("    problem:\n", "    problem:\n      initial: guess\n", 19, "tasks[0].problem.initial",
     ["'detect'", "'model'", "guess"]),
    ("    problem:\n", "    problem:\n      after: one\n", 19, "tasks[0].problem.after",
     ["goes with 'initial: model'"]),
    ("    problem:\n", "    problem:\n      types: {k3: cube}\n", 19,
     "tasks[0].problem.types.k3", ["'k3' is not an object of the scene"]),
    ("    problem:\n", "    problem:\n      types: {b1: pyramid}\n", 19,
     "tasks[0].problem.types.b1", ["unknown type 'pyramid'"]),
    ("    problem:\n", "    problem:\n      delete_facts: [posQ is clear]\n", 19,
     "tasks[0].problem.delete_facts[0]", ["'posQ'"]),
    ("    problem:\n", "    final: [b1 is on b9]\n    problem:\n", 18, "tasks[0].final[0]",
     ["'b9'"]),
    ("    problem:\n", "    tolerance: {xy: 0}\n    problem:\n", 18, "tasks[0].tolerance.xy",
     ["positive"]),
    ("    problem:\n", "    tolerance: {width: 1}\n    problem:\n", 18,
     "tasks[0].tolerance.width", ["unknown field"]),
    ("title: a small scenario", "title: a small scenario\nrequires: nowhere", 3, "requires",
     ["no scenario named 'nowhere'"]),
    ("title: a small scenario", "title: a small scenario\nrequires: small", 3, "requires",
     ["loop"]),
    ("title: a small scenario", "title: a small scenario\ntitle: again", 3, "title",
     ["duplicate key"]),
    ("    scene:", "    scene:\n      objects: [\n", 9, "", ["YAML syntax error"]),
    # what the plan must look like
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    plan: {steps: 2}\n",
     21, "tasks[0].plan.steps", ["unknown field"]),
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    plan: {max_steps: 1.5}\n",
     21, "tasks[0].plan.max_steps", ["whole number"]),
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    plan: {max_steps: 0}\n",
     21, "tasks[0].plan.max_steps", ["positive"]),
    ("      goal: [b1 is on posM]\n",
     "      goal: [b1 is on posM]\n    plan: {actions: [move-grip]}\n", 21,
     "tasks[0].plan.actions[0]", ["unknown action 'move-grip'", "move-vacuum"]),
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    plan: {arms: [middle]}\n",
     21, "tasks[0].plan.arms[0]", ["left or right"]),
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    plan: {unmoved: [b9]}\n",
     21, "tasks[0].plan.unmoved[0]", ["'b9' is not an object of the scene"]),
    ("      goal: [b1 is on posM]\n", "      goal: [b1 is on posM]\n    hint: out of reach\n",
     21, "tasks[0].hint", ["expect: no plan"]),
    ("      goal: [b1 is on posM]\n",
     "      goal: [b1 is on posM]\n    expect: no plan\n    plan: {max_steps: 2}\n", 22,
     "tasks[0].plan", ["expects no plan"]),
]
# the one case above that is not an error (another pose is still saved): dropped
CASES = [c for c in CASES if c[4]]


@pytest.mark.parametrize("old, new, line, field, words", CASES,
                         ids=[f"{c[3] or 'syntax'}-{i}" for i, c in enumerate(CASES)])
def test_mistakes_name_file_line_and_field(tmp_path, old, new, line, field, words):
    assert old in BASE
    exc = error_of(tmp_path, BASE.replace(old, new, 1))
    assert exc.source.endswith("s.yaml")
    assert (exc.line, exc.field) == (line, field), str(exc)
    for w in words:
        assert w in exc.message, str(exc)
    # the printed form is what a person sees: file:line: field: message
    assert str(exc).startswith(f"{exc.source}:{line}: " + (f"{field}: " if field else ""))


def test_a_task_without_a_scene_has_no_objects(tmp_path):
    exc = error_of(tmp_path, """\
        scenario: empty
        tasks:
          - name: t
            problem: {goal: [posA is clear]}
        """)
    assert (exc.line, exc.field) == (3, "tasks[0]") and "no objects on the table" in exc.message


def test_task_names_are_unique_along_a_chain(tmp_path):
    write(tmp_path, BASE, "a.yaml")
    exc = error_of(tmp_path, """\
        scenario: next
        requires: small
        tasks:
          - name: one
            problem: {goal: [b1 is on posB]}
        """, "b.yaml")
    assert exc.source.endswith("b.yaml") and (exc.line, exc.field) == (4, "tasks[0].name")
    assert "used twice" in exc.message


def test_a_model_problem_must_follow_the_task_that_executed(tmp_path):
    text = BASE + ("  - name: two\n"
                   "    scene:\n"
                   "      objects:\n"
                   "        - {name: b1, type: base, at: posC}\n"
                   "    problem:\n"
                   "      initial: model\n"
                   "      after: one\n"
                   "      goal: [b1 is on posA]\n")
    exc = error_of(tmp_path, text)
    assert (exc.line, exc.field) == (26, "tasks[1].problem.initial")
    assert "no longer shows" in exc.message
    exc = error_of(tmp_path, text.replace("after: one", "after: zero"))
    assert (exc.line, exc.field) == (27, "tasks[1].problem.after")
    assert "no task named 'zero'" in exc.message


def test_two_files_with_one_scenario_name(tmp_path):
    a = write(tmp_path, BASE, "a.yaml")
    b = write(tmp_path, BASE, "b.yaml")
    with pytest.raises(InputError) as info:
        load_catalog(CELL, [a, b])
    assert info.value.source.endswith("b.yaml") and info.value.line == 1
    assert info.value.field == "scenario" and "also used by" in info.value.message


def test_a_broken_neighbour_does_not_stop_a_file_that_does_not_need_it(tmp_path):
    write(tmp_path, "scenario: [broken\n", "z.yaml")
    cat = load(tmp_path, BASE, "a.yaml")
    assert cat.wanted == ["small"]


def test_a_chain_that_needs_a_broken_file_says_why(tmp_path):
    write(tmp_path, "scenario: small\ntasks: 3\n", "a.yaml")
    exc = error_of(tmp_path, BASE.replace("scenario: small", "scenario: next\nrequires: small"),
                   "b.yaml")
    assert (exc.line, exc.field) == (2, "requires")
    assert "a.yaml:2: tasks:" in exc.message


def test_tasks_must_be_a_list(tmp_path):
    exc = error_of(tmp_path, "scenario: s\ntitle: t\ntasks: a lot\n")
    assert (exc.line, exc.field) == (3, "tasks") and "list of tasks" in exc.message


def test_missing_file_and_empty_folder(tmp_path):
    with pytest.raises(InputError) as info:
        load_catalog(CELL, [str(tmp_path / "nope.yaml")])
    assert "no such scenario file" in str(info.value)
    with pytest.raises(InputError) as info:
        load_catalog(CELL, [str(tmp_path)])
    assert str(info.value).startswith(str(tmp_path)) and "no scenario files" in str(info.value)
