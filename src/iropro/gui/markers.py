"""visualization_msgs for the GUI: the drag markers, object boxes, table pads, the menu button
and the text panels. Pure message builders (no master needed); node.py publishes them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Sequence, Tuple

from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import (InteractiveMarker, InteractiveMarkerControl, Marker,
                                    MarkerArray)

from ..domain import Landmark
from .panels import Panel

UNKNOWN_COLOR = (0.6, 0.6, 0.6)
POSITION_COLOR = (0.92, 0.92, 0.92)
GRIPPER_COLORS = {"claw": (0.95, 0.75, 0.2), "suction": (0.3, 0.8, 0.95)}
MAIN_MENU = "main_menu"


def gripper_name(arm: str) -> str:
    return f"gripper_{arm}"


def object_name(name: str) -> str:
    return f"object_{name}"


def position_name(name: str) -> str:
    return f"position_{name}"


def marker_kind(marker_name: str) -> Tuple[str, str]:
    """('gripper', 'left'), ('object', 'obj1'), ('position', 'posA'), ('main', '')."""
    if marker_name == MAIN_MENU:
        return "main", ""
    for kind in ("gripper", "object", "position"):
        if marker_name.startswith(kind + "_"):
            return kind, marker_name[len(kind) + 1:]
    return "", marker_name


# ---- small builders -----------------------------------------------------------------------
def quaternion(q: Sequence[float]) -> Quaternion:
    """A unit quaternion (rviz warns about unnormalised ones)."""
    n = math.sqrt(sum(v * v for v in q)) or 1.0
    return Quaternion(q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def pose(position: Sequence[float], orientation: Sequence[float] = (0, 0, 0, 1)) -> Pose:
    p = Pose()
    p.position = Point(*position)
    p.orientation = quaternion(orientation)
    return p


def color(rgb: Sequence[float], alpha: float = 1.0) -> ColorRGBA:
    return ColorRGBA(rgb[0], rgb[1], rgb[2], alpha if len(rgb) < 4 else rgb[3] * alpha)


def shape(kind: int, size: Sequence[float], rgb, alpha: float = 1.0,
          offset: Sequence[float] = (0, 0, 0)) -> Marker:
    m = Marker()
    m.type = kind
    m.scale = Vector3(*size)
    m.color = color(rgb, alpha)
    m.pose = pose(offset)
    return m


def text(words: str, height: float, rgb, offset: Sequence[float] = (0, 0, 0)) -> Marker:
    m = Marker()
    m.type = Marker.TEXT_VIEW_FACING
    m.text = words
    m.scale.z = height
    m.color = color(rgb)
    m.pose = pose(offset)
    return m


def _axis_controls(scale: float) -> List[InteractiveMarkerControl]:
    """Move and rotate along each axis of the marker (the 6-DoF drag of the tutorials)."""
    out = []
    for axis, q in (("x", (1, 0, 0, 1)), ("y", (0, 0, 1, 1)), ("z", (0, 1, 0, 1))):
        for mode, verb in ((InteractiveMarkerControl.MOVE_AXIS, "move"),
                           (InteractiveMarkerControl.ROTATE_AXIS, "rotate")):
            c = InteractiveMarkerControl()
            c.name = f"{verb}_{axis}"
            c.orientation = quaternion(q)
            c.interaction_mode = mode
            out.append(c)
    return out


def _menu_control(markers: Iterable[Marker], name: str = "menu") -> InteractiveMarkerControl:
    c = InteractiveMarkerControl()
    c.name = name
    c.interaction_mode = InteractiveMarkerControl.MENU
    c.always_visible = True
    c.markers.extend(markers)
    return c


# ---- the markers ----------------------------------------------------------------------------
def gripper_marker(arm: str, gripper: str, position, orientation, frame: str = "base",
                   scale: float = 0.2, relaxed: bool = False) -> InteractiveMarker:
    """A 6-DoF drag handle at the gripper's tool frame; its body opens the gripper menu."""
    im = InteractiveMarker()
    im.header.frame_id = frame
    im.name = gripper_name(arm)
    im.description = f"{arm} gripper ({'suction' if gripper == 'suction' else 'claw'}): " + \
        ("relaxed, drag it" if relaxed else "held (menu > Relax arm)")
    im.scale = scale
    im.pose = pose(position, orientation)
    rgb = GRIPPER_COLORS.get(gripper, (0.8, 0.8, 0.8))
    alpha = 0.85 if relaxed else 0.45
    if gripper == "suction":
        body = [shape(Marker.CYLINDER, (0.045, 0.045, 0.05), rgb, alpha, (0, 0, -0.025))]
    else:
        body = [shape(Marker.CUBE, (0.03, 0.09, 0.025), rgb, alpha, (0, 0, -0.06)),
                shape(Marker.CUBE, (0.012, 0.012, 0.05), rgb, alpha, (0, 0.03, -0.025)),
                shape(Marker.CUBE, (0.012, 0.012, 0.05), rgb, alpha, (0, -0.03, -0.025))]
    im.controls.append(_menu_control(body, "body"))
    im.controls.extend(_axis_controls(scale))
    return im


def object_marker(lm: Landmark, rgb, label_height: float = 0.045) -> InteractiveMarker:
    """The detected box in its type's colour, named, with the object menu."""
    im = InteractiveMarker()
    im.header.frame_id = lm.frame or "base"
    im.name = object_name(lm.name)
    im.description = ""
    im.scale = max(lm.size) * 1.5 if any(lm.size) else 0.1
    im.pose = pose(lm.position, lm.orientation)
    size = tuple(max(v, 0.005) for v in lm.size)
    box = shape(Marker.CUBE, size, rgb, 0.8)
    label = text(f"{lm.name} ({lm.type})", label_height, (1, 1, 1),
                 (0, 0, size[2] / 2.0 + 0.035))
    im.controls.append(_menu_control([box, label]))
    return im


def position_marker(lm: Landmark, label_height: float = 0.04) -> InteractiveMarker:
    """A table position: a flat pad with its name beside it."""
    im = InteractiveMarker()
    im.header.frame_id = lm.frame or "base"
    im.name = position_name(lm.name)
    im.scale = 0.08
    im.pose = pose(lm.position)
    sx, sy, sz = (max(v, 0.004) for v in lm.size)
    pad = shape(Marker.CUBE, (sx * 1.4, sy * 1.4, sz), POSITION_COLOR, 0.7)
    label = text(lm.name, label_height, (0.95, 0.95, 0.6), (sx * 0.9 + 0.03, 0, 0.01))
    im.controls.append(_menu_control([pad, label]))
    return im


def main_menu_marker(position, frame: str = "base", title: str = "iRoPro menu",
                     hint: str = "click for the menu") -> InteractiveMarker:
    """The one button beside the robot that holds the whole loop's menu."""
    im = InteractiveMarker()
    im.header.frame_id = frame
    im.name = MAIN_MENU
    im.scale = 0.2
    im.pose = pose(position)
    button = shape(Marker.CYLINDER, (0.14, 0.14, 0.04), (0.2, 0.55, 0.95), 0.95)
    ring = shape(Marker.CYLINDER, (0.17, 0.17, 0.02), (0.95, 0.95, 0.95), 0.9, (0, 0, -0.02))
    label = text(title, 0.06, (1, 1, 1), (0, 0, 0.10))
    sub = text(hint, 0.035, (0.8, 0.9, 1.0), (0, 0, 0.05))
    im.controls.append(_menu_control([button, ring, label, sub]))
    return im


# ---- text panels ----------------------------------------------------------------------------
@dataclass
class PanelLayout:
    """Where panels go (in `frame`) and how big text is. Each column has a top; its panels are
    stacked downwards one after the other, so a longer panel pushes the next one down instead
    of running into it. Text faces the viewer wherever the camera is."""

    frame: str = "base"
    text_height: float = 0.052
    line_spacing: float = 1.28
    focus_scale: float = 1.1
    gap: float = 0.06
    columns: Dict[str, Tuple[float, float, float]] = field(default_factory=lambda: {
        "top": (0.0, 0.0, 1.5),          # the status line, above the robot
        "left": (-0.1, -1.6, 1.2),       # the action side: action model / perception
        "right": (-0.1, 1.6, 1.2),       # the problem and its plan
    })
    column_of: Dict[str, str] = field(default_factory=lambda: {
        "status": "top", "action model": "left", "perception": "left",
        "problem": "right", "plan": "right"})


def panel_markers(panels: Sequence[Panel], layout: PanelLayout, stamp=None) -> MarkerArray:
    """One TEXT_VIEW_FACING marker per line (so each line has its own colour), after a
    DELETEALL so lines of a panel that got shorter disappear."""
    out = MarkerArray()
    clear = Marker()
    clear.action = Marker.DELETEALL
    clear.header.frame_id = layout.frame
    out.markers.append(clear)
    tops = {name: list(xyz) for name, xyz in layout.columns.items()}
    for panel in panels:
        col = tops.get(layout.column_of.get(panel.name, ""))
        if col is None:
            continue
        x, y, z = col
        size = layout.text_height * (layout.focus_scale if panel.focused else 1.0)
        for i, line in enumerate(panel.lines):
            h = size * line.scale
            m = text(line.text or " ", h, line.color, (x, y, z))
            m.header.frame_id = layout.frame
            if stamp is not None:
                m.header.stamp = stamp
            m.ns = panel.name
            m.id = i
            m.action = Marker.ADD
            out.markers.append(m)
            z -= h * layout.line_spacing
        col[2] = z - layout.gap
    return out
