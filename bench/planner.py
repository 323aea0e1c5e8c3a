#!/usr/bin/env python3
"""The planner's benchmark: every iropro_ff configuration side by side with FF 2.3 and Fast
Downward, on the shared IPC sample and on generated tabletop families, in one run.

    bench/planner.py                          # both sets, every configuration, 60 s / 4096 MB
    bench/planner.py --sets tabletop --configs default lama --comparators fd
    bench/planner.py --quick                  # 2 tasks per IPC domain, 10 s: a smoke run

Run it with the venv's python ($IROPRO_VENV/bin/python, which has matplotlib for the plot).

Sets. `ipc`: the 199 tasks of ../shared/pddl/baseline.csv (per domain the first ten problems
plus the three largest FF solves), the set whose FF 2.3, LAMA and BFWS figures BASELINE.md
gives. `tabletop`: bench/tabletop_families.py (towers of 4..12 cubes on the thesis's four
positions, several towers at once, Hanoi-style stack moves, blocks worlds of four stacks), 32
tasks of growing size. Both sets are split into what took part in choosing the default
configuration ("tuning") and what did not ("held out"); every table gives both.

Comparators. `fd`: Fast Downward's lama-first, run here (bench/setup_comparators.sh installs
up-fast-downward into its own venv). FF 2.3 cannot be run on this machine: no Debian package
exists and PyPI's only build (up-ff 0.0.0) is a macOS arm64 binary; its figures come from
baseline.csv (measured on this kind of machine, 60 s and 4 GiB, two runs in parallel) and are
labelled "ff-2.3 (stored)", as are the stored LAMA figures, "lama (stored)". Tabletop tasks have
no stored figures: there FD is the live comparator.

Every plan of every planner is checked by tools/validate_plan.py (its own PDDL reader, nothing
shared with the planner); an invalid plan counts as unsolved and is listed. Times are wall
seconds and CPU seconds (user + system, to the microsecond, from wait4) of the whole process;
memory is the peak resident set (iropro_ff reports its own VmHWM, the others are measured by GNU
time). Results go to OUT/results.csv (re-runs skip what is there
with --resume), the tables to stdout and OUT/tables.md, the plot of cost against objects to
docs/img/planner_tabletop.png.
"""
from __future__ import annotations

import argparse
import csv
import glob
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import tabletop_families  # noqa: E402
import validate_plan  # noqa: E402

# iropro_ff configurations: name -> extra command-line switches. "default" is what a bare
# `iropro_ff` (and the library's PlannerOptions) runs: FF's strategy. The core's planner node
# runs ehc-lama+bfws (launch/planner.launch `search`), the configuration these figures chose.
CONFIGS = {
    "default": [],
    "ff": ["--search", "ff"],              # FF's strategy: EHC, then greedy best-first on h_FF
    "gbfs": ["--search", "gbfs"],          # greedy best-first on h_FF alone
    "lama": ["--search", "lama"],          # lazy greedy search on h_FF + landmark count
    "ehc-lama": ["--search", "ehc-lama"],  # EHC, then the lazy landmark search
    "bfws": ["--search", "bfws"],          # best-first width search alone, BFWS(f5), complete
    # as in the portfolio: states of novelty above 2 dropped, progress by the landmark count
    "k2-bfws": ["--search", "bfws", "--width-prune", "2", "--width-landmarks"],
    "lama+bfws": ["--search", "lama+bfws"],  # the lazy landmark search and k2-bfws in turns
    "ehc-lama+bfws": ["--search", "ehc-lama+bfws"],  # EHC, then lama+bfws
    "ehc-lama+bfws-1": ["--search", "ehc-lama+bfws", "--width-share", "1"],  # an even split
}
# IPC domains that took part in choosing the default; the rest are held out.
TUNING_DOMAINS = {"barman-sat14-strips", "blocks", "childsnack-sat14-strips", "depot", "driverlog",
                  "freecell", "gripper", "hanoi"}
STORED = {"ff-2.3 (stored)": "ff", "lama (stored)": "fd-lama-first"}


def default_pddl_dir():
    d = ROOT
    for _ in range(4):
        cand = os.path.join(os.path.dirname(d), "shared", "pddl")
        if os.path.isdir(cand):
            return cand
        d = os.path.dirname(d)
    return os.path.join(os.path.dirname(ROOT), "shared", "pddl")


def natural_key(name):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


# --------------------------------------------------------------------------------------------
# Tasks
# --------------------------------------------------------------------------------------------
def ipc_tasks(pddl_dir, domains=None, quick=False):
    """(set, group, task, objects, domain path, problem path, tuning?) from baseline.csv."""
    rows = []
    with open(os.path.join(pddl_dir, "baseline.csv")) as f:
        seen = set()
        for r in csv.DictReader(f):
            key = (r["domain"], r["problem"])
            if key in seen or (domains and r["domain"] not in domains):
                continue
            seen.add(key)
            rows.append(key)
    rows.sort(key=lambda k: (k[0], natural_key(k[1])))
    if quick:
        per = {}
        rows = [k for k in rows if per.setdefault(k[0], []).append(k) or len(per[k[0]]) <= 2]
    return [("ipc", d, p, None, os.path.join(pddl_dir, d, "domain.pddl"),
             os.path.join(pddl_dir, d, p), d in TUNING_DOMAINS) for d, p in rows]


def tabletop_tasks(out_dir, families=None):
    folder = os.path.join(out_dir, "tabletop")
    rows = tabletop_families.write(folder)
    domain = os.path.join(folder, "domain.pddl")
    return [("tabletop", fam, name, n, domain, path, fam in tabletop_families.TUNING)
            for fam, name, n, path in rows if not families or fam in families]


def stored_figures(pddl_dir):
    out = {}
    with open(os.path.join(pddl_dir, "baseline.csv")) as f:
        for r in csv.DictReader(f):
            out[(r["planner"], r["domain"], r["problem"])] = r
    return out


# --------------------------------------------------------------------------------------------
# Running
# --------------------------------------------------------------------------------------------
def plan_steps(text):
    return [line for line in text.splitlines() if line.strip().startswith("(")]


def check(domain, problem, plan):
    with open(domain) as f:
        d = f.read()
    with open(problem) as f:
        p = f.read()
    try:
        r = validate_plan.validate(d, p, plan)
    except validate_plan.InputError as exc:
        return False, f"validator: {exc}"
    return r.valid, r.message


def timed(cmd, cwd, time_limit, memory_mb, cpu_limit=0.0, gnu_time=True):
    """Runs cmd: wall seconds, peak RSS in MB (GNU time's; None without it), CPU seconds (user +
    system of the process and what it waited for, in microseconds from wait4: GNU time prints
    hundredths, and most IPC tasks take less than one), exit code, output. With cpu_limit, the
    kernel stops it a second past that many CPU seconds. gnu_time=False runs cmd alone (when it
    reports its own peak memory), so the CPU seconds are its own, not GNU time's as well."""
    import resource
    rss_file = os.path.join(cwd, "rss")
    if gnu_time and os.access("/usr/bin/time", os.X_OK):
        cmd = ["/usr/bin/time", "-f", "%M", "-o", rss_file] + cmd

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, ((memory_mb + 512) << 20, (memory_mb + 512) << 20))
        if cpu_limit:
            cpu = int(cpu_limit) + 1
            resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 1))
    out_path = os.path.join(cwd, "out")
    t0 = time.perf_counter()
    with open(out_path, "wb") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, cwd=cwd,
                                preexec_fn=limit, start_new_session=True)
        usage, pause, killed = None, 0.0005, False
        while usage is None:
            pid, status, ru = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                usage = ru
            elif not killed and time.perf_counter() - t0 > time_limit + 5:
                os.killpg(proc.pid, 9)
                killed = True
            else:
                time.sleep(pause)
                pause = min(pause * 2, 0.05)
    wall = time.perf_counter() - t0
    cpu = usage.ru_utime + usage.ru_stime
    rss = None
    try:
        with open(rss_file) as f:
            rss = int(f.read().strip().splitlines()[-1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    with open(out_path, errors="replace") as f:
        output = f.read()
    return wall, rss, cpu, proc.returncode, output


def run_iropro(args, config, domain, problem):
    with tempfile.TemporaryDirectory(prefix="iropro-bench-") as tmp:
        plan_file = os.path.join(tmp, "plan")
        cmd = [args.planner, "-q", "-o", domain, "-f", problem, "-t", str(args.time),
               "-m", str(args.memory), "--plan-file", plan_file] + CONFIGS[config]
        # iropro_ff reports its own peak memory (VmHWM; GNU time would add the pages of the fork
        # before exec), so it runs alone and the CPU seconds are its own
        wall, rss, cpu, rc, out = timed(cmd, tmp, args.time, args.memory, args.cpu_limit,
                                        gnu_time=False)
        m = re.search(r"peak memory: (\d+) kB", out)
        rss = int(m.group(1)) / 1024.0 if m else None
        plan = None
        if rc == 0 and os.path.exists(plan_file):
            with open(plan_file) as f:
                plan = f.read()
        return wall, rss, cpu, plan, (out.strip().splitlines() or [""])[0]


def fd_driver(venv):
    found = glob.glob(os.path.join(venv, "lib", "python3*", "site-packages", "up_fast_downward",
                                   "downward", "fast-downward.py"))
    return found[0] if found else None


def run_fd(args, domain, problem):
    with tempfile.TemporaryDirectory(prefix="iropro-bench-fd-") as tmp:
        d, p = os.path.join(tmp, "domain.pddl"), os.path.join(tmp, "problem.pddl")
        shutil.copyfile(domain, d)
        shutil.copyfile(problem, p)
        plan_file = os.path.join(tmp, "plan")
        cmd = [os.path.join(args.comparator_venv, "bin", "python"), fd_driver(args.comparator_venv),
               # FD's limits are CPU seconds (RLIMIT_CPU, which it sets itself)
               "--overall-time-limit", f"{int(args.cpu_limit or args.time)}s",
               "--overall-memory-limit", f"{args.memory}M",
               "--alias", "lama-first", "--plan-file", plan_file, d, p]
        wall, rss, cpu, rc, out = timed(cmd, tmp, args.time, args.memory)
        plan = None
        if os.path.exists(plan_file) and wall <= args.time:
            with open(plan_file) as f:
                plan = f.read()
        return wall, rss, cpu, plan, f"exit {rc}"


def run_one(args, planner, task):
    _, group, name, n, domain, problem, _ = task
    if planner == "fd":
        wall, rss, cpu, plan, line = run_fd(args, domain, problem)
    else:
        wall, rss, cpu, plan, line = run_iropro(args, planner, domain, problem)
    valid, why = (None, "")
    if plan is not None:
        valid, why = check(domain, problem, plan)
    over = args.cpu_limit and cpu is not None and cpu > args.cpu_limit
    if over:  # solved, but not within the CPU budget: counts as unsolved
        line = f"over the CPU limit of {args.cpu_limit:g} s ({cpu:.1f} s): {line}"
    return dict(set=task[0], group=group, task=name, objects="" if n is None else n,
                planner=planner,
                solved=int(bool(valid) and not over), valid="" if valid is None else int(valid),
                length=len(plan_steps(plan)) if plan else "", wall=f"{wall:.3f}",
                cpu="" if cpu is None else f"{cpu:.4f}",
                rss="" if rss is None else f"{rss:.1f}", time_limit=args.time,
                note=why if valid is False else line)


FIELDS = ["set", "group", "task", "objects", "planner", "solved", "valid", "length", "wall", "cpu",
          "rss", "time_limit", "note"]


# --------------------------------------------------------------------------------------------
# Tables and plot
# --------------------------------------------------------------------------------------------
def median(xs):
    return statistics.median(xs) if xs else None


def fmt(x, spec="{:.2f}"):
    return "-" if x is None else spec.format(x)


def result_table(rows, tasks, planners, stored, title):
    """Coverage per group with tuning / held-out subtotals; then time and memory against the
    reference (FF 2.3 where stored, else FD) on the tasks both solve."""
    by = {(r["planner"], r["group"], r["task"]): r for r in rows}
    for label, key in stored.items():
        for t in tasks:
            s = STORED_DATA.get((key, t[1], t[2]))
            if s:
                by[(label, t[1], t[2])] = dict(
                    planner=label, group=t[1], task=t[2], solved=int(s["solved"] == "1"),
                    wall=s["wall_seconds"], rss=s["peak_rss_mb"], length=s["plan_length"])
    cols = planners + list(stored)
    tuning_groups = {t[1] for t in tasks if t[6]}
    groups = sorted({t[1] for t in tasks}, key=lambda g: (g not in tuning_groups, g))
    out = [f"### {title}: coverage (solved with a valid plan / tasks)", "",
           "| " + " | ".join(["group", "tuning", "tasks"] + cols) + " |",
           "| " + " | ".join(["---", "---", "---:"] + ["---:"] * len(cols)) + " |"]

    def solved(p, ts):
        return sum(1 for t in ts if by.get((p, t[1], t[2]), {}).get("solved") in (1, "1"))
    for g in groups:
        ts = [t for t in tasks if t[1] == g]
        out.append("| " + " | ".join([g, "yes" if ts[0][6] else "held out", str(len(ts))] +
                                     [str(solved(p, ts)) for p in cols]) + " |")
    parts = (("tuning", [t for t in tasks if t[6]]), ("held out", [t for t in tasks if not t[6]]),
             ("all", tasks))
    for label, sel in parts:
        label = "**all**" if label == "all" else label
        out.append("| " + " | ".join([label, "", str(len(sel))] +
                                     [f"**{solved(p, sel)}**" for p in cols]) + " |")

    def ok(q, t):
        return by.get((q, t[1], t[2]), {}).get("solved") in (1, "1")

    def values(q, common, k):
        return [float(by[(q, t[1], t[2])][k]) for t in common
                if by[(q, t[1], t[2])].get(k) not in ("", None, "NA")]
    ref = "ff-2.3 (stored)" if "ff-2.3 (stored)" in stored else ("fd" if "fd" in planners else None)
    if ref:
        stored_note = (" (stored figures, measured on this kind of machine at another time: "
                       "compare them with iropro_ff's CPU seconds, which the load of the machine "
                       "changes least)") if ref in stored else ""
        out += ["", f"### {title}: medians on the tasks each solves together with {ref}"
                f"{stored_note}",
                "", f"| planner | part | common | wall s | CPU s | wall s {ref} | MB | MB {ref} |",
                "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for p in cols:
            if p == ref:
                continue
            for label, sel in parts:
                common = [t for t in sel if ok(p, t) and ok(ref, t)]
                out.append(f"| {p} | {label} | {len(common)} | "
                           f"{fmt(median(values(p, common, 'wall')), '{:.3f}')} | "
                           f"{fmt(median(values(p, common, 'cpu')), '{:.4f}')} | "
                           f"{fmt(median(values(ref, common, 'wall')), '{:.3f}')} | "
                           f"{fmt(median(values(p, common, 'rss')), '{:.1f}')} | "
                           f"{fmt(median(values(ref, common, 'rss')), '{:.1f}')} |")
    if "fd" in planners:
        # Measured side by side in this run: the ratios hold whatever the load was.
        out += ["", f"### {title}: against Fast Downward lama-first run side by side (median of "
                "per-task ratios on the tasks both solve; below 1 = iropro_ff needs less)", "",
                "| planner | part | common | wall ratio | CPU ratio | memory ratio |",
                "| --- | --- | ---: | ---: | ---: | ---: |"]
        for p in planners:
            if p == "fd":
                continue
            for label, sel in parts:
                common = [t for t in sel if ok(p, t) and ok("fd", t)]

                def ratio(k):
                    rs = []
                    for t in common:
                        a, b = by[(p, t[1], t[2])].get(k), by[("fd", t[1], t[2])].get(k)
                        if a not in ("", None) and b not in ("", None):
                            rs.append(max(float(a), 0.005) / max(float(b), 0.005))
                    return median(rs)
                out.append(f"| {p} | {label} | {len(common)} | {fmt(ratio('wall'), '{:.3f}')} | "
                           f"{fmt(ratio('cpu'), '{:.3f}')} | {fmt(ratio('rss'), '{:.3f}')} |")
    bad = [r for r in rows if r.get("valid") in (0, "0")]
    if bad:
        out += ["", "Invalid plans (counted as unsolved):"]
        out += [f"- {r['planner']} {r['group']}/{r['task']}: {r['note']}" for r in bad]
    return "\n".join(out)


STORED_DATA = {}


def plot(rows, tasks, planners, path, time_limit):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fams = []
    for t in tasks:
        if t[1] not in fams:
            fams.append(t[1])
    fig, axes = plt.subplots(1, len(fams), figsize=(4.2 * len(fams), 3.8), sharey=True)
    by = {(r["planner"], r["task"]): r for r in rows}
    for ax, fam in zip(axes, fams):
        ts = sorted((t for t in tasks if t[1] == fam), key=lambda t: t[3])
        for p in planners:
            xs, ys, fx = [], [], []
            for t in ts:
                r = by.get((p, t[2]))
                if not r:
                    continue
                if r["solved"] in (1, "1"):
                    xs.append(t[3])
                    ys.append(max(float(r.get("cpu") or r["wall"]), 1e-3))
                else:
                    fx.append(t[3])
            line, = ax.plot(xs, ys, marker="o", ms=4, label=p)
            if fx:
                ax.plot(fx, [time_limit * 1.4] * len(fx), ls="none", marker="x", ms=7,
                        color=line.get_color())
        ax.set_yscale("log")
        ax.axhline(time_limit, color="grey", lw=0.8, ls=":")
        ax.set_title(fam + ("" if ts and ts[0][6] else " (held out)"))
        ax.set_xlabel("objects")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("CPU seconds (x = unsolved in %g s)" % time_limit)
    axes[-1].legend(fontsize=8, loc="lower right")
    fig.suptitle("Planning time against the number of objects, generated tabletop families")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fig.savefig(path, dpi=90)


# --------------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pddl-dir", default=default_pddl_dir())
    ap.add_argument("--planner",
                    default=os.path.join(ROOT, "ws", "devel", "lib", "iropro", "iropro_ff"))
    ap.add_argument("--sets", nargs="+", default=["ipc", "tabletop"], choices=["ipc", "tabletop"])
    ap.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    ap.add_argument("--comparators", nargs="*", default=["fd"], choices=["fd"])
    ap.add_argument("--fd-on-ipc", action="store_true",
                    help="run FD on the IPC sample too (otherwise its stored figures stand there)")
    ap.add_argument("--comparator-venv",
                    default=os.path.join(ROOT, "bench", "out", "comparators-venv"))
    ap.add_argument("--domains", nargs="*", help="only these IPC domains / tabletop families")
    ap.add_argument("--time", type=float, default=60.0, help="seconds per task")
    ap.add_argument("--memory", type=int, default=4096, help="MB per task")
    ap.add_argument("--cpu-limit", type=float, default=0.0,
                    help="a run counts as solved only within this many CPU seconds (0 = no such "
                    "limit): with a longer --time, measures a niced bench on a busy machine as "
                    "if it had the cores to itself")
    ap.add_argument("--jobs", type=int, default=2,
                    help="runs in parallel (at most 2 on this machine)")
    ap.add_argument("--quick", action="store_true", help="2 tasks per IPC domain, 10 s each")
    ap.add_argument("--solved-by", metavar="STORED",
                    help="only the IPC tasks that this planner of baseline.csv solved (e.g. ff): "
                    "the tasks of the time and memory medians, without the long unsolved runs")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "out", "planner"))
    ap.add_argument("--resume", action="store_true",
                    help="keep results.csv rows of the same time limit")
    ap.add_argument("--plot", default=os.path.join(ROOT, "docs", "img", "planner_tabletop.png"))
    args = ap.parse_args()
    args.planner = os.path.abspath(args.planner)
    args.out = os.path.abspath(args.out)  # the planners run in their own folders
    if args.quick:
        args.time = min(args.time, 10.0)
    if "fd" in args.comparators and not fd_driver(args.comparator_venv):
        print(f"Fast Downward is not installed in {args.comparator_venv}: run "
              "bench/setup_comparators.sh; going on without it", file=sys.stderr)
        args.comparators = []
    os.makedirs(args.out, exist_ok=True)
    STORED_DATA.update(stored_figures(args.pddl_dir))
    tasks = []
    if "ipc" in args.sets:
        ipc = ipc_tasks(args.pddl_dir, args.domains, args.quick)
        if args.solved_by:
            ipc = [t for t in ipc
                   if STORED_DATA.get((args.solved_by, t[1], t[2]), {}).get("solved") == "1"]
        tasks += ipc
    if "tabletop" in args.sets:
        tasks += tabletop_tasks(args.out, args.domains)
    csv_path = os.path.join(args.out, "results.csv")
    done = {}
    if args.resume and os.path.exists(csv_path):
        with open(csv_path) as f:
            for r in csv.DictReader(f):
                if float(r["time_limit"]) == args.time:
                    done[(r["planner"], r["group"], r["task"])] = r
    jobs = []
    for t in tasks:
        planners = list(args.configs)
        if "fd" in args.comparators and (t[0] == "tabletop" or args.fd_on_ipc):
            planners.append("fd")
        jobs += [(p, t) for p in planners if (p, t[1], t[2]) not in done]
    started = time.time()
    load_start = os.getloadavg()[0]
    print(f"planner bench: {len(tasks)} tasks, {len(jobs)} runs to do ({len(done)} kept), "
          f"{args.time:g} s and {args.memory} MB each, {args.jobs} in parallel", flush=True)
    rows = list(done.values())
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in FIELDS})
        f.flush()
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for i, r in enumerate(pool.map(lambda j: run_one(args, *j), jobs)):
                rows.append(r)
                w.writerow(r)
                f.flush()
                mark = "ok " if r["solved"] else ("BAD" if r["valid"] == 0 else "-- ")
                print(f"[{i + 1}/{len(jobs)} {time.time() - started:6.0f}s] {mark} "
                      f"{r['planner']:9s} {r['group']:24s} {r['task']:30s} "
                      f"{float(r['wall']):7.2f}s {r['cpu'] or '?':>6s}s CPU "
                      f"{r['rss'] or '?':>7s} MB {r['length'] or '':>4} {r['note'][:60]}",
                      flush=True)
    planners = list(args.configs) + (["fd"] if args.comparators else [])
    parts = []
    ipc = [t for t in tasks if t[0] == "ipc"]
    if ipc:
        live = ["fd"] if args.fd_on_ipc and args.comparators else []
        parts.append(result_table(rows, ipc, list(args.configs) + live, STORED,
                                  "IPC sample (baseline.csv)"))
    tab = [t for t in tasks if t[0] == "tabletop"]
    if tab:
        parts.append(result_table(rows, tab, planners, {}, "Generated tabletop families"))
        if args.plot:
            try:
                plot([r for r in rows if r["set"] == "tabletop"], tab, planners, args.plot,
                     args.cpu_limit or args.time)
                parts.append(f"plot: {os.path.relpath(args.plot, ROOT)}")
            except ImportError:
                parts.append("no plot: matplotlib is missing (run the bench with the venv's "
                             "python, $IROPRO_VENV/bin/python)")
    load = os.getloadavg()
    parts.insert(0, f"Run of {time.strftime('%Y-%m-%d %H:%M')}: {len(jobs)} runs in "
                 f"{time.time() - started:.0f} s, {args.time:g} s and {args.memory} MB per task"
                 + (f" (solved only within {args.cpu_limit:g} CPU s)" if args.cpu_limit else "")
                 + ", "
                 f"{args.jobs} in parallel; machine load at the start {load_start:.1f}, at the end "
                 f"{load[0]:.1f} (1-minute averages, {os.cpu_count()} cores).")
    text = "\n\n".join(parts)
    with open(os.path.join(args.out, "tables.md"), "w") as f:
        f.write(text + "\n")
    print("\n" + text)


if __name__ == "__main__":
    main()
