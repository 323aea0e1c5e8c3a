"""The shared vocabulary of iropro, as plain Python: types, facts, landmarks, actions, problems.

Every component speaks these objects: perception produces Landmarks, the teaching core turns them
into a WorldState and infers ActionModels, the planner consumes a Domain and a Problem written as
PDDL (iropro.pddl), and execution walks PlanSteps. ROS messages mirror them one to one
(iropro.rosmsg converts). Nothing here needs ROS, so all of it is unit-tested without a master.
"""
from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

KIND_POSITION = "position"
KIND_OBJECT = "object"
UNKNOWN_TYPE = "unknown"


class DomainError(ValueError):
    """A request that the domain's rules refuse (wrong arity, wrong type, unknown name, ...)."""


# --------------------------------------------------------------------------------------------
# Types
# --------------------------------------------------------------------------------------------
class TypeHierarchy:
    """A tree of types: element > {position, object}; object > {cube, base, roof}.

    Kept as child -> parent so that "is a cube an element?" is a walk up the tree, which is the
    question typing asks all the time (a parameter of type element accepts a cube).
    """

    def __init__(self, parents: Mapping[str, Optional[str]]):
        self._parents: Dict[str, Optional[str]] = dict(parents)
        roots = [t for t, p in self._parents.items() if p is None]
        if len(roots) != 1:
            raise DomainError(f"a type hierarchy needs exactly one root type, got {sorted(roots)}")
        for t, p in self._parents.items():
            if p is not None and p not in self._parents:
                raise DomainError(f"type '{t}' has unknown parent type '{p}'")
        for t in self._parents:
            seen = set()
            while t is not None:
                if t in seen:
                    raise DomainError(f"type hierarchy has a cycle through '{t}'")
                seen.add(t)
                t = self._parents[t]
        self.root = roots[0]

    def __contains__(self, name):
        return name in self._parents

    def __iter__(self):
        return iter(self._parents)

    def __eq__(self, other):
        return isinstance(other, TypeHierarchy) and self._parents == other._parents

    def __repr__(self):
        return f"TypeHierarchy({self._parents!r})"

    @property
    def parents(self) -> Dict[str, Optional[str]]:
        return dict(self._parents)

    def parent(self, name: str) -> Optional[str]:
        self.require(name)
        return self._parents[name]

    def require(self, name: str) -> None:
        if name not in self._parents:
            raise DomainError(f"unknown type '{name}' (known: {', '.join(self._parents)})")

    def ancestors(self, name: str) -> List[str]:
        """The type itself, then its parent, up to the root."""
        self.require(name)
        out = []
        t: Optional[str] = name
        while t is not None:
            out.append(t)
            t = self._parents[t]
        return out

    def is_a(self, name: str, ancestor: str) -> bool:
        """True when `name` is `ancestor` or one of its subtypes."""
        return ancestor in self.ancestors(name)

    def children(self, name: str) -> List[str]:
        self.require(name)
        return [t for t, p in self._parents.items() if p == name]

    def descendants(self, name: str) -> List[str]:
        """All strict subtypes, breadth first."""
        out, frontier = [], [name]
        while frontier:
            kids = [c for t in frontier for c in self.children(t)]
            out.extend(kids)
            frontier = kids
        return out

    def leaves(self) -> List[str]:
        return [t for t in self._parents if not self.children(t)]

    def depth_order(self) -> List[str]:
        """Types with every parent before its children (for writing PDDL :types)."""
        return [self.root] + self.descendants(self.root)


# --------------------------------------------------------------------------------------------
# Facts
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, order=True)
class Predicate:
    """A fact or literal: on(obj1, posA), or with negated=True, "obj1 is not on posA".

    Arguments are landmark names in a state and variables (?obj) in an action model.
    """

    name: str
    args: Tuple[str, ...] = ()
    negated: bool = False

    def __post_init__(self):
        if not isinstance(self.args, tuple):
            object.__setattr__(self, "args", tuple(self.args))

    def positive(self) -> "Predicate":
        return Predicate(self.name, self.args, False) if self.negated else self

    def negate(self) -> "Predicate":
        return Predicate(self.name, self.args, not self.negated)

    def substitute(self, mapping: Mapping[str, str]) -> "Predicate":
        """Replace arguments through mapping (variables to landmarks or back); others stay."""
        return Predicate(self.name, tuple(mapping.get(a, a) for a in self.args), self.negated)

    def atom_pddl(self) -> str:
        return "(" + " ".join((self.name,) + self.args) + ")"

    def pddl(self) -> str:
        atom = self.atom_pddl()
        return f"(not {atom})" if self.negated else atom

    def __str__(self):
        return self.pddl()

    @staticmethod
    def parse(text: str) -> "Predicate":
        """Parse '(on obj1 posA)' or '(not (clear posB))'."""
        tokens = re.findall(r"[()]|[^\s()]+", text)
        neg = False
        if tokens[:2] == ["(", "not"] and tokens[-2:] == [")", ")"]:
            neg, tokens = True, tokens[2:-1]
        if len(tokens) < 3 or tokens[0] != "(" or tokens[-1] != ")" or "(" in tokens[1:-1] \
                or ")" in tokens[1:-1]:
            raise DomainError(f"not a literal: {text!r} (expected e.g. '(on obj1 posA)')")
        return Predicate(tokens[1], tuple(tokens[2:-1]), neg)


@dataclass(frozen=True)
class PredicateDef:
    """A predicate of the domain: its typed parameters and how it reads in English."""

    name: str
    params: Tuple[Tuple[str, str], ...]     # ((variable, type), ...), e.g. (("?o", "object"), ...)
    english: str = ""                       # "{0} is on {1}"
    negated_english: str = ""               # "{0} is not on {1}"
    meaning: str = ""

    @property
    def arity(self) -> int:
        return len(self.params)

    @property
    def param_types(self) -> Tuple[str, ...]:
        return tuple(t for _, t in self.params)


class Vocabulary:
    """Types plus predicate definitions: what facts can be said, and how to say them in English."""

    def __init__(self, types: TypeHierarchy, predicates: Iterable[PredicateDef]):
        self.types = types
        self.predicates: Dict[str, PredicateDef] = {}
        for p in predicates:
            for _, t in p.params:
                types.require(t)
            self.predicates[p.name] = p

    def definition(self, name: str) -> PredicateDef:
        try:
            return self.predicates[name]
        except KeyError:
            raise DomainError(f"unknown predicate '{name}' (known: {', '.join(self.predicates)})") \
                from None

    def check(self, fact: Predicate, type_of: Mapping[str, str]) -> None:
        """Refuse a fact with the wrong number of arguments or an argument of the wrong type.

        type_of maps each argument (landmark or variable) to its type.
        """
        d = self.definition(fact.name)
        if len(fact.args) != d.arity:
            raise DomainError(
                f"'{fact.name}' takes {d.arity} argument{'s' if d.arity != 1 else ''} "
                f"({', '.join(d.param_types)}), got {len(fact.args)}: {self.english(fact)}")
        for i, (arg, want) in enumerate(zip(fact.args, d.param_types)):
            name = arg[1:] if arg.startswith("?") else arg
            if arg not in type_of:
                raise DomainError(f"'{name}' is not a parameter or landmark here")
            have = type_of[arg]
            if have == UNKNOWN_TYPE or not self.types.is_a(have, want):
                raise DomainError(f"'{fact.name}' needs {_a(want)} as argument {i + 1}, "
                                  f"but {name} is {_a(have)}: {self.english(fact)}")

    def english(self, fact: Predicate) -> str:
        """'obj1 is on posA' / 'posB is not clear'; variables lose their '?'."""
        d = self.predicates.get(fact.name)
        args = [a[1:] if a.startswith("?") else a for a in fact.args]
        template = None
        if d is not None and len(args) == d.arity:
            template = d.negated_english if fact.negated else d.english
        if not template:
            text = f"{fact.name}({', '.join(args)})"
            return f"not {text}" if fact.negated else text
        return template.format(*args)

    def parse_english(self, text: str) -> Predicate:
        """Read back what english() writes: 'obj is clear' -> clear(?obj) when obj is a variable.

        Names are returned as written; a caller that knows the action's parameters maps 'obj'
        to '?obj'. The longest matching template wins, so 'is not on' is never read as 'is on'.
        """
        words = " ".join(text.strip().split())
        candidates = []
        for d in self.predicates.values():
            for template, neg in ((d.negated_english, True), (d.english, False)):
                if not template:
                    continue
                pattern = re.escape(template)
                for i in range(d.arity):
                    pattern = pattern.replace(re.escape("{%d}" % i), r"(?P<a%d>[^\s]+)" % i)
                m = re.fullmatch(pattern, words, flags=re.IGNORECASE)
                if m:
                    candidates.append((len(template), Predicate(
                        d.name, tuple(m.group(f"a{i}") for i in range(d.arity)), neg)))
        if not candidates:
            examples = "; ".join(d.english.format(*[t for t in d.param_types])
                                 for d in self.predicates.values() if d.english)
            raise DomainError(f"cannot read {text!r} as a fact; say it like: {examples}")
        return max(candidates, key=lambda c: c[0])[1]


def _a(word: str) -> str:
    return ("an " if word[:1].lower() in "aeiou" else "a ") + word


# --------------------------------------------------------------------------------------------
# Landmarks and world state
# --------------------------------------------------------------------------------------------
@dataclass
class Landmark:
    """A table position or a perceived object, with its box in `frame` (normally base)."""

    name: str
    kind: str                                   # KIND_POSITION or KIND_OBJECT
    type: str
    position: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)   # x, y, z, w
    size: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    color: Tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)
    frame: str = "base"
    point_count: int = 0

    def __post_init__(self):
        if self.kind not in (KIND_POSITION, KIND_OBJECT):
            raise DomainError(f"landmark '{self.name}': kind must be position or object, "
                              f"got '{self.kind}'")
        self.position = tuple(float(v) for v in self.position)
        self.orientation = tuple(float(v) for v in self.orientation)
        self.size = tuple(float(v) for v in self.size)
        self.color = tuple(float(v) for v in self.color)
        if len(self.color) == 3:
            self.color = self.color + (1.0,)


class WorldState:
    """What the robot believes: landmarks and the positive facts that hold (closed world).

    Each fact may carry a reason ("obj1's centre is 0.01 m from posA"), shown by the GUI so a user
    can see why the robot thinks something, and correct it.
    """

    def __init__(self, landmarks: Iterable[Landmark] = (), facts: Iterable[Predicate] = (),
                 reasons: Optional[Mapping[Predicate, str]] = None):
        self.landmarks: Dict[str, Landmark] = {}
        for lm in landmarks:
            self.add_landmark(lm)
        self._facts: Dict[Predicate, str] = {}
        for f in facts:
            self.add(f, (reasons or {}).get(f, ""))

    # landmarks
    def add_landmark(self, lm: Landmark) -> None:
        if lm.name in self.landmarks:
            raise DomainError(f"two landmarks are named '{lm.name}'")
        self.landmarks[lm.name] = lm

    def type_of(self) -> Dict[str, str]:
        return {n: lm.type for n, lm in self.landmarks.items()}

    # facts
    @property
    def facts(self) -> List[Predicate]:
        return sorted(self._facts)

    def reason(self, fact: Predicate) -> str:
        return self._facts.get(fact.positive(), "")

    def add(self, fact: Predicate, reason: str = "") -> None:
        if fact.negated:
            raise DomainError(f"a state holds only true facts; {fact.pddl()} means removing it")
        self._facts[fact] = reason or self._facts.get(fact, "")

    def remove(self, fact: Predicate) -> None:
        self._facts.pop(fact.positive(), None)

    def holds(self, literal: Predicate) -> bool:
        """Closed world: a negated literal holds when its atom is absent."""
        return (literal.positive() in self._facts) != literal.negated

    def apply(self, effects: Iterable[Predicate], reason: str = "") -> None:
        """Delete-then-add: when one action deletes and adds the same fact, the add wins."""
        effects = list(effects)
        for e in effects:
            if e.negated:
                self.remove(e)
        for e in effects:
            if not e.negated:
                self.add(e, reason)

    def copy(self) -> "WorldState":
        out = WorldState()
        out.landmarks = {n: copy.copy(lm) for n, lm in self.landmarks.items()}
        out._facts = dict(self._facts)
        return out

    def __eq__(self, other):
        return isinstance(other, WorldState) and set(self._facts) == set(other._facts) \
            and set(self.landmarks) == set(other.landmarks)

    def __repr__(self):
        return f"WorldState({len(self.landmarks)} landmarks, {len(self._facts)} facts)"


# --------------------------------------------------------------------------------------------
# Actions, problems, plans
# --------------------------------------------------------------------------------------------
KEYFRAME_POSE = "pose"
KEYFRAME_GRIPPER = "gripper"
GRIPPER_OPEN = "open"
GRIPPER_CLOSE = "close"


@dataclass
class Keyframe:
    """One step of a demonstration on one arm.

    A pose keyframe is the gripper's tool-frame pose relative to a reference landmark (an action
    parameter such as ?obj once the action is lifted), so replaying on moved objects moves it too.
    A gripper keyframe opens or closes the claw, or switches the suction cup off or on.
    """

    arm: str
    kind: str                                           # KEYFRAME_POSE or KEYFRAME_GRIPPER
    reference: str = "base"
    position: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    joint_seed: Tuple[float, ...] = ()
    gripper_command: str = ""                           # GRIPPER_OPEN / GRIPPER_CLOSE
    gripper_position: float = 0.0                       # claw opening in percent

    def __post_init__(self):
        if self.arm not in ("left", "right"):
            raise DomainError(f"keyframe arm must be left or right, got '{self.arm}'")
        if self.kind not in (KEYFRAME_POSE, KEYFRAME_GRIPPER):
            raise DomainError(f"keyframe kind must be pose or gripper, got '{self.kind}'")
        if self.kind == KEYFRAME_GRIPPER and self.gripper_command not in (GRIPPER_OPEN,
                                                                          GRIPPER_CLOSE):
            raise DomainError(f"gripper keyframe needs command open or close, "
                              f"got '{self.gripper_command}'")
        self.position = tuple(float(v) for v in self.position)
        self.orientation = tuple(float(v) for v in self.orientation)
        self.joint_seed = tuple(float(v) for v in self.joint_seed)


@dataclass(frozen=True)
class Parameter:
    name: str       # ?obj
    type: str       # cube


@dataclass
class ActionModel:
    """A taught action: typed parameters, preconditions, effects (negated = delete), keyframes."""

    name: str
    parameters: List[Parameter] = field(default_factory=list)
    preconditions: List[Predicate] = field(default_factory=list)
    effects: List[Predicate] = field(default_factory=list)
    arm: str = "left"
    keyframes: List[Keyframe] = field(default_factory=list)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise DomainError(f"action '{self.name}' has no parameter '{name}'")

    def type_of(self) -> Dict[str, str]:
        return {p.name: p.type for p in self.parameters}

    def bind(self, args: Sequence[str]) -> Dict[str, str]:
        if len(args) != len(self.parameters):
            raise DomainError(f"action '{self.name}' takes {len(self.parameters)} arguments, "
                              f"got {len(args)}")
        return {p.name: a for p, a in zip(self.parameters, args)}

    def ground(self, args: Sequence[str]) -> Tuple[List[Predicate], List[Predicate]]:
        """(preconditions, effects) with the parameters replaced by the given landmarks."""
        m = self.bind(args)
        return ([p.substitute(m) for p in self.preconditions],
                [e.substitute(m) for e in self.effects])

    def applicable(self, state: WorldState, args: Sequence[str]) -> bool:
        pre, _ = self.ground(args)
        return all(state.holds(p) for p in pre)


@dataclass
class Domain:
    """A planning domain: the vocabulary's types and predicates plus the taught actions."""

    name: str
    types: TypeHierarchy
    predicates: List[PredicateDef]
    actions: List[ActionModel] = field(default_factory=list)
    constants: Dict[str, str] = field(default_factory=dict)
    requirements: Tuple[str, ...] = (":strips", ":typing", ":negative-preconditions")

    def action(self, name: str) -> ActionModel:
        for a in self.actions:
            if a.name.lower() == name.lower():
                return a
        raise DomainError(f"no action named '{name}'")

    def vocabulary(self) -> Vocabulary:
        return Vocabulary(self.types, self.predicates)


@dataclass
class PlanStep:
    action: str
    args: Tuple[str, ...] = ()
    text: str = ""

    def __post_init__(self):
        self.args = tuple(self.args)

    def pddl(self) -> str:
        return "(" + " ".join((self.action,) + self.args) + ")"


@dataclass
class Problem:
    """Objects (name -> type, in order), the initial facts and the goal literals."""

    name: str
    domain: str = "iropro"
    objects: Dict[str, str] = field(default_factory=dict)
    init: List[Predicate] = field(default_factory=list)
    goal: List[Predicate] = field(default_factory=list)
    landmarks: Dict[str, Landmark] = field(default_factory=dict)   # geometry; not part of PDDL

    def initial_state(self) -> WorldState:
        return WorldState(self.landmarks.values(), self.init)

    def goal_holds(self, state: WorldState) -> bool:
        return all(state.holds(g) for g in self.goal)

    def resolve(self, name: str) -> str:
        """An object's name as declared, from any spelling (planners may lower-case names)."""
        for n in self.objects:
            if n.lower() == name.lower():
                return n
        raise DomainError(f"problem '{self.name}' has no object '{name}'")


def simulate_plan(domain: Domain, problem: Problem, steps: Sequence[PlanStep]) -> WorldState:
    """Apply a plan symbolically; raises DomainError naming the first step that does not apply."""
    state = WorldState(facts=problem.init)
    for i, step in enumerate(steps, 1):
        action = domain.action(step.action)
        args = [problem.resolve(a) for a in step.args]
        pre, eff = action.ground(args)
        missing = [p for p in pre if not state.holds(p)]
        if missing:
            raise DomainError(f"step {i} {step.pddl()} does not apply: "
                              f"{', '.join(m.pddl() for m in missing)} not true")
        state.apply(eff)
    return state
