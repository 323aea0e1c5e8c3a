#!/usr/bin/env python3
"""Every scenario in scenarios/ through the real stack (simulator, perception, planner, core as
demo.launch starts them): each task goes as its scenario expects, each goal of an executed task
holds in the simulator's ground truth (/sim/get_ground_truth, asked here right after the task,
independently of the runner's own check), the unreachable goal ends with the core's hints, and
the report folder has a summary, the PDDL and a picture of every task."""
import os
import tempfile
import time
import unittest

import rospy
import rostest

from iropro import PACKAGE_ROOT, workcell
from iropro.scenario.facts import FactReader, GroundTruthJudge
from iropro.scenario.format import load_catalog
from iropro.scenario.report import Machine, ReportWriter
from iropro.scenario.ros_stack import RosStack, call_with_deadline
from iropro.scenario.runner import ScenarioRunner, _landmark
from iropro.msg import Landmark
from iropro.srv import GetLandmarks

SCENARIOS = os.path.join(PACKAGE_ROOT, "scenarios")
UNREACHABLE = "unreachable-goal"


class CheckingRunner(ScenarioRunner):
    """The demo's runner, plus the test's own look at the table after every task."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.verdicts = {}          # (scenario, task) -> [(goal, holds, why)]

    def run_task(self, s, task):
        tr = super().run_task(s, task)
        r = call_with_deadline("/sim/get_ground_truth", GetLandmarks, 15.0)
        truth = [_landmark(m) for m in r.landmarks.landmarks if m.kind == Landmark.KIND_OBJECT]
        judge = GroundTruthJudge(self.cell, truth, task.tolerance)
        types = dict(task.scene_objects)
        types.update(task.problem.types)
        types.update({p: "position" for p in self.cell.positions})
        reader = FactReader(self.cell.vocabulary())
        out = []
        for g in task.problem.goal:
            v = judge.judge(reader.read(g, types))
            out.append((g, v.holds, v.reason))
        self.verdicts[(s.name, task.name)] = out
        return tr


class DemoScenariosTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_demo_scenarios")
        cls.cell = workcell.load()
        cls.catalog = load_catalog(cls.cell, [SCENARIOS])
        for name in ("/iropro_core/list_actions", "/sim/load_scene", "/sim/get_ground_truth",
                     "/planner/plan", "/tabletop_segmentation/segment"):
            rospy.wait_for_service(name, timeout=180.0)
        cls.report = tempfile.mkdtemp(prefix="demo-report-", dir=os.environ.get("ROS_HOME"))
        lines = []

        def say(line):
            lines.append(line)
            rospy.loginfo(line)
        t0 = time.monotonic()
        stack = RosStack(cls.cell)
        stack.wait_ready(60.0)
        cls.runner = CheckingRunner(stack, cls.catalog, cls.cell, cls.report, say,
                                    step_pictures=False)
        cls.results = {r.name: r for r in cls.runner.run(cls.catalog.wanted)}
        machine = Machine.now("rostest")
        machine.wall_seconds = time.monotonic() - t0
        machine.load_end = Machine.load_average()
        cls.readme = ReportWriter(cls.report).write(list(cls.results.values()), machine)
        rospy.loginfo("demo_scenarios: %d scenarios in %.0f s, report %s", len(cls.results),
                      machine.wall_seconds, cls.readme)

    def check_scenario(self, name):
        """Every task of one scenario; all problems are collected and said at once (subTest
        failures are not attributed to a test case in rosunit's XML)."""
        res = self.results.get(name)
        self.assertIsNotNone(res, f"{name} did not run")
        self.assertTrue(res.tasks, f"{name} has no task results")
        problems = []
        for t in res.tasks:
            where = f"{name}/{t.name}"
            folder = os.path.join(self.report, name, t.name)
            if not t.ok:
                problems.append(f"{where}: {t.reason} (plan: {t.plan}, hints: {t.hints})")
            if not os.path.exists(os.path.join(folder, "final.png")):
                problems.append(f"{where}: no final.png in the report")
            if t.expected == "no plan":
                if t.planned:
                    problems.append(f"{where}: a plan was found where none should be")
                if not t.hints:
                    problems.append(f"{where}: no plan, but no hints")
                continue
            if not t.planned:
                problems.append(f"{where}: not planned: {t.outcome}")
                continue
            domain = os.path.join(folder, "domain.pddl")
            if not (os.path.exists(domain) and os.path.getsize(domain) > 0):
                problems.append(f"{where}: no domain.pddl in the report")
            if t.executed:
                verdicts = self.runner.verdicts.get((name, t.name), [])
                if not verdicts:
                    problems.append(f"{where}: executed, but the test saw no goal")
                for goal, holds, why in verdicts:
                    if not holds:
                        problems.append(f"{where}: '{goal}' is false in the simulator's ground "
                                        f"truth: {why}")
                if not t.goal_satisfied_in_sim:
                    problems.append(f"{where}: the runner says the goal is not true in the sim")
        self.assertFalse(problems, "\n".join(problems))

    def test_every_scenario_ran(self):
        self.assertEqual(sorted(self.results), sorted(self.catalog.wanted))

    def test_unreachable_goal_reports_hints(self):
        res = self.results[UNREACHABLE]
        (t,) = res.tasks
        self.assertEqual(t.outcome, "no plan")
        self.assertTrue(t.hints)
        with open(self.readme, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("The core's hints:", text)
        for h in t.hints:
            self.assertIn(h, text)

    def test_report_summary(self):
        with open(self.readme, encoding="utf-8") as f:
            text = f.read()
        for res in self.results.values():
            for t in res.tasks:
                self.assertIn(f"| {res.name} | {t.name} |", text)


def _add_scenario_tests():
    """One test per scenario file, so a failure names the scenario."""
    cat = load_catalog(workcell.load(), [SCENARIOS])
    for name in cat.wanted:
        def test(self, name=name):
            self.check_scenario(name)
        setattr(DemoScenariosTest, f"test_scenario_{name.replace('-', '_')}", test)


_add_scenario_tests()

if __name__ == "__main__":
    rostest.rosrun("iropro", "demo_scenarios", DemoScenariosTest)
