#!/usr/bin/env python3
"""Benchmark: every recorded demonstration learned, then used elsewhere, judged on the simulator.

  source tools/env.sh; python3 bench/learn_demos.py [FILE.csv ...] [--json OUT] [--markdown]

On one private headless simulated cell (its own ROS master; iropro.scenario.private_stack), for
each recording (default: all of test/data/demos, the study's 15): the table set as the
recording found it, /iropro_core/learn_demo (keyframes found in the recording, the robot
re-enacting them, the scene detected before and after, the conditions inferred), then the
verification of learn_demo --verify: a fresh table with the object on another position than the
recorded one, a problem whose goal is another position than the recorded goal, the planner's
plan (which must use the learned action), execution, and the object on the simulator's ground
truth. Prints a table per recording: the keyframes kept (in order) and dropped, the conditions,
the move checked, the object's distance to the goal position's centre and the outcome.

Tuning: the extraction's settings were set looking at the extraction reports of all 15 files
before any was executed; two rules came from particular files (the approach/retreat height rule
from Participant10 move-electric-roof, whose carry is shorter than two approach distances; the
made-up retreat from Participant14 ...-103800, which ends at the object). The table marks them.

Held out: with --taught, the same cell first records new demonstrations nobody tuned on (the
moves in TAUGHT, none of them the study's posB -> posM: the relaxed arm pushed through its
teach target as the scenarios' demonstrations do, each saved by stop_demo as a recording of
the study's format), then learns and checks each of them exactly like a study file. Their rows
are marked "held out" and counted apart.
"""
import argparse
import glob
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import iropro  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(HERE, "..", "src"))

SHAPED_RULES = ("Participant10-interop-traj-move-electric-roof", "-103800")

# Held-out demonstrations (--taught), chosen before any was run: (arm, object type, yaw of the
# object, from, to). Paths as in scenarios/72-1 (suction, a base) and 72-6 (claw, a roof).
TAUGHT = [("right", "base", 0.0, "posA", "posM"),
          ("right", "base", 0.0, "posM", "posA"),
          ("right", "base", 0.0, "posB", "posA"),
          ("left", "roof", 1.5708, "posC", "posM"),
          ("left", "roof", 1.5708, "posM", "posC"),
          ("left", "roof", 1.5708, "posB", "posC")]
SHORT = {"approach": "A", "grasp": "G", "close": "c", "lift": "L", "turn": "t", "pause": "p",
         "place approach": "P", "release": "R", "open": "o", "retreat": "T"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="*")
    ap.add_argument("--json", default="", help="also write the rows as JSON here")
    ap.add_argument("--markdown", action="store_true", help="print the table as markdown")
    ap.add_argument("--pictures", default="", help="camera pictures after learning and after "
                                                   "the verification, in this folder")
    ap.add_argument("--plots", default="", help="a plot per recording of the tool path with "
                                                "the keyframes kept and dropped, in this folder")
    ap.add_argument("--plots-only", action="store_true",
                    help="only the plots (no simulator): the extraction alone")
    ap.add_argument("--taught", action="store_true",
                    help="also record the held-out demonstrations of TAUGHT on the simulator "
                         "and learn them the same way")
    ap.add_argument("--taught-only", action="store_true",
                    help="only the held-out demonstrations (no study files)")
    ap.add_argument("--taught-moves", default="",
                    help="only these of TAUGHT (indices from 0, comma-separated)")
    args = ap.parse_args()
    taught = ([TAUGHT[int(i)] for i in args.taught_moves.split(",")] if args.taught_moves
              else TAUGHT)
    files = args.files or sorted(glob.glob(os.path.join(HERE, "..", "test", "data", "demos",
                                                        "*.csv")))
    if args.taught_only:
        files, args.taught = [], True
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)                      # pybullet prints on stdout

    import rospy

    from iropro import recording, workcell
    from iropro.core import keyframe_extraction as kx
    from iropro.kinematics import ArmKinematics
    from iropro.scenario.learn_cli import NEEDED, SIM
    from iropro import rosmsg
    from iropro.scenario.learning import (Learner, choose_route, reachable_route,
                                          recorded_places)
    from iropro.scenario.private_stack import PrivateStack
    from iropro.scenario.ros_stack import RosStack
    from iropro.scenario.runner import ScenarioRunner

    cell = workcell.load()
    kin = {a: ArmKinematics(a) for a in ("left", "right")}
    extractor = kx.KeyframeExtractor(cell, kin)
    rows = []
    load = os.getloadavg()[0]
    t_all = time.monotonic()
    if args.plots_only:
        for path in files:
            ext = extractor.extract(recording.read_csv(path))
            out.write(plot(ext, recording.read_csv(path), kin, args.plots or ".") + "\n")
        return 0
    with PrivateStack() as private:
        private.start(say=lambda s: print(s, file=sys.stderr))
        rospy.init_node("bench_learn_demos", anonymous=True, disable_signals=True)
        private.wait_for(NEEDED + SIM)
        stack = RosStack(cell)
        stack.wait_ready(120.0)
        learner = Learner(stack, cell, lambda s: print(f"  {s}", file=sys.stderr, flush=True))

        def one(k, path, held_out=False):
            name = os.path.basename(path)
            print(f"[{k + 1}] {name}", file=sys.stderr, flush=True)
            row = {"file": name, "shaped_a_rule": any(s in name for s in SHAPED_RULES),
                   "held_out": held_out}
            rows.append(row)
            t0 = time.monotonic()
            try:
                ext = extractor.extract(recording.read_csv(path))
            except recording.RecordingError as exc:
                row.update(learned=False, refusal=exc.kind, message=str(exc))
                return
            row["extract_s"] = round(time.monotonic() - t0, 2)
            if args.plots:
                plot(ext, recording.read_csv(path), kin, args.plots)
            rec_from, rec_to = recorded_places(ext, cell)
            frm, to = choose_route(cell, ext.arm, rec_from, rec_to)
            row.update(arm=ext.arm, object=ext.object_type, recorded=f"{rec_from}->{rec_to}",
                       keyframes="".join(SHORT.get(s.kind, "?") for s in ext.steps),
                       kept=len(ext.steps), dropped=len(ext.dropped),
                       jitter=sum(1 for c in ext.dropped if "jitter" in c.why),
                       table_z=round(ext.table_z, 3))
            clear_session(stack)      # each recording on its own: no earlier actions, problems
            t1 = time.monotonic()
            learner.set_recorded_scene(ext)
            res = learner.learn(os.path.abspath(path), f"learned-{k + 1}")
            row["learn_s"] = round(time.monotonic() - t1, 1)
            row["learned"] = bool(res.success)
            picture(stack, args.pictures, f"{k + 1:02d}-learned", name)
            if not res.success:
                row.update(refusal=res.refusal, message=res.message,
                           truth_after=[(lm.name, [round(c, 3) for c in lm.position])
                                        for lm in stack.ground_truth()])
                return
            row["warnings"] = list(res.warnings)
            a = res.action
            row["pre"] = len(a.preconditions)
            row["eff"] = len(a.effects)
            row["params"] = ", ".join(f"{p.name} - {p.type}" for p in a.parameters)
            route, tried = reachable_route(cell, ext.arm, rosmsg.action_from_msg(a), kin,
                                           ext.object_type, rec_from, rec_to)
            row["unreachable"] = [f"{f}->{t}" for f, t, why in tried if why]
            if route is not None:
                frm, to = route
            t2 = time.monotonic()
            v = learner.verify(a.name, ext.object_type, frm, to, problem=f"verify-{k + 1}")
            row["verify_s"] = round(time.monotonic() - t2, 1)
            picture(stack, args.pictures, f"{k + 1:02d}-verified", f"{name}: {frm} -> {to}")
            row.update(checked=f"{frm}->{to}", error_m=None if v.object_error_m != v.object_error_m
                       else round(v.object_error_m, 4), ok=v.ok, message=v.message,
                       plan="; ".join(v.plan), execution=v.execution,
                       corrections=v.corrections)

        # the held-out demonstrations first: new code and new data fail fast
        if args.taught:
            runner = ScenarioRunner(stack, None, cell, say=lambda s: print(s, file=sys.stderr),
                                    step_pictures=False)
            saved = os.path.join(private.tmp, "recordings")
            for j, move in enumerate(taught):
                k = len(files) + j
                print(f"[{k + 1}] teaching {move}", file=sys.stderr, flush=True)
                clear_session(stack)
                try:
                    path = teach(runner, learner, saved, *move)
                except Exception as exc:       # noqa: BLE001 (a failed one is a row, not a stop)
                    arm, typ, _, frm, to = move
                    rows.append({"file": f"taught-{typ}-{frm}-{to}", "held_out": True,
                                 "shaped_a_rule": False, "arm": arm, "learned": False,
                                 "refusal": "not recorded",
                                 "message": f"the demonstration failed: "
                                            f"{type(exc).__name__}: {exc}"})
                    continue
                one(k, path, held_out=True)
                save(rows, args.json)
        for k, path in enumerate(files):
            one(k, path)
            save(rows, args.json)
        rows.sort(key=lambda r: r["held_out"])
    total = time.monotonic() - t_all
    for k in kin.values():
        k.close()

    ok = sum(1 for r in rows if r.get("ok"))
    shaped = [r for r in rows if r["shaped_a_rule"]]
    rest = [r for r in rows if not r["shaped_a_rule"] and not r["held_out"]]
    held = [r for r in rows if r["held_out"]]
    sep = " | " if args.markdown else "  "
    head = ["recording", "arm", "recorded", "keyframes", "kept", "dropped (jitter)", "table z",
            "learned", "out of reach", "checked", "error cm", "on goal (truth)",
            "core's own check"]
    lines = [sep.join(head)]
    if args.markdown:
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        short = r["file"].replace("-interop-traj", "")[:34] + ("*" if r["shaped_a_rule"] else "")
        if r["held_out"]:
            short = "held out: " + short
        cells = [short, r.get("arm", ""), r.get("recorded", ""), r.get("keyframes", ""),
                 str(r.get("kept", "")), f"{r.get('dropped', '')} ({r.get('jitter', '')})",
                 str(r.get("table_z", "")), "yes" if r.get("learned") else
                 f"no: {r.get('refusal', '')}", ", ".join(r.get("unreachable", [])) or "-",
                 r.get("checked", ""),
                 "" if r.get("error_m") is None else f"{r['error_m'] * 100:.1f}",
                 "yes" if r.get("ok") else "NO",
                 "" if "execution" not in r else
                 ("ok" if r["execution"] == "succeeded" else "mismatch")]
        lines.append(("| " + " | ".join(cells) + " |") if args.markdown else sep.join(cells))
    out.write("\n".join(lines) + "\n")
    out.write("\nkeyframes: A approach, G grasp, c close, L lift, t turn, p pause, P place "
              "approach, R release, o open, T retreat. * = a file that shaped an extraction "
              "rule.\n")
    out.write(f"verified on ground truth: {ok}/{len(rows)} (study files that shaped a rule: "
              f"{sum(1 for r in shaped if r.get('ok'))}/{len(shaped)}, the other study files: "
              f"{sum(1 for r in rest if r.get('ok'))}/{len(rest)}, held-out demonstrations: "
              f"{sum(1 for r in held if r.get('ok'))}/{len(held)}); {total / 60:.1f} min in "
              f"all, load {load:.1f} at the start\n")
    for r in rows:
        if not r.get("ok") or r.get("execution", "succeeded") != "succeeded":
            out.write(f"{r['file']}: {r.get('message', '')}\n")
    out.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0 if ok == len(rows) else 1


def save(rows, path):
    """The rows so far (a long run interrupted keeps what it measured)."""
    if path:
        with open(path, "w") as f:
            json.dump(rows, f, indent=1)


def clear_session(stack):
    for n in stack.core("list_actions").names:
        stack.core("delete_action", action=n)
    for n in stack.core("list_problems").names:
        stack.core("delete_problem", problem=n)


def teach(runner, learner, saved, arm, object_type, yaw, frm, to):
    """A new demonstration on the simulator: the object on `frm`, the relaxed arm pushed to
    take it and put it on `to` (save_pose never pressed: only the recording counts), saved by
    stop_demo as a recording; its path."""
    from iropro.scenario import paths
    from iropro.scenario.format import Demonstrate, Gripper, Home, Move
    from iropro.scenario.runner import TaskResult
    learner.fresh_table(f"objects:\n  - {{name: o1, type: {object_type}, at: {frm}, "
                        f"yaw: {yaw}}}\n")
    if object_type == "roof":        # claw: the jaw across the roof's 4 cm (scenario 72-6)
        g = paths.GRASPS["top-turned"]
        legs = [("o1", 0.10), ("o1", -0.035), "close", (frm, 0.15), (to, 0.15), (to, 0.018),
                "open", (to, 0.12)]
    else:                            # suction cup on the base's top (scenario 72-1)
        g = paths.GRASPS["top"]
        legs = [("o1", 0.10), ("o1", -0.002), "close", (frm, 0.15), (to, 0.15), (to, 0.052),
                "open", (to, 0.15)]
    path = []
    for i, leg in enumerate(legs):
        if isinstance(leg, str):
            path.append(Gripper(i, leg))
        else:
            fine = leg == ("o1", -0.002)
            path.append(Move(i, leg[0], (0.0, 0.0, leg[1]), g, "", save=False,
                             tolerance=0.0015 if fine else 0.003))
    path.append(Home(len(legs)))
    action = f"taught-{object_type}-{frm}-{to}"
    before = set(os.listdir(saved)) if os.path.isdir(saved) else set()
    runner.demonstrate(Demonstrate(0, action, arm, path, generate=False),
                       TaskResult("held-out", action, action, ""))
    new = sorted(f for f in os.listdir(saved) if f.endswith(".csv") and f not in before)
    if len(new) != 1:
        raise RuntimeError(f"stop_demo saved {len(new)} recordings in {saved}, not one")
    return os.path.join(saved, new[0])


def plot(ext, rec, kin, folder):
    """The tool's height and distance travelled over time, the gripper, and every candidate:
    kept keyframes as dots (labelled), dropped ones as crosses."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    os.makedirs(folder, exist_ok=True)
    k = max(1, len(rec) // 1500)
    t = rec.times[::k]
    pts = np.array([np.asarray(kin[ext.arm].fk(list(q))[0]) for q in rec.joints[ext.arm][::k]])
    fig, ax = plt.subplots(figsize=(11, 3.6))
    ax.plot(t, pts[:, 2], color="0.3", lw=1, label="tool z (m)")
    ax.plot(t, pts[:, 0] - 0.6, color="0.7", lw=1, label="tool x - 0.6 (m)")
    g = rec.gripper[ext.arm][::k]
    ax.fill_between(t, -0.25, -0.25 + 0.05 * (g < (50 if ext.gripper == "claw" else 99.5)),
                    color="tab:orange", alpha=0.4, label="gripper closed / on")
    for s in ext.steps:
        if s.candidate is None:
            continue
        c = s.candidate
        ax.plot(c.time, c.tool[0][2], "o", color="tab:blue")
        ax.annotate(SHORT.get(c.kind, "?"), (c.time, c.tool[0][2]), textcoords="offset points",
                    xytext=(0, 6), ha="center", fontsize=8, color="tab:blue")
    for c in ext.dropped:
        j = min(len(t) - 1, int(np.searchsorted(t, c.time)))
        ax.plot(c.time, pts[j, 2], "x", color="tab:red", ms=5)
    ax.set_xlabel("time (s)")
    ax.set_ylim(-0.26, max(0.25, float(pts[:, 2].max()) + 0.03))
    ax.set_title(f"{os.path.basename(ext.source)[:70]}: {len(ext.steps)} keyframes kept (dots), "
                 f"{len(ext.dropped)} dropped (crosses)", fontsize=9)
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    out = os.path.join(folder, os.path.splitext(os.path.basename(ext.source))[0][:60] + ".png")
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def picture(stack, folder, stem, title):
    if not folder:
        return
    os.makedirs(folder, exist_ok=True)
    try:
        stack.snapshot(os.path.join(folder, stem + ".png"), title)
    except Exception as exc:             # noqa: BLE001 (a missing picture is only said)
        print(f"  no picture: {exc}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
