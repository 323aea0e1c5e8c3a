#!/usr/bin/env python3
"""Count test cases in JUnit XML files (pytest, gtest, rostest) and print `N passed, N failed`.

Usage: test_summary.py RESULTS_DIR   (exit 1 when anything failed or nothing ran)
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        yield ("<unreadable>", os.path.basename(path), f"cannot parse {path}: {exc}")
        return
    suites = [root] if root.tag == "testsuite" else list(root.iter("testsuite"))
    bad_cases = 0
    for case in root.iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            bad_cases += 1
        name = f"{case.get('classname', '')}.{case.get('name', '')}".strip(".")
        bad = case.find("failure")
        if bad is None:
            bad = case.find("error")
        if case.find("skipped") is not None and bad is None:
            yield ("skipped", name, "")
        elif bad is not None:
            yield ("failed", name, (bad.get("message") or bad.text or "").strip()[:300])
        else:
            yield ("passed", name, "")
    # A runner that crashed before its first test case (rosunit, gtest) still reports errors
    # on the suite: count them, or a broken test would read as "nothing failed".
    declared = sum(int(s.get("errors", 0) or 0) + int(s.get("failures", 0) or 0) for s in suites)
    for _ in range(max(0, declared - bad_cases)):
        yield ("failed", os.path.basename(path),
               "the test runner reported an error outside any test case "
               "(did the test script start?)")


def main():
    root = sys.argv[1]
    files = sorted(glob.glob(os.path.join(root, "**", "*.xml"), recursive=True))
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    failures = []
    for f in files:
        per = {"passed": 0, "failed": 0, "skipped": 0}
        for status, name, why in cases(f):
            if status == "<unreadable>":
                status = "failed"
            per[status] += 1
            if status == "failed":
                failures.append((os.path.basename(f), name, why))
        for k in counts:
            counts[k] += per[k]
        print(f"  {os.path.relpath(f, root):60s} {per['passed']:4d} passed "
              f"{per['failed']:3d} failed"
              + (f" {per['skipped']} skipped" if per["skipped"] else ""))
    for f, name, why in failures:
        print(f"  FAILED {f}: {name}: {why.splitlines()[0] if why else ''}")
    skipped = f", {counts['skipped']} skipped" if counts["skipped"] else ""
    print(f"{counts['passed']} passed, {counts['failed']} failed{skipped}")
    total = counts["passed"] + counts["failed"]
    return 0 if counts["failed"] == 0 and total > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
