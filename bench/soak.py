#!/usr/bin/env python3
"""Soak: the demo's scenarios again and again on ONE stack, so a leak or a slowdown shows.

  source tools/env.sh
  python3 bench/soak.py --minutes 60 [--scenario scenarios/] [--csv soak.csv]

Starts its own ROS master on a free port and the demo's stack (launch/demo.launch run:=false:
simulator, perception, planner, teaching core, workcell), then runs every scenario (the demo's
order, each from a fresh session as `make demo`
does) round after round until the time is up. Per round one line: the outcome (tasks as their
scenario expects), the round's wall time, the machine's load, and each node's resident memory
(VmRSS from /proc, the node's pid from its own XML-RPC getPid). At the end a table: per node the
memory of the first round, the last, the largest, and the change from round 2 to the last (round
1 loads libraries, models and caches once, so the steady state starts after it); per round time
the same. The targets (issue 18): every round as expected, memory flat within 10 %.

Exit status: 0 when every round went as expected and memory stayed within --memory-tolerance,
1 otherwise, 2 when the stack did not come up.
"""
from __future__ import annotations

import argparse
import csv
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))


def free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def node_pids(master_uri: str) -> dict:
    """{node name: pid} of every node registered with the master that answers getPid."""
    master = xmlrpc.client.ServerProxy(master_uri)
    code, _, state = master.getSystemState("/soak")
    names = set()
    if code == 1:
        for group in state:
            for _, nodes in group:
                names.update(nodes)
    out = {}
    for n in sorted(names):
        try:
            code, _, uri = master.lookupNode("/soak", n)
            if code != 1:
                continue
            proxy = xmlrpc.client.ServerProxy(uri)
            code, _, pid = proxy.getPid("/soak")
            if code == 1:
                out[n] = int(pid)
        except (OSError, xmlrpc.client.Error):
            continue
    return out


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (0 when it is gone)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def short(node: str) -> str:
    return node.rsplit("/", 1)[-1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=60.0, help="how long to run (default 60)")
    ap.add_argument("--rounds", type=int, default=0, help="stop after this many rounds (0: none)")
    ap.add_argument("--scenario", default=os.path.join(ROOT, "scenarios"),
                    help="scenario file or folder (default: the demo's scenarios/)")
    ap.add_argument("--csv", default="", help="also write the per-round figures to this CSV")
    ap.add_argument("--memory-tolerance", type=float, default=10.0,
                    help="largest memory growth per node from round 2 to the last, %% (10)")
    ap.add_argument("--log", default="", help="roslaunch's output (default: a temporary file)")
    args = ap.parse_args(argv)

    port = free_port()
    master_uri = f"http://127.0.0.1:{port}"
    os.environ["ROS_MASTER_URI"] = master_uri
    os.environ.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
    log_path = args.log or tempfile.mkstemp(prefix="iropro-soak-", suffix=".log")[1]
    db = tempfile.mkstemp(prefix="iropro-soak-", suffix=".db")[1]
    os.unlink(db)
    cmd = ["roslaunch", "-p", str(port), "iropro", "demo.launch", "run:=false",
           f"db_path:={db}"]
    log = open(log_path, "w")
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    print(f"[soak] {' '.join(cmd)} (master {master_uri}, log {log_path})", flush=True)
    try:
        return soak(args, master_uri, launch)
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait(10)
        log.close()
        for path in (db, db + "-wal", db + "-shm"):
            if os.path.exists(path):
                os.unlink(path)


def soak(args, master_uri, launch) -> int:
    import rospy

    from iropro import workcell, yamlio
    from iropro.scenario.cli import NEEDED
    from iropro.scenario.format import load_catalog
    from iropro.scenario.ros_stack import RosStack
    from iropro.scenario.runner import ScenarioRunner, StackError

    cell = workcell.load()
    try:
        catalog = load_catalog(cell, [args.scenario])
    except yamlio.InputError as exc:
        print(f"[soak] ERROR: {exc}")
        return 2
    rospy.init_node("soak", anonymous=True, disable_signals=True)
    for name in NEEDED:
        try:
            rospy.wait_for_service(name, timeout=180)
        except rospy.ROSException:
            print(f"[soak] ERROR: {name} did not come up in 180 s (see the log)")
            return 2
    stack = RosStack(cell)
    try:
        stack.wait_ready(180)
    except StackError as exc:
        print(f"[soak] ERROR: {exc}")
        return 2
    end = time.monotonic() + args.minutes * 60.0
    rows = []
    nodes = []
    print(f"[soak] {len(catalog.wanted)} scenarios per round, {args.minutes:.0f} min; load "
          f"{' '.join(f'{v:.1f}' for v in os.getloadavg())} on {os.cpu_count()} cores",
          flush=True)
    round_no = 0
    stopping = []

    def stop(signum, frame):
        """First Ctrl-C / SIGTERM: finish this round, then the summary; second: stop now."""
        if stopping:
            raise SystemExit(1)
        stopping.append(signum)
        print("[soak] stopping after this round (again to stop now)", flush=True)
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    out = open(args.csv, "w", newline="") if args.csv else None
    writer = None
    while time.monotonic() < end and (not args.rounds or round_no < args.rounds) \
            and not stopping:
        if launch.poll() is not None:
            print(f"[soak] ERROR: roslaunch ended (exit {launch.returncode})")
            break
        round_no += 1
        t0 = time.monotonic()
        # a report folder as `make demo` has: scenarios that continue from another start from
        # its exported session (and each task's picture is taken, as in the demo)
        report = tempfile.mkdtemp(prefix=f"iropro-soak-round{round_no}-")
        runner = ScenarioRunner(stack, catalog, cell, report, lambda line: None,
                                step_pictures=False)
        try:
            results = runner.run(catalog.wanted)
        finally:
            shutil.rmtree(report, ignore_errors=True)
        seconds = time.monotonic() - t0
        tasks = [t for s in results for t in s.tasks]
        good = sum(t.ok for t in tasks)
        failed = [f"{t.scenario}/{t.name}: {t.reason}" for t in tasks if not t.ok]
        pids = node_pids(master_uri)
        mem = {short(n): rss_mb(pid) for n, pid in pids.items() if not n.startswith("/soak")}
        if not nodes:
            nodes = sorted(mem)
            print("[soak] round | as expected | seconds | load 1 min | " +
                  " | ".join(f"{n} MB" for n in nodes), flush=True)
        load1 = os.getloadavg()[0]
        rows.append({"round": round_no, "ok": good == len(tasks), "tasks": len(tasks),
                     "good": good, "seconds": seconds, "load": load1,
                     **{n: mem.get(n, 0.0) for n in nodes}})
        verdict = "yes" if good == len(tasks) else "NO "
        print(f"[soak] {round_no:5d} | {good:2d}/{len(tasks):2d} {verdict}"
              f" | {seconds:7.1f} | {load1:5.1f} | " +
              " | ".join(f"{mem.get(n, 0.0):7.1f}" for n in nodes), flush=True)
        for f in failed:
            print(f"[soak]       failed: {f}", flush=True)
        if out is not None:                 # row by row: a stopped soak keeps its figures
            if writer is None:
                writer = csv.DictWriter(out, fieldnames=list(rows[0]))
                writer.writeheader()
            writer.writerow(rows[-1])
            out.flush()
    if out is not None:
        out.close()
    return summary(rows, nodes, args.memory_tolerance)


def summary(rows, nodes, tolerance) -> int:
    if not rows:
        print("[soak] no round ran")
        return 1
    steady = rows[1:] if len(rows) > 1 else rows
    print(f"[soak] {len(rows)} rounds, {sum(r['ok'] for r in rows)} as expected; round time "
          f"first {rows[0]['seconds']:.0f} s, from round 2 median "
          f"{sorted(r['seconds'] for r in steady)[len(steady) // 2]:.0f} s, "
          f"last {rows[-1]['seconds']:.0f} s; load {min(r['load'] for r in rows):.1f}-"
          f"{max(r['load'] for r in rows):.1f}")
    print("| node | round 1 (MB) | round 2 (MB) | last (MB) | largest (MB) | round 2 to last |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    worst = 0.0
    for n in nodes:
        first, base, last = rows[0][n], steady[0][n], rows[-1][n]
        top = max(r[n] for r in rows)
        change = 100.0 * (last - base) / base if base else 0.0
        worst = max(worst, change)
        print(f"| {n} | {first:.1f} | {base:.1f} | {last:.1f} | {top:.1f} | {change:+.1f} % |")
    ok = all(r["ok"] for r in rows) and worst <= tolerance
    print(f"[soak] {'PASS' if ok else 'FAIL'}: every round as expected "
          f"{'yes' if all(r['ok'] for r in rows) else 'no'}, largest memory growth "
          f"{worst:+.1f} % (target within {tolerance:.0f} %)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
