#!/usr/bin/env python3
"""Benchmark of iropro_ff against FF 2.3's figures: coverage, time and memory per domain.

Sample rule (the issue's): per domain, the problems in natural name order; the first ten are
always run, then larger ones until the planner fails three times in a row. Each run gets a time
and memory limit (60 s, 4096 MB by default); at most --jobs runs go in parallel. Every plan is
checked with our own validator (iropro_validate_plan). The thesis problems (test/data/thesis) are
run through the CLI too, several times each, to report their wall time.

Comparisons with FF use the issue's coverage figures, and FF's per-problem times and peak memory
from BASELINE.md's baseline.csv (a 199-task subset: only the overlap is compared, and the table
says how many problems that was).

    bench/planner.py                    # the full sample, 60 s / 4096 MB per problem
    bench/planner.py --quick            # 3 problems per domain, 10 s each: a smoke run
    bench/planner.py --domains blocks gripper --time 10
"""
import argparse
import csv
import datetime
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# FF 2.3 on this machine, from the issue: solved / tasks of the same sample rule.
FF_FIGURES = {
    "miconic": (140, 140), "freecell": (67, 70), "logistics98": (25, 25), "logistics00": (18, 18),
    "rovers": (27, 30), "satellite": (24, 26), "mprime": (24, 25), "blocks": (21, 25),
    "depot": (12, 12), "gripper": (10, 10), "zenotravel": (10, 10), "tidybot-sat11-strips": (6, 10),
    "driverlog": (5, 8), "barman-sat14-strips": (0, 3), "childsnack-sat14-strips": (0, 3),
    "hanoi": (0, 3),
}
THESIS = ["swap", "blocks-world-task2", "blocks-world-task34", "house"]


def natural_key(name):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


def default_pddl_dir():
    """../shared/pddl from the repository, or from one of its parents (a worktree sits deeper)."""
    d = ROOT
    for _ in range(4):
        cand = os.path.join(os.path.dirname(d), "shared", "pddl")
        if os.path.isdir(cand):
            return cand
        d = os.path.dirname(d)
    return os.path.join(os.path.dirname(ROOT), "shared", "pddl")


def run_planner(args, domain, problem, time_limit, memory_mb):
    """One run: wall seconds, peak RSS (MB), exit code, plan text (or None), last output line."""
    with tempfile.TemporaryDirectory(prefix="iropro-bench-") as tmp:
        plan_file = os.path.join(tmp, "plan")
        cmd = [args.planner, "-q", "-o", domain, "-f", problem, "-t", str(time_limit),
               "-m", str(memory_mb), "--plan-file", plan_file]
        out_path = os.path.join(tmp, "out")
        with open(out_path, "wb") as out:
            t0 = time.perf_counter()
            p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
            # the planner stops itself; this is a backstop
            killer = threading.Timer(time_limit + 15, p.kill)
            killer.start()
            _, status, ru = os.wait4(p.pid, 0)
            wall = time.perf_counter() - t0
            killer.cancel()
            p.returncode = os.waitstatus_to_exitcode(status)
        with open(out_path, errors="replace") as f:
            lines = f.read().strip().splitlines()
        # Peak memory as the planner reports it (its VmHWM). ru_maxrss of a child forked from this
        # Python would include Python's own pages, which Linux carries over exec.
        rss = ru.ru_maxrss / 1024.0
        for line in lines:
            m = re.match(r"peak memory: (\d+) kB", line)
            if m:
                rss = int(m.group(1)) / 1024.0
        plan = None
        if p.returncode == 0 and os.path.exists(plan_file):
            with open(plan_file) as f:
                plan = f.read()
        return wall, rss, p.returncode, plan, (lines[0] if lines else "")


def run_comparator(args, name, domain, problem, time_limit, memory_mb):
    """A comparator planner on a private copy of the task (pyperplan writes its plan beside the
    problem): wall seconds, peak RSS (MB, via GNU time when present), solved, plan text."""
    import resource
    import shutil
    venv = args.comparator_venv
    with tempfile.TemporaryDirectory(prefix=f"iropro-bench-{name}-") as tmp:
        d, p = os.path.join(tmp, "domain.pddl"), os.path.join(tmp, "problem.pddl")
        shutil.copyfile(domain, d)
        shutil.copyfile(problem, p)
        plan_file = os.path.join(tmp, "plan")
        if name == "fd":
            python = f"python{sys.version_info.major}.{sys.version_info.minor}"
            driver = os.path.join(venv, "lib", python, "site-packages", "up_fast_downward",
                                  "downward", "fast-downward.py")
            cmd = [os.path.join(venv, "bin", "python"), driver, "--alias", "lama-first",
                   "--plan-file", plan_file, d, p]
        else:
            cmd = [os.path.join(venv, "bin", "pyperplan"), "-H", "hff", "-s", "gbf", d, p]
            plan_file = p + ".soln"
        rss_file = os.path.join(tmp, "rss")
        if os.access("/usr/bin/time", os.X_OK):
            cmd = ["/usr/bin/time", "-f", "%M", "-o", rss_file] + cmd

        def limit():
            resource.setrlimit(resource.RLIMIT_AS, (memory_mb << 20, memory_mb << 20))
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp,
                                preexec_fn=limit)
        try:
            proc.wait(timeout=time_limit)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        wall = time.perf_counter() - t0
        rss = None
        try:
            with open(rss_file) as f:
                rss = int(f.read().strip().splitlines()[-1]) / 1024.0
        except (OSError, ValueError, IndexError):
            pass
        plan = None
        if wall < time_limit and os.path.exists(plan_file):
            with open(plan_file) as f:
                plan = "\n".join(line for line in f.read().splitlines()
                                 if line.strip().startswith("("))
        return wall, rss, plan


def validate(args, domain, problem, plan):
    with tempfile.NamedTemporaryFile("w", suffix=".plan", delete=False) as f:
        f.write(plan)
        path = f.name
    try:
        r = subprocess.run([args.validator, domain, problem, path], capture_output=True, text=True,
                           timeout=120)
        return r.returncode == 0, r.stdout.strip()
    finally:
        os.unlink(path)


def bench_domain(args, pool, name):
    folder = os.path.join(args.pddl_dir, name)
    domain = os.path.join(folder, "domain.pddl")
    problems = sorted((f for f in os.listdir(folder) if f.endswith(".pddl") and f != "domain.pddl"),
                      key=natural_key)
    first = args.first
    results = {}
    if args.baseline_set:
        # Exactly the problems of baseline.csv, no stop rule: a like-for-like comparison.
        listed = {prob for (dom, prob) in args.baseline_ff if dom == name}
        problems = [p for p in problems if p in listed]
        first = len(problems)

    def job(p):
        r = run_planner(args, domain, os.path.join(folder, p), args.time, args.memory)
        wall, rss, rc, plan, line = r
        if wall < 1.0 and args.repeat_fast > 1:
            # Sub-second times are at the mercy of the shared machine: the median of a few runs.
            walls = [wall] + [run_planner(args, domain, os.path.join(folder, p), args.time,
                                          args.memory)[0]
                              for _ in range(args.repeat_fast - 1)]
            wall = median(walls)
        valid, why = (None, "")
        if plan is not None:
            valid, why = validate(args, domain, os.path.join(folder, p), plan)
        length = (len([s for s in plan.splitlines() if s.strip().startswith("(")])
                  if plan else None)
        return dict(problem=p, wall=wall, rss=rss, rc=rc, solved=rc == 0 and valid is True,
                    valid=valid, why=why, length=length, line=line)

    # The first ten in parallel, then in pairs, applying the stop rule in order.
    for p, fut in [(p, pool.submit(job, p)) for p in problems[:first]]:
        results[p] = fut.result()
    order = problems[:first]
    fails = 0
    for p in order:
        fails = 0 if results[p]["solved"] else fails + 1
    i = first
    while i < len(problems) and fails < 3 and not args.quick and not args.baseline_set:
        batch = problems[i:i + args.jobs]
        futs = [(p, pool.submit(job, p)) for p in batch]
        for p, fut in futs:
            r = fut.result()
            if fails >= 3:
                continue  # ran in parallel beyond the stopping point: not part of the sample
            results[p] = r
            order.append(p)
            fails = 0 if r["solved"] else fails + 1
        i += len(batch)
    rows = [results[p] for p in order]
    for name in args.comparators:
        def cjob(p, name=name):
            wall, rss, plan = run_comparator(args, name, domain, os.path.join(folder, p), args.time,
                                             args.memory)
            ok = plan is not None and validate(args, domain, os.path.join(folder, p), plan)[0]
            return p, dict(wall=wall, rss=rss, solved=ok, planned=plan is not None)
        for p, res in [f.result() for f in [pool.submit(cjob, r["problem"]) for r in rows]]:
            results[p][name] = res
    for r in rows:
        mark = "ok " if r["solved"] else ("BAD" if r["valid"] is False else "-- ")
        print(f"  {mark} {name:24s} {r['problem']:28s} rc={r['rc']} {r['wall']:8.3f}s "
              f"{r['rss']:7.1f} MB {r['line'][:70]}"
              f"{'  ' + r['why'] if r['valid'] is False else ''}", flush=True)
    return rows


def load_baseline(pddl_dir):
    path = os.path.join(pddl_dir, "baseline.csv")
    base = {}
    if not os.path.exists(path):
        return base
    with open(path) as f:
        for row in csv.DictReader(f):
            base.setdefault(row["planner"], {})[(row["domain"], row["problem"])] = row
    return base


def median(xs):
    return statistics.median(xs) if xs else None


def fmt(x, spec="{:.2f}"):
    return "-" if x is None else spec.format(x)


def thesis_times(args):
    folder = os.path.join(ROOT, "test", "data", "thesis")
    domain = os.path.join(folder, "domain.pddl")
    rows = []
    for name in THESIS:
        problem = os.path.join(folder, name + ".pddl")
        walls = []
        last = None
        for _ in range(args.thesis_runs):
            last = run_planner(args, domain, problem, 10, 512)
            walls.append(last[0])
        wall, rss, rc, plan, line = last
        valid = None
        if plan is not None:
            valid, _ = validate(args, domain, problem, plan)
        outcome = {0: "plan", 2: "unsolvable (proved)", 1: "input error",
                   3: "limit"}.get(rc, f"rc {rc}")
        steps = len([s for s in plan.splitlines() if s.strip()]) if plan is not None else None
        rows.append((name, outcome, steps, valid, median(walls) * 1000, max(walls) * 1000, rss))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pddl-dir", default=default_pddl_dir())
    devel_bin = os.path.join(ROOT, "ws", "devel", "lib", "iropro")
    ap.add_argument("--planner", default=os.path.join(devel_bin, "iropro_ff"))
    ap.add_argument("--validator", default=os.path.join(devel_bin, "iropro_validate_plan"))
    ap.add_argument("--time", type=float, default=60.0, help="seconds per problem")
    ap.add_argument("--memory", type=int, default=4096, help="MB per problem")
    ap.add_argument("--jobs", type=int, default=2,
                    help="problems run in parallel (at most 2 on this machine)")
    ap.add_argument("--first", type=int, default=10, help="problems always run per domain")
    ap.add_argument("--quick", action="store_true",
                    help="3 problems per domain, 10 s each, no larger ones")
    ap.add_argument("--domains", nargs="*", help="only these domains")
    ap.add_argument("--baseline-set", action="store_true",
                    help="run exactly the 199 problems of baseline.csv instead of the sample rule")
    ap.add_argument("--thesis-runs", type=int, default=20)
    ap.add_argument("--repeat-fast", type=int, default=3,
                    help="runs of each problem solved in under 1 s; the median wall time counts")
    ap.add_argument("--comparators", nargs="*", default=[], choices=["fd", "pyperplan"],
                    help="also run these on every task (venv from bench/setup_comparators.sh)")
    ap.add_argument("--comparator-venv",
                    default=os.path.join(ROOT, "bench", "out", "comparators-venv"))
    ap.add_argument("--csv",
                    help="write per-problem rows here (default bench/out/planner-<time>.csv)")
    args = ap.parse_args()
    if args.quick:
        args.first, args.time = 3, min(args.time, 10.0)
    if args.comparators and not os.path.isdir(args.comparator_venv):
        sys.exit(f"bench/planner.py: no comparator venv at {args.comparator_venv}; "
                 "run bench/setup_comparators.sh")
    for tool in (args.planner, args.validator):
        if not os.access(tool, os.X_OK):
            sys.exit(f"bench/planner.py: {tool} is missing; build first (tools/build.sh)")
    if not os.path.isdir(args.pddl_dir):
        sys.exit(f"bench/planner.py: no benchmark folder {args.pddl_dir} (use --pddl-dir)")
    domains = sorted(d for d in os.listdir(args.pddl_dir)
                     if os.path.isfile(os.path.join(args.pddl_dir, d, "domain.pddl")))
    if args.domains:
        domains = [d for d in domains if d in args.domains]
    load0 = os.getloadavg()
    started = datetime.datetime.now()
    print(f"iropro_ff benchmark, {started:%Y-%m-%d %H:%M}: {args.time:g} s and {args.memory} MB "
          f"per problem, {args.jobs} in parallel, load average at start "
          f"{load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}", flush=True)
    base = load_baseline(args.pddl_dir)
    ff = base.get("ff", {})
    args.baseline_ff = ff
    all_rows = {}
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for d in domains:
            all_rows[d] = bench_domain(args, pool, d)
    load1 = os.getloadavg()

    # Per-domain table.
    sample = "the 199 tasks of baseline.csv" if args.baseline_set else (
        "first 3 per domain (--quick)" if args.quick
        else "first ten per domain, then larger until 3 failures in a row")
    lines = ["", f"Sample: {sample}. FF (issue): FF 2.3's solved/tasks on the issue's sample. "
             "baseline.csv: of the tasks run here that baseline.csv also has, how many we / FF "
             "solved. Time and memory ratios: ours / FF per task, over the tasks both solved "
             "(median; the memory column also gives the largest ratio).", "",
             "| domain | solved / tasks | FF (issue) | baseline.csv: ours / FF / tasks | invalid | "
             "median time ratio | median s ours / FF | median memory ratio | max memory ratio |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    tot_s = tot_t = tot_ff_s = tot_ff_t = tot_bad = 0
    tot_bo = tot_bf = tot_bt = 0
    all_ratios, all_mem = [], []
    csv_rows = []
    for d in domains:
        rows = all_rows[d]
        solved = sum(r["solved"] for r in rows)
        bad = sum(r["valid"] is False for r in rows)
        ratios, mem, ours_t, ff_t = [], [], [], []
        b_ours = b_ff = b_tasks = 0
        for r in rows:
            b = ff.get((d, r["problem"]))
            csv_rows.append([d, r["problem"], int(r["solved"]), r["valid"], r["length"],
                             f"{r['wall']:.4f}", f"{r['rss']:.1f}", r["rc"]])
            if b:
                b_tasks += 1
                b_ours += int(r["solved"])
                b_ff += int(b["solved"] == "1")
            if b and b["solved"] == "1" and r["solved"]:
                fw, fm = float(b["wall_seconds"]), float(b["peak_rss_mb"])
                ratios.append(r["wall"] / fw)
                mem.append(r["rss"] / fm)
                ours_t.append(r["wall"])
                ff_t.append(fw)
        all_ratios += ratios
        all_mem += mem
        fs, ft = FF_FIGURES.get(d, (None, None))
        tot_s += solved
        tot_t += len(rows)
        tot_bad += bad
        if fs is not None:
            tot_ff_s += fs
            tot_ff_t += ft
        ff_txt = f"{fs}/{ft}" if fs is not None else "-"
        verdict = ("" if fs is None or solved >= fs or args.baseline_set or args.quick
                   else " (fewer)")
        tot_bo += b_ours
        tot_bf += b_ff
        tot_bt += b_tasks
        lines.append(f"| {d} | {solved}/{len(rows)}{verdict} | {ff_txt} | "
                     f"{b_ours} / {b_ff} / {b_tasks} | {bad} | "
                     f"{fmt(median(ratios))} | "
                     f"{fmt(median(ours_t), '{:.3f}')} / {fmt(median(ff_t), '{:.3f}')} | "
                     f"{fmt(median(mem))} | "
                     f"{fmt(max(mem) if mem else None)} |")
    lines.append(f"| **all** | **{tot_s}/{tot_t}** | **{tot_ff_s}/{tot_ff_t}** | "
                 f"**{tot_bo} / {tot_bf} / {tot_bt}** | "
                 f"{tot_bad} | **{fmt(median(all_ratios))}** ({len(all_ratios)} tasks) | | "
                 f"**{fmt(median(all_mem))}** | "
                 f"{fmt(max(all_mem) if all_mem else None)} |")
    print("\n".join(lines))

    if args.comparators:
        lines.append("")
        lines.append("Comparators, side by side on the same tasks and limits (fd = Fast Downward "
                     "lama-first from up-fast-downward, times include its Python driver and "
                     "translator; pyperplan = gbf with hff). "
                     "Time ratio: ours / theirs per task both solved, median.")
        lines.append("")
        head = "| domain | ours |" + "".join(f" {c} solved | ours / {c} time |"
                                             for c in args.comparators)
        lines.append(head)
        lines.append("| --- | ---: |" + " ---: | ---: |" * len(args.comparators))
        agg = {c: [] for c in args.comparators}
        tot = {c: 0 for c in args.comparators}
        for d in domains:
            rows = all_rows[d]
            cells = f"| {d} | {sum(r['solved'] for r in rows)}/{len(rows)} |"
            for c in args.comparators:
                solved = sum(1 for r in rows if r.get(c, {}).get("solved"))
                tot[c] += solved
                ratios = [r["wall"] / r[c]["wall"] for r in rows
                          if r["solved"] and r.get(c, {}).get("solved")]
                agg[c] += ratios
                cells += f" {solved}/{len(rows)} | {fmt(median(ratios), '{:.3f}')} |"
            lines.append(cells)
        cells = f"| **all** | **{tot_s}/{tot_t}** |"
        for c in args.comparators:
            cells += (f" **{tot[c]}/{tot_t}** | **{fmt(median(agg[c]), '{:.3f}')}** "
                      f"({len(agg[c])} tasks) |")
        lines.append(cells)
        print("\n".join(lines[-(len(domains) + 5):]))

    th = thesis_times(args)
    tl = ["", f"Thesis problems through the CLI (test/data/thesis, {args.thesis_runs} runs each, "
          "wall time of the whole process):", "",
          "| problem | outcome | steps | valid | median ms | max ms | peak MB |",
          "| --- | --- | ---: | --- | ---: | ---: | ---: |"]
    for name, outcome, steps, valid, med, mx, rss in th:
        said = "-" if valid is None else ("yes" if valid else "NO")
        tl.append(f"| {name} | {outcome} | {fmt(steps, '{}')} | {said} | "
                  f"{med:.1f} | {mx:.1f} | {rss:.1f} |")
    tl.append("")
    tl.append(f"Load average at start {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, at the end "
              f"{load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} (2 cores); "
              f"{datetime.datetime.now() - started} in all.")
    print("\n".join(tl))
    out = args.csv or os.path.join(ROOT, "bench", "out", f"planner-{started:%Y%m%d-%H%M}.csv")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["domain", "problem", "solved", "valid", "plan_length", "wall_seconds",
                    "peak_rss_mb", "exit_code"])
        w.writerows(csv_rows)
    with open(out[:-4] + ".md", "w") as f:
        f.write("\n".join(lines + tl) + "\n")
    print(f"\nper-problem rows: {out}")
    return 0 if tot_bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
