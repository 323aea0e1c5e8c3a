#!/usr/bin/env python3
"""Perception benchmark in simulation: random scenes rendered by the simulator's Kinect, segmented
by segment_pcd, typed and named by the core, scored against the simulator's ground truth.

Scenes come from iropro.sim.random_scenes (1 to 6 objects, piles of 2 to 4, each object turned
up to +-20 deg and shifted up to 1.5 cm on the one below; seeds --seed .. --seed + --scenes - 1).
A scene whose piles did not stand as placed (physics toppled one) is replaced by the next seed
not in use (counted in the table). Every scene is rendered at each --resolutions at once and
saved as an organized PCD; segment_pcd --json segments it with the cell's camera pose, pinned to
one core (taskset) and repeated --repeat times for the median time. The detected boxes then go
through the core's WorldStateBuilder (types, stacks, what stands on what), as on the robot.

Per configuration (resolution x settings) it prints:

* exact: scenes whose detected objects match the true ones one to one (centres within
  --match-distance in x-y and 2.5 cm in z, nothing left over on either side);
* typed: scenes exact with every object of its true type (the core's classification);
* stacks: scenes typed with what every object stands on right (table or the object below);
* type acc.: true objects that were matched and given their type, over all true objects;
* box err: median and 95th percentile of the largest box difference (footprint sides sorted,
  height) of matched objects, the top object of each pile separately from those under
  something (a single view does not see under a roof);
* time: median and 95th percentile of the pipeline's CPU time per frame (wall clock next to
  it), from segment_pcd's own clock.

--held-out runs the same on seeds the settings were not tuned on (see the closing note of
issue 14); --save-failures DIR keeps the PCD, the result and a picture of every scene not
"stacks", to look at.
"""
import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "src"))

from iropro import workcell  # noqa: E402
from iropro.domain import KIND_OBJECT, Landmark, UNKNOWN_TYPE  # noqa: E402
from iropro.core.world import Detected, WorldStateBuilder  # noqa: E402
from iropro.sim import random_scenes  # noqa: E402
from iropro.sim.camera import Kinect  # noqa: E402

TUNING_SEED = 0
HELD_OUT_SEED = 100000


def find_segment_pcd():
    for candidate in (os.path.join(ROOT, "ws", "devel", "lib", "iropro", "segment_pcd"),
                      shutil.which("segment_pcd") or ""):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def write_pcd(path, xyz, rgb):
    """An organized binary PCD (x y z rgb, NaN where nothing was seen), viewpoint at the origin."""
    h, w = xyz.shape[:2]
    packed = ((rgb[:, :, 0].astype(np.uint32) << 16) | (rgb[:, :, 1].astype(np.uint32) << 8)
              | rgb[:, :, 2].astype(np.uint32))
    data = np.empty((h, w, 4), dtype=np.float32)
    data[:, :, :3] = xyz
    data[:, :, 3] = packed.view(np.float32)
    header = (f"# .PCD v0.7 - iropro bench/perception_sim.py\nVERSION 0.7\nFIELDS x y z rgb\n"
              f"SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH {w}\nHEIGHT {h}\n"
              f"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {w * h}\nDATA binary\n")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(data.tobytes())


def segment(exe, pcd, camera, repeat, extra, image=None):
    args = [exe, pcd, "--json", "--camera-pose", *map(str, camera["xyz"]),
            *map(str, camera["ypr"]), "--repeat", str(repeat)] + list(extra)
    if image:
        args += ["--save-image", image]
    if shutil.which("taskset"):
        args = ["taskset", "-c", "0"] + args
    out = subprocess.run(args, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"segment_pcd failed on {pcd}: {out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def detections_of(result):
    """segment_pcd's objects as the core's Detected (the node's Robot.detect gives the same)."""
    out = []
    for o in result.get("objects", []):
        yaw = o["yaw"]
        lm = Landmark("", KIND_OBJECT, o.get("type") or UNKNOWN_TYPE, tuple(o["center"]),
                      (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)),
                      tuple(o["size"]), tuple(o.get("color", (0.5, 0.5, 0.5))) + (1.0,),
                      "base", int(o["points"]))
        out.append(Detected(lm, o.get("note", ""), int(o.get("supported_by", -1))))
    return out


def corners(center, size, yaw):
    """The 8 corners of an upright box."""
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for dx in (-0.5, 0.5):
        for dy in (-0.5, 0.5):
            for dz in (-0.5, 0.5):
                x, y = dx * size[0], dy * size[1]
                out.append((center[0] + c * x - s * y, center[1] + s * x + c * y,
                            center[2] + dz * size[2]))
    return out


def box_error(center, size, yaw, true_center, true_size, true_yaw):
    """The largest distance between corresponding corners of two upright boxes, over the ways
    a box names the same corners (turned by 180 deg, or by 90 with its sides swapped): centre,
    yaw and size errors in one number (metres)."""
    truth = corners(true_center, true_size, true_yaw)
    best = math.inf
    for turn in range(4):
        sx, sy = (size[0], size[1]) if turn % 2 == 0 else (size[1], size[0])
        mine = corners(center, (sx, sy, size[2]), yaw + turn * math.pi / 2)
        worst = max(min(math.dist(a, b) for b in mine) for a in truth)
        best = min(best, worst)
    return best


def yaw_of(q):
    return math.atan2(2.0 * (q[3] * q[2] + q[0] * q[1]), 1.0 - 2.0 * (q[1] ** 2 + q[2] ** 2))


def score_scene(truth, perception, match_distance):
    """Match true objects (name -> (type, centre, size, support)) to the perceived landmarks."""
    objs = [lm for lm in perception.state.landmarks.values() if lm.kind == KIND_OBJECT]
    pairs = []
    for tn, t in truth.items():
        for lm in objs:
            dxy = math.hypot(lm.position[0] - t["center"][0], lm.position[1] - t["center"][1])
            dz = abs(lm.position[2] - t["center"][2])
            if dxy <= match_distance and dz <= 0.025:
                pairs.append((dxy + dz, tn, lm.name))
    pairs.sort()
    match, used = {}, set()
    for _, tn, pn in pairs:
        if tn not in match and pn not in used:
            match[tn] = pn
            used.add(pn)
    exact = len(match) == len(truth) == len(objs)
    types = {n: lm.type for n, lm in perception.state.landmarks.items()}
    typed_ok = {tn: types[pn] == truth[tn]["type"] for tn, pn in match.items()}
    on = {f.args[0]: f.args[1] for f in perception.state.facts if f.name == "on"}
    support_ok = {}
    for tn, pn in match.items():
        want = truth[tn]["support"]
        got = on.get(pn, "")
        if want not in truth:          # the table, or a position on it
            support_ok[tn] = got == "" or got not in used
        else:
            support_ok[tn] = got == match.get(want, "?")
    errors = []
    for tn, pn in match.items():
        lm = perception.state.landmarks[pn]
        t = truth[tn]
        e = box_error(lm.position, lm.size, yaw_of(lm.orientation), t["center"], t["size"],
                      t["yaw"])
        covered = any(o["support"] == tn for o in truth.values())
        errors.append((e, covered))
    return {"exact": exact, "typed": exact and all(typed_ok.values()),
            "stacks": exact and all(typed_ok.values()) and all(support_ok.values()),
            "type_right": sum(typed_ok.values()), "objects": len(truth), "found": len(objs),
            "errors": errors}


def pct(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(math.ceil(q * len(v))) - 1)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=None, help="first seed (default: the tuning set)")
    ap.add_argument("--held-out", action="store_true", help="the held-out seeds (not tuned on)")
    ap.add_argument("--resolutions", default="320x240,640x480")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--match-distance", type=float, default=0.02)
    ap.add_argument("--param", action="append", default=[], help="segment_pcd --param NAME=VALUE")
    ap.add_argument("--save-failures", default="")
    ap.add_argument("--json", default="", help="also write every scene's scores here")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()
    exe = find_segment_pcd()
    if exe is None:
        sys.exit("segment_pcd not found: run tools/build.sh first")
    seed0 = args.seed if args.seed is not None else (
        HELD_OUT_SEED if args.held_out else TUNING_SEED)
    cell = workcell.load()
    from iropro.sim.simulator import Simulator
    sim = Simulator(cell, camera=True, camera_width=320, camera_height=240)
    cams = {}
    for res in args.resolutions.split(","):
        w, h = (int(v) for v in res.split("x"))
        cams[res] = sim.camera if (w, h) == (320, 240) else Kinect(
            sim.world.p, cell.camera, w, h, hardware_gl=sim.world.renderer != "tiny")
    extra = [a for p in args.param for a in ("--param", p)]
    builder = WorldStateBuilder(cell)
    tmp = tempfile.mkdtemp(prefix="iropro-bench-")
    rows = {res: [] for res in cams}
    skipped = 0
    seed = seed0
    done = 0
    started = time.time()
    try:
        while done < args.scenes:
            scene, spec = random_scenes.random_scene(cell, seed)
            seed += 1
            sim.load_scene(scene)
            sim.advance(0.5)
            why = random_scenes.settled(sim, scene)
            if why is not None:
                skipped += 1
                continue
            done += 1
            truth = {}
            for lm in sim.ground_truth():
                placed = next(o for o in scene if o.name == lm.name)
                truth[lm.name] = {"type": lm.type, "center": lm.position, "size": lm.size,
                                  "yaw": yaw_of(lm.orientation), "support": placed.support}
            for res, cam in cams.items():
                frame = cam.capture()
                pcd = os.path.join(tmp, f"{res}.pcd")
                write_pcd(pcd, frame.xyz, frame.rgb)
                result = segment(exe, pcd, cell.camera, args.repeat, extra)
                builder.tracker.forget()
                perception = builder.build(detections_of(result))
                s = score_scene(truth, perception, args.match_distance)
                s.update(seed=seed - 1, piles=[list(p) for p in spec.piles],
                         cpu=result.get("cpu_seconds", float("nan")),
                         wall=result.get("seconds", float("nan")), status=result["status"])
                rows[res].append(s)
                if not s["stacks"] and args.save_failures:
                    os.makedirs(args.save_failures, exist_ok=True)
                    base = os.path.join(args.save_failures, f"seed{seed - 1}_{res}")
                    shutil.copy(pcd, base + ".pcd")
                    segment(exe, pcd, cell.camera, 1, extra, image=base + ".png")
                    with open(base + ".json", "w", encoding="utf-8") as f:
                        json.dump({"truth": truth, "result": result, "score": s,
                                   "perceived": {n: [lm.type, lm.position, lm.size]
                                                 for n, lm in perception.state.landmarks.items()
                                                 if lm.kind == KIND_OBJECT},
                                   "notes": perception.notes}, f, indent=1, default=str)
            if not args.quiet and done % 25 == 0:
                print(f"[bench] {done}/{args.scenes} scenes, {time.time() - started:.0f} s",
                      file=sys.stderr, flush=True)
    finally:
        sim.close()
        shutil.rmtree(tmp, ignore_errors=True)

    which = "held-out" if args.held_out else "tuning"
    settings = " ".join(args.param) or "defaults"
    print(f"\n{args.scenes} random scenes ({which} seeds {seed0}..{seed - 1}; {skipped} seeds "
          f"skipped: a pile did not stand as placed), settings: {settings}")
    head = (f"| {'configuration':<14} | exact | typed | stacks | type acc. | box err top med/95 mm "
            f"| box err under med/95 mm | CPU ms med/95 | wall ms med |")
    print(head)
    print("|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|")
    for res, rs in rows.items():
        n = len(rs)
        top = [e for r in rs for e, covered in r["errors"] if not covered]
        under = [e for r in rs for e, covered in r["errors"] if covered]
        cpu = [r["cpu"] * 1000 for r in rs]
        wall = [r["wall"] * 1000 for r in rs]
        objects = sum(r["objects"] for r in rs)
        print(f"| {res:<14} | {100.0 * sum(r['exact'] for r in rs) / n:5.1f} "
              f"| {100.0 * sum(r['typed'] for r in rs) / n:5.1f} "
              f"| {100.0 * sum(r['stacks'] for r in rs) / n:6.1f} "
              f"| {100.0 * sum(r['type_right'] for r in rs) / objects:9.1f} "
              f"| {statistics.median(top) * 1000 if top else float('nan'):9.1f} / "
              f"{pct(top, 0.95) * 1000:5.1f} "
              f"| {statistics.median(under) * 1000 if under else float('nan'):11.1f} / "
              f"{pct(under, 0.95) * 1000:5.1f} "
              f"| {statistics.median(cpu):6.1f} / {pct(cpu, 0.95):5.1f} "
              f"| {statistics.median(wall):11.1f} |")
    load = os.getloadavg()
    print(f"(load average {load[0]:.1f}, {load[1]:.1f}, {load[2]:.1f}; in %: of scenes, "
          f"type acc. of objects)")
    for res, rs in rows.items():
        bad = [r["seed"] for r in rs if not r["stacks"]]
        if bad:
            print(f"{res}: not right: seeds {', '.join(map(str, bad[:40]))}"
                  f"{' ...' if len(bad) > 40 else ''}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, default=str)


if __name__ == "__main__":
    main()
