"""`rosrun iropro learn_demo FILE.csv [--name N] [--json] [--verify]`: a new action from a
recorded demonstration (docs/LEARNING.md).

The recording is read and its keyframes found here first, so a bad file is refused at once
(exit 2) without any robot. Then, on the running stack when there is one (the action goes into
its database), else on a private headless simulated cell (its database: --db, by default the
core's default one, so the action is there the next time the stack starts): the simulated table
is set as the recording found it, the core learns, and the action, its keyframes and conditions
are printed in English with the report of what was kept and dropped and why.

--verify then moves the object on a fresh simulated cell from another position than the
recorded one to another goal position with the planner's plan, judged on the simulator's
ground truth. With --json the last line on stdout is
  {"action", "arm", "keyframes", "preconditions", "effects",
   "verified": {"from", "to", "object_error_m", "ok"}}  (verified: null without --verify;
   a refusal adds "refusal" and "message").

Exit status: 0 learned (and verified, with --verify); 1 not learned or not verified (the robot
could not re-enact it, the stack failed); 2 refused: a malformed file (file:line: column), a
recording without a grasp, with two arms acting, moving the object twice, or cut off; or the
recorded object not on the table.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

REFUSED = {"malformed", "truncated", "no_grasp", "two_arms", "several_moves", "scene"}
CORE = "/iropro_core/learn_demo"
NEEDED = (CORE, "/iropro_core/list_actions", "/planner/plan", "/tabletop_segmentation/segment")
SIM = ("/sim/load_scene", "/sim/get_ground_truth")


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="learn_demo", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("file", help="the recording (.csv)")
    ap.add_argument("--name", default="", help="the new action's name (default: from the file)")
    ap.add_argument("--json", action="store_true", help="end with one JSON line on stdout")
    ap.add_argument("--verify", action="store_true",
                    help="check the action on a fresh simulated cell, from and to other places")
    ap.add_argument("--from", dest="frm", default="", metavar="POS",
                    help="--verify: where the object starts (default: not the recorded place)")
    ap.add_argument("--to", default="", metavar="POS",
                    help="--verify: the goal position (default: not the recorded one)")
    ap.add_argument("--object-type", default="",
                    help="the object's type (default: from the file name or the gripper)")
    ap.add_argument("--private", action="store_true",
                    help="always use a private simulated cell, even when a stack is running")
    ap.add_argument("--db", default="", help="the private cell's database (default: the "
                                             "core's default, $ROS_HOME/iropro.db)")
    ap.add_argument("--keep-scene", action="store_true",
                    help="do not set the simulated table (the object is already in place)")
    ap.add_argument("--wait", type=float, default=180.0,
                    help="seconds to wait for the stack's services (default 180)")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    # pybullet's C code prints to stdout: keep stdout for the report alone
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    import rospy
    argv = rospy.myargv(sys.argv)[1:] if argv is None else argv
    args = parse_args(argv)
    text = sys.stderr if args.json else out

    def say(line: str) -> None:
        print(f"[learn_demo] {line}", file=text, flush=True)

    def finish(code: int, payload: dict) -> int:
        if args.json:
            out.write(json.dumps(payload) + "\n")
        out.flush()
        return code

    from .. import recording, workcell, yamlio
    from ..core import keyframe_extraction as kx
    from ..kinematics import ArmKinematics
    from .learning import Learner, choose_route, recorded_places, result_json
    kin = {}
    try:
        cell = workcell.load()
        rec = recording.read_csv(args.file)         # a bad file is refused before anything
        kin = {a: ArmKinematics(a) for a in ("left", "right")}
        ext = kx.KeyframeExtractor(cell, kin).extract(rec, args.object_type)
    except recording.RecordingError as exc:
        print(f"learn_demo: refused: {exc}", file=sys.stderr, flush=True)
        return finish(2, result_json(None, refusal=exc.kind, message=str(exc)))
    except yamlio.InputError as exc:
        print(f"learn_demo: {exc}", file=sys.stderr, flush=True)
        return finish(2, result_json(None, refusal="malformed", message=str(exc)))
    for line in ext.report():
        say(line)
    path = os.path.abspath(args.file)
    rec_from, rec_to = recorded_places(ext, cell)
    try:
        frm, to = choose_route(cell, ext.arm, rec_from, rec_to, args.frm, args.to)
    except ValueError as exc:
        print(f"learn_demo: --from/--to: {exc}", file=sys.stderr)
        return finish(2, result_json(ext, refusal="malformed", message=str(exc)))

    from .private_stack import PrivateStack, service_registered
    private = None
    uri = os.environ.get("ROS_MASTER_URI", "http://127.0.0.1:11311")
    running = not args.private and service_registered(uri, CORE)
    try:
        if not running:
            from ..core.store import default_path
            private = PrivateStack(db_path=args.db or default_path())
            private.start(timeout=args.wait, say=say)
        rospy.init_node("learn_demo", anonymous=True, disable_signals=True)
        if private is not None:
            private.wait_for(NEEDED + SIM, timeout=args.wait)
        from .ros_stack import RosStack
        stack = RosStack(cell)
        stack.wait_ready(args.wait)
        learner = Learner(stack, cell, say)
        sim = all(_has_service(s) for s in SIM)
        if sim and not args.keep_scene:
            learner.set_recorded_scene(ext)
        res = learner.learn(path, args.name, args.object_type)
        if not res.success:
            print(f"learn_demo: {'refused' if res.refusal in REFUSED else 'failed'}: "
                  f"{res.message}", file=sys.stderr, flush=True)
            return finish(2 if res.refusal in REFUSED else 1,
                          result_json(ext, res, refusal=res.refusal, message=res.message))
        say(res.message)
        for line in list(res.description) + [f"warning: {w}" for w in res.warnings]:
            say(line)
        verification = None
        if args.verify:
            if not (args.frm or args.to):
                frm, to = _route(cell, ext, res, kin, rec_from, rec_to, (frm, to), say)
            verification = _verify(learner, stack, private, res, ext, frm, to, say, args)
        code = 0 if verification is None or verification.ok else 1
        return finish(code, result_json(ext, res, verification))
    except Exception as exc:              # noqa: BLE001 (the stack failing is said, exit 1)
        print(f"learn_demo: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        return finish(1, result_json(ext, refusal="other", message=str(exc)))
    finally:
        if private is not None:
            private.stop()
        for k in kin.values():
            k.close()


def _route(cell, ext, res, kin, rec_from, rec_to, default, say):
    """The verification's move: the first the arm can do (the execution's own dry run)."""
    from .. import rosmsg
    from .learning import reachable_route
    obj_type = next((p.type for p in res.action.parameters if p.name == "?obj"), ext.object_type)
    route, tried = reachable_route(cell, ext.arm, rosmsg.action_from_msg(res.action), kin,
                                   obj_type, rec_from, rec_to)
    for frm, to, why in tried:
        if why:
            say(f"not checked {frm} -> {to}: {why}")
    if route is None:
        say("the arm reaches no other move with this action: checking the default one anyway")
        return default
    return route


def _has_service(name: str) -> bool:
    import rospy
    try:
        rospy.wait_for_service(name, timeout=2.0)
        return True
    except rospy.ROSException:
        return False


def _verify(learner, stack, private, res, ext, frm, to, say, args):
    """On the private cell when learning ran there (the table is set afresh); otherwise the
    action goes into a private cell of its own (exported, imported) so the running one is not
    disturbed twice."""
    from .learning import Verification
    obj_type = next((p.type for p in res.action.parameters if p.name == "?obj"), ext.object_type)
    if private is not None:
        return learner.verify(res.action.name, obj_type, frm, to)
    bundle = os.path.join(tempfile.mkdtemp(prefix="iropro-learn-"), "learned.json")
    exp = stack.core("export", paths=[bundle], format="json")
    if not exp.success:
        return Verification(frm, to, message=f"export refused: {exp.message}")
    say("verifying on a fresh private simulated cell")
    v = _verify_elsewhere(bundle, res.action.name, obj_type, frm, to, say, args)
    return v


def _verify_elsewhere(bundle, action, obj_type, frm, to, say, args):
    """A private cell in a child process (rospy is bound to this process's master)."""
    import subprocess
    cmd = [sys.executable, "-m", "iropro.scenario.verify_cli", bundle, action, obj_type, frm,
           to, "--wait", str(args.wait)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    for line in r.stderr.splitlines():
        if line.startswith("[learn_demo]"):
            say(line[len("[learn_demo] "):])
    from .learning import Verification
    try:
        d = json.loads(r.stdout.strip().splitlines()[-1])
        return Verification(d["from"], d["to"], d["object_error_m"] if d["object_error_m"]
                            is not None else float("nan"), bool(d["ok"]), d.get("plan", []),
                            d.get("message", ""), execution=d.get("execution", ""))
    except (IndexError, ValueError, KeyError):
        return Verification(frm, to, message=f"the private cell failed: {r.stderr[-500:]}")


if __name__ == "__main__":
    sys.exit(main())
