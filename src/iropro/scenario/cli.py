"""`rosrun iropro run_scenario FILE... [--json] [--report DIR]`: scenarios through the running
stack (launch/demo.launch starts it), progress for a person on stdout, a report folder.

Exit status: 0 when every task went as its scenario expects, 1 when one did not, 2 when a
scenario file is wrong (file:line: field: message) or the stack is not there.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

from .. import workcell, yamlio
from .format import load_catalog

# relative: the stack's own, in this node's namespace
NEEDED = ("iropro_core/list_actions", "sim/load_scene", "sim/get_ground_truth",
          "planner/plan", "tabletop_segmentation/segment")


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="run_scenario", description=__doc__.split("\n\n")[0])
    ap.add_argument("targets", nargs="+", metavar="FILE",
                    help="scenario files or folders (a folder: all its *.yaml in name order)")
    ap.add_argument("--json", action="store_true",
                    help='print one line {"tasks": [...]} on stdout (progress goes to stderr)')
    ap.add_argument("--report", metavar="DIR", default=None,
                    help="report folder (default: $IROPRO_REPORTS, or reports/ under "
                         "$ROS_HOME, then <timestamp>)")
    ap.add_argument("--no-report", action="store_true", help="write no report folder")
    ap.add_argument("--no-step-pictures", action="store_true",
                    help="only the final picture of each task, none after each plan step")
    ap.add_argument("--check", action="store_true",
                    help="only read and check the scenario files, print what would run")
    ap.add_argument("--wait", type=float, default=120.0,
                    help="seconds to wait for the stack's services (default 120)")
    ap.add_argument("--workcell", default="", help="workcell file (default config/workcell.yaml)")
    return ap.parse_args(argv)


def default_report_dir() -> str:
    """Reports go where the user can write, never into the package (an install's share is
    read-only): $IROPRO_REPORTS (make demo sets the checkout's reports/), else
    $ROS_HOME/reports (~/.ros/reports)."""
    root = os.environ.get("IROPRO_REPORTS") or os.path.join(
        os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros"), "reports")
    return os.path.join(root, time.strftime("%Y%m%d-%H%M%S"))


def main(argv=None) -> int:
    import rospy
    argv = rospy.myargv(sys.argv)[1:] if argv is None else argv
    args = parse_args(argv)
    out = sys.stderr if args.json else sys.stdout

    def say(line: str) -> None:
        print(line, file=out, flush=True)

    try:
        cell = workcell.load(args.workcell or None)
        catalog = load_catalog(cell, args.targets)
    except yamlio.InputError as exc:
        say(f"[demo] ERROR: {exc}")
        return 2
    order = []
    for name in catalog.wanted:
        for link in catalog.chain(name):
            if link not in order:
                order.append(link)
    if args.check:
        for name in order:
            s = catalog.get(name).scenario
            say(f"[demo] {s.name}: {len(s.tasks)} tasks ({', '.join(t.name for t in s.tasks)})"
                + (f", after {s.requires}" if s.requires else ""))
        return 0

    from .report import Machine, ReportWriter, json_line
    from .ros_stack import RosStack
    from .runner import ScenarioRunner, StackError
    rospy.init_node("run_scenario", anonymous=True)
    report_dir = "" if args.no_report else (args.report or default_report_dir())
    machine = Machine.now(time.strftime("%Y-%m-%d %H:%M:%S"))
    t0 = time.monotonic()
    say(f"[demo] {len(order)} scenario(s): {', '.join(order)}; waiting for the stack")
    for name in NEEDED:
        try:
            rospy.wait_for_service(name, timeout=args.wait)
        except rospy.ROSException:
            say(f"[demo] ERROR: {name} is not there after {args.wait:.0f} s: is the stack "
                f"running (roslaunch iropro demo.launch)?")
            return 2
        except rospy.ROSInterruptException:
            return 2
    stack = RosStack(cell)
    try:
        stack.wait_ready(args.wait)
    except StackError as exc:
        say(f"[demo] ERROR: {exc}")
        return 2
    runner = ScenarioRunner(stack, catalog, cell, report_dir, say,
                            step_pictures=not args.no_step_pictures)
    results = runner.run(catalog.wanted)
    machine.wall_seconds = time.monotonic() - t0
    machine.load_end = Machine.load_average()
    tasks = [t for s in results for t in s.tasks]
    ok = all(t.ok for t in tasks)
    if report_dir:
        path = ReportWriter(report_dir).write(results, machine)
        say(f"[demo] report: {path}")
    say(f"[demo] {'DONE' if ok else 'DONE WITH FAILURES'}: {sum(t.ok for t in tasks)} of "
        f"{len(tasks)} tasks as expected in {machine.wall_seconds / 60:.1f} min")
    if args.json:
        print(json_line(results), flush=True)
    return 0 if ok else 1
