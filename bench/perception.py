#!/usr/bin/env python3
"""Tabletop perception benchmark: time and accuracy of segment_pcd over the recorded clouds.

For every PCD file of --clouds-dir (default /work/shared/data/clouds) it runs
`segment_pcd FILE --json` (pinned to one core, median of --repeat runs) and compares the objects
with the mOSD labels (object id = label // 10; the table is 1-9, 0 invalid):

* count: objects found vs gt_objects (distinct ids >= 2) and gt_parts (distinct labels >= 20);
* match: a labelled object and a found one match when each holds more than half of the other's
  points (the labelled object's points above the table, the same candidates the pipeline sees);
* size error: for matched objects, the largest difference between the found box and the box of
  the labelled points fitted the same way (segment_pcd --label-field does both with one fitter),
  over the two footprint sides (sorted) and the height;
* time: the pipeline's own time (file loading excluded).

It prints one row per file and one per scene category, next to the reference figures of the
README's quick open3d pipeline ("ref" columns), then the machine's load average, since timings
on a shared machine are only as good as the load allows.
"""
import argparse
import csv
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CATEGORIES = [("Boxes", "boxes"), ("Stacked", "stacked"), ("Occluded", "occluded"),
              ("Cylindric", "cylinders"), ("Mixed", "mixed"), ("Complex", "cluttered")]
BOX_CATEGORIES = ("boxes", "stacked")
# Clouds that are not Kinect frames in an optical frame: their own frame option and settings.
SPECIAL = {"table.pcd": ["--frame", "zup", "--params-file",
                         os.path.join(ROOT, "config", "perception_sparse_zup.yaml")]}


def find_segment_pcd():
    for candidate in (os.path.join(ROOT, "ws", "devel", "lib", "iropro", "segment_pcd"),
                      shutil.which("segment_pcd")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    try:
        out = subprocess.run(["catkin_find", "iropro", "segment_pcd"], capture_output=True,
                             text=True, check=False).stdout.split()
        if out:
            return out[0]
    except OSError:
        pass
    return None


def read_reference(clouds_dir):
    """The README's scene descriptions (for categories) and counts.csv (reference figures)."""
    categories, by_eye = {}, {}
    readme = os.path.join(clouds_dir, "README.md")
    if os.path.exists(readme):
        with open(readme, encoding="utf-8") as f:
            for line in f:
                cells = [c.strip() for c in line.split("|")]
                if len(cells) < 8 or not cells[1].endswith(".pcd"):
                    continue
                scene = cells[4]
                categories[cells[1]] = "other"
                for word, name in CATEGORIES:
                    if scene.startswith(word):
                        categories[cells[1]] = name
                m = re.match(r"by eye (\d+)", cells[5])
                if m:
                    by_eye[cells[1]] = int(m.group(1))
    reference = {}
    counts = os.path.join(clouds_dir, "counts.csv")
    if os.path.exists(counts):
        with open(counts, encoding="utf-8") as f:
            for row in csv.DictReader(f):
                reference[row["file"]] = {"clusters": int(row["our_clusters"]),
                                          "ms": float(row["t_pipeline_ms"])}
    return categories, by_eye, reference


def has_field(path, name):
    with open(path, "rb") as f:
        for _ in range(12):
            line = f.readline().decode("ascii", "replace")
            if line.startswith("FIELDS"):
                return name in line.split()[1:]
    return False


def run_one(exe, path, args):
    cmd = [exe, path, "--json", "--repeat", str(args.repeat)]
    cmd += SPECIAL.get(os.path.basename(path), ["--params-file", args.params_file])
    if has_field(path, "label"):
        cmd += ["--label-field", "label"]
    for p in args.param:
        cmd += ["--param", p]
    if args.save_images:
        base = os.path.splitext(os.path.basename(path))[0]
        cmd += ["--save-image", os.path.join(args.save_images, base + ".png")]
    if args.cores and shutil.which("taskset"):
        cmd = ["taskset", "-c", args.cores] + cmd
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"{path}: segment_pcd failed ({proc.returncode}): {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def box_dims(obj):
    sx, sy, sz = obj["size"]
    a, b = sorted((sx, sy), reverse=True)
    return a, b, sz


def evaluate(result):
    """Counts, matches and size errors of one file with labels."""
    truth = [g for g in result.get("ground_truth", []) if g["points"] > 0]
    found = result["objects"]
    matches = []
    for g in truth:
        best, best_overlap = None, 0
        for k, o in enumerate(found):
            overlap = sum(n for label, n in o.get("label_counts", {}).items()
                          if int(label) // 10 == g["id"])
            if overlap > best_overlap:
                best, best_overlap = k, overlap
        if best is None:
            continue
        o = found[best]
        if 2 * best_overlap > g["points"] and 2 * best_overlap > o["points"]:
            err = max(abs(a - b) for a, b in zip(box_dims(o), box_dims(g)))
            matches.append({"id": g["id"], "object": best, "error": err})
    gt_objects = len({g["id"] for g in result.get("ground_truth", [])})
    gt_parts = len({v for g in result.get("ground_truth", []) for v in g["label_values"]})
    return {"gt_objects": gt_objects, "gt_parts": gt_parts, "matches": matches,
            "visible_gt": len(truth)}


def fmt_ms(v):
    return "-" if v is None else f"{v:.1f}"


def table(headers, rows):
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(headers)]
    line = "| " + " | ".join(str(h).ljust(w) for h, w in zip(headers, widths)) + " |"
    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    out = [line, sep]
    for r in rows:
        out.append("| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--clouds-dir", default="/work/shared/data/clouds")
    ap.add_argument("--segment-pcd", default=None, help="the executable (default: the devel one)")
    ap.add_argument("--params-file", default=os.path.join(ROOT, "config", "perception_mosd.yaml"))
    ap.add_argument("--param", action="append", default=[], help="NAME=VALUE for segment_pcd")
    ap.add_argument("--repeat", type=int, default=5, help="runs per file (median time)")
    ap.add_argument("--cores", default="0", help="taskset CPU list ('' for no pinning)")
    ap.add_argument("--files", nargs="*", help="only these file names")
    ap.add_argument("--save-images", default=None, help="folder for a picture per cloud")
    ap.add_argument("--json-out", default=None, help="write every raw result here")
    args = ap.parse_args()

    exe = args.segment_pcd or find_segment_pcd()
    if not exe:
        sys.exit("bench/perception.py: segment_pcd not found; build first (tools/build.sh)")
    if not os.path.isdir(args.clouds_dir):
        sys.exit(f"bench/perception.py: {args.clouds_dir}: no such folder")
    if args.save_images:
        os.makedirs(args.save_images, exist_ok=True)
    categories, by_eye, reference = read_reference(args.clouds_dir)
    files = sorted(f for f in os.listdir(args.clouds_dir) if f.endswith(".pcd"))
    if args.files:
        files = [f for f in files if f in args.files]
    load_before = os.getloadavg()
    started = time.time()

    rows, per_file, raw = [], [], {}
    for name in files:
        result = run_one(exe, os.path.join(args.clouds_dir, name), args)
        raw[name] = result
        found = len(result["objects"])
        ref = reference.get(name, {})
        ms = result["seconds"] * 1e3
        cpu_ms = result.get("cpu_seconds", result["seconds"]) * 1e3
        entry = {"file": name, "category": categories.get(name, "other"), "found": found,
                 "ms": ms, "cpu_ms": cpu_ms, "ref_clusters": ref.get("clusters"),
                 "ref_ms": ref.get("ms"),
                 "status": result["status"], "organized": result["height"] > 1}
        if "ground_truth" in result:
            ev = evaluate(result)
            entry.update(ev)
            errs = [m["error"] for m in ev["matches"]]
            entry["max_err_cm"] = max(errs) * 100 if errs else None
            gt = f"{ev['gt_objects']}/{ev['gt_parts']}"
            matched = f"{len(ev['matches'])}/{ev['visible_gt']}"
            err = ("-" if not errs
                   else f"{statistics.median(errs) * 100:.1f} / {max(errs) * 100:.1f}")
            ok = ("yes" if found == ev["gt_objects"]
                  else "parts" if found == ev["gt_parts"] else "no")
        else:
            gt = f"~{by_eye[name]} (eye)" if name in by_eye else "-"
            matched, err, ok = "-", "-", "-"
        rows.append([name, entry["category"], result["status"], gt, found,
                     "-" if entry["ref_clusters"] is None else entry["ref_clusters"], ok, matched,
                     err, f"{ms:.1f}", f"{cpu_ms:.1f}", fmt_ms(entry["ref_ms"]),
                     f"{result.get('level_seconds', 0) * 1e3:.1f}"])
        per_file.append(entry)

    print(f"segment_pcd: {exe}\nparams: {args.params_file} {' '.join(args.param)}\n"
          f"{len(files)} clouds, median of {args.repeat} runs each, "
          f"pinned to CPU {args.cores or '(none)'}\n")
    print("Per file (gt = labelled objects/parts; ref = the README's open3d pipeline; size error ="
          " median / max over matched objects, cm; ms = wall clock, cpu = this thread's CPU time;"
          " level = optical-frame levelling, not in ms)")
    print(table(["file", "category", "status", "gt", "found", "ref", "count ok", "matched",
                 "size err cm", "ms", "cpu ms", "ref ms", "level ms"], rows))

    summary = []
    for _, cat in CATEGORIES + [("", "other")]:
        entries = [e for e in per_file if e["category"] == cat]
        if not entries:
            continue
        labelled = [e for e in entries if "gt_objects" in e]
        ok = sum(1 for e in labelled if e["found"] == e["gt_objects"])
        ok_parts = sum(1 for e in labelled if e["found"] == e["gt_parts"])
        ref_ok = sum(1 for e in labelled if e["ref_clusters"] == e["gt_objects"])
        mae = (statistics.mean(abs(e["found"] - e["gt_objects"]) for e in labelled)
               if labelled else None)
        ref_mae = (statistics.mean(abs(e["ref_clusters"] - e["gt_objects"]) for e in labelled
                                   if e["ref_clusters"] is not None) if labelled else None)
        matched = sum(len(e["matches"]) for e in labelled)
        visible = sum(e["visible_gt"] for e in labelled)
        errs = [m["error"] for e in labelled for m in e["matches"]]
        within = sum(1 for x in errs if x <= 0.01)
        summary.append([cat, len(entries), f"{ok}/{len(labelled)}" if labelled else "-",
                        f"{ref_ok}/{len(labelled)}" if labelled else "-",
                        f"{ok_parts}/{len(labelled)}" if labelled else "-",
                        "-" if mae is None else f"{mae:.2f}",
                        "-" if ref_mae is None else f"{ref_mae:.2f}",
                        f"{matched}/{visible}" if labelled else "-",
                        f"{within}/{len(errs)}" if errs else "-",
                        "-" if not errs else f"{statistics.median(errs) * 100:.1f}",
                        f"{statistics.median(e['ms'] for e in entries):.1f}",
                        fmt_ms(statistics.median(e["ref_ms"] for e in entries
                                                 if e["ref_ms"] is not None)
                               if any(e["ref_ms"] is not None for e in entries) else None)])
    print("\nPer category (count ok = found == gt_objects; parts = found == gt_parts; |err| = mean"
          " absolute count error; within 1 cm = matched objects whose box is within 1 cm)")
    print(table(["category", "scenes", "count ok", "ref ok", "= parts", "|err|", "ref |err|",
                 "matched", "within 1 cm", "med err cm", "med ms", "ref med ms"], summary))

    organized = [e["ms"] for e in per_file if e["organized"]]
    organized_cpu = [e["cpu_ms"] for e in per_file if e["organized"]]
    all_ms = [e["ms"] for e in per_file]
    boxes = [e for e in per_file if e["category"] in BOX_CATEGORIES and "gt_objects" in e]
    box_errs = [m["error"] for e in boxes for m in e["matches"]]
    print("\nTargets")
    print(table(["what", "target", "measured"], [
        ["median ms, 640x480 organized clouds (one core)", "<= 33",
         f"{statistics.median(organized):.1f} (max {max(organized):.1f}, n={len(organized)})"
         if organized else "-"],
        ["median CPU ms, the same clouds", "<= 33",
         f"{statistics.median(organized_cpu):.1f} (max {max(organized_cpu):.1f})"
         if organized_cpu else "-"],
        ["median ms, all clouds", "-", f"{statistics.median(all_ms):.1f}" if all_ms else "-"],
        ["box + stacked scenes with count == gt_objects", ">= 90 %",
         f"{sum(1 for e in boxes if e['found'] == e['gt_objects'])}/{len(boxes)}"],
        ["matched box objects within 1 cm", "all",
         f"{sum(1 for x in box_errs if x <= 0.01)}/{len(box_errs)}"],
    ]))
    load_after = os.getloadavg()
    print(f"\nload average before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}, "
          f"after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f} "
          f"({os.cpu_count()} CPUs), wall time {time.time() - started:.0f} s")
    if args.json_out:
        with open(args.json_out, "w", encoding="utf-8") as f:
            json.dump(raw, f)


if __name__ == "__main__":
    main()
