"""Scenes and stand-ins shared by the core's unit tests.

perceived(): a box as tabletop segmentation reports it (kind object, type unknown, centre and
extents in base), standing on the table or on a pad. The stand-in arm/kinematics are a real (if
simple) robot model: a Cartesian gantry whose joints ARE the tool position plus a wrist yaw, so
IK has one exact answer, limits are real limits, and FK of what execution sends can be checked
against where the keyframe should have put the tool.
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
if os.path.join(ROOT, "src") not in sys.path:
    try:
        import iropro  # noqa: F401
    except ImportError:
        sys.path.insert(0, os.path.join(ROOT, "src"))

from iropro import workcell  # noqa: E402
from iropro.core import geometry  # noqa: E402
from iropro.core.execution import (ArmDriver, Cancelled, GripperDriver, MotionError,  # noqa: E402
                                   PlanExecutor)
from iropro.core.session import TeachingCore  # noqa: E402
from iropro.core.store import Store  # noqa: E402
from iropro.domain import KIND_OBJECT, UNKNOWN_TYPE, Landmark  # noqa: E402

CELL = workcell.load()
SPEED_FRACTION = CELL.speed_fraction
PAD_TOP = CELL.table.height + CELL.pad_size[2]
DOWN = (1.0, 0.0, 0.0, 0.0)     # tool z pointing down (180 deg about x)


def perceived(x, y, size, yaw=0.0, floor=PAD_TOP, name="", color=(0.5, 0.5, 0.5, 1.0)):
    return Landmark(name, KIND_OBJECT, UNKNOWN_TYPE, (x, y, floor + size[2] / 2.0),
                    geometry.yaw_quaternion(yaw), size, color, point_count=500)


def at(pos_name, type_name, yaw=0.0, dx=0.0, dy=0.0, floor=PAD_TOP, swap_xy=False):
    x, y = CELL.positions[pos_name]
    s = CELL.object_types[type_name].size
    if swap_xy:
        s = (s[1], s[0], s[2])
    return perceived(x + dx, y + dy, s, yaw, floor)


class GantryKinematics:
    """joints = (x, y, z, yaw, 0, 0, 0) of the tool, tool pointing down; limits are a box."""

    def __init__(self, lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1),
                 upper=(1.0, 0.9, 0.6, 3.0, 1, 1, 1)):
        self.joint_names = [f"j{i}" for i in range(7)]
        self.lower, self.upper = list(lower), list(upper)
        self.max_velocity = [0.5, 0.5, 0.5, 2.0, 1.0, 1.0, 1.0]
        self.calls = []

    def fk(self, q):
        yaw_q = geometry.yaw_quaternion(q[3])
        # tool orientation = yaw about base z, then pointing down
        from tf import transformations as t
        quat = t.quaternion_multiply(yaw_q, DOWN)
        return (q[0], q[1], q[2]), tuple(quat)

    def ik(self, pos, quat, seed=None, pos_tol=0.0, rot_tol=0.0):
        """Exact, or (pos_tol > 0) the nearest tool position within the limits when that is
        no farther than pos_tol, like iropro.kinematics at the edge of the workspace."""
        self.calls.append((tuple(pos), tuple(quat), tuple(seed or ())))
        from tf import transformations as t
        r = t.quaternion_matrix(quat)
        if r[2, 2] > -0.99:
            raise ValueError("the gantry's tool can only point down")
        yaw = math.atan2(r[1, 0], r[0, 0])
        q = [pos[0], pos[1], pos[2], yaw, 0.0, 0.0, 0.0]
        if pos_tol > 0:
            near = [min(max(v, lo), hi) for v, lo, hi in zip(q[:3], self.lower, self.upper)]
            if math.dist(near, q[:3]) <= pos_tol:
                q[:3] = near
        for i, (lo, hi) in enumerate(zip(self.lower, self.upper)):
            if not lo <= q[i] <= hi:
                raise ValueError(f"joint {i} would be {q[i]:.3f}, outside [{lo}, {hi}]")
        return q


class RecordingArms(ArmDriver):
    """Executes trajectories instantly (the last point becomes the joints) and records them."""

    def __init__(self, start=None, fail_at=None, stop_after=None):
        self.q = {"left": list(start or [0.6, 0.7, 0.1, 0, 0, 0, 0]),
                  "right": list(start or [0.66, -0.7, 0.18, 0, 0, 0, 0])}
        self.trajectories = []
        self.fail_at = fail_at
        self.stop_after = stop_after

    def joints(self, arm):
        return list(self.q[arm])

    def follow(self, arm, joint_names, points, should_stop):
        if self.fail_at is not None and len(self.trajectories) == self.fail_at:
            raise MotionError("path tolerance violated on j2")
        if should_stop():
            raise Cancelled()
        self.trajectories.append((arm, list(joint_names), points))
        self.q[arm] = list(points[-1].positions)
        if self.stop_after is not None and len(self.trajectories) >= self.stop_after:
            self.stop_after = None
            self.stop_flag[0] = True


class RecordingGripper(GripperDriver):
    def __init__(self):
        self.commands = []

    def command(self, arm, command, position):
        self.commands.append((arm, command, position))


def tool_above(lm, height, yaw=0.0):
    """A tool pose `height` above a landmark's top centre, pointing down."""
    from tf import transformations as t
    frame = geometry.landmark_frame(lm)
    top = frame[:3, 3]
    quat = t.quaternion_multiply(geometry.yaw_quaternion(geometry.yaw_of(
        geometry.pose_of(frame)[1]) + yaw), DOWN)
    return (float(top[0]), float(top[1]), float(top[2] + height)), tuple(float(v) for v in quat)


def breadth_first_planner(max_states=20000):
    """A real (small) planner for tests: reads the PDDL text it is given with iropro.pddl and
    searches it breadth first with the product's brute force (iropro.core.brute_force, symbols
    only: the PDDL already carries the reach facts). Answers like /planner/plan: PLAN_FOUND,
    EMPTY_PLAN, UNSOLVABLE, TIME_LIMIT (state budget) or PARSE_ERROR."""
    from iropro import pddl
    from iropro.core import solving as S
    from iropro.core.brute_force import shortest_plan

    def plan(domain_pddl, problem_pddl, time_limit):
        try:
            dom, _ = pddl.read_domain(domain_pddl, "domain")
            prob, _ = pddl.read_problem(problem_pddl, "problem", dom)
        except pddl.PddlError as exc:
            return S.PlannerReply(S.REPLY_PARSE_ERROR, message=str(exc))
        try:
            steps, seen = shortest_plan(dom, prob, max_states=max_states)
        except RuntimeError:
            return S.PlannerReply(S.REPLY_TIME_LIMIT, message="state budget spent",
                                  expanded_states=max_states + 1)
        if steps is None:
            return S.PlannerReply(S.REPLY_UNSOLVABLE, message="search space exhausted",
                                  expanded_states=seen)
        if not steps:
            return S.PlannerReply(S.REPLY_EMPTY_PLAN)
        return S.PlannerReply(S.REPLY_PLAN_FOUND, steps, expanded_states=seen)

    return plan


class TableWorld:
    """A small simulated cell for session tests: boxes on the table, a hand per arm.

    Perception reports each box as segmentation would (unknown type, centre, extents); the hand
    is wherever the test (the "user") or a trajectory puts it; closing the gripper picks the
    box at the tool point, a held box moves with the hand, opening sets it down on the highest
    surface under it. It is the Robot, the ArmDriver and the GripperDriver at once.
    """

    trusts_types = False

    def __init__(self, boxes):
        from tf import transformations as t
        self._t = t
        self.boxes = {}                       # id -> [type, x, y, floor, yaw]
        for i, (type_name, pos_name) in enumerate(boxes):
            x, y = CELL.positions[pos_name]
            self.boxes[f"b{i}"] = [type_name, x, y, PAD_TOP, 0.0]
        self.hand = {"left": [0.6, 0.7, 0.1, 0.0], "right": [0.66, -0.7, 0.18, 0.0]}
        self.held = {}
        self.detections = 0
        self.fail_detect = False

    # Robot
    def landmarks(self):
        out = []
        for bid, (t, x, y, floor, yaw) in self.boxes.items():
            out.append(perceived(x, y, CELL.object_types[t].size, yaw, floor))
        return out

    def detect(self, expected=()):
        from iropro.core.errors import CoreError
        if self.fail_detect:
            raise CoreError("segmentation: no cloud received in 5 s")
        self.detections += 1
        return self.landmarks()

    def tool_pose(self, arm):
        x, y, z, yaw = self.hand[arm]
        quat = self._t.quaternion_multiply(geometry.yaw_quaternion(yaw), DOWN)
        return (x, y, z), tuple(float(v) for v in quat)

    def joints(self, arm):
        return list(self.hand[arm]) + [0.0, 0.0, 0.0]

    def move_hand(self, arm, pose):
        """The user (or the arm) puts the hand at a tool pose; a held box comes along."""
        (x, y, z), quat = pose
        yaw = geometry.yaw_of(self._t.quaternion_multiply(quat, self._t.quaternion_inverse(DOWN)))
        old = self.hand[arm]
        self.hand[arm] = [x, y, z, yaw]
        if arm in self.held:
            b = self.boxes[self.held[arm]]
            b[1] += x - old[0]
            b[2] += y - old[1]
            b[3] += z - old[2]

    def gripper(self, arm, command, position):
        from iropro.core.demonstration import point_to_box_distance
        if command == "close" and arm not in self.held:
            point = self.hand[arm][:3]
            near = sorted((point_to_box_distance(point, lm), bid)
                          for bid, lm in zip(self.boxes, self.landmarks()))
            if near and near[0][0] <= 0.02:
                self.held[arm] = near[0][1]
        elif command == "open" and arm in self.held:
            bid = self.held.pop(arm)
            b = self.boxes[bid]
            floor = PAD_TOP
            for other, (t, x, y, f, _) in self.boxes.items():
                top = f + CELL.object_types[t].size[2]
                if other != bid and abs(x - b[1]) < 0.03 and abs(y - b[2]) < 0.03 and \
                        top <= b[3] + 0.01:
                    floor = max(floor, top)
            b[3] = floor
        return ""

    def holds(self, arm):
        return arm in self.held

    # GripperDriver
    def command(self, arm, command, position):
        self.gripper(arm, command, position)

    def where(self):
        """Ground truth: box type and the position or box it stands on."""
        out = {}
        for bid, (t, x, y, f, _) in self.boxes.items():
            pads = sorted((math.hypot(x - px, y - py), n) for n, (px, py) in CELL.positions.items())
            out[bid] = (t, pads[0][1] if pads[0][0] < 0.01 else None, round(f - PAD_TOP, 3))
        return out


class TableWorldArms(ArmDriver):
    """Runs trajectories on TableWorld through the gantry's forward kinematics."""

    def __init__(self, world, kin):
        self.world, self.kin = world, kin
        self.trajectories = 0

    def joints(self, arm):
        return self.world.joints(arm)

    def follow(self, arm, joint_names, points, should_stop):
        if should_stop():
            raise Cancelled()
        self.trajectories += 1
        self.world.move_hand(arm, self.kin.fk(points[-1].positions))


def make_core(path, world):
    """A whole TeachingCore over the table world, without ROS: the gantry arm on both sides, the
    breadth-first planner and a database at `path` (the GUI and session tests share it)."""
    kin = GantryKinematics()
    vocabulary = CELL.vocabulary()

    def factory(domain):
        return PlanExecutor(domain, vocabulary, {"left": kin, "right": kin},
                            TableWorldArms(world, kin), world, SPEED_FRACTION)
    return TeachingCore(CELL, Store(str(path)), world, breadth_first_planner(), factory)


def ff_binary(name="iropro_ff"):
    """The built planner (or its plan validator) in the workspace's devel space, or None."""
    import shutil
    ws = os.environ.get("IROPRO_WS", os.path.join(ROOT, "ws"))
    for path in (os.path.join(ws, "devel", "lib", "iropro", name), shutil.which(name)):
        if path and os.access(path, os.X_OK):
            return path
    return None


def ff_cli_planner(binary):
    """The real planner (iropro_ff, the binary planner_node wraps) as the core's planner
    callable: PDDL text to files, the CLI's exit code and plan file back to a PlannerReply."""
    import subprocess
    import tempfile

    from iropro.core import solving as S

    def plan(domain_pddl, problem_pddl, time_limit, optimal=False, optimal_time_limit=0.0):
        with tempfile.TemporaryDirectory(prefix="iropro-ff-") as tmp:
            paths = [os.path.join(tmp, n) for n in ("domain.pddl", "problem.pddl", "plan")]
            for p, text in zip(paths, (domain_pddl, problem_pddl)):
                with open(p, "w") as f:
                    f.write(text)
            cmd = [binary, "-o", paths[0], "-f", paths[1], "-t", f"{time_limit:g}", "-m", "512",
                   "--plan-file", paths[2], "-q"]
            if optimal:
                cmd += ["--optimal"] + (["--optimal-time", f"{optimal_time_limit:g}"]
                                        if optimal_time_limit > 0 else [])
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=time_limit + 30)
            lines = (run.stdout + run.stderr).splitlines()
            warnings = [ln for ln in lines if ": warning: " in ln]
            errors = [ln for ln in lines if ": error: " in ln or ln.startswith("error")]
            if run.returncode == 0:
                steps = []
                if os.path.exists(paths[2]):
                    for ln in open(paths[2]):
                        ln = ln.strip()
                        if ln.startswith("(") and not ln.startswith(";"):
                            words = ln.strip("()").split()
                            steps.append((words[0], tuple(words[1:])))
                outcome = S.REPLY_PLAN_FOUND if steps else S.REPLY_EMPTY_PLAN
                reply = S.PlannerReply(outcome, steps, warnings=warnings)
                reply.optimal = bool(optimal and "(proved shortest)" in run.stdout)
                return reply
            if run.returncode == 2:
                return S.PlannerReply(S.REPLY_UNSOLVABLE, message="proved unsolvable",
                                      warnings=warnings)
            if run.returncode == 3:
                memory = any("memory" in ln for ln in lines)
                return S.PlannerReply(S.REPLY_MEMORY_LIMIT if memory else S.REPLY_TIME_LIMIT,
                                      message="; ".join(lines[-2:]), warnings=warnings)
            return S.PlannerReply(S.REPLY_PARSE_ERROR,
                                  message="; ".join(errors or lines[-3:]), warnings=warnings)
    return plan


def ff_planner():
    """Our planner (iropro_ff, built in the catkin workspace) as the solver's planner callable,
    through its command line: what /planner/plan answers, without ROS."""
    binary = ff_binary()
    if binary is None:
        raise RuntimeError("iropro_ff is not built: run tools/build.sh")
    return ff_cli_planner(binary)


# ---- a cell of two gantry arms with limited reach (reach tests) -----------------------------
# the left arm's gantry stops short of posA (y -0.33), the right one's short of posC (y 0.25)
LEFT_GANTRY = dict(lower=(0.3, -0.15, -0.3, -3.0, -1, -1, -1), upper=(1.0, 0.9, 0.6, 3.0, 1, 1, 1))
RIGHT_GANTRY = dict(lower=(0.3, -0.9, -0.3, -3.0, -1, -1, -1), upper=(1.0, 0.1, 0.6, 3.0, 1, 1, 1))


def gantry_move(name, arm, obj_type="object", from_type="element", to_type="element",
                clear=True):
    """A taught top pick-and-place on a gantry arm (the tool points down): the shape of the
    thesis's claw-top and suction-top, keyframes relative to ?obj, ?from and ?to."""
    from iropro.domain import ActionModel, Keyframe, Parameter
    P = __import__("iropro.domain", fromlist=["Predicate"]).Predicate

    def pose(ref, z):
        return Keyframe(arm, "pose", ref, (0.0, 0.0, z), DOWN)
    kfs = [pose("?obj", 0.10), pose("?obj", -0.02),
           Keyframe(arm, "gripper", gripper_command="close"),
           pose("?from", 0.15), pose("?to", 0.15), pose("?to", 0.03),
           Keyframe(arm, "gripper", gripper_command="open", gripper_position=100.0),
           pose("?to", 0.12)]
    pre = [P("on", ("?obj", "?from")), P("clear", ("?to",))]
    if clear:
        pre.append(P("clear", ("?obj",)))
    eff = [P("on", ("?obj", "?to")), P("clear", ("?from",)), P("on", ("?obj", "?from"), True),
           P("clear", ("?to",), True)]
    return ActionModel(name, [Parameter("?obj", obj_type), Parameter("?from", from_type),
                              Parameter("?to", to_type)], pre, eff, arm, kfs)


def table_problem(objects, goal=(), name="p"):
    """A problem as detection makes it: objects (name, type, position or the object under it),
    the cell's positions, on / clear facts and the static facts of the types."""
    from iropro.domain import Predicate, Problem
    prob = Problem(name)
    for lm in CELL.position_landmarks():
        prob.landmarks[lm.name] = lm
        prob.objects[lm.name] = "position"
    for n, t, below in objects:
        size = CELL.object_types[t].size
        if below in CELL.positions:
            x, y = CELL.positions[below]
            z = PAD_TOP
        else:
            b = prob.landmarks[below]
            x, y, z = b.position[0], b.position[1], b.position[2] + b.size[2] / 2.0
        prob.landmarks[n] = Landmark(n, KIND_OBJECT, t, (x, y, z + size[2] / 2.0), size=size)
        prob.objects[n] = t
        prob.init.append(Predicate("on", (n, below)))
    taken = {f.args[1] for f in prob.init}
    prob.init += [Predicate("clear", (n,)) for n in prob.objects if n not in taken]
    prob.init += [f for f, _ in CELL.static_facts(list(prob.landmarks.values()))]
    prob.goal = [Predicate.parse(g) if g.startswith("(") else g for g in goal]
    return prob


class BaxterTable(TableWorld):
    """TableWorld whose hands are Baxter's tool frames (joints -> FK): boxes are (type, x, y,
    yaw) on the table; a trajectory puts the arm at its last point."""

    def __init__(self, kin, boxes):
        super().__init__([])
        self.kin = kin
        self.q = {"left": [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0],
                  "right": [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]}
        for i, (t, x, y, yaw) in enumerate(boxes):
            self.boxes[f"b{i}"] = [t, x, y, PAD_TOP, yaw]
        for arm in self.q:
            self.move_hand(arm, self.kin[arm].fk(self.q[arm]))

    def tool_pose(self, arm):
        p, q = self.kin[arm].fk(self.q[arm])
        return tuple(float(v) for v in p), tuple(float(v) for v in q)

    def joints(self, arm):
        return list(self.q[arm])


class BaxterArms(ArmDriver):
    def __init__(self, world):
        self.world = world
        self.moves = 0

    def joints(self, arm):
        return self.world.joints(arm)

    def follow(self, arm, joint_names, points, should_stop):
        if should_stop():
            raise Cancelled()
        self.moves += 1
        self.world.q[arm] = list(points[-1].positions)
        self.world.move_hand(arm, self.world.kin[arm].fk(self.world.q[arm]))


def baxter_core(path, kin, world, recordings_dirs=()):
    """A TeachingCore over a BaxterTable: Baxter's kinematics for execution and for learning
    from recordings (kin: arm -> iropro.kinematics.ArmKinematics)."""
    vocabulary = CELL.vocabulary()
    arms = BaxterArms(world)

    def factory(domain):
        return PlanExecutor(domain, vocabulary, kin, arms, world, SPEED_FRACTION)
    return TeachingCore(CELL, Store(str(path)), world, breadth_first_planner(), factory,
                        kinematics=lambda: kin, recordings_dirs=recordings_dirs)
