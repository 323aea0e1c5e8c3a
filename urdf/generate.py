#!/usr/bin/env python3
"""Regenerates the committed URDF files from iropro.sim.model and config/workcell.yaml.

    python3 urdf/generate.py          # writes urdf/baxter.urdf, urdf/workcell.urdf, urdf/objects/*
    python3 urdf/generate.py --check  # exits 1 when a committed file differs (the tests do this)
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from iropro import workcell  # noqa: E402
from iropro.sim import model  # noqa: E402


def generated_files(cell):
    """{relative path: text} for every generated file."""
    files = {"baxter.urdf": model.baxter_urdf(), "workcell.urdf": model.workcell_urdf(cell)}
    for name, t in cell.object_types.items():
        mesh = None
        if name == "roof":
            files["objects/roof.obj"] = model.roof_obj(t.size)
            mesh = "roof.obj"
        files[f"objects/{name}.urdf"] = model.object_urdf(name, t.size, t.color, mesh)
    return files


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args()
    cell = workcell.load(os.path.join(HERE, "..", "config", "workcell.yaml"))
    stale = []
    for rel, text in generated_files(cell).items():
        path = os.path.join(HERE, rel)
        old = open(path, encoding="utf-8").read() if os.path.exists(path) else None
        if old == text:
            continue
        if args.check:
            stale.append(rel)
        else:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            print(f"wrote urdf/{rel}")
    if stale:
        print("out of date (run urdf/generate.py): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
