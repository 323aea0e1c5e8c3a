"""URDF text for our simplified Baxter, the work-cell table and the three object types.

Written from /work/shared/baxter-kinematics.md (numbers only): the kinematic tree is exact, the
shapes are primitives. One generator serves two uses, so they cannot drift apart:
  * urdf/generate writes the committed files (urdf/baxter.urdf, urdf/workcell.urdf, urdf/objects/);
  * the simulator builds the table and objects from whatever workcell file it was given.
A test checks that the committed files equal what this module generates today.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple
from xml.sax.saxutils import quoteattr

H = math.pi / 2.0

# -------------------------------------------------------------------------------------------
# Numbers from baxter-kinematics.md
# -------------------------------------------------------------------------------------------
# §4: arm joints, identical for both sides below the mount: (name, parent, child, xyz, rpy,
# lower, upper, effort, velocity).
ARM_JOINTS = [
    ("s0", "arm_mount", "upper_shoulder", (0.055695, 0, 0.011038), (0, 0, 0),
     -1.70168, 1.70168, 50.0, 1.5),
    ("s1", "upper_shoulder", "lower_shoulder", (0.069, 0, 0.27035), (-H, 0, 0),
     -2.147, 1.047, 50.0, 1.5),
    ("e0", "lower_shoulder", "upper_elbow", (0.102, 0, 0), (H, 0, H),
     -3.05418, 3.05418, 50.0, 1.5),
    ("e1", "upper_elbow", "lower_elbow", (0.069, 0, 0.26242), (-H, -H, 0),
     -0.05, 2.618, 50.0, 1.5),
    ("w0", "lower_elbow", "upper_forearm", (0.10359, 0, 0), (H, 0, H),
     -3.059, 3.059, 15.0, 4.0),
    ("w1", "upper_forearm", "lower_forearm", (0.01, 0, 0.2707), (-H, -H, 0),
     -1.5708, 2.094, 15.0, 4.0),
    ("w2", "lower_forearm", "wrist", (0.115975, 0, 0), (H, 0, H),
     -3.059, 3.059, 15.0, 4.0),
]
ARM_JOINT_ORDER = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"]

# §4c: mass, COM and collision cylinders (radius, length, centre z) per link; extra cylinders
# stand for the visual-only frames (upper_elbow_visual, upper_forearm_visual), re-expressed in
# the link's own frame (their frames sit 0.005 further / 0.01559 nearer along the link's z).
ARM_LINKS = {
    "upper_shoulder": (5.70044, (0.01783, 0.00086, 0.19127), [(0.06, 0.2722, 0.1361)]),
    "lower_shoulder": (3.22698, (0.06845, 0.00269, -0.00529), [(0.06, 0.12, 0.0)]),
    "upper_elbow": (4.31272, (-0.00276, 0.00132, 0.18086),
                    [(0.06, 0.107, -0.0535), (0.06, 0.273, 0.005 + 0.1365)]),
    "lower_elbow": (2.07206, (0.02611, 0.00159, -0.01117), [(0.06, 0.10, 0.0)]),
    "upper_forearm": (2.24665, (-0.00168, 0.0046, 0.13952),
                      [(0.06, 0.088, -0.044), (0.06, 0.272, 0.136 - 0.01559)]),
    "lower_forearm": (1.60979, (0.06041, 0.00697, 0.006), [(0.06, 0.10, 0.0)]),
    "wrist": (0.35093, (0.00198, 0.00125, 0.01855), [(0.06, 0.165, 0.0)]),
    "hand": (0.19125, (0.01093, 0.00042, -0.01532), [(0.04, 0.0464, -0.0232)]),
}
HAND_OFFSET = 0.11355                     # wrist -> hand along z
MOUNT_XYZ = (0.024645, 0.219645, 0.118588)  # torso -> left_arm_mount (right: y negated)
MOUNT_YAW = 0.7854

# §5a: electric claw with extended narrow fingers, basic soft tips, inner grasp.
CLAW_BASE_OFFSET = 0.025                  # hand -> gripper_base
CLAW_FINGER_LENGTH = 0.1127
CLAW_ENDPOINT = CLAW_FINGER_LENGTH + 0.02  # gripper_base -> gripper (0.1327; hand total 0.1577)
# The finger slot sets the jaw's range. baxter-kinematics.md names slot 4 for iRoPro's claw
# (tips 5.35 .. 9.52 cm apart), but the recorded demonstrations hold a roof at 9 .. 21 % open
# (median 13 %): slot 4 cannot give that for either width of a roof (6.7 cm would read 32 %,
# 4 cm does not fit), while slot 3 (3.45 .. 7.62 cm) reads 13 % on the roof's 4 cm. We model
# slot 3; docs/SIMULATOR.md gives the numbers.
CLAW_SLOT = 3
CLAW_FINGER_Y = (CLAW_SLOT - 1) * 0.0095 - 0.011   # finger joint origin, +y left / -y right
CLAW_FINGER_Z = 0.02
CLAW_TRAVEL = 0.020833                    # per finger, 0 = closed, +travel = open
CLAW_LATERAL = 0.01725                    # narrow finger: the finger box sits this far outwards
CLAW_TIP = (0.016, 0.007, 0.037)          # basic soft tip box
CLAW_TIP_INSET = 0.0045                   # tip box centre: this far inwards of the finger line
CLAW_TIP_DROP = 0.015                     # ... and this far below the finger end
# Gap between the two tip pads at 0 % and 100 %: the inner tip face sits at
# finger_y + travel + lateral - inset - tip_half_width on each side.
CLAW_TIP_INNER = CLAW_FINGER_Y + CLAW_LATERAL - CLAW_TIP_INSET - CLAW_TIP[1] / 2.0
CLAW_GAP_CLOSED = 2.0 * CLAW_TIP_INNER                      # 0.0345 (slot 3)
CLAW_GAP_OPEN = 2.0 * (CLAW_TIP_INNER + CLAW_TRAVEL)        # 0.0762

# §5b: vacuum gripper with cup: gripper_base at the hand, endpoint 0.08 further.
VACUUM_ENDPOINT = 0.08
VACUUM_RADIUS = 0.02
VACUUM_CUP_RADIUS = 0.024

# §2: head and fixed torso frames.
HEAD_PAN = ((0.06, 0, 0.686), -1.3963, 1.3963)

BAXTER_RED = (0.62, 0.06, 0.06, 1.0)
DARK = (0.16, 0.16, 0.17, 1.0)
SILVER = (0.72, 0.72, 0.74, 1.0)
BLACK = (0.05, 0.05, 0.05, 1.0)
FRAME_MASS = 1e-3                         # kg, for links that are only frames
COLOR_NAMES = {BAXTER_RED: "baxter_red", DARK: "dark_grey", SILVER: "silver", BLACK: "black"}


# -------------------------------------------------------------------------------------------
# A tiny URDF writer
# -------------------------------------------------------------------------------------------
def _f(v):
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _vec(v):
    return " ".join(_f(x) for x in v)


def box(size):
    return f'<box size="{_vec(size)}"/>'


def cylinder(radius, length):
    return f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>'


def mesh(filename, scale=(1, 1, 1)):
    return f'<mesh filename={quoteattr(filename)} scale="{_vec(scale)}"/>'


class Shape:
    """One geometry placed in a link, used as visual, collision or both."""

    def __init__(self, geometry, xyz=(0, 0, 0), rpy=(0, 0, 0), color=None, visual=True,
                 collision=True, name=None):
        self.geometry, self.xyz, self.rpy, self.color = geometry, xyz, rpy, color
        self.visual, self.collision, self.name = visual, collision, name


class Urdf:
    """Accumulates links and joints, then prints them in a stable order."""

    def __init__(self, name):
        self.name = name
        self.parts: List[str] = []
        self.materials = {}

    def _material(self, color):
        key = tuple(round(c, 4) for c in color)
        if key not in self.materials:
            self.materials[key] = COLOR_NAMES.get(key, "rgb_" + "_".join(
                f"{int(round(c * 255)):02x}" for c in key[:3]))
        return self.materials[key]

    def link(self, name, shapes: Sequence[Shape] = (), mass=None, com=(0, 0, 0), inertia=None,
             root=False):
        out = [f'  <link name="{name}">']
        if mass is None:
            # A bare frame: without an inertial, pybullet would give it 1 kg.
            mass, inertia = FRAME_MASS, (1e-9, 1e-9, 1e-9)
        ixx, iyy, izz = inertia if inertia is not None else (1e-4 * mass,) * 3
        if not root:      # KDL (robot_state_publisher) refuses a root link with an inertia
            out += ['    <inertial>', f'      <origin xyz="{_vec(com)}" rpy="0 0 0"/>',
                    f'      <mass value="{_f(mass)}"/>',
                    f'      <inertia ixx="{ixx:.3e}" ixy="0" ixz="0" iyy="{iyy:.3e}" iyz="0" '
                    f'izz="{izz:.3e}"/>',
                    '    </inertial>']
        for s in shapes:
            origin = f'<origin xyz="{_vec(s.xyz)}" rpy="{_vec(s.rpy)}"/>'
            if s.visual:
                named = f' name="{s.name}"' if s.name else ""
                out += [f'    <visual{named}>', f'      {origin}',
                        f'      <geometry>{s.geometry}</geometry>']
                if s.color is not None:
                    out.append(f'      <material name="{self._material(s.color)}"/>')
                out.append('    </visual>')
            if s.collision:
                out += ['    <collision>', f'      {origin}',
                        f'      <geometry>{s.geometry}</geometry>', '    </collision>']
        out.append('  </link>')
        self.parts.append("\n".join(out))

    def joint(self, name, kind, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=None,
              limits=None, damping=None):
        out = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/>',
               f'    <child link="{child}"/>', f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>']
        if axis is not None:
            out.append(f'    <axis xyz="{_vec(axis)}"/>')
        if limits is not None:
            lo, hi, effort, vel = limits
            out.append(f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="{_f(effort)}" '
                       f'velocity="{_f(vel)}"/>')
        if damping is not None:
            out.append(f'    <dynamics damping="{_f(damping)}" friction="0"/>')
        out.append('  </joint>')
        self.parts.append("\n".join(out))

    def text(self, comment=""):
        head = ['<?xml version="1.0"?>']
        if comment:
            head.append("<!-- " + comment.replace("--", "-") + " -->")
        head.append(f'<robot name="{self.name}">')
        mats = [f'  <material name="{n}"><color rgba="{_vec(c)}"/></material>'
                for c, n in self.materials.items()]
        return "\n".join(head + mats + self.parts + ["</robot>", ""])


def box_inertia(mass, size):
    x, y, z = size
    return (mass * (y * y + z * z) / 12.0, mass * (x * x + z * z) / 12.0,
            mass * (x * x + y * y) / 12.0)


def cyl_rpy_along(axis):
    """rpy that turns a URDF cylinder (along z) to lie along x or y."""
    return {"x": (0, H, 0), "y": (H, 0, 0), "z": (0, 0, 0)}[axis]


# -------------------------------------------------------------------------------------------
# The robot
# -------------------------------------------------------------------------------------------
def baxter_urdf() -> str:
    u = Urdf("baxter")
    u.link("base", root=True)
    # Torso and pedestal: only a rough envelope, kept behind the Kinect (which sits at
    # x 0.189, z 0.775 in base) so the camera never looks out through the robot's own body.
    u.link("torso", [
        Shape(box((0.26, 0.30, 0.62)), (-0.06, 0, 0.27), color=DARK),
        Shape(box((0.20, 0.44, 0.14)), (-0.04, 0, 0.12), color=BAXTER_RED),
        Shape(cylinder(0.085, 0.01), (0.0947, 0, 0.817), color=DARK, collision=False,
              name="sonar_ring"),
    ], mass=35.34, com=(-0.05, 0, 0.3), inertia=(1.8, 1.8, 0.6))
    u.joint("torso_t0", "fixed", "base", "torso")
    u.link("pedestal", [
        Shape(cylinder(0.14, 0.78), (-0.05, 0, -0.45), color=DARK),
        Shape(box((0.75, 0.72, 0.08)), (-0.05, 0, -0.884), color=DARK),
    ], mass=60.86, com=(-0.05, 0, -0.6), inertia=(5.0, 5.0, 3.0))
    u.joint("pedestal_fixed", "fixed", "torso", "pedestal")

    # Head (§2)
    u.link("head", [Shape(box((0.15, 0.15, 0.10)), (0, 0, 0.0), color=DARK)],
           mass=0.548, inertia=(0.002, 0.002, 0.002))
    xyz, lo, hi = HEAD_PAN
    u.joint("head_pan", "revolute", "torso", "head", xyz, (0, 0, 0), (0, 0, 1),
            (lo, hi, 50000, 10000))
    u.link("screen", [Shape(box((0.26, 0.19, 0.02)), (0, 0, -0.01), color=BLACK)],
           mass=0.44, inertia=(0.002, 0.002, 0.002))
    u.joint("head_nod", "fixed", "head", "screen", (0.1227, 0, 0), (1.75057, 0, H))
    u.link("display", [Shape(box((0.218, 0.16, 0.001)), (0, 0, 0), (0.2618, 0, 0),
                             color=(0.1, 0.3, 0.5, 1.0), collision=False)])
    u.joint("display_joint", "fixed", "screen", "display", (0, -0.016, 0))
    u.link("head_camera")
    u.joint("head_camera", "fixed", "head", "head_camera", (0.12839, 0, 0.06368), (1.75057, 0, H))
    u.link("sonar_ring")
    u.joint("sonar_s0", "fixed", "torso", "sonar_ring", (0.0947, 0, 0.817))
    u.link("left_torso_itb")
    u.joint("left_torso_itb_fixed", "fixed", "torso", "left_torso_itb",
            (-0.08897, 0.15593, 0.389125), (-H, 3.1415, 0))
    u.link("right_torso_itb")
    u.joint("right_torso_itb_fixed", "fixed", "torso", "right_torso_itb",
            (-0.08897, -0.15593, 0.389125), (H, 0, 0))

    for side in ("left", "right"):
        _arm(u, side)
    _claw(u, "left")
    _vacuum(u, "right")
    return u.text("iropro's simplified Baxter, generated by urdf/generate from "
                  "iropro.sim.model; numbers from baxter-kinematics.md. Do not edit by hand.")


def _arm(u: Urdf, side):
    sign = 1.0 if side == "left" else -1.0
    u.link(f"{side}_arm_mount")
    x, y, z = MOUNT_XYZ
    u.joint(f"{side}_torso_arm_mount", "fixed", "torso", f"{side}_arm_mount", (x, sign * y, z),
            (0, 0, sign * MOUNT_YAW))
    for name, parent, child, xyz, rpy, lo, hi, effort, vel in ARM_JOINTS:
        mass, com, cyls = ARM_LINKS[child]
        color = BAXTER_RED if child in ("upper_shoulder", "upper_elbow", "upper_forearm") else DARK
        shapes = [Shape(cylinder(r, length), (0, 0, cz), color=color) for r, length, cz in cyls]
        u.link(f"{side}_{child}", shapes, mass=mass, com=com,
               inertia=(0.02 * mass, 0.02 * mass, 0.01 * mass))
        u.joint(f"{side}_{name}", "revolute", f"{side}_{parent}", f"{side}_{child}", xyz, rpy,
                (0, 0, 1), (lo, hi, effort, vel), damping=0.7)
    mass, com, cyls = ARM_LINKS["hand"]
    u.link(f"{side}_hand", [Shape(cylinder(r, length), (0, 0, cz), color=SILVER)
                            for r, length, cz in cyls], mass=mass, com=com,
           inertia=(2e-4, 2e-4, 2e-4))
    u.joint(f"{side}_hand", "fixed", f"{side}_wrist", f"{side}_hand", (0, 0, HAND_OFFSET))
    # §4a: hand-mounted sensor frames
    for child, xyz, rpy in (("hand_camera", (0.03825, 0.012, 0.015355), (0, 0, -1.5708)),
                            ("hand_camera_axis", (0.03825, 0.012, 0.015355), (0, 0, 0)),
                            ("hand_range", (0.032, -0.020245, 0.0288), (0, -H, -H)),
                            ("hand_accelerometer", (0.00198, 0.000133, -0.0146), (0, 0, 0))):
        u.link(f"{side}_{child}")
        u.joint(f"{side}_{child}", "fixed", f"{side}_hand", f"{side}_{child}", xyz, rpy)


def claw_finger_joint_names(side="left"):
    g = side[0]
    return [f"{g}_gripper_l_finger_joint", f"{g}_gripper_r_finger_joint"]


def claw_finger_boxes(percent_open: float):
    """The claw's finger shapes (bar, knuckle, soft tip of each finger) as (centre, size) boxes
    in the tool frame (`left_gripper`: z along the fingers, y across the jaw), at an opening in
    percent. The same boxes as the URDF's collision shapes: what touches the table first."""
    travel = CLAW_TRAVEL * min(max(float(percent_open), 0.0), 100.0) / 100.0
    out = []
    for reflect in (1.0, -1.0):
        y0, z0 = reflect * (CLAW_FINGER_Y + travel), CLAW_FINGER_Z - CLAW_ENDPOINT
        tip_z = CLAW_FINGER_LENGTH - CLAW_TIP_DROP
        for centre, size in (
                ((0, reflect * CLAW_LATERAL, 0.0615), (0.01, 0.0135, CLAW_FINGER_LENGTH)),
                ((-0.005 * reflect, -0.003 * reflect, 0.0083),
                 (0.01, CLAW_LATERAL + 0.03275, 0.017)),
                ((0, reflect * (CLAW_LATERAL - CLAW_TIP_INSET), tip_z), CLAW_TIP)):
            out.append(((centre[0], y0 + centre[1], z0 + centre[2]), size))
    return out


def box_corners(centre, size):
    """The 8 corners of an axis-aligned box (in its own frame)."""
    return [tuple(c + s * h / 2.0 for c, s, h in zip(centre, signs, size))
            for signs in ((sx, sy, sz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1))]


def _claw(u: Urdf, side):
    g = side[0]
    u.link(f"{side}_gripper_base", [
        Shape(cylinder(0.029, 0.10), (0, 0, 0), (-H, math.pi, 0), color=DARK),
    ], mass=0.3, inertia=(3e-4, 3e-4, 3e-4))
    u.joint(f"{side}_gripper_base_fixed", "fixed", f"{side}_hand", f"{side}_gripper_base",
            (0, 0, CLAW_BASE_OFFSET))
    for finger, reflect in (("l", 1.0), ("r", -1.0)):
        tip_z = CLAW_FINGER_LENGTH - CLAW_TIP_DROP
        shapes = [
            # finger bar, knuckle, soft tip (the tip is part of the finger link here)
            Shape(box((0.01, 0.0135, CLAW_FINGER_LENGTH)), (0, reflect * CLAW_LATERAL, 0.0615),
                  color=SILVER),
            Shape(box((0.01, CLAW_LATERAL + 0.03275, 0.017)),
                  (-0.005 * reflect, -0.003 * reflect, 0.0083), color=SILVER),
            Shape(box(CLAW_TIP), (0, reflect * (CLAW_LATERAL - CLAW_TIP_INSET), tip_z),
                  color=BLACK),
        ]
        u.link(f"{g}_gripper_{finger}_finger", shapes, mass=0.03, com=(0, reflect * 0.01, 0.06),
               inertia=(3e-5, 3e-5, 1e-5))
        lo, hi = (0.0, CLAW_TRAVEL) if reflect > 0 else (-CLAW_TRAVEL, 0.0)
        u.joint(f"{g}_gripper_{finger}_finger_joint", "prismatic", f"{side}_gripper_base",
                f"{g}_gripper_{finger}_finger", (0, reflect * CLAW_FINGER_Y, CLAW_FINGER_Z),
                axis=(0, 1, 0), limits=(lo, hi, 20.0, 5.0), damping=0.7)
    u.link(f"{side}_gripper")
    u.joint(f"{side}_endpoint", "fixed", f"{side}_gripper_base", f"{side}_gripper",
            (0, 0, CLAW_ENDPOINT))


def _vacuum(u: Urdf, side):
    u.link(f"{side}_gripper_base", [
        Shape(cylinder(VACUUM_RADIUS, 0.06), (0, 0, 0.03), color=DARK),
        Shape(cylinder(VACUUM_CUP_RADIUS, 0.02), (0, 0, VACUUM_ENDPOINT - 0.01),
              color=BLACK),  # cup
    ], mass=0.3, com=(0, 0, 0.04), inertia=(2e-4, 2e-4, 1e-4))
    u.joint(f"{side}_gripper_base_fixed", "fixed", f"{side}_hand", f"{side}_gripper_base")
    u.link(f"{side}_gripper")
    u.joint(f"{side}_endpoint", "fixed", f"{side}_gripper_base", f"{side}_gripper",
            (0, 0, VACUUM_ENDPOINT))


# -------------------------------------------------------------------------------------------
# The cell: floor, table with legs, position marks
# -------------------------------------------------------------------------------------------
TABLE_COLOR = (0.76, 0.62, 0.42, 1.0)     # light wood: far from every object colour
PAD_COLOR = (0.95, 0.95, 0.92, 1.0)       # white tape marks
FLOOR_COLOR = (0.42, 0.43, 0.45, 1.0)
FLOOR_Z = -0.93                           # base is 0.93 above the floor (§1)
PAD_THICKNESS = 0.0015                    # drawn as tape, not as a bump objects stand on


def workcell_urdf(cell) -> str:
    """Table top (collision), legs, position marks (visual only) and the floor, in `base`."""
    t = cell.table
    u = Urdf("workcell")
    cx, cy = t.center
    sx, sy = t.size
    top_z = t.height - t.thickness / 2.0
    leg_h = t.height - t.thickness - FLOOR_Z
    shapes = [Shape(box((sx, sy, t.thickness)), (cx, cy, top_z), color=TABLE_COLOR)]
    for dx in (-1, 1):
        for dy in (-1, 1):
            shapes.append(Shape(box((0.05, 0.05, leg_h)),
                                (cx + dx * (sx / 2 - 0.05), cy + dy * (sy / 2 - 0.05),
                                 FLOOR_Z + leg_h / 2), color=TABLE_COLOR))
    px, py, _ = cell.pad_size
    for name, (x, y) in sorted(cell.positions.items()):
        shapes.append(Shape(box((px, py, PAD_THICKNESS)), (x, y, t.height + PAD_THICKNESS / 2),
                            color=PAD_COLOR, collision=False, name=name))
    shapes.append(Shape(box((6.0, 6.0, 0.02)), (0.5, 0, FLOOR_Z - 0.01), color=FLOOR_COLOR))
    u.link("workcell", shapes)
    # (no file path in the text: the committed file must not depend on where the clone is)
    return u.text("the work cell (config/workcell.yaml), generated by iropro.sim.model; "
                  f"table top at z={t.height} in base")


# -------------------------------------------------------------------------------------------
# Objects
# -------------------------------------------------------------------------------------------
OBJECT_DENSITY = 500.0                    # kg/m^3, light wood
ROOF_EAVE_FRACTION = 0.5                  # walls take this part of the height, the gable the rest


def roof_vertices(size) -> List[Tuple[float, float, float]]:
    """A pentagonal prism centred on its box: walls, then a gable whose ridge runs along y.
    The slopes (about 51 degrees for the cell's roof) leave no flat top for a suction cup."""
    x, y, z = (s / 2.0 for s in size)
    eave = -z + 2 * z * ROOF_EAVE_FRACTION
    section = [(-x, -z), (x, -z), (x, eave), (0.0, z), (-x, eave)]
    return [(sx, yy, sz) for yy in (-y, y) for sx, sz in section]


def roof_obj(size) -> str:
    """Wavefront OBJ text of the roof prism (a closed convex mesh, outward faces)."""
    v = roof_vertices(size)
    lines = ["# iropro roof: pentagonal prism, ridge along y (generated by iropro.sim.model)"]
    lines += [f"v {_f(a)} {_f(b)} {_f(c)}" for a, b, c in v]
    # vertices 1-5 at -y, 6-10 at +y (OBJ is 1-based); counter-clockwise seen from outside
    faces = [(1, 2, 3, 4, 5), (10, 9, 8, 7, 6)]
    for i in range(5):
        j = (i + 1) % 5
        faces.append((i + 1, i + 6, j + 6, j + 1))
    lines += ["f " + " ".join(map(str, f)) for f in faces]
    return "\n".join(lines) + "\n"


def object_urdf(type_name, size, color, mesh_path: Optional[str] = None) -> str:
    """One object type. Roofs need mesh_path (the OBJ of roof_obj); the others are boxes."""
    mass = OBJECT_DENSITY * size[0] * size[1] * size[2]
    if type_name == "roof":
        if mesh_path is None:
            raise ValueError("a roof needs the path of its mesh")
        mass *= 0.75
        geometry = mesh(mesh_path)
    else:
        geometry = box(size)
    u = Urdf(type_name)
    u.link("body", [Shape(geometry, color=tuple(color) + (1.0,))], mass=mass,
           inertia=box_inertia(mass, size))
    return u.text(f"iropro object type '{type_name}' {size[0]} x {size[1]} x {size[2]} m, "
                  "generated by iropro.sim.model")
