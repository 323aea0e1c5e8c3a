"""The work cell: table, positions, object types, type hierarchy, predicates, stacking rules.

One loader for every node, so the simulator, perception defaults, the teaching core and the GUI
agree on where posA is and how big a cube is. A broken file is refused with file:line: field.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

from . import package_path, yamlio
from .domain import (KIND_POSITION, Landmark, Predicate, PredicateDef, TypeHierarchy,
                     Vocabulary, DomainError)

DEFAULT_PATH = package_path("config", "workcell.yaml")


@dataclass(frozen=True)
class ObjectType:
    name: str
    size: Tuple[float, float, float]
    color: Tuple[float, float, float]
    properties: Tuple[str, ...]
    shape: str = "box"        # box, or gable (a roof: no flat top, a ridge along its y)


SHAPES = ("box", "gable")


@dataclass(frozen=True)
class Table:
    height: float
    center: Tuple[float, float]
    size: Tuple[float, float]
    thickness: float


@dataclass(frozen=True)
class Arm:
    name: str
    gripper: str              # claw or suction
    tool_frame: str
    start_position: Tuple[float, float, float]


class Workcell:
    def __init__(self, source, frame, table, pad_size, positions, types, object_types,
                 position_properties, predicates, stacking, perception, camera, arms,
                 speed_fraction):
        self.source = source
        self.frame: str = frame
        self.table: Table = table
        self.pad_size: Tuple[float, float, float] = pad_size
        self.positions: Dict[str, Tuple[float, float]] = positions
        self.types: TypeHierarchy = types
        self.object_types: Dict[str, ObjectType] = object_types
        self.position_properties: Tuple[str, ...] = position_properties
        self.predicates: Dict[str, PredicateDef] = predicates
        self.stacking: Dict[str, Tuple[str, ...]] = stacking
        self.perception: Dict[str, object] = perception
        self.camera: Dict[str, object] = camera
        self.arms: Dict[str, Arm] = arms
        self.speed_fraction: float = speed_fraction

    def vocabulary(self) -> Vocabulary:
        return Vocabulary(self.types, self.predicates.values())

    def position_landmarks(self) -> List[Landmark]:
        """The fixed table positions as landmarks: flat pads lying on the table top."""
        z = self.table.height + self.pad_size[2] / 2.0
        return [Landmark(name, KIND_POSITION, "position", (x, y, z), size=self.pad_size,
                         color=(0.9, 0.9, 0.9, 1.0), frame=self.frame)
                for name, (x, y) in self.positions.items()]

    def may_stack(self, obj_type: str, support_type: str) -> bool:
        """May an object of obj_type stand on an element of support_type? (rules, by hierarchy)"""
        allowed = self.stacking.get(obj_type, ())
        return any(self.types.is_a(support_type, t) for t in allowed)

    def static_facts(self, landmarks: List[Landmark]) -> List[Tuple[Predicate, str]]:
        """thin / flat / stackable for a scene, each with the rule that gave it."""
        out = []
        for lm in landmarks:
            props = self.position_properties if lm.kind == KIND_POSITION else \
                (self.object_types[lm.type].properties if lm.type in self.object_types else ())
            for p in props:
                out.append((Predicate(p, (lm.name,)),
                            f"every {lm.type} is {p} (workcell type rules)"))
        for obj in landmarks:
            if obj.type not in self.object_types:
                continue
            for sup in landmarks:
                if sup is obj or sup.type not in self.types:
                    continue
                if self.may_stack(obj.type, sup.type):
                    out.append((Predicate("stackable", (obj.name, sup.name)),
                                f"a {obj.type} may stand on a {sup.type} "
                                "(workcell stacking rules)"))
        return out


# --------------------------------------------------------------------------------------------
# Loading and validation
# --------------------------------------------------------------------------------------------
def _get(doc, data, key, path, kind=None):
    field = f"{path}.{key}" if path else key
    if not isinstance(data, dict) or key not in data:
        raise doc.error(field, "missing field")
    value = data[key]
    if kind is not None and not isinstance(value, kind):
        raise doc.error(field, f"must be a {_kind_name(kind)}, got {type(value).__name__}")
    return value


def _kind_name(kind):
    names = {dict: "mapping", list: "list", str: "string"}
    if isinstance(kind, tuple):
        return " or ".join(names.get(k, k.__name__) for k in kind)
    return names.get(kind, kind.__name__)


def _number(doc, value, field, positive=False, nonneg=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(field, f"must be a number, got {value!r}")
    if positive and value <= 0:
        raise doc.error(field, f"must be positive, got {value}")
    if nonneg and value < 0:
        raise doc.error(field, f"must not be negative, got {value}")
    return float(value)


def _vector(doc, value, field, n, positive=False):
    if not isinstance(value, list) or len(value) != n:
        raise doc.error(field, f"must be a list of {n} numbers, got {value!r}")
    return tuple(_number(doc, v, f"{field}[{i}]", positive=positive) for i, v in enumerate(value))


def load(path: Optional[str] = None) -> Workcell:
    """Load and check a workcell file (default: $IROPRO_WORKCELL or config/workcell.yaml)."""
    path = path or os.environ.get("IROPRO_WORKCELL") or DEFAULT_PATH
    return parse(yamlio.load_file(path))


def load_text(text: str, source: str = "<workcell>") -> Workcell:
    return parse(yamlio.load_text(text, source))


def parse(doc: yamlio.YamlDoc) -> Workcell:
    d = doc.data
    if not isinstance(d, dict):
        raise doc.error("", "the workcell file must be a mapping")
    frame = _get(doc, d, "frame", "", str)

    t = _get(doc, d, "table", "", dict)
    table = Table(height=_number(doc, _get(doc, t, "height", "table"), "table.height"),
                  center=_vector(doc, _get(doc, t, "center", "table"), "table.center", 2),
                  size=_vector(doc, _get(doc, t, "size", "table"), "table.size", 2, positive=True),
                  thickness=_number(doc, _get(doc, t, "thickness", "table"), "table.thickness",
                                    positive=True))

    pad = _vector(doc, _get(doc, d, "position_pad_size", ""), "position_pad_size", 3, positive=True)
    raw_positions = _get(doc, d, "positions", "", dict)
    if not raw_positions:
        raise doc.error("positions", "at least one table position is needed")
    positions = {str(n): _vector(doc, v, f"positions.{n}", 2) for n, v in raw_positions.items()}

    raw_types = _get(doc, d, "types", "", dict)
    for name, parent in raw_types.items():
        if parent is not None and not isinstance(parent, str):
            raise doc.error(f"types.{name}", f"parent must be a type name or null, got {parent!r}")
        if parent is not None and parent not in raw_types:
            raise doc.error(f"types.{name}", f"unknown parent type '{parent}'")
    try:
        types = TypeHierarchy(raw_types)
    except DomainError as exc:
        raise doc.error("types", str(exc)) from None
    for needed in ("position", "object"):
        if needed not in types:
            raise doc.error("types", f"the hierarchy must have a '{needed}' type")

    raw_preds = _get(doc, d, "predicates", "", dict)
    predicates = {}
    for name, spec in raw_preds.items():
        f = f"predicates.{name}"
        if not isinstance(spec, dict):
            raise doc.error(f, "must be a mapping with params and english")
        params = _get(doc, spec, "params", f, list)
        for i, ptype in enumerate(params):
            if ptype not in types:
                raise doc.error(f"{f}.params[{i}]", f"unknown type '{ptype}'")
        english = _get(doc, spec, "english", f, str)
        negated = str(spec.get("negated", ""))
        for tfield, template in (("english", english), ("negated", negated)):
            if not template:
                continue
            for i in range(len(params)):
                if "{%d}" % i not in template:
                    raise doc.error(f"{f}.{tfield}", f"template must mention {{{i}}}: {template!r}")
        var_names = _variable_names(params)
        predicates[name] = PredicateDef(name, tuple(zip(var_names, params)), english, negated,
                                        str(spec.get("meaning", "")))

    raw_objects = _get(doc, d, "object_types", "", dict)
    object_types = {}
    for name, spec in raw_objects.items():
        f = f"object_types.{name}"
        if name not in types:
            raise doc.error(f, f"'{name}' is not in the type hierarchy")
        if not types.is_a(name, "object"):
            raise doc.error(f, f"'{name}' is not a subtype of object")
        if not isinstance(spec, dict):
            raise doc.error(f, "must be a mapping with size, color and properties")
        size = _vector(doc, _get(doc, spec, "size", f), f"{f}.size", 3, positive=True)
        color = _vector(doc, _get(doc, spec, "color", f), f"{f}.color", 3)
        for i, c in enumerate(color):
            if not 0.0 <= c <= 1.0:
                raise doc.error(f"{f}.color[{i}]", f"must be between 0 and 1, got {c}")
        props = tuple(_get(doc, spec, "properties", f, list))
        for i, p in enumerate(props):
            if p not in predicates or predicates[p].arity != 1:
                raise doc.error(f"{f}.properties[{i}]", f"'{p}' is not a one-argument predicate")
        shape = spec.get("shape", "box")
        if shape not in SHAPES:
            raise doc.error(f"{f}.shape", f"must be one of {', '.join(SHAPES)}, got {shape!r}")
        object_types[name] = ObjectType(name, size, color, props, shape)

    pos_props = tuple(d.get("position_properties", []) or [])
    for i, p in enumerate(pos_props):
        if p not in predicates or predicates[p].arity != 1:
            raise doc.error(f"position_properties[{i}]", f"'{p}' is not a one-argument predicate")

    raw_stacking = _get(doc, d, "stacking", "", dict)
    stacking = {}
    for name, supports in raw_stacking.items():
        f = f"stacking.{name}"
        if name not in object_types:
            raise doc.error(f, f"'{name}' is not an object type")
        if not isinstance(supports, list):
            raise doc.error(f, "must be a list of types")
        for i, s in enumerate(supports):
            if s not in types:
                raise doc.error(f"{f}[{i}]", f"unknown type '{s}'")
        stacking[name] = tuple(supports)

    perception = dict(_get(doc, d, "perception", "", dict))
    for key in ("plane_max_angle_deg", "table_min_points", "plane_inlier_distance",
                "object_min_height", "cluster_tolerance", "cluster_min_points",
                "cluster_max_points", "on_position_threshold", "type_match_tolerance"):
        perception[key] = _number(doc, _get(doc, perception, key, "perception"),
                                  f"perception.{key}", positive=True)
    crop = _get(doc, perception, "crop_box", "perception", dict)
    for axis in ("x", "y", "z"):
        lo, hi = _vector(doc, _get(doc, crop, axis, "perception.crop_box"),
                         f"perception.crop_box.{axis}", 2)
        if lo >= hi:
            raise doc.error(f"perception.crop_box.{axis}", f"lower bound {lo} must be below {hi}")

    camera = dict(_get(doc, d, "camera", "", dict))
    for key in ("parent", "frame", "optical_frame"):
        _get(doc, camera, key, "camera", str)
    camera["xyz"] = _vector(doc, _get(doc, camera, "xyz", "camera"), "camera.xyz", 3)
    camera["ypr"] = _vector(doc, _get(doc, camera, "ypr", "camera"), "camera.ypr", 3)
    for key in ("width", "height", "fx", "fy", "cx", "cy"):
        camera[key] = _number(doc, _get(doc, camera, key, "camera"), f"camera.{key}", positive=True)

    raw_arms = _get(doc, d, "arms", "", dict)
    arms = {}
    for side in ("left", "right"):
        a = _get(doc, raw_arms, side, "arms", dict)
        f = f"arms.{side}"
        gripper = _get(doc, a, "gripper", f, str)
        if gripper not in ("claw", "suction"):
            raise doc.error(f"{f}.gripper", f"must be claw or suction, got '{gripper}'")
        arms[side] = Arm(side, gripper, _get(doc, a, "tool_frame", f, str),
                         _vector(doc, _get(doc, a, "start_position", f), f"{f}.start_position", 3))
    speed = _number(doc, _get(doc, raw_arms, "speed_fraction", "arms"), "arms.speed_fraction",
                    positive=True)
    if speed > 1.0:
        raise doc.error("arms.speed_fraction", f"must be at most 1, got {speed}")

    return Workcell(doc.source, frame, table, pad, positions, types, object_types, pos_props,
                    predicates, stacking, perception, camera, arms, speed)


def _variable_names(param_types):
    """?e, ?o ... from the type initials, numbered when two would clash."""
    names = []
    for t in param_types:
        base = "?" + t[0]
        name, k = base, 2
        while name in names:
            name, k = f"{base}{k}", k + 1
        names.append(name)
    return names
