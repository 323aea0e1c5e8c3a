"""Scenario files: reading them and checking them completely before anything runs.

The format is documented in docs/SCENARIOS.md. A scenario is read into plain dataclasses
(Scenario, Task, the teaching steps, Problem) and checked in the context of the scenarios it
builds on (`requires`): every object, action, task and scenario it names must exist at that
point, every fact must read as English over the scene's names with the right types, and a task
that continues from where an execution left things must really come right after it. Every
complaint is an iropro.yamlio.InputError, "file:line: field: message".
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple, Union

import yaml

from .. import yamlio
from ..domain import DomainError
from ..sim import scene as scene_mod
from .facts import FactReader, Tolerance
from .paths import GRASPS

NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")
PDDL_WORDS = {"not", "and", "or", "define"}
ARMS = ("left", "right")
EXPECT_PLAN, EXPECT_NO_PLAN = "plan", "no plan"
INITIAL_DETECT, INITIAL_MODEL = "detect", "model"
REFERENCE_NEAREST = "nearest"

SCENARIO_KEYS = {"scenario", "title", "source", "description", "requires", "tasks", "tolerance"}
TASK_KEYS = {"name", "title", "note", "scene", "teach", "problem", "expect", "execute",
             "check_perception", "final", "tolerance", "timeout", "plan", "hint"}
PLAN_KEYS = {"max_steps", "actions", "arms", "unmoved"}
PROBLEM_KEYS = {"name", "initial", "after", "delete_facts", "add_facts", "types", "goal"}
TOLERANCE_KEYS = {"xy", "z", "tilt_deg"}
DEMO_KEYS = {"demonstrate", "arm", "path", "generate", "replay", "note"}
MOVE_KEYS = {"to", "offset", "grasp", "orientation", "save", "reference", "tolerance", "step",
             "note"}
GRIPPER_KEYS = {"gripper", "position", "note"}
HOME_KEYS = {"home", "note"}
# edit steps: the key that names the operation -> (its other keys, what the value is)
EDIT_STEPS = {
    "add_precondition": ({"action", "note"}, "condition"),
    "add_effect": ({"action", "note"}, "condition"),
    "delete_precondition": ({"action", "note"}, "condition"),
    "delete_effect": ({"action", "note"}, "condition"),
    "negate_precondition": ({"action", "note"}, "condition"),
    "negate_effect": ({"action", "note"}, "condition"),
    "change_type": ({"action", "type", "note"}, "parameter"),
    "copy_action": ({"as", "note"}, "action"),
    "rename_action": ({"as", "note"}, "action"),
    "delete_action": ({"note"}, "action"),
}


# ------------------------------------------------------------------------------------------
# The model
# ------------------------------------------------------------------------------------------
@dataclass
class Move:
    """Push the gripper to a pose relative to a landmark; save it as a keyframe (or not)."""
    line: int
    to: str                                   # scene object, table position or "base"
    offset: Tuple[float, float, float]
    orientation: Tuple[float, float, float, float]
    grasp: str                                # the preset's name, or "" for a quaternion
    save: bool = True
    reference: str = ""                       # save_pose's frame: "" = `to`; nearest; base; a name
    tolerance: float = 0.003                  # how close the hand gets before the pose counts
    step: float = 0.01                        # metres between the hand's pushes along the way


@dataclass
class Gripper:
    line: int
    command: str                              # open / close
    position: float = 0.0


@dataclass
class Home:
    """Back to where the arm was when the demonstration started (not saved)."""
    line: int


PathStep = Union[Move, Gripper, Home]


@dataclass
class Demonstrate:
    line: int
    action: str
    arm: str
    path: List[PathStep]
    generate: bool = True
    replay: bool = False


@dataclass
class Edit:
    """One GUI edit of an action: op is a key of EDIT_STEPS."""
    line: int
    op: str
    action: str
    value: str                 # the condition text, the parameter, or (copy/rename) the new name
    type: str = ""

    @property
    def section(self) -> str:
        return "effect" if self.op.endswith("_effect") else "precondition"

    @property
    def service(self) -> str:
        """The iropro_core service that does it."""
        if self.op.endswith(("_precondition", "_effect")):
            return self.op.split("_")[0] + "_condition"
        return self.op


@dataclass
class SetTable:
    """The person re-arranges the table (a simulator scene) between teaching steps."""
    line: int
    scene_yaml: str
    objects: Dict[str, str]


TeachStep = Union[Demonstrate, Edit, SetTable]


@dataclass
class Problem:
    line: int
    name: str
    initial: str                               # detect / model
    after: str = ""                            # with model: the task whose end it continues
    delete_facts: List[str] = field(default_factory=list)
    add_facts: List[str] = field(default_factory=list)
    types: Dict[str, str] = field(default_factory=dict)
    goal: List[str] = field(default_factory=list)


@dataclass
class PlanRules:
    """What a plan must look like (empty: anything goes)."""
    max_steps: int = 0                           # 0 = no limit
    actions: List[str] = field(default_factory=list)    # only these actions (empty: any)
    arms: List[str] = field(default_factory=list)       # only these arms (empty: any)
    unmoved: List[str] = field(default_factory=list)    # objects no step may move


@dataclass
class Task:
    line: int
    name: str
    title: str
    note: str
    scene_yaml: str                            # the table at the start ("" = as it is)
    table: Dict[str, str]                      # the objects scene_yaml puts there -> type
    teach: List[TeachStep]
    problem: Problem
    expect: str
    execute: bool
    check_perception: bool
    final: List[str]
    tolerance: Tolerance
    timeout: float                             # seconds for the execution (0 = by plan length)
    # set by ScenarioReader.check: the objects on the table when the problem is posed (after
    # the teaching steps), name -> type
    scene_objects: Dict[str, str] = field(default_factory=dict)
    rules: PlanRules = field(default_factory=PlanRules)
    hint: str = ""                               # expect no plan: a hint must say this
    # set by ScenarioReader.check: the taught actions then, name -> arm
    action_arms: Dict[str, str] = field(default_factory=dict)

    def facts_to_check(self) -> List[str]:
        """What must hold in the simulator at the end: the goal plus the extra final facts."""
        return list(dict.fromkeys(self.problem.goal + self.final))


@dataclass
class Scenario:
    name: str
    title: str
    source: str
    description: str
    requires: str
    tasks: List[Task]
    path: str

    def demonstrations(self) -> List[Demonstrate]:
        return [s for t in self.tasks for s in t.teach if isinstance(s, Demonstrate)]


@dataclass
class Context:
    """What is true of the session when a task starts (for checking references)."""
    actions: Dict[str, str] = field(default_factory=dict)      # action (lower) -> name as taught
    objects: Dict[str, str] = field(default_factory=dict)      # on the table: name -> type
    tasks: List[str] = field(default_factory=list)
    last_executed: str = ""                                    # the model is where it left things
    model_valid: bool = False
    arms: Dict[str, str] = field(default_factory=dict)         # action (lower) -> its arm

    def copy(self) -> "Context":
        return Context(dict(self.actions), dict(self.objects), list(self.tasks),
                       self.last_executed, self.model_valid, dict(self.arms))


# ------------------------------------------------------------------------------------------
# Reading
# ------------------------------------------------------------------------------------------
class ScenarioReader:
    """Reads scenario files against a work cell; see the module docstring."""

    def __init__(self, cell):
        self.cell = cell
        self.vocabulary = cell.vocabulary()
        self.facts = FactReader(self.vocabulary)

    # ---- helpers ------------------------------------------------------------------------------
    @staticmethod
    def _mapping(doc, value, f, keys, what):
        if not isinstance(value, dict):
            raise doc.error(f, f"{what} must be a mapping (key: value lines), got "
                               f"{_kind(value)}")
        for k in value:
            if k not in keys:
                raise doc.error(f"{f}.{k}" if f else str(k),
                                f"unknown field '{k}' in {what} (known: "
                                f"{', '.join(sorted(keys))})")
        return value

    @staticmethod
    def _string(doc, value, f, what="a string", allow_empty=False):
        if not isinstance(value, str) or (not allow_empty and not value.strip()):
            raise doc.error(f, f"must be {what}, got {_kind(value)}")
        return value.strip()

    def _name(self, doc, value, f, what):
        v = self._string(doc, value, f, f"{what} (one word)")
        if not NAME_RE.match(v) or v.lower() in PDDL_WORDS:
            raise doc.error(f, f"'{v}' is not a valid {what}: one word of letters, digits, '-' "
                               f"and '_' starting with a letter")
        return v

    @staticmethod
    def _bool(doc, value, f):
        if not isinstance(value, bool):
            raise doc.error(f, f"must be true or false, got {_kind(value)}")
        return value

    @staticmethod
    def _number(doc, value, f, positive=False, nonneg=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise doc.error(f, f"must be a number, got {_kind(value)}")
        if positive and value <= 0:
            raise doc.error(f, f"must be positive, got {value}")
        if nonneg and value < 0:
            raise doc.error(f, f"must not be negative, got {value}")
        return float(value)

    def _vector(self, doc, value, f, n):
        if not isinstance(value, list) or len(value) != n:
            raise doc.error(f, f"must be a list of {n} numbers, got {_kind(value)}")
        return tuple(self._number(doc, v, f"{f}[{i}]") for i, v in enumerate(value))

    @staticmethod
    def _list(doc, value, f, what):
        if value is None:
            return []
        if not isinstance(value, list):
            raise doc.error(f, f"must be a list of {what} (each '- ...'), got {_kind(value)}")
        return value

    def _fact(self, doc, text, f, objects):
        types = dict(objects)
        types.update({p: "position" for p in self.cell.positions})
        if not isinstance(text, str):
            raise doc.error(f, f"must be a fact in English such as 'c2 is on c1', got "
                               f"{_kind(text)}")
        try:
            self.facts.read(text, types)
        except DomainError as exc:
            raise doc.error(f, f"'{text}': {exc}") from None
        return text.strip()

    def _tolerance(self, doc, value, f, default: Tolerance) -> Tolerance:
        if value is None:
            return default
        self._mapping(doc, value, f, TOLERANCE_KEYS, "a tolerance")
        kw = {k: self._number(doc, value[k], f"{f}.{k}", positive=True) for k in value}
        return Tolerance(**{**default.__dict__, **kw})

    # ---- files --------------------------------------------------------------------------------
    def read_file(self, path: str) -> Tuple[Scenario, yamlio.YamlDoc]:
        """Parse one file (structure only; check() resolves its references)."""
        doc = yamlio.load_file(path)
        return self.parse(doc), doc

    def parse(self, doc: yamlio.YamlDoc) -> Scenario:
        data = doc.data
        if not isinstance(data, dict) or not data:
            raise doc.error("", "a scenario file is a mapping with 'scenario:' (its name) and "
                                "'tasks:'")
        self._mapping(doc, data, "", SCENARIO_KEYS, "a scenario")
        if "scenario" not in data:
            raise doc.error("scenario", "missing: every scenario needs a name ('scenario: "
                                        "tower-of-three')")
        name = self._name(doc, data["scenario"], "scenario", "scenario name")
        requires = ""
        if data.get("requires") is not None:
            requires = self._name(doc, data["requires"], "requires", "scenario name")
        tol = self._tolerance(doc, data.get("tolerance"), "tolerance", Tolerance())
        if "tasks" not in data:
            raise doc.error("tasks", "missing: a scenario needs at least one task")
        raw_tasks = self._list(doc, data["tasks"], "tasks", "tasks")
        if not raw_tasks:
            raise doc.error("tasks", "a scenario needs at least one task")
        tasks = [self._task(doc, t, f"tasks[{i}]", tol) for i, t in enumerate(raw_tasks)]
        text = {k: self._string(doc, data[k], k, "a string", allow_empty=True)
                for k in ("title", "source", "description") if data.get(k) is not None}
        return Scenario(name, text.get("title", name), text.get("source", ""),
                        text.get("description", ""), requires, tasks, doc.source)

    def _task(self, doc, raw, f, tol) -> Task:
        self._mapping(doc, raw, f, TASK_KEYS, "a task")
        if "name" not in raw:
            raise doc.error(f, "a task needs a name ('name: tower-3')")
        name = self._name(doc, raw["name"], f"{f}.name", "task name")
        scene_yaml, scene_objects = "", {}
        if raw.get("scene") is not None:
            scene_yaml, scene_objects = self._scene(doc, raw["scene"], f"{f}.scene")
        teach = [self._teach_step(doc, s, f"{f}.teach[{i}]")
                 for i, s in enumerate(self._list(doc, raw.get("teach"), f"{f}.teach",
                                                  "teaching steps"))]
        if "problem" not in raw:
            raise doc.error(f, f"task '{name}' needs a problem (its goal)")
        problem = self._problem(doc, raw["problem"], f"{f}.problem", name)
        expect = EXPECT_PLAN
        if raw.get("expect") is not None:
            expect = self._string(doc, raw["expect"], f"{f}.expect")
            if expect not in (EXPECT_PLAN, EXPECT_NO_PLAN):
                raise doc.error(f"{f}.expect", f"must be '{EXPECT_PLAN}' or '{EXPECT_NO_PLAN}', "
                                               f"got '{expect}'")
        execute = expect == EXPECT_PLAN
        if raw.get("execute") is not None:
            execute = self._bool(doc, raw["execute"], f"{f}.execute")
            if execute and expect == EXPECT_NO_PLAN:
                raise doc.error(f"{f}.execute", "a task that expects no plan has nothing to "
                                                "execute")
        check = self._bool(doc, raw["check_perception"], f"{f}.check_perception") \
            if raw.get("check_perception") is not None else True
        final = [self._string(doc, x, f"{f}.final[{i}]", "a fact in English")
                 for i, x in enumerate(self._list(doc, raw.get("final"), f"{f}.final", "facts"))]
        timeout = self._number(doc, raw["timeout"], f"{f}.timeout", positive=True) \
            if raw.get("timeout") is not None else 0.0
        text = {k: self._string(doc, raw[k], f"{f}.{k}", "a string", allow_empty=True)
                for k in ("title", "note") if raw.get(k) is not None}
        rules = PlanRules()
        if raw.get("plan") is not None:
            if expect == EXPECT_NO_PLAN:
                raise doc.error(f"{f}.plan", "a task that expects no plan has no plan to check: "
                                             "say the hint it must give with 'hint:'")
            rules = self._rules(doc, raw["plan"], f"{f}.plan")
        hint = ""
        if raw.get("hint") is not None:
            if expect != EXPECT_NO_PLAN:
                raise doc.error(f"{f}.hint", "'hint' is what an expected 'no plan' must say: "
                                             "use it with 'expect: no plan'")
            hint = self._string(doc, raw["hint"], f"{f}.hint", "words a hint must contain")
        task = Task(doc.line(f), name, text.get("title", name), text.get("note", ""),
                    scene_yaml, scene_objects, teach, problem, expect, execute, check, final,
                    self._tolerance(doc, raw.get("tolerance"), f"{f}.tolerance", tol), timeout)
        task.rules, task.hint = rules, hint
        return task

    def _rules(self, doc, raw, f) -> PlanRules:
        self._mapping(doc, raw, f, PLAN_KEYS, "plan rules")
        r = PlanRules()
        if raw.get("max_steps") is not None:
            v = self._number(doc, raw["max_steps"], f"{f}.max_steps", positive=True)
            if v != int(v):
                raise doc.error(f"{f}.max_steps", f"must be a whole number of steps, got {v}")
            r.max_steps = int(v)
        for key in ("actions", "arms", "unmoved"):
            items = [self._string(doc, x, f"{f}.{key}[{i}]", "a name")
                     for i, x in enumerate(self._list(doc, raw.get(key), f"{f}.{key}",
                                                      key))]
            setattr(r, key, items)
        for i, a in enumerate(r.arms):
            if a not in ("left", "right"):
                raise doc.error(f"{f}.arms[{i}]", f"an arm is left or right, got '{a}'")
        return r

    def _scene(self, doc, raw, f):
        """The simulator's own scene format, checked by the simulator's parser, with this file's
        lines and the field path inside the scenario."""
        prefix = f + "."
        lines = {k[len(prefix):]: v for k, v in doc._lines.items() if k.startswith(prefix)}
        lines[""] = doc.line(f)
        sub = yamlio.YamlDoc(raw, lines, doc.source)
        try:
            placed = scene_mod.parse(sub, self.cell)
        except yamlio.InputError as exc:
            raise yamlio.InputError(exc.source, exc.line,
                                    f"{f}.{exc.field}" if exc.field else f,
                                    exc.message) from None
        return yaml.safe_dump(raw, sort_keys=False), {o.name: o.type for o in placed}

    def _teach_step(self, doc, raw, f) -> TeachStep:
        if not isinstance(raw, dict):
            raise doc.error(f, f"a teaching step is a mapping ('demonstrate: move', "
                               f"'add_precondition: obj is clear', ...), got {_kind(raw)}")
        ops = [k for k in raw if k in ("demonstrate", "scene") or k in EDIT_STEPS]
        if len(ops) != 1:
            known = ", ".join(["demonstrate", "scene"] + sorted(EDIT_STEPS))
            if not ops:
                bad = next(iter(raw), "")
                raise doc.error(f"{f}.{bad}" if bad else f,
                                f"unknown teaching step '{bad}' (known: {known})")
            raise doc.error(f, f"one operation per step, got {', '.join(ops)}")
        op = ops[0]
        if op == "scene":
            self._mapping(doc, raw, f, {"scene", "note"}, "a scene step")
            text, objects = self._scene(doc, raw["scene"], f"{f}.scene")
            return SetTable(doc.line(f), text, objects)
        if op == "demonstrate":
            self._mapping(doc, raw, f, DEMO_KEYS, "a demonstration")
            action = self._name(doc, raw["demonstrate"], f"{f}.demonstrate", "action name")
            arm = self._string(doc, raw.get("arm", ""), f"{f}.arm", "left or right")
            if arm not in ARMS:
                raise doc.error(f"{f}.arm", f"must be left or right, got '{arm}'")
            if "path" not in raw:
                raise doc.error(f, f"demonstration of {action}: 'path:' (the waypoints) is "
                                   f"missing")
            path = [self._path_step(doc, s, f"{f}.path[{i}]")
                    for i, s in enumerate(self._list(doc, raw["path"], f"{f}.path", "steps"))]
            if not any(isinstance(s, Move) and s.save for s in path):
                raise doc.error(f"{f}.path", f"demonstration of {action} saves no pose: the "
                                             f"action would have no motion")
            gen = self._bool(doc, raw["generate"], f"{f}.generate") \
                if "generate" in raw else True
            rep = self._bool(doc, raw["replay"], f"{f}.replay") if "replay" in raw else False
            return Demonstrate(doc.line(f), action, arm, path, gen, rep)
        keys, what = EDIT_STEPS[op]
        self._mapping(doc, raw, f, keys | {op}, f"a {op} step")
        value_f = f"{f}.{op}"
        if what == "condition":
            value = self._string(doc, raw[op], value_f, "a condition in English")
            try:
                self.facts.read_condition(value)
            except DomainError as exc:
                raise doc.error(value_f, f"'{value}': {exc}") from None
        elif what == "parameter":
            value = self._string(doc, raw[op], value_f, "a parameter name").lstrip("?")
            if not NAME_RE.match(value):
                raise doc.error(value_f, f"'{value}' is not a parameter name")
        else:
            value = self._name(doc, raw[op], value_f, "action name")
        if what == "action":
            action = value
            value = ""
            if op in ("copy_action", "rename_action"):
                if "as" not in raw:
                    raise doc.error(f, f"{op} needs 'as:' (the new name)")
                value = self._name(doc, raw["as"], f"{f}.as", "action name")
        else:
            if "action" not in raw:
                raise doc.error(f, f"{op} needs 'action:' (which action to edit)")
            action = self._name(doc, raw["action"], f"{f}.action", "action name")
        type_ = ""
        if op == "change_type":
            if "type" not in raw:
                raise doc.error(f, "change_type needs 'type:' (the new type)")
            type_ = self._string(doc, raw["type"], f"{f}.type", "a type")
            if type_ not in self.cell.types:
                raise doc.error(f"{f}.type", f"unknown type '{type_}' (known: "
                                             f"{', '.join(self.cell.types)})")
        return Edit(doc.line(f), op, action, value, type_)

    def _path_step(self, doc, raw, f) -> PathStep:
        if raw == "home":
            return Home(doc.line(f))
        if not isinstance(raw, dict):
            raise doc.error(f, f"a path step is 'home', a move ('to: c1 ...') or a gripper "
                               f"command ('gripper: close'), got {_kind(raw)}")
        if "gripper" in raw:
            self._mapping(doc, raw, f, GRIPPER_KEYS, "a gripper step")
            cmd = self._string(doc, raw["gripper"], f"{f}.gripper", "open or close")
            if cmd not in ("open", "close"):
                raise doc.error(f"{f}.gripper", f"must be open or close, got '{cmd}'")
            pos = self._number(doc, raw["position"], f"{f}.position", nonneg=True) \
                if "position" in raw else 0.0
            if pos > 100:
                raise doc.error(f"{f}.position", f"a claw opening is 0..100 %, got {pos}")
            return Gripper(doc.line(f), cmd, pos)
        if "home" in raw:
            self._mapping(doc, raw, f, HOME_KEYS, "a home step")
            if raw["home"] is not True:
                raise doc.error(f"{f}.home", "write 'home' or 'home: true'")
            return Home(doc.line(f))
        self._mapping(doc, raw, f, MOVE_KEYS, "a move")
        if "to" not in raw:
            raise doc.error(f, "a move needs 'to:' (the landmark it is relative to, or base)")
        to = self._name(doc, raw["to"], f"{f}.to", "landmark name")
        offset = self._vector(doc, raw["offset"], f"{f}.offset", 3) if "offset" in raw \
            else (0.0, 0.0, 0.0)
        if "grasp" in raw and "orientation" in raw:
            raise doc.error(f, "give 'grasp:' or 'orientation:', not both")
        grasp, quat = "top", GRASPS["top"]
        if "grasp" in raw:
            grasp = self._string(doc, raw["grasp"], f"{f}.grasp")
            if grasp not in GRASPS:
                raise doc.error(f"{f}.grasp", f"unknown grasp '{grasp}' (known: "
                                              f"{', '.join(GRASPS)})")
            quat = GRASPS[grasp]
        elif "orientation" in raw:
            q = self._vector(doc, raw["orientation"], f"{f}.orientation", 4)
            n = math.sqrt(sum(v * v for v in q))
            if n < 1e-6:
                raise doc.error(f"{f}.orientation", "a quaternion [x, y, z, w] cannot be zero")
            grasp, quat = "", tuple(v / n for v in q)
        save = self._bool(doc, raw["save"], f"{f}.save") if "save" in raw else True
        ref = ""
        if "reference" in raw:
            ref = self._name(doc, raw["reference"], f"{f}.reference", "landmark name")
            if not save:
                raise doc.error(f"{f}.reference", "a pose that is not saved has no reference")
        tol = self._number(doc, raw["tolerance"], f"{f}.tolerance", positive=True) \
            if "tolerance" in raw else 0.003
        step = self._number(doc, raw["step"], f"{f}.step", positive=True) \
            if "step" in raw else 0.01
        if step > 0.05:
            raise doc.error(f"{f}.step", f"at most 0.05 m between pushes, got {step}")
        return Move(doc.line(f), to, offset, quat, grasp, save, ref, tol, step)

    def _problem(self, doc, raw, f, task_name) -> Problem:
        self._mapping(doc, raw, f, PROBLEM_KEYS, "a problem")
        name = self._name(doc, raw["name"], f"{f}.name", "problem name") if "name" in raw \
            else task_name
        initial = INITIAL_DETECT
        if raw.get("initial") is not None:
            initial = self._string(doc, raw["initial"], f"{f}.initial")
            if initial not in (INITIAL_DETECT, INITIAL_MODEL):
                raise doc.error(f"{f}.initial", f"must be '{INITIAL_DETECT}' (perception) or "
                                                f"'{INITIAL_MODEL}' (where the last execution "
                                                f"left things), got '{initial}'")
        after = ""
        if raw.get("after") is not None:
            after = self._name(doc, raw["after"], f"{f}.after", "task name")
        if initial == INITIAL_MODEL and not after:
            raise doc.error(f"{f}.initial", "a problem that starts from the robot's model says "
                                            "after which task ('after: <task>')")
        if after and initial != INITIAL_MODEL:
            raise doc.error(f"{f}.after", "'after:' goes with 'initial: model'")
        types = {}
        if raw.get("types") is not None:
            self._mapping(doc, raw["types"], f"{f}.types", set(raw["types"]) if isinstance(
                raw["types"], dict) else set(), "object types")
            for obj, t in raw["types"].items():
                t = self._string(doc, t, f"{f}.types.{obj}", "a type")
                if t not in self.cell.types:
                    raise doc.error(f"{f}.types.{obj}", f"unknown type '{t}' (known: "
                                                        f"{', '.join(self.cell.types)})")
                types[str(obj)] = t
        goal = [self._string(doc, x, f"{f}.goal[{i}]", "a fact in English")
                for i, x in enumerate(self._list(doc, raw.get("goal"), f"{f}.goal", "facts"))]
        if not goal:
            raise doc.error(f"{f}.goal" if "goal" in raw else f,
                            f"problem '{name}' needs a goal (facts such as 'c2 is on c1')")
        lists = {k: [self._string(doc, x, f"{f}.{k}[{i}]", "a fact in English")
                     for i, x in enumerate(self._list(doc, raw.get(k), f"{f}.{k}", "facts"))]
                 for k in ("delete_facts", "add_facts")}
        return Problem(doc.line(f), name, initial, after, lists["delete_facts"],
                       lists["add_facts"], types, goal)

    # ---- references ---------------------------------------------------------------------------
    def check(self, scenario: Scenario, doc: yamlio.YamlDoc, start: Context) -> Context:
        """Resolve every name against the session the scenario starts from; returns the
        context it ends with (for the scenarios that require it)."""
        ctx = start.copy()
        seen_tasks = {t.lower() for t in ctx.tasks}
        for i, task in enumerate(scenario.tasks):
            f = f"tasks[{i}]"
            if task.name.lower() in seen_tasks:
                raise doc.error(f"{f}.name", f"task name '{task.name}' is used twice (task names "
                                             f"are folders of the report)")
            seen_tasks.add(task.name.lower())
            if task.scene_yaml:
                ctx.objects = dict(task.table)
                ctx.model_valid = False
            for j, step in enumerate(task.teach):
                self._check_step(doc, step, f"{f}.teach[{j}]", ctx)
            task.scene_objects = dict(ctx.objects)      # the table when the problem is posed
            p, pf = task.problem, f"{f}.problem"
            if p.initial == INITIAL_MODEL:
                known = [t.lower() for t in ctx.tasks]
                if p.after.lower() not in known:
                    raise doc.error(f"{pf}.after", f"no task named '{p.after}' before this one "
                                                   f"(tasks so far: "
                                                   f"{', '.join(ctx.tasks) or 'none'})")
                if p.after.lower() != ctx.last_executed.lower():
                    raise doc.error(f"{pf}.after", f"'{p.after}' is not the last task that "
                                                   f"executed a plan (that is "
                                                   f"'{ctx.last_executed or 'none'}')")
                if not ctx.model_valid:
                    raise doc.error(f"{pf}.initial", f"the robot's model no longer shows where "
                                                     f"'{p.after}' left things (a scene was set "
                                                     f"or an action demonstrated since): use "
                                                     f"'initial: detect'")
            if not ctx.objects:
                raise doc.error(f, f"task '{task.name}' has no objects on the table: give it a "
                                   f"scene")
            for key in ("delete_facts", "add_facts", "goal"):
                for k, text in enumerate(getattr(p, key)):
                    self._fact(doc, text, f"{pf}.{key}[{k}]", ctx.objects)
            for obj, t in p.types.items():
                if obj not in ctx.objects:
                    raise doc.error(f"{pf}.types.{obj}", f"'{obj}' is not an object of the scene "
                                                         f"(known: {', '.join(ctx.objects)})")
            checked = dict(ctx.objects)
            checked.update(p.types)
            for k, text in enumerate(task.final):
                self._fact(doc, text, f"{f}.final[{k}]", checked)
            taught = ", ".join(ctx.actions.values()) or "none yet"
            for k, a in enumerate(task.rules.actions):
                if a.lower() not in ctx.actions:
                    raise doc.error(f"{f}.plan.actions[{k}]", f"unknown action '{a}' (taught so "
                                                              f"far: {taught})")
            for k, o in enumerate(task.rules.unmoved):
                if o not in ctx.objects:
                    raise doc.error(f"{f}.plan.unmoved[{k}]", f"'{o}' is not an object of the "
                                                              f"scene (known: "
                                                              f"{', '.join(ctx.objects)})")
            task.action_arms = {ctx.actions[k]: ctx.arms.get(k, "") for k in ctx.actions}
            ctx.tasks.append(task.name)
            if task.execute:
                ctx.last_executed = task.name
                ctx.model_valid = True
        return ctx

    def _check_step(self, doc, step: TeachStep, f: str, ctx: Context) -> None:
        taught = ", ".join(ctx.actions.values()) or "none yet"
        if isinstance(step, SetTable):
            ctx.objects = dict(step.objects)
            ctx.model_valid = False
            return
        if isinstance(step, Demonstrate):
            if step.action.lower() in ctx.actions:
                raise doc.error(f"{f}.demonstrate", f"there is already an action named "
                                                    f"'{ctx.actions[step.action.lower()]}' (a "
                                                    f"demonstration teaches a new one)")
            if not ctx.objects:
                raise doc.error(f, "a demonstration needs objects on the table: give the task a "
                                   "scene")
            for k, s in enumerate(step.path):
                if isinstance(s, Move):
                    for key, name in (("to", s.to), ("reference", s.reference)):
                        if not name or name == "base" or (key == "reference" and
                                                          name == REFERENCE_NEAREST):
                            continue
                        if name not in ctx.objects and name not in self.cell.positions:
                            known = ", ".join(list(ctx.objects) + list(self.cell.positions))
                            raise doc.error(f"{f}.path[{k}].{key}",
                                            f"'{name}' is not an object of the scene or a table "
                                            f"position (known: {known})")
            ctx.actions[step.action.lower()] = step.action
            ctx.arms[step.action.lower()] = step.arm
            ctx.model_valid = False      # start/stop detect the scene: the model is redone
            return
        key = "action"
        if step.action.lower() not in ctx.actions:
            where = f"{f}.{step.op}" if step.op in ("copy_action", "rename_action",
                                                    "delete_action") else f"{f}.{key}"
            raise doc.error(where, f"unknown action '{step.action}' (taught so far: {taught})")
        if step.op in ("copy_action", "rename_action"):
            if step.value.lower() in ctx.actions and \
                    (step.op == "copy_action" or step.value.lower() != step.action.lower()):
                raise doc.error(f"{f}.as", f"there is already an action named '{step.value}'")
            arm = ctx.arms.get(step.action.lower(), "")
            if step.op == "rename_action":
                del ctx.actions[step.action.lower()]
            ctx.actions[step.value.lower()] = step.value
            ctx.arms[step.value.lower()] = arm
        elif step.op == "delete_action":
            del ctx.actions[step.action.lower()]


def _kind(value) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, (int, float)):
        return f"{value} (a number)"
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


# ------------------------------------------------------------------------------------------
# Folders of scenarios and what they build on
# ------------------------------------------------------------------------------------------
@dataclass
class Loaded:
    scenario: Scenario
    doc: yamlio.YamlDoc
    start: Optional[Context] = None       # the session it starts from (after `requires`)
    end: Optional[Context] = None


class Catalog:
    """Scenario files by name; each is checked in the context of the chain it requires.

    Files that are only there to be found (the other files of a folder) may be broken without
    stopping the ones asked for, unless a chain needs them: then their error is the answer.
    """

    def __init__(self, cell, wanted: Sequence[str], others: Sequence[str] = ()):
        self.reader = ScenarioReader(cell)
        self.by_name: Dict[str, Loaded] = {}
        self.order: List[str] = []
        self.broken: Dict[str, yamlio.InputError] = {}
        self.wanted: List[str] = []
        for path in list(wanted) + [o for o in others if o not in wanted]:
            try:
                s, doc = self.reader.read_file(path)
            except yamlio.InputError as exc:
                if path in wanted:
                    raise
                self.broken[path] = exc
                continue
            key = s.name.lower()
            if key in self.by_name:
                if path not in wanted and self.by_name[key].scenario.path != path:
                    continue
                raise doc.error("scenario", f"scenario name '{s.name}' is also used by "
                                            f"{self.by_name[key].scenario.path}")
            self.by_name[key] = Loaded(s, doc)
            self.order.append(key)
            if path in wanted and s.name not in self.wanted:
                self.wanted.append(s.name)
        for name in self.wanted:
            self._check(name.lower(), ())

    def _check(self, key: str, chain: Tuple[str, ...]) -> Context:
        loaded = self.by_name[key]
        if loaded.end is not None:
            return loaded.end
        s = loaded.scenario
        start = Context()
        if s.requires:
            req = s.requires.lower()
            if req not in self.by_name:
                extra = "".join(f"; {p} could not be read: {e}" for p, e in self.broken.items())
                raise loaded.doc.error("requires", f"no scenario named '{s.requires}' (known: "
                                                   f"{', '.join(self.names()) or 'none'}){extra}")
            if req in chain or req == key:
                raise loaded.doc.error("requires", "the scenarios require each other in a loop: "
                                                   + " -> ".join(chain + (key, req)))
            start = self._check(req, chain + (key,))
        loaded.start = start
        loaded.end = self.reader.check(s, loaded.doc, start)
        return loaded.end

    def names(self) -> List[str]:
        return [self.by_name[k].scenario.name for k in self.order]

    def get(self, name: str) -> Loaded:
        loaded = self.by_name[name.lower()]
        if loaded.end is None:
            self._check(name.lower(), ())
        return loaded

    def chain(self, name: str) -> List[str]:
        """The scenario and everything it builds on, first first."""
        out = []
        key = name.lower()
        while key:
            out.append(key)
            key = self.get(key).scenario.requires.lower()
        return [self.by_name[k].scenario.name for k in reversed(out)]


def scenario_files(folder: str) -> List[str]:
    """The scenario files of a folder, in name order (the order they run in)."""
    return sorted(os.path.join(folder, f) for f in os.listdir(folder)
                  if f.endswith((".yaml", ".yml")) and not f.startswith("."))


def load_catalog(cell, targets: Sequence[str]) -> Catalog:
    """Files or folders -> a Catalog whose `wanted` lists the scenarios to run, in order.

    A file given alone brings the other files of its folder into the catalog, so that the
    scenarios it requires can be found (and run first)."""
    wanted, others = [], []
    for t in targets:
        if os.path.isdir(t):
            fs = scenario_files(t)
            if not fs:
                raise yamlio.InputError(t, None, "", "no scenario files (*.yaml) in the folder")
            wanted += [f for f in fs if f not in wanted]
        elif os.path.isfile(t):
            if t not in wanted:
                wanted.append(t)
            others += scenario_files(os.path.dirname(os.path.abspath(t)))
        else:
            raise yamlio.InputError(t, None, "", "no such scenario file or folder")
    real = {os.path.realpath(w) for w in wanted}
    others = [o for o in dict.fromkeys(others) if os.path.realpath(o) not in real]
    return Catalog(cell, wanted, others)
