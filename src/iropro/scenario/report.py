"""The report folder of a demo run: what a person reads afterwards.

    README.md                     the summary table, then per scenario and task: the goal, the
                                  plan, what the simulator shows (checks and a picture), the
                                  core's hints for failures, the teaching log
    summary.json                  everything of the table, machine-readable
    <scenario>/<task>/final.png   the camera's view of the table when the task ended
    <scenario>/<task>/domain.pddl, problem.pddl, plan.txt   the taught domain and the problem,
                                                         and what the planner said
    <scenario>/<task>/planner-domain.pddl, planner-problem.pddl   what the planner was given
                                                         (with the arms' reach, names canonical)
    <scenario>/session.json, <scenario>/pddl/   the core's own export at the end of the scenario
"""
from __future__ import annotations

import json
import os
import platform
from dataclasses import dataclass, field
from typing import List, Optional, Sequence

from .runner import ScenarioResult, TaskResult


@dataclass
class Machine:
    """How loaded the machine was: the demo's timings mean little without it."""
    host: str = ""
    cores: int = 0
    load_start: Sequence[float] = ()
    load_end: Sequence[float] = ()
    wall_seconds: float = 0.0
    started: str = ""
    notes: List[str] = field(default_factory=list)

    @staticmethod
    def load_average() -> Sequence[float]:
        try:
            return tuple(round(v, 2) for v in os.getloadavg())
        except OSError:
            return ()

    @classmethod
    def now(cls, started: str = "") -> "Machine":
        return cls(platform.node(), os.cpu_count() or 0, cls.load_average(), (), 0.0, started)


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def summary_table(results: Sequence[ScenarioResult]) -> List[str]:
    """The table of the report, one row per task (markdown)."""
    rows = ["| scenario | task | planned | executed | goal true in sim | plan round trip (ms) "
            "| execution (s) | execution, sim time (s) | as expected |",
            "| --- | --- | :---: | :---: | :---: | ---: | ---: | ---: | :---: |"]
    for s in results:
        for t in s.tasks:
            expect = "" if t.expected == "plan" else f" ({t.expected})"
            rows.append(f"| {s.name} | {t.name} | {_yes(t.planned)} | {_yes(t.executed)} | "
                        f"{_yes(t.goal_satisfied_in_sim)} | {t.plan_seconds * 1000:.0f} | "
                        f"{t.exec_seconds:.1f} | {t.exec_sim_seconds:.1f} | "
                        f"{'yes' if t.ok else '**no**'}{expect} |")
    return rows


def json_line(results: Sequence[ScenarioResult]) -> str:
    """The one line `run_scenario --json` prints."""
    return json.dumps({"tasks": [t.summary() for s in results for t in s.tasks]},
                      separators=(",", ":"))


class ReportWriter:
    def __init__(self, folder: str):
        self.folder = folder

    def _task_folder(self, s: ScenarioResult, t: TaskResult) -> str:
        return os.path.join(self.folder, s.name, t.name)

    def _rel(self, path: str) -> str:
        return os.path.relpath(path, self.folder)

    def write_task_files(self, s: ScenarioResult, t: TaskResult) -> List[str]:
        folder = self._task_folder(s, t)
        os.makedirs(folder, exist_ok=True)
        out = []
        for name, text in (("domain.pddl", t.domain_pddl), ("problem.pddl", t.problem_pddl),
                           ("planner-domain.pddl", getattr(t, "planner_domain_pddl", "")),
                           ("planner-problem.pddl", getattr(t, "planner_problem_pddl", ""))):
            if text:
                path = os.path.join(folder, name)
                with open(path, "w", encoding="utf-8") as f:
                    f.write(text if text.endswith("\n") else text + "\n")
                out.append(path)
        path = os.path.join(folder, "plan.txt")
        with open(path, "w", encoding="utf-8") as f:
            f.write(f"outcome: {t.outcome or '(not solved)'}\n")
            for i, step in enumerate(t.plan):
                f.write(f"{i + 1}. {step}\n")
            for h in t.hints:
                f.write(f"hint: {h}\n")
            for r in getattr(t, "recoveries", []):
                f.write(f"recovery: {r}\n")
        out.append(path)
        path = os.path.join(folder, "log.txt")
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(t.log) + "\n")
        out.append(path)
        return out

    def write(self, results: Sequence[ScenarioResult], machine: Optional[Machine] = None) -> str:
        os.makedirs(self.folder, exist_ok=True)
        for s in results:
            for t in s.tasks:
                self.write_task_files(s, t)
        tasks = [t for s in results for t in s.tasks]
        ok = sum(t.ok for t in tasks)
        lines = ["# iropro demo: the thesis's benchmark and user-study tasks on the simulator",
                 "",
                 f"{ok} of {len(tasks)} tasks as expected."]
        if machine is not None:
            load = lambda v: ", ".join(f"{x:.2f}" for x in v) if v else "unknown"  # noqa: E731
            lines += ["",
                      f"Run {machine.started} on {machine.host} ({machine.cores} cores): "
                      f"{machine.wall_seconds / 60:.1f} min wall time. Load average (1, 5, 15 "
                      f"min) {load(machine.load_start)} at the start, {load(machine.load_end)} "
                      f"at the end."]
            lines += [f"{n}" for n in machine.notes]
        plan_ms = [t.plan_seconds * 1000 for t in tasks if t.outcome]
        if plan_ms:
            lines += ["", f"Planning, the solve service's round trip: median "
                          f"{sorted(plan_ms)[len(plan_ms) // 2]:.0f} ms, max {max(plan_ms):.0f} ms "
                          f"over {len(plan_ms)} tasks."]
        lines += ["", "## Summary", ""] + summary_table(results)
        for s in results:
            lines += ["", f"## {s.name}: {s.title}", ""]
            if s.source:
                lines.append(f"From {s.source}. File `{os.path.basename(s.path)}`; {s.start}; "
                             f"{s.seconds:.0f} s.")
            files = []
            if s.bundle:
                files.append(f"[session.json]({self._rel(s.bundle)})")
            if s.pddl_files:
                files += [f"[{os.path.basename(p)}]({self._rel(p)})" for p in s.pddl_files]
            if files:
                lines.append("The core's export at the end: " + ", ".join(files) + ".")
            for t in s.tasks:
                lines += self._task_section(s, t)
        path = os.path.join(self.folder, "README.md")
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
        with open(os.path.join(self.folder, "summary.json"), "w", encoding="utf-8") as f:
            json.dump({"machine": machine.__dict__ if machine else None,
                       "tasks": [dict(t.summary(), title=t.title, outcome=t.outcome,
                                      planner_seconds=t.planner_seconds,
                                      exec_sim_seconds=t.exec_sim_seconds,
                                      teach_seconds=t.teach_seconds,
                                      checks=[c.__dict__ for c in t.checks],
                                      names=t.names) for t in tasks]},
                      f, indent=1)
        return path

    def _task_section(self, s: ScenarioResult, t: TaskResult) -> List[str]:
        folder = self._task_folder(s, t)
        rel = self._rel(folder)
        verdict = "as expected" if t.ok else "**FAILED**"
        out = ["", f"### {t.name}: {t.title} ({verdict})", ""]
        if t.picture:
            out += [f"![{t.name}: the table at the end]({self._rel(t.picture)})", ""]
        if t.step_pictures:
            out += ["Step by step (the table after each step but the last):", "",
                    " ".join(f'<img src="{self._rel(p)}" width="240" alt="after step {k}">'
                             for k, p in t.step_pictures), ""]
        if t.names:
            out.append("The robot's names: " + ", ".join(f"{k} = {v}" for k, v in
                                                         t.names.items()) + ".")
        if t.outcome:
            out.append(f"Planner: {t.outcome}, {t.plan_seconds * 1000:.0f} ms round trip "
                       f"({t.planner_seconds * 1000:.1f} ms in the planner).")
        if t.plan:
            out += [""] + [f"{i + 1}. {step}" for i, step in enumerate(t.plan)]
        if t.executed or t.exec_seconds:
            out += ["", f"Execution: {'done' if t.executed else 'failed'} in "
                        f"{t.exec_seconds:.1f} s ({t.exec_sim_seconds:.1f} s of simulated "
                        f"time)."]
        if t.reason:
            out += ["", f"Why it failed: {t.reason}"]
        if t.hints:
            out += ["", "The core's hints:", ""] + [f"- {h}" for h in t.hints]
        if getattr(t, "recoveries", []):
            out += ["", "What execution did about failed steps:", ""] + \
                [f"- {r}" for r in t.recoveries]
        if t.checks:
            out += ["", "In the simulator at the end:", ""]
            out += [f"- {'✓' if c.holds else '✗'} {c.fact}: {c.reason}" for c in t.checks]
        out += ["", f"Files: [domain.pddl]({rel}/domain.pddl), [problem.pddl]({rel}/problem.pddl)"
                    f", [plan.txt]({rel}/plan.txt), [log.txt]({rel}/log.txt)" +
                (f", what the planner was given: [planner-domain.pddl]({rel}/planner-domain.pddl)"
                 f", [planner-problem.pddl]({rel}/planner-problem.pddl)."
                 if getattr(t, "planner_domain_pddl", "") else ".")]
        if t.log:
            out += ["", "<details><summary>What the person did, and the core's answers"
                        "</summary>", "", "```"] + t.log + ["```", "", "</details>"]
        return out
