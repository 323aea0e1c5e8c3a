"""The menus of the GUI as plain trees, built from what the core last said.

Every leaf carries a Command that names everything it acts on (the action, the section, the
fact as PDDL), never "the open one". A menu that rviz still shows after the model changed (the
action was deleted, renamed, a condition removed) therefore does what its title said or is
refused by the core with the reason, never something else. Commands of kind "core" are exactly
the service calls of docs/CORE_API.md; the others are the few things only the GUI does
(showing a view, choosing the reference landmark) or that need the GUI's care (solve and execute
check first, relax remembers the arm's state, replay and execute run in the background).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

from ..domain import ActionModel, Predicate, UNKNOWN_TYPE, Vocabulary
from . import facts, names
from .view import VIEWS, CoreView, Display

GROUP_LIMIT = 12        # a submenu longer than this is split one level further


@dataclass(frozen=True)
class Command:
    """What a menu entry does: a kind plus its fields (a core service and its request fields,
    for kind "core")."""

    kind: str
    fields: Tuple[Tuple[str, Any], ...] = ()

    def get(self, key: str, default=None):
        for k, v in self.fields:
            if k == key:
                return v
        return default

    @property
    def kw(self) -> Dict[str, Any]:
        return dict(self.fields)

    @property
    def key(self) -> str:
        return self.kind + "(" + ", ".join(f"{k}={v!r}" for k, v in self.fields) + ")"

    @property
    def service(self) -> str:
        return self.get("service", "") if self.kind in ("core", "shelf") else ""

    def request(self) -> Dict[str, Any]:
        """The request fields (everything but the service's name)."""
        return {k: v for k, v in self.fields if k != "service"}


def command(kind: str, **fields) -> Command:
    return Command(kind, tuple(sorted(fields.items())))


def core(service: str, **fields) -> Command:
    return command("core", service=service, **fields)


def explain(text: str) -> Command:
    return command("explain", text=text)


@dataclass
class MenuNode:
    title: str
    command: Optional[Command] = None
    children: List["MenuNode"] = field(default_factory=list)

    def add(self, title: str, cmd: Optional[Command] = None) -> "MenuNode":
        node = MenuNode(title, cmd)
        self.children.append(node)
        return node

    def sub(self, title: str) -> "MenuNode":
        return self.add(title)

    def find(self, *path: str) -> Optional["MenuNode"]:
        """The node under this one at a path of titles (a title may be a prefix: 'Solve')."""
        node = self
        for title in path:
            match = [c for c in node.children if c.title == title] or \
                [c for c in node.children if c.title.startswith(title)]
            if not match:
                return None
            node = match[0]
        return node

    def leaves(self, prefix: Tuple[str, ...] = ()):
        """(path of titles, command) of every leaf below, depth first."""
        for c in self.children:
            path = prefix + (c.title,)
            if c.children:
                yield from c.leaves(path)
            else:
                yield path, c.command


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------
def _template(vocabulary: Vocabulary, name: str) -> str:
    d = vocabulary.predicates.get(name)
    if d is None or not d.english:
        return name
    return d.english.format(*(["…"] * d.arity))


def _fact_menu(parent: MenuNode, vocabulary: Vocabulary, literals: Sequence[Predicate],
               make, empty: str) -> None:
    """Literals grouped by predicate (then by first argument when a group is long)."""
    if not literals:
        parent.add(empty, explain(empty))
        return
    for pred, lits in facts.by_predicate(literals).items():
        group = parent.sub(_template(vocabulary, pred))
        if len(lits) <= GROUP_LIMIT:
            for lit in lits:
                group.add(vocabulary.english(lit), make(lit))
            continue
        firsts: Dict[str, List[Predicate]] = {}
        for lit in lits:
            firsts.setdefault(lit.args[0], []).append(lit)
        for first, sub in firsts.items():
            node = group.sub(f"{names_of(first)} …")
            for lit in sub:
                node.add(vocabulary.english(lit), make(lit))


def names_of(arg: str) -> str:
    return arg[1:] if arg.startswith("?") else arg


def _gripper_word(cell, arm: str) -> str:
    return cell.arms[arm].gripper if cell is not None and arm in cell.arms else ""


def arm_label(cell, arm: str) -> str:
    kind = _gripper_word(cell, arm)
    return f"the {arm} arm ({'suction cup' if kind == 'suction' else kind or 'gripper'})"


# --------------------------------------------------------------------------------------------
# the main menu
# --------------------------------------------------------------------------------------------
def main_menu(view: CoreView, display: Display, vocabulary: Vocabulary, cell) -> MenuNode:
    root = MenuNode("iRoPro")
    waiting_menu(root, view)
    actions_menu(root.sub("Actions"), view, vocabulary, cell)
    problems_menu(root.sub("Problems"), view, vocabulary, display)
    shelf_menu(root.sub("Shelf"), view)
    v = root.sub("View")
    for name in VIEWS:
        v.add(("[x] " if display.focus == name else "[ ] ") + name, command("view", view=name))
    root.add("Refresh", command("refresh"))
    return root


def _saved_items_entries(m: MenuNode, kind: str, existing, current: str, owned: str,
                         none_open: str, rename_suggestions) -> Optional[str]:
    """Open and Delete over every saved action or problem, then Copy, Rename, Check and Close of
    the open one. The core treats both kinds alike (open_/delete_/copy_/rename_/save_/quit_ +
    kind), so one builder keeps their menus worded and ordered alike. Returns the open one's
    name, or None (with an entry saying how to open one) when nothing is open."""
    def op(verb, name, **kw):
        return core(f"{verb}_{kind}", **{kind: name}, **kw)
    if existing:
        opener = m.sub("Open")
        for n in existing:
            opener.add(n + (" (open)" if current == n else ""), op("open", n))
        deleter = m.sub("Delete")
        for n in existing:
            deleter.add(f"delete {n} and its {owned}", op("delete", n))
    if not current:
        m.add(f"(no {kind} open: make a new one or open one)", explain(none_open))
        return None
    copy = names.copy_name(current, existing)
    m.add(f"Copy as {copy}", op("copy", current, new_name=copy))
    ren = m.sub(f"Rename {current}")
    for suggestion in rename_suggestions():
        ren.add(f"to {suggestion}", op("rename", current, new_name=suggestion))
    ren.add(f"any other name: rosrun iropro iropro_cli rename-{kind} ...",
            explain(f"type it in a terminal: rosrun iropro iropro_cli rename-{kind} {current} "
                    f"NEW-NAME"))
    m.add(f"Check {current} (save)", op("save", current))
    m.add(f"Close {current}", op("quit", current))
    return current


def actions_menu(m: MenuNode, view: CoreView, vocabulary: Vocabulary, cell) -> None:
    existing = view.action_names
    new = m.sub("New action")
    generated = names.numbered("action", existing)
    for arm in ("left", "right"):
        new.add(f"on {arm_label(cell, arm)}: named {generated}",
                core("add_action", action=generated, arm=arm))
    recordings_menu(m.sub("Learn from a recording"), view)
    a = view.action
    name = _saved_items_entries(
        m, "action", existing, a.name if a is not None else "", "demonstrations",
        "no action is open: Actions > New action, or Actions > Open",
        lambda: names.action_name_suggestions(a, _gripper_word(cell, a.arm), existing))
    if name is None:
        return
    demonstration_menu(m.sub("Demonstration"), a, cell)
    conditions_menu(m.sub("Conditions"), a, vocabulary)
    parameters_menu(m.sub("Parameters"), a, vocabulary)


def recordings_menu(m: MenuNode, view: CoreView) -> None:
    """The recordings the core knows, grouped by the action their file names (the study's
    files by move-electric-roof / move-vacuum-base); each learns a new action from it."""
    if not view.recordings:
        m.add("(no recordings: the core lists the .csv files of its ~recordings_dirs)",
              explain("no recordings to learn from: put .csv recordings in the core's "
                      "recordings folders (~recordings_dirs), or record one: a demonstration "
                      "is saved as one when it stops; then View > Refresh"))
        return
    m.add("the robot re-enacts the recording on the table as it is: its object must stand "
          "where the recording grasps it", explain(
              "learning from a recording: the robot moves the object as the recording did, "
              "the scene before and after gives the conditions; in the simulator, "
              "rosrun iropro learn_demo FILE sets the table first"))
    groups: Dict[str, List[str]] = {}
    for path in view.recordings:
        groups.setdefault(names.recording_group(path), []).append(path)
    for group, paths in groups.items():
        node = m.sub(f"{group} ({len(paths)})") if len(groups) > 1 else m
        for path in paths:
            node.add(names.recording_title(path), command("learn", path=path))


def demonstration_menu(m: MenuNode, a: ActionModel, cell) -> None:
    name = a.name
    m.add("Detect the scene before (gives preconditions)",
          core("detect_conditions", action=name, which="precondition"))
    m.add("Detect the scene after (gives effects)",
          core("detect_conditions", action=name, which="effect"))
    other = "left" if a.arm == "right" else "right"
    m.add(f"Start demonstration on {arm_label(cell, a.arm)}",
          core("start_demo", action=name, arm=a.arm))
    m.add(f"Start demonstration on {arm_label(cell, other)}",
          core("start_demo", action=name, arm=other))
    m.add("Stop demonstration", core("stop_demo"))
    m.add(f"Replay {name} on the scene as it is now", command("replay", action=name))
    m.add("Generate the conditions from the demonstration", core("generate_action", action=name))


def conditions_menu(m: MenuNode, a: ActionModel, vocabulary: Vocabulary) -> None:
    for section, title in (("precondition", "Preconditions (when)"),
                           ("effect", "Effects (then)")):
        present = a.preconditions if section == "precondition" else a.effects
        node = m.sub(title)
        if not present:
            node.add("(none)", explain(f"{a.name} has no {section}s yet"))
        for lit in present:
            c = node.sub(vocabulary.english(lit))
            c.add("remove", core("delete_condition", target=a.name, section=section,
                                 text=lit.pddl()))
            c.add(f"negate: {vocabulary.english(lit.negate())}",
                  core("negate_condition", target=a.name, section=section, text=lit.pddl()))
    for section, title in (("precondition", "Add precondition"), ("effect", "Add effect")):
        choices = facts.condition_choices(vocabulary, a, section)
        _fact_menu(m.sub(title), vocabulary, choices,
                   lambda lit, s=section: core("add_condition", target=a.name, section=s,
                                               text=lit.pddl()),
                   f"(no parameters: demonstrate {a.name} and generate it first)")


def parameters_menu(m: MenuNode, a: ActionModel, vocabulary: Vocabulary) -> None:
    if not a.parameters:
        m.add("(none yet: generate the action from a demonstration)",
              explain(f"{a.name} has no parameters yet: demonstrate it, then Demonstration > "
                      f"Generate"))
        return
    for p in a.parameters:
        node = m.sub(f"{names_of(p.name)} ({p.type}): change type to")
        choices = facts.parameter_type_choices(vocabulary, a, p.name)
        if not choices:
            node.add("(no other type fits its conditions)",
                     explain(f"every other type would make a condition of {a.name} about "
                             f"{names_of(p.name)} ill-typed: remove that condition first"))
        for t in choices:
            node.add(t, core("change_type", target=a.name, name=names_of(p.name), type=t))


# what execution does when a step fails (ExecutePlan.on_failure), and the choices it offers
ON_FAILURE = (("ask", "ask me (retry, continue, re-plan or stop)"),
              ("replan", "detect the scene and plan again by itself"),
              ("stop", "stop"))
CHOICES = (("retry", "Retry the step (after setting things right)"),
           ("continue", "Continue: the step is done (I did it by hand)"),
           ("replan", "Re-plan from what the camera sees"),
           ("stop", "Stop here"))


def waiting_menu(m: MenuNode, view: CoreView) -> None:
    """An execution that waits after a failed step: the thesis's per-step choices, first in
    the main menu while it waits."""
    prog = view.progress
    if prog.state != "waiting_for_choice":
        return
    w = m.sub(f"Execution waits: step {prog.step + 1} failed")
    w.add(f"(why: {prog.failure})", explain(f"step {prog.step + 1} failed: {prog.failure}"))
    for choice, label in CHOICES:
        if not prog.choices or choice in prog.choices:
            w.add(label, command("execution_choice", choice=choice))


def execution_menu(m: MenuNode, display: Optional[Display]) -> None:
    """What execution does when a step fails."""
    if display is None:
        return
    f = m.sub("When a step fails")
    for policy, label in ON_FAILURE:
        mark = "(*) " if display.on_failure == policy else "( ) "
        f.add(mark + label, command("on_failure", policy=policy))


def problems_menu(m: MenuNode, view: CoreView, vocabulary: Vocabulary,
                  display: Optional[Display] = None) -> None:
    existing = view.problem_names
    generated = names.numbered("problem", existing)
    m.add(f"New problem: named {generated}", core("add_problem", problem=generated))
    p = view.problem
    name = _saved_items_entries(
        m, "problem", existing, p.name if p is not None else "", "plans",
        "no problem is open: Problems > New problem, or Problems > Open",
        lambda: names.problem_name_suggestions(p, existing))
    if name is None:
        return
    det = m.sub("Detect initial state")
    det.add("with the camera", core("detect_initial_state", problem=name, use_model=False))
    det.add("from where the last execution left things",
            core("detect_initial_state", problem=name, use_model=True))
    types = m.sub("Object types")
    objects = [(n, t) for n, t in p.objects.items() if t != "position"]
    if not objects:
        types.add("(no objects: detect the initial state)",
                  explain(f"{name} has no objects yet: Problems > Detect initial state"))
    for n, t in objects:
        node = types.sub(f"{n} ({t}): change type to")
        for new in facts.retype_choices(vocabulary, t, exclude_root=True):
            if new != "position":
                node.add(new, core("change_object_type", target=name, name=n, type=new))
    usable = {n: t for n, t in p.objects.items() if t != UNKNOWN_TYPE}
    # the initial state and the goal are edited alike: each fact with "remove", then the
    # well-typed facts that are not there yet (core operations delete_/add_ + what)
    for title, listed, add_title, choices, what in (
            ("Initial facts", p.init, "Add a fact",
             facts.initial_fact_choices(vocabulary, usable, p.init), "initial_fact"),
            ("Goal", p.goal, "Add a goal fact",
             facts.goal_choices(vocabulary, usable, p.goal), "goal")):
        sub = m.sub(title)
        for lit in listed:
            sub.sub(vocabulary.english(lit)).add(
                "remove", core(f"delete_{what}", target=name, text=lit.pddl()))
        _fact_menu(sub.sub(add_title), vocabulary, choices,
                   lambda lit, what=what: core(f"add_{what}", target=name, text=lit.pddl()),
                   "(no objects: detect the initial state)")
    m.add(f"Solve {name}", command("solve", problem=name))
    m.add("Show plan", command("show_plan", problem=name))
    m.add("Show hints (why no plan?)", core("show_hints", problem=name))
    m.add("Execute plan", command("execute", problem=name))
    execution_menu(m, display)
    m.add("Stop the robot", command("stop"))


SHELF_PARAMETERS = (
    ("rows", "rows", ((1, "1"), (2, "as many as fit"))),
    ("columns", "columns", tuple((k, str(k)) for k in range(1, 8))),
    ("stacks", "stacks", tuple((k, str(k)) for k in range(1, 5)) + ((5, "5 or more"),)),
    ("row_gap", "row gap", ((0, "touching"), (1, "apart"))),
    ("column_gap", "column gap", ((0, "touching"), (1, "apart"))),
)


def shelf_menu(m: MenuNode, view: CoreView) -> None:
    s = view.shelf
    if s is None:
        m.add("(the shelf node is not running)",
              explain("no shelf arrangements: the shelf node (/shelf/arrangements) is not "
                      "running or has not said anything yet"))
        return
    m.add(f"status: {s.message or s.status}", explain(f"shelf: {s.message or s.status}"))
    props = m.sub("Suggested arrangements")
    if not s.proposals:
        props.add("(none)", explain("the shelf node proposes nothing yet"))
    for p in s.proposals:
        mark = "[x] " if s.selected_rank == p.rank else ""
        props.add(f"{mark}{p.rank}. {p.text} ({100.0 * p.probability:.0f} %)",
                  command("shelf", service="select", rank=p.rank))
    spec = m.sub("Specify")
    for param, title, values in SHELF_PARAMETERS:
        now = s.specified.get(param)
        node = spec.sub(f"{title}" + (f" (now {dict(values).get(now, now)})"
                                      if now is not None else ""))
        for value, label in values:
            node.add(label, command("shelf", service="specify", parameter=param, value=value,
                                    clear=False))
        if now is not None:
            node.add("forget it", command("shelf", service="specify", parameter=param, value=0,
                                          clear=True))
    spec.add("forget everything specified",
             command("shelf", service="specify", parameter="", value=0, clear=True))
    m.add("Confirm the selected arrangement (else the most likely)",
          command("shelf", service="confirm", rows=0))


# --------------------------------------------------------------------------------------------
# marker menus
# --------------------------------------------------------------------------------------------
def gripper_menu(arm: str, view: CoreView, display: Display, cell) -> MenuNode:
    root = MenuNode(f"{arm} gripper")
    ref = display.reference
    root.add(f"Save pose (relative to {ref or 'the nearest landmark'})",
             core("save_pose", arm=arm, reference=ref))
    rel = root.sub("Save pose relative to")
    rel.add("the nearest landmark", core("save_pose", arm=arm, reference=""))
    rel.add("base (absolute)", core("save_pose", arm=arm, reference="base"))
    for n in _landmark_names(view, cell):
        rel.add(n, core("save_pose", arm=arm, reference=n))
    if _gripper_word(cell, arm) == "suction":
        root.add("Suction on (grasp)", core("gripper", arm=arm, gripper_command="close",
                                            gripper_position=0.0))
        root.add("Suction off (release)", core("gripper", arm=arm, gripper_command="open",
                                               gripper_position=0.0))
    else:
        root.add("Close gripper (grasp)", core("gripper", arm=arm, gripper_command="close",
                                               gripper_position=0.0))
        root.add("Open gripper (release)", core("gripper", arm=arm, gripper_command="open",
                                                gripper_position=100.0))
    relaxed = display.relaxed.get(arm, False)
    root.add(("[x] " if relaxed else "[ ] ") + "Relax arm (drag the gripper to teach)",
             command("relax", arm=arm, relaxed=True))
    root.add(("[x] " if not relaxed else "[ ] ") + "Freeze arm (hold it still)",
             command("relax", arm=arm, relaxed=False))
    a = view.action
    if a is not None and a.name:
        root.add(f"Start demonstration of {a.name} on this arm",
                 core("start_demo", action=a.name, arm=arm))
    root.add("Stop demonstration", core("stop_demo"))
    return root


def _landmark_names(view: CoreView, cell) -> List[str]:
    out = list(cell.positions) if cell is not None else []
    if view.world is not None:
        out = list(dict.fromkeys(list(view.world.landmarks) + out))
    return out


def object_menu(name: str, type_name: str, view: CoreView, display: Display,
                vocabulary: Vocabulary) -> MenuNode:
    root = MenuNode(name)
    why = _reasons(view, name)
    root.add(f"{name}: {type_name} (why?)",
             explain(f"{name}: " + ("; ".join(why) if why else f"a {type_name}")))
    p = view.problem
    if p is not None and p.name and name in p.objects:
        node = root.sub(f"Change type in {p.name}")
        for t in facts.retype_choices(vocabulary, p.objects[name], exclude_root=True):
            if t != "position":
                node.add(t, core("change_object_type", target=p.name, name=name, type=t))
    else:
        root.add("Change type (open a problem that has it first)",
                 explain(f"types are corrected in a problem: open or make one and detect its "
                         f"initial state, then change {name}'s type"))
    mark = "[x] " if display.reference == name else ""
    root.add(f"{mark}Use as reference landmark for saved poses", command("reference", name=name))
    if display.reference == name:
        root.add("Stop using it (nearest landmark again)", command("reference", name=""))
    return root


def position_menu(name: str, display: Display) -> MenuNode:
    root = MenuNode(name)
    root.add(f"{name}: a table position", explain(f"{name} is a fixed table position"))
    mark = "[x] " if display.reference == name else ""
    root.add(f"{mark}Use as reference landmark for saved poses", command("reference", name=name))
    if display.reference == name:
        root.add("Stop using it (nearest landmark again)", command("reference", name=""))
    return root


def _reasons(view: CoreView, name: str) -> List[str]:
    w = view.world
    if w is None:
        return []
    out = []
    for f in w.facts:
        if f.args and f.args[0] == name and w.reason(f):
            out.append(w.reason(f))
    return out


def leaves_with(root: MenuNode, kind: str, **fields) -> List[Tuple[Tuple[str, ...], Command]]:
    """Leaves whose command is of a kind and has the given field values (for tests, the
    activity-log mapping and the CLI's "which menu does this" answer)."""
    out = []
    for path, cmd in root.leaves():
        if cmd is None or cmd.kind != kind:
            continue
        if all(cmd.get(k) == v for k, v in fields.items()):
            out.append((path, cmd))
    return out


def all_commands(root: MenuNode) -> Iterable[Command]:
    for _, cmd in root.leaves():
        if cmd is not None:
            yield cmd
