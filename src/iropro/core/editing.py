"""Checked edits of an action model: the user as the expert who corrects what was inferred.

Every edit returns a NEW ActionModel (the caller stores it in one transaction) or raises
CoreError with a sentence saying why it was refused:
* a fact the vocabulary cannot say (unknown predicate, wrong number of arguments, an argument of
  the wrong type, a name that is not a parameter);
* a contradiction inside the preconditions or inside the effects (a fact and its negation; "A is
  clear" together with "obj is on A"; an object on itself; two objects on each other);
* a duplicate, or removing/negating a condition the action does not have;
* a parameter type that is unknown, or that makes an existing condition ill-typed (named).
"""
from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass, field
from typing import Iterable, List, Mapping, Optional

from ..domain import ActionModel, DomainError, Parameter, Predicate, Vocabulary
from . import language
from .errors import CoreError

PRECONDITION = "precondition"
EFFECT = "effect"
SECTIONS = (PRECONDITION, EFFECT)

# The two predicates whose meaning the consistency rules know: something on an element means
# that element is not clear.
ON, CLEAR = "on", "clear"


def contradictions(vocabulary: Vocabulary, literals: Iterable[Predicate],
                   ground: bool = False) -> List[str]:
    """Why a set of literals that must hold together cannot (empty when it can).

    ground: the literals name objects, not variables, so two distinct names are two distinct
    things (one object on two supports, or two objects on one support, is impossible too).
    """
    lits = list(dict.fromkeys(literals))
    say = vocabulary.english
    out = []
    pos = [lit for lit in lits if not lit.negated]
    neg = {lit.positive() for lit in lits if lit.negated}
    for f in pos:
        if f in neg:
            out.append(f"'{say(f)}' and '{say(f.negate())}' cannot both hold")
    ons = [lit for lit in pos if lit.name == ON and len(lit.args) == 2]
    clear = {lit.args[0] for lit in pos if lit.name == CLEAR and len(lit.args) == 1}
    for o in ons:
        if o.args[0] == o.args[1]:
            out.append(f"'{say(o)}': nothing can be on itself")
        if o.args[1] in clear:
            c = Predicate(CLEAR, (o.args[1],))
            out.append(f"'{say(c)}' contradicts '{say(o)}': an element with something on it "
                       f"is not clear")
    for a, b in itertools.combinations(ons, 2):
        if a.args == (b.args[1], b.args[0]) and a.args[0] != a.args[1]:
            out.append(f"'{say(a)}' and '{say(b)}': two things cannot be on each other")
        elif ground and a.args[0] == b.args[0] and a.args[1] != b.args[1]:
            out.append(f"'{say(a)}' and '{say(b)}': one object cannot be on two things at once")
        elif ground and a.args[1] == b.args[1] and a.args[0] != b.args[0]:
            out.append(f"'{say(a)}' and '{say(b)}': only one object fits on "
                       f"{language.strip(a.args[1])}")
    return out


@dataclass
class Edit:
    action: ActionModel
    message: str
    warnings: List[str] = field(default_factory=list)


class ActionEditor:
    def __init__(self, vocabulary: Vocabulary):
        self.vocabulary = vocabulary

    # ---- reading ------------------------------------------------------------------------------
    def literal(self, action: ActionModel, given, bindings: Optional[Mapping[str, str]] = None
                ) -> Predicate:
        """A Predicate or English text -> a checked literal over the action's variables."""
        lit = language.read_literal(self.vocabulary, given)
        lit = language.to_parameters(lit, action, bindings)
        try:
            self.vocabulary.check(lit, action.type_of())
        except DomainError as exc:
            raise CoreError(f"{action.name}: {exc}") from None
        return lit

    @staticmethod
    def _section(section: str) -> str:
        s = (section or "").strip().lower()
        aliases = {"pre": PRECONDITION, "preconditions": PRECONDITION, "precondition": PRECONDITION,
                   "eff": EFFECT, "effects": EFFECT, "effect": EFFECT}
        if s not in aliases:
            raise CoreError(f"section must be precondition or effect, got '{section}'")
        return aliases[s]

    def _check_section(self, action: ActionModel, section: str, literals: List[Predicate]):
        problems = contradictions(self.vocabulary, literals)
        if problems:
            what = "preconditions" if section == PRECONDITION else "effects"
            raise CoreError(f"refused: the {what} of {action.name} would contradict each "
                            f"other: {'; '.join(problems)}")

    @staticmethod
    def _list(action: ActionModel, section: str) -> List[Predicate]:
        return action.preconditions if section == PRECONDITION else action.effects

    # ---- conditions ---------------------------------------------------------------------------
    def add(self, action: ActionModel, section: str, given,
            bindings: Optional[Mapping[str, str]] = None) -> Edit:
        section = self._section(section)
        lit = self.literal(action, given, bindings)
        new = copy.deepcopy(action)
        lst = self._list(new, section)
        say = self.vocabulary.english
        if lit in lst:
            raise CoreError(f"'{say(lit)}' is already {_a(section)} of {action.name}")
        lst.append(lit)
        self._check_section(action, section, lst)
        warnings = []
        if section == EFFECT and lit in new.preconditions:
            warnings.append(f"'{say(lit)}' is already required before {action.name}: as an effect "
                            f"it changes nothing")
        return Edit(new, f"added {section} '{say(lit)}' to {action.name}", warnings)

    def remove(self, action: ActionModel, section: str, given,
               bindings: Optional[Mapping[str, str]] = None) -> Edit:
        section = self._section(section)
        lit = self._existing(action, section, given, bindings)
        new = copy.deepcopy(action)
        self._list(new, section).remove(lit)
        return Edit(new, f"removed {section} '{self.vocabulary.english(lit)}' from {action.name}")

    def negate(self, action: ActionModel, section: str, given,
               bindings: Optional[Mapping[str, str]] = None) -> Edit:
        section = self._section(section)
        lit = self._existing(action, section, given, bindings)
        new = copy.deepcopy(action)
        lst = self._list(new, section)
        flipped = lit.negate()
        if flipped in lst:
            raise CoreError(f"'{self.vocabulary.english(flipped)}' is already {_a(section)} of "
                            f"{action.name}: remove '{self.vocabulary.english(lit)}' instead")
        lst[lst.index(lit)] = flipped
        self._check_section(action, section, lst)
        say = self.vocabulary.english
        return Edit(new, f"{section} '{say(lit)}' of {action.name} is now '{say(flipped)}'")

    def _existing(self, action, section, given, bindings) -> Predicate:
        lit = language.to_parameters(language.read_literal(self.vocabulary, given), action,
                                     bindings)
        lst = self._list(action, section)
        if lit not in lst:
            have = "; ".join(self.vocabulary.english(other) for other in lst) or "none"
            raise CoreError(f"'{self.vocabulary.english(lit)}' is not {_a(section)} of "
                            f"{action.name} (its {section}s: {have})")
        return lit

    # ---- parameters ---------------------------------------------------------------------------
    def set_type(self, action: ActionModel, parameter: str, new_type: str) -> Edit:
        types = self.vocabulary.types
        if new_type not in types:
            raise CoreError(f"unknown type '{new_type}' (known: {', '.join(types.depth_order())})")
        var = language.to_parameters(Predicate("_", (parameter,)), action).args[0]
        old = action.parameter(var).type
        if old == new_type:
            raise CoreError(f"{language.strip(var)} is already {_a(new_type)}")
        new = copy.deepcopy(action)
        new.parameters = [Parameter(p.name, new_type) if p.name == var else p
                          for p in new.parameters]
        bad = []
        for lit in new.preconditions + new.effects:
            if var not in lit.args:
                continue
            try:
                self.vocabulary.check(lit, new.type_of())
            except DomainError as exc:
                bad.append(str(exc))
        if bad:
            raise CoreError(f"cannot make {language.strip(var)} {_a(new_type)}: "
                            f"{'; '.join(bad)}. Remove or change "
                            f"{'that condition' if len(bad) == 1 else 'those conditions'} first")
        if types.is_a(new_type, old):
            how = f"specialised from {old} to {new_type}: {action.name} now applies to fewer things"
        elif types.is_a(old, new_type):
            how = f"generalised from {old} to {new_type}: {action.name} now applies to more things"
        else:
            how = f"changed from {old} to {new_type}"
        return Edit(new, f"{language.strip(var)} {how}")

    # ---- whole actions ------------------------------------------------------------------------
    def problems(self, action: ActionModel) -> List[str]:
        """Everything wrong with an action (used on import, where nothing was checked yet)."""
        out = []
        names = [p.name for p in action.parameters]
        for n in names:
            if names.count(n) > 1:
                out.append(f"parameter {n} is declared twice")
        for p in action.parameters:
            if p.type not in self.vocabulary.types:
                out.append(f"parameter {p.name} has unknown type '{p.type}'")
        if out:
            return sorted(set(out))
        for lit in action.preconditions + action.effects:
            try:
                self.vocabulary.check(lit, action.type_of())
            except DomainError as exc:
                out.append(str(exc))
        for section in SECTIONS:
            out += contradictions(self.vocabulary, self._list(action, section))
        return out


def _a(section: str) -> str:
    return ("an " if section[0] in "aeiou" else "a ") + section
