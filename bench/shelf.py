#!/usr/bin/env python3
"""Benchmark: time of one goal-inference update (target: under 1 ms), as a table.

  python3 bench/shelf.py [--updates N]

Times the posterior alone (tau_M and a specification in, ranked top four out) and the whole path a
world state takes in the shelf node (estimation from the placed boxes, posterior, top four).
Median and 95th percentile over N updates with varying inputs; the machine's load is printed
because the numbers are only as quiet as the machine.
"""
import argparse
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import iropro  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(HERE, "..", "src"))

from iropro.domain import Landmark  # noqa: E402
from iropro.shelf import (ArrangementEstimator, ArrangementPosterior, ArrangementPrior,  # noqa
                          ObservedArrangement, Placement, ShelfBoard, Specification, load_config)
from iropro.shelf.session import ShelfSession  # noqa: E402

C, H = 0.066, 0.05
TARGET_US = 1000.0


def timed(fn, inputs, repeat):
    times = []
    for i in range(repeat):
        arg = inputs[i % len(inputs)]
        t0 = time.perf_counter()
        fn(arg)
        times.append((time.perf_counter() - t0) * 1e6)
    times.sort()
    return statistics.median(times), times[int(0.95 * (len(times) - 1))], times[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--updates", type=int, default=20000)
    args = ap.parse_args()
    if args.updates < 10:
        ap.error("--updates must be at least 10")

    cfg = load_config()
    post = ArrangementPosterior(ArrangementPrior(cfg.prior, cfg.bounds))
    observed = [ObservedArrangement(n, m, s, g if n > 1 else None, g if m > 1 else None)
                for n in (0, 1, 2) for m in (1, 2, 3, 5) for s in (1, 2, 4) for g in (0, 1)]
    specs = [Specification(), Specification({"m": 2}), Specification({"s": 3, "dn": 1}),
             Specification({"n": 2, "m": 4, "s": 5})]

    def posterior_only(o):
        post.update(o).top()

    pairs = []
    for o in observed:
        for s in specs:
            try:
                post.update(o, s)
                pairs.append((o, s))
            except ValueError:          # the specification contradicts these placements
                pass

    def posterior_with_spec(pair):
        post.update(*pair).top()

    board = ShelfBoard.from_settings(cfg.board)
    est = ArrangementEstimator(board, cfg.estimation)

    def layout(count):
        x0, y0 = -board.half[0] + C / 2, -board.half[1] + C / 2
        cells = [(r, c, level) for level in (1, 2) for r in range(2) for c in range(3)][:count]
        return [Placement(f"obj{i}", (x0 + r * C, y0 + c * C, (level - 0.5) * H), (C, C, H))
                for i, (r, c, level) in enumerate(cells)]

    layouts = [layout(k) for k in (1, 2, 4, 8, 12)]

    def estimate_and_infer(pl):
        post.update(est.estimate(pl).observed).top()

    session = ShelfSession(cfg)
    worlds = [[Landmark(p.name, "object", "cube", board.to_base(p.position), size=p.size)
               for p in pl] for pl in layouts]

    def world_state(lms):
        session.observe(lms)

    rows = [
        ("posterior, placements only (tau_M)", posterior_only, observed),
        ("posterior, placements + specification", posterior_with_spec, pairs),
        ("estimate tau_M from 1-12 boxes + posterior", estimate_and_infer, layouts),
        ("world state -> top four (shelf node path)", world_state, worlds),
    ]
    load = os.getloadavg()
    print(f"shelf goal inference: {len(post.space)} arrangements, {args.updates} updates per row; "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores")
    print(f"{'update':<46}{'median us':>11}{'p95 us':>10}{'max us':>10}  target")
    print("-" * 88)
    ok = True
    for name, fn, inputs in rows:
        for _ in range(200):                      # warm up caches and numpy's dispatch
            fn(inputs[0])
        med, p95, worst = timed(fn, inputs, args.updates)
        target = "< 1000 us" if name.startswith("posterior") else ""
        verdict = ""
        if target:
            verdict = "ok" if p95 < TARGET_US else "MISSED"
            ok &= p95 < TARGET_US
        print(f"{name:<46}{med:>11.1f}{p95:>10.1f}{worst:>10.1f}  {target} {verdict}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
