#!/usr/bin/env python3
"""Benchmark: how long the teaching core's steps take, as a table (target: a user operation,
saved to disk, well under 100 ms at the 95th percentile, so the GUI answers at once).

  python3 bench/core.py [--repeat N]

Rows: the world state from a detection of 2 / 6 / 12 boxes; inferring an action from a
demonstration; the hints for a problem with no plan; one saved user operation end to end
(TeachingCore.edit_condition: read, check, write, commit with synchronous=FULL); a solve's own
work around the planner (PDDL out, the plan simulated back), the planner excluded. The machine's
load is printed because the numbers are only as quiet as the machine.
"""
import argparse
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "test", "python"))
try:
    import iropro  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(HERE, "..", "src"))

from core_helpers import CELL, at, perceived  # noqa: E402

from iropro.core import serialize, solving  # noqa: E402
from iropro.core.hints import HintFinder  # noqa: E402
from iropro.core.inference import infer_action  # noqa: E402
from iropro.core.session import TeachingCore  # noqa: E402
from iropro.core.store import Store  # noqa: E402
from iropro.core.world import ObjectTracker, WorldStateBuilder  # noqa: E402
from iropro.domain import Predicate  # noqa: E402

TARGET_MS = 100.0


def timed(fn, repeat):
    times = []
    for i in range(repeat):
        t0 = time.perf_counter()
        fn(i)
        times.append((time.perf_counter() - t0) * 1e3)
    times.sort()
    return statistics.median(times), times[int(0.95 * (len(times) - 1))], times[-1]


def scene(n):
    boxes = []
    names = list(CELL.positions)
    types = ["base", "cube", "roof"]
    for i in range(n):
        if i < len(names):
            boxes.append(at(names[i], types[i % 3]))
        else:
            boxes.append(perceived(0.5 + 0.08 * (i % 4), -0.5 + 0.09 * i, CELL.object_types[
                types[i % 3]].size))
    return boxes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    from test_core_problems import domain_with, swap_scene, taught_move
    from test_core_teaching import demonstrate_move

    rows = []
    for n in (2, 6, 12):
        b = WorldStateBuilder(CELL, ObjectTracker())
        boxes = scene(n)
        rows.append((f"world state from {n} boxes",
                     *timed(lambda i: b.build(boxes), args.repeat)))
    demo, _ = demonstrate_move()
    vocab = CELL.vocabulary()
    rows.append(("infer an action from a demonstration",
                 *timed(lambda i: infer_action("move", demo, vocab), args.repeat)))
    prob, _ = swap_scene()
    prob.goal = [Predicate("on", ("obj1", "obj2"))]
    dom = domain_with(taught_move())
    finder = HintFinder(vocab)
    rows.append(("hints for a problem with no plan",
                 *timed(lambda i: finder.find(dom, prob), args.repeat)))

    with tempfile.TemporaryDirectory() as tmp:
        core = TeachingCore(CELL, Store(os.path.join(tmp, "bench.db")))
        with core.store.transaction():
            core.store.put_action("iropro", "move", serialize.action_to(taught_move()))

        def op(i):
            core.edit_condition("move", "precondition", "obj is thin",
                                "add" if i % 2 == 0 else "delete")
        rows.append(("one saved user operation (add/delete a condition)",
                     *timed(op, args.repeat)))

    prob.goal = [Predicate("on", ("obj1", "posB")), Predicate("on", ("obj2", "posA"))]
    plan = [("move", ("obj2", "posB", "posC")), ("move", ("obj1", "posA", "posB")),
            ("move", ("obj2", "posC", "posA"))]
    s = solving.Solver(lambda d, p, t: solving.PlannerReply(solving.REPLY_PLAN_FOUND, plan),
                       finder)
    rows.append(("solve, around the planner (PDDL out, plan checked)",
                 *timed(lambda i: s.solve(dom, prob), args.repeat)))

    load = os.getloadavg()
    print(f"iropro core benchmark: {args.repeat} repeats, load average {load[0]:.2f} "
          f"{load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores")
    print(f"| {'step':52} | median ms | p95 ms | max ms |")
    print(f"| {'-' * 52} | --------- | ------ | ------ |")
    for name, med, p95, mx in rows:
        print(f"| {name:52} | {med:9.2f} | {p95:6.2f} | {mx:6.2f} |")
    worst = max(r[2] for r in rows)
    verdict = "meets" if worst < TARGET_MS else "MISSES"
    print(f"slowest p95 {worst:.1f} ms: {verdict} the {TARGET_MS:.0f} ms target")
    return 0 if worst < TARGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
