"""Checking one learned action on a fresh private simulated cell (learn_demo --verify's second
half when the action was learned on a running stack): import the exported bundle, keep only
that action, move the object from one position to another through the planner, judge on the
simulator's ground truth. Prints one JSON line (Verification.summary, plan, message).

    python3 -m iropro.scenario.verify_cli BUNDLE.json ACTION OBJECT_TYPE FROM TO [--wait S]
"""
from __future__ import annotations

import argparse
import json
import os
import sys


def main(argv=None) -> int:
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    ap = argparse.ArgumentParser(prog="verify_cli")
    for a in ("bundle", "action", "object_type", "frm", "to"):
        ap.add_argument(a)
    ap.add_argument("--wait", type=float, default=180.0)
    args = ap.parse_args(argv)
    import rospy

    from .. import workcell
    from .learn_cli import NEEDED, SIM
    from .learning import Learner, Verification
    from .private_stack import PrivateStack
    from .ros_stack import RosStack

    def say(line):
        print(f"[learn_demo] {line}", file=sys.stderr, flush=True)
    cell = workcell.load()
    v = Verification(args.frm, args.to)
    with PrivateStack() as private:
        try:
            private.start(timeout=args.wait, say=say)
            rospy.init_node("learn_demo_verify", anonymous=True, disable_signals=True)
            private.wait_for(NEEDED + SIM, timeout=args.wait)
            stack = RosStack(cell)
            stack.wait_ready(args.wait)
            imp = stack.core("import", paths=[args.bundle], format="json", replace=True)
            if not imp.success:
                raise RuntimeError(f"import refused: {imp.message}")
            for other in stack.core("list_actions").names:
                if other != args.action:
                    stack.core("delete_action", action=other)
            v = Learner(stack, cell, say).verify(args.action, args.object_type, args.frm,
                                                 args.to)
        except Exception as exc:          # noqa: BLE001 (reported in the line)
            v.message = f"{type(exc).__name__}: {exc}"
    out.write(json.dumps(dict(v.summary(), plan=v.plan, message=v.message)) + "\n")
    out.flush()
    return 0 if v.ok else 1


if __name__ == "__main__":
    sys.exit(main())
