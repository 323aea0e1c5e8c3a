#!/usr/bin/env python3
"""Benchmark: the arms' reach and the plans over it, for every task of the shipped scenarios.

  python3 bench/reach.py [REPORT_FOLDER] [--repeat N]

REPORT_FOLDER is what `make demo` wrote (reports/<date-time>/, the newest one by default): each
scenario's session.json holds the actions as they were demonstrated and edited there. Each task's
problem is built from its scene in the scenario file as the simulator places it (names are the
scene's; facts derived as perception would, with the true types), or, for a task that starts
from the robot's model, taken from the session. Per task:

  reach cold   the reach relations of every action over the problem's places, from scratch
               (a fresh analysis: no IK answer known), milliseconds, median of N
  cpu          the processor time of reach cold (what it costs on an idle machine)
  reach again  the same problem detected again with every object 2 mm off (what a second
               detection of the same table gives): only new IK targets are solved
  targets      distinct IK targets the problem needed (cold), and how many were new again
  optimal      the planner's plan length in optimal mode (A* with LM-cut), * = proved shortest,
               (edge) = some step at the edge of its arm's reach (no plan does without)
  fast         the plan length of its satisficing search (FF's enforced hill-climbing)
  optimum      the fewest steps, by brute-force breadth-first search over the same actions and
               reach (iropro.core.brute_force), or - when too big for it
The target is reach under 200 ms per problem on this machine (a solve adds the planner's time).
The machine's load is printed: the numbers are only as quiet as the machine. The IK give-up
rule (PATIENCE, MIN_GAIN in iropro.core.reach) was tuned on two tasks, rebuild-house and
move-roof; their rows are marked "(tuned)", the others were not looked at while tuning.
"""
import argparse
import copy
import glob
import os
import random
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(ROOT, "test", "python"))
try:
    import iropro  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))

from core_helpers import ff_planner  # noqa: E402

from iropro import workcell  # noqa: E402
from iropro.core import geometry, solving, transfer  # noqa: E402
from iropro.core.brute_force import shortest_plan  # noqa: E402
from iropro.core.hints import HintFinder  # noqa: E402
from iropro.core.problems import problem_from_state  # noqa: E402
from iropro.core.reach import ReachAnalysis  # noqa: E402
from iropro.core.solving import planning_problem  # noqa: E402
from iropro.core.world import ObjectTracker, WorldStateBuilder  # noqa: E402
from iropro.domain import KIND_OBJECT, Domain, Landmark  # noqa: E402
from iropro.kinematics import ArmKinematics  # noqa: E402
from iropro.scenario.facts import FactReader  # noqa: E402
from iropro.scenario.format import load_catalog, scenario_files  # noqa: E402
from iropro.sim import scene as scene_mod  # noqa: E402

TARGET_MS = 200.0
TUNED = {"rebuild-house", "move-roof"}


def newest_report():
    found = sorted(glob.glob(os.path.join(ROOT, "reports", "*", "summary.json")))
    return os.path.dirname(found[-1]) if found else ""


def scene_problem(cell, scene_yaml, name):
    """The task's problem as a detection of its scene would give it (scene names)."""
    placed = scene_mod.load_text(scene_yaml, cell)
    lms = [Landmark(o.name, KIND_OBJECT, o.type, o.position, geometry.yaw_quaternion(o.yaw),
                    o.size) for o in placed]
    builder = WorldStateBuilder(cell, ObjectTracker())
    state = builder.build(lms, trust_types=True, keep_names=True).state
    return problem_from_state(name, "iropro", state).problem


def jittered(problem, rng, d=0.002):
    """The same problem as a second detection sees it: every object a little off."""
    p = copy.deepcopy(problem)
    for lm in p.landmarks.values():
        if lm.kind == KIND_OBJECT:
            lm.position = (lm.position[0] + rng.uniform(-d, d), lm.position[1] + rng.uniform(-d, d),
                           lm.position[2])
    return p


def same_length(planned: str, optimum: str) -> bool:
    if optimum == "none":
        return planned == "no plan"
    return planned.split()[0].rstrip("*") == optimum


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("report", nargs="?", default="")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    report = args.report or newest_report()
    if not report or not os.path.isdir(report):
        sys.exit("no demo report found: run `make demo` first, or give its folder "
                 "(reports/<date-time>/)")
    cell = workcell.load()
    vocab = cell.vocabulary()
    kin = {a: ArmKinematics(a) for a in ("left", "right")}
    reader = FactReader(vocab)
    catalog = load_catalog(cell, scenario_files(os.path.join(ROOT, "scenarios")))
    rows, rng = [], random.Random(7)
    solver = solving.Solver(ff_planner(), HintFinder(vocab, {a: arm.gripper for a, arm in
                                                             cell.arms.items()}))
    fast = solving.Solver(ff_planner(), HintFinder(vocab), optimal_time_limit=0.0)
    for name in catalog.names():
        session = os.path.join(report, name, "session.json")
        if not os.path.exists(session):
            continue
        c = transfer.import_bundle(session, vocab)
        dom = Domain("iropro", cell.types, list(cell.predicates.values()), c.actions)
        last_scene = ""
        for task in catalog.get(name).scenario.tasks:
            # the table when the problem is posed: the task's scene, or the last one its
            # teaching steps set
            last_scene = task.scene_yaml or last_scene
            for step in task.teach:
                last_scene = getattr(step, "scene_yaml", "") or last_scene
            if task.problem.initial == "detect" and last_scene:
                prob = scene_problem(cell, last_scene, task.problem.name)
                types = dict(task.scene_objects)
                types.update(task.problem.types)
                types.update({p: "position" for p in cell.positions})
                for obj, t in task.problem.types.items():
                    if obj in prob.objects:
                        prob.objects[obj] = t
                        prob.landmarks[obj].type = t
                prob.goal = [reader.read(g, types) for g in task.problem.goal]
            else:
                stored = [p for p in c.problems if p.name == task.problem.name]
                if not stored:
                    continue
                prob = stored[0]
            pp, _ = planning_problem(dom, prob)
            pp.landmarks = prob.landmarks
            cold, cpu = [], []
            for _ in range(args.repeat):
                ra = ReachAnalysis(cell, kin)
                t0, c0 = time.perf_counter(), time.process_time()
                reach = ra.analyse(dom.actions, pp, cell.types)
                cold.append((time.perf_counter() - t0) * 1e3)
                cpu.append((time.process_time() - c0) * 1e3)
            again = jittered(pp, rng)
            t0 = time.perf_counter()
            reach2 = ra.analyse(dom.actions, again, cell.types)
            warm = (time.perf_counter() - t0) * 1e3
            sol = solver.solve(dom, prob, 30.0, reach, ra)
            quick = fast.solve(dom, prob, 30.0, reach, ra)
            try:
                # a plan at the edge of the workspace is compared with the optimum there
                best, _ = shortest_plan(dom, pp, reach.at_edge() if sol.at_edge else reach, ra,
                                        max_states=60000)
                optimum = "none" if best is None else str(len(best))
            except RuntimeError:
                optimum = "-"
            length = (f"{len(sol.steps)}{'*' if sol.optimal else ''}"
                      f"{' (edge)' if sol.at_edge else ''}" if sol.found else sol.outcome)
            rows.append((name, task.name + (" (tuned)" if task.name in TUNED else ""),
                         len([n for n, lm in pp.landmarks.items() if lm.kind == KIND_OBJECT]),
                         statistics.median(cold), warm, reach.targets, reach2.solved, length,
                         str(len(quick.steps)) if quick.found else quick.outcome, optimum,
                         statistics.median(cpu)))
    load = os.getloadavg()
    print(f"# reach and plan lengths per scenario task ({os.cpu_count()} cores, load "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; report {os.path.relpath(report, ROOT)})")
    print()
    print("| scenario | task | objects | reach cold (ms) | cpu (ms) | reach again (ms) | "
          "targets (new) | optimal | fast | optimum |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.0f} | {r[10]:.0f} | {r[4]:.0f} | {r[5]} "
              f"({r[6]}) | {r[7]} | {r[8]} | {r[9]} |")
    cold = [r[3] for r in rows]
    print()
    print(f"reach cold: median {statistics.median(cold):.0f} ms, worst {max(cold):.0f} ms "
          f"(cpu: median {statistics.median(r[10] for r in rows):.0f}, worst "
          f"{max(r[10] for r in rows):.0f} ms; target {TARGET_MS:.0f} ms); again: worst "
          f"{max(r[4] for r in rows):.0f} ms; "
          f"{sum(1 for r in rows if same_length(r[7], r[9]))} of {len(rows)} "
          f"tasks as short as brute force finds (or no plan where it finds none)")
    for label, part in (("tuned on", [r for r in rows if r[1].endswith("(tuned)")]),
                        ("held out", [r for r in rows if not r[1].endswith("(tuned)")])):
        if part:
            cpu = [r[10] for r in part]
            print(f"{label}: {len(part)} tasks, cpu median {statistics.median(cpu):.0f} ms, "
                  f"worst {max(cpu):.0f} ms, {sum(1 for c in cpu if c < TARGET_MS)} under "
                  f"{TARGET_MS:.0f} ms; cold wall median "
                  f"{statistics.median(r[3] for r in part):.0f} ms")


if __name__ == "__main__":
    main()
