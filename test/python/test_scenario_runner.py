"""The scenario runner against a stand-in stack (no master, no simulator), and the report
folder it writes: a task that cannot be planned ends with the core's hints, a stack that does
not answer fails the task and not the run, the goal is judged on the simulator's poses and not
on what the robot believes."""
import json
import os
from types import SimpleNamespace as NS

from iropro import workcell
from iropro.domain import KIND_OBJECT, Landmark
from iropro.scenario.format import load_catalog
from iropro.scenario.report import Machine, ReportWriter, json_line, summary_table
from iropro.scenario.runner import ScenarioRunner, Stack, StackError, TaskResult, Timing

CELL = workcell.load()
TABLE = CELL.table.height


def on_pad(name, type_, pad, tilted=False):
    size = CELL.object_types[type_].size
    x, y = CELL.positions[pad]
    q = (0.7071, 0.0, 0.0, 0.7071) if tilted else (0.0, 0.0, 0.0, 1.0)
    return Landmark(name, KIND_OBJECT, type_, (x, y, TABLE + size[2] / 2), q, tuple(size))


def msg(lm):
    """A landmark as the core's messages carry it (what the runner reads)."""
    p, o = lm.position, lm.orientation
    return NS(name=lm.name, kind=lm.kind, type=lm.type,
              pose=NS(pose=NS(position=NS(x=p[0], y=p[1], z=p[2]),
                              orientation=NS(x=o[0], y=o[1], z=o[2], w=o[3]))),
              size=NS(x=lm.size[0], y=lm.size[1], z=lm.size[2]))


class FakeStack(Stack):
    """The core and the simulator, as far as a task without demonstrations needs them.

    outcome: what the planner says (or problem name -> that); after: where the objects are once
    the plan ran; silent: services that never answer (StackError, as RosStack raises after its
    deadline)."""

    def __init__(self, outcome="plan found", after=None, silent=(), exec_state="succeeded"):
        self.truth = []
        self.outcome = outcome
        self.after = after
        self.silent = set(silent)
        self.exec_state = exec_state
        self.calls = []
        self.problems = []
        self.goals = []

    def core(self, service, timeout=30.0, **req):
        self.calls.append((service, req))
        if service in self.silent:
            raise StackError(f"/iropro_core/{service} gave no answer in {timeout:.0f} s")
        ok = NS(success=True, message=f"{service} done", warnings=[], names=[], files=[],
                description=[])
        if service == "list_problems":
            ok.names = list(self.problems)
        elif service == "add_problem":
            self.problems.append(req["problem"])
        elif service == "detect_initial_state":
            objs = [msg(NS(**{**lm.__dict__, "name": f"obj{i + 1}"}))
                    for i, lm in enumerate(self.truth)]
            ok.problem = NS(objects=objs, init=[], goal=[])
        elif service == "add_goal":
            self.goals.append(req["text"])
        elif service == "solve":
            outcome = self.outcome.get(req["problem"], "plan found") \
                if isinstance(self.outcome, dict) else self.outcome
            steps = [NS(text="move-vacuum obj1 from posB to posM", action="", args=[])] \
                if outcome == "plan found" else []
            ok.result = NS(outcome=outcome, seconds=0.002, steps=steps,
                           hints=["no action puts a cube on a base"],
                           message="the goal cannot be reached")
        elif service == "show_hints":
            ok.description = ["nothing reaches (on obj2 obj1)"]
            ok.result = NS(hints=["generalise ?to of move-vacuum to element"])
        elif service == "describe":
            ok.domain_pddl, ok.problem_pddl = "(define (domain d))", "(define (problem p))"
        return ok

    def execute(self, problem, check_perception, timeout, feedback):
        feedback("step 1/1 (move-vacuum obj1 from posB to posM) - moving")
        if self.after is not None:
            self.truth = self.after
        ok = self.exec_state == "succeeded"
        return self.exec_state, NS(success=ok, message="done" if ok else "arm stuck",
                                   steps_done=int(ok))

    def load_scene(self, scene_yaml):
        import yaml
        self.truth = [on_pad(o["name"], o["type"], o["at"])
                      for o in yaml.safe_load(scene_yaml)["objects"]]

    def ground_truth(self):
        return list(self.truth)

    def snapshot(self, path, title=""):
        with open(path, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n")
        return path

    def sleep(self, seconds):
        pass


SCENARIO = """\
scenario: small
title: a small one
source: a test
tasks:
  - name: move
    scene:
      objects:
        - {name: b1, type: base, at: posB}
        - {name: k1, type: cube, at: posC}
    problem:
      name: p
      goal: [b1 is on posM]
    final: [k1 is on posC]
  - name: impossible
    problem:
      name: q
      goal: [k1 is on b1]
    expect: no plan
"""


def run(tmp_path, stack, text=SCENARIO, report=True):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    cat = load_catalog(CELL, [str(path)])
    folder = str(tmp_path / "report") if report else ""
    lines = []
    runner = ScenarioRunner(stack, cat, CELL, folder, lines.append, Timing())
    results = runner.run(cat.wanted)
    return results, lines, folder


def test_a_plan_executed_and_judged_on_the_simulator(tmp_path):
    stack = FakeStack(after=[on_pad("b1", "base", "posM"), on_pad("k1", "cube", "posC")])
    (res,), lines, _ = run(tmp_path, stack, SCENARIO.split("  - name: impossible")[0])
    t = res.tasks[0]
    assert t.planned and t.executed and t.goal_satisfied_in_sim and t.ok, t.reason
    assert t.plan == ["move-vacuum obj1 from posB to posM"]
    assert t.names == {"b1": "obj1", "k1": "obj2"}
    # the goal went to the core over the robot's names
    assert stack.goals == ["(on obj1 posM)"]
    assert [c.holds for c in t.checks] == [True, True]
    assert any("OK: planned yes, executed yes" in line for line in lines)


def test_the_robot_believing_it_is_not_enough(tmp_path):
    # the execution succeeds, but in the simulator the base lies on its side at posM
    stack = FakeStack(after=[on_pad("b1", "base", "posM", tilted=True),
                             on_pad("k1", "cube", "posC")])
    (res,), _, _ = run(tmp_path, stack, SCENARIO.split("  - name: impossible")[0])
    t = res.tasks[0]
    assert t.executed and not t.goal_satisfied_in_sim and not t.ok
    assert "b1 is on posM" in t.reason and "tilted" in t.reason


def test_no_plan_expected_ends_with_the_hints(tmp_path):
    stack = FakeStack(outcome={"q": "no plan"},
                      after=[on_pad("b1", "base", "posM"), on_pad("k1", "cube", "posC")])
    results, lines, folder = run(tmp_path, stack)
    ReportWriter(folder).write(results)
    t = results[0].tasks[1]
    assert t.ok and not t.planned and not t.executed and t.outcome == "no plan"
    assert t.hints == ["no action puts a cube on a base",
                       "generalise ?to of move-vacuum to element"]
    assert any("hint: generalise ?to" in line for line in lines)
    assert ("show_hints", {"problem": "q"}) in stack.calls
    text = open(os.path.join(folder, "README.md")).read()
    assert "The core's hints:" in text and "- generalise ?to of move-vacuum to element" in text
    plan = open(os.path.join(folder, "small", "impossible", "plan.txt")).read()
    assert plan.startswith("outcome: no plan") and "hint: no action puts a cube" in plan


def test_a_plan_where_none_was_expected_is_a_failure(tmp_path):
    stack = FakeStack(outcome="plan found")
    (res,), _, _ = run(tmp_path, stack)
    t = res.tasks[1]
    assert t.planned and not t.ok and "expected no plan" in t.reason
    # and it was not executed
    assert [c for c, _ in stack.calls].count("solve") == 2 and not t.executed


def test_a_silent_planner_fails_the_task_not_the_run(tmp_path):
    stack = FakeStack(silent={"solve"})
    (res,), lines, folder = run(tmp_path, stack)
    assert [t.ok for t in res.tasks] == [False, False]
    assert all("no answer: /iropro_core/solve gave no answer" in t.reason for t in res.tasks)
    # each task still got its picture and the scenario its export
    assert os.path.exists(os.path.join(folder, "small", "impossible", "final.png"))
    assert ("export", {"paths": [os.path.join(folder, "small", "session.json")],
                       "format": "json"}) in stack.calls


def test_a_failed_execution_says_so(tmp_path):
    stack = FakeStack(exec_state="aborted")
    (res,), _, _ = run(tmp_path, stack, SCENARIO.split("  - name: impossible")[0])
    t = res.tasks[0]
    assert t.planned and not t.executed and not t.ok
    assert t.reason == "execution aborted: arm stuck"


def test_a_scenario_whose_requirement_never_ran_is_reported(tmp_path):
    (tmp_path / "a.yaml").write_text(SCENARIO)
    nxt = SCENARIO.replace("scenario: small", "scenario: next\nrequires: small") \
        .replace("name: move", "name: move2").replace("name: impossible", "name: impossible2")
    (tmp_path / "b.yaml").write_text(nxt)
    cat = load_catalog(CELL, [str(tmp_path / "b.yaml")])
    assert cat.chain("next") == ["small", "next"]
    runner = ScenarioRunner(FakeStack(), cat, CELL, "", lambda _: None, Timing())
    res = runner.run_scenario("next")       # alone, without what it requires
    assert all(not t.ok and "has not run" in t.reason for t in res.tasks)


# ---- the report folder ---------------------------------------------------------------------
def test_report_files_table_and_json(tmp_path):
    stack = FakeStack(outcome={"q": "no plan"},
                      after=[on_pad("b1", "base", "posM"), on_pad("k1", "cube", "posC")])
    results, _, folder = run(tmp_path, stack)
    machine = Machine.now("today")
    machine.wall_seconds = 90.0
    path = ReportWriter(folder).write(results, machine)
    assert path == os.path.join(folder, "README.md")
    text = open(path).read()
    assert "2 of 2 tasks as expected." in text and "1.5 min wall time" in text
    assert "| small | move | yes | yes | yes |" in text
    assert "| small | impossible | no | no | no |" in text and "yes (no plan) |" in text
    for f in ("domain.pddl", "problem.pddl", "plan.txt", "log.txt", "final.png"):
        assert os.path.exists(os.path.join(folder, "small", "move", f)), f
    assert open(os.path.join(folder, "small", "move", "domain.pddl")).read() == \
        "(define (domain d))\n"
    assert "1. move-vacuum obj1 from posB to posM" in \
        open(os.path.join(folder, "small", "move", "plan.txt")).read()
    summary = json.load(open(os.path.join(folder, "summary.json")))
    assert [t["name"] for t in summary["tasks"]] == ["move", "impossible"]
    assert summary["machine"]["cores"] == os.cpu_count()
    line = json.loads(json_line(results))
    keys = {"name", "plan", "planned", "executed", "goal_satisfied_in_sim", "plan_seconds",
            "exec_seconds"}
    assert all(keys <= set(t) for t in line["tasks"])
    assert line["tasks"][0]["goal_satisfied_in_sim"] is True
    assert line["tasks"][1]["hints"]


def test_summary_table_marks_failures(tmp_path):
    from iropro.scenario.runner import ScenarioResult
    s = ScenarioResult("s", "t", "", "s.yaml")
    s.tasks = [TaskResult("s", "a", "A", "plan", planned=True, plan_seconds=0.0123,
                          exec_seconds=4.26, ok=False, reason="fell")]
    rows = summary_table([s])
    assert rows[2] == "| s | a | yes | no | no | 12 | 4.3 | 0.0 | **no** |"


# ---- what a plan must look like ---------------------------------------------------------
def test_an_expected_refusal_for_another_reason_fails(tmp_path):
    stack = FakeStack(outcome={"q": "no plan"},
                      after=[on_pad("b1", "base", "posM"), on_pad("k1", "cube", "posC")])
    right = SCENARIO.replace("    expect: no plan\n",
                             "    expect: no plan\n    hint: puts a CUBE\n")
    (res,), _, _ = run(tmp_path, stack, right, report=False)
    assert res.tasks[1].ok, res.tasks[1].reason
    wrong = SCENARIO.replace("    expect: no plan\n",
                             "    expect: no plan\n    hint: does not reach posA\n")
    stack = FakeStack(outcome={"q": "no plan"},
                      after=[on_pad("b1", "base", "posM"), on_pad("k1", "cube", "posC")])
    (res,), _, _ = run(tmp_path, stack, wrong, report=False)
    t = res.tasks[1]
    assert not t.ok and "for another reason" in t.reason and "does not reach posA" in t.reason


RULES = """\
scenario: rules
tasks:
  - name: one
    scene:
      objects:
        - {name: c1, type: cube, at: posB}
        - {name: c2, type: cube, on: c1}
        - {name: c3, type: cube, at: posC}
    teach:
      - demonstrate: claw-side
        arm: left
        path: [{to: c3, offset: [0, 0, 0.1]}, {gripper: close}, {to: posM}, {gripper: open}]
      - demonstrate: suction-top
        arm: right
        path: [{to: c3, offset: [0, 0, 0.1]}, {gripper: close}, {to: posM}, {gripper: open}]
    problem:
      name: p
      goal: [c1 is on posM]
    plan: {max_steps: 1, actions: [suction-top], arms: [right], unmoved: [c2]}
"""
DOMAIN = """(define (domain d) (:requirements :strips :typing)
  (:types position object - element cube - object)
  (:predicates (on ?o - object ?e - element) (clear ?e - element))
  (:action claw-side :parameters (?obj - cube ?from ?to - position)
    :precondition (and (on ?obj ?from) (clear ?to))
    :effect (and (on ?obj ?to) (not (on ?obj ?from)) (clear ?from) (not (clear ?to))))
  (:action suction-top :parameters (?obj - cube ?from ?to - position)
    :precondition (and (on ?obj ?from) (clear ?to) (clear ?obj))
    :effect (and (on ?obj ?to) (not (on ?obj ?from)) (clear ?from) (not (clear ?to)))))"""
PROBLEM = """(define (problem p) (:domain d)
  (:objects obj1 obj2 obj3 - cube posA posB posC posM - position)
  (:init (on obj1 posB) (on obj2 obj1) (on obj3 posC) (clear obj2) (clear obj3) (clear posA)
         (clear posM))
  (:goal (on obj1 posM)))"""


def test_plan_rules_name_every_step_that_breaks_them(tmp_path):
    path = tmp_path / "r.yaml"
    path.write_text(RULES)
    task = load_catalog(CELL, [str(path)]).get("rules").scenario.tasks[0]
    runner = ScenarioRunner(FakeStack(), load_catalog(CELL, [str(path)]), CELL, "",
                            lambda s: None, Timing())
    tr = TaskResult("rules", "one", "", "plan", names={"c1": "obj1", "c2": "obj2", "c3": "obj3"},
                    domain_pddl=DOMAIN, problem_pddl=PROBLEM,
                    steps=[("claw-side", ("obj1", "posB", "posM")),
                           ("suction-top", ("obj3", "posC", "posA"))])
    broken = runner.broken_rules(task, tr)
    assert broken == [
        "2 steps, at most 1 wanted",
        "step 1 uses claw-side, not one of suction-top",
        "step 1 uses the left arm (claw-side), not right",
        # c2 rides on c1, which the side grasp carries: it moves too
        "step 1 moves c2, which must stay where it is"]
    tr.steps = [("suction-top", ("obj3", "posC", "posA"))]
    assert runner.broken_rules(task, tr) == []
