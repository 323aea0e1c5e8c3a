"""Export and import: PDDL files (what other planners and people read) and a JSON bundle (all of
it: actions with their keyframes, demonstrations, problems with their geometry, plans).

Imports are checked completely before anything is stored, and refused with file:line: field:
message: a type or predicate the work cell does not know, an ill-typed or contradictory action,
a name that is already taken (unless replace is asked for). PDDL carries no motion, so actions
imported from PDDL have no keyframes until demonstrated, and problems no geometry until the
initial state is detected (both are said as warnings).
"""
from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

from .. import pddl, yamlio
from ..domain import ActionModel, Domain, DomainError, Problem, Vocabulary
from . import serialize
from .demonstration import Demonstration
from .editing import ActionEditor
from .errors import CoreError
from .solving import Solution
from .store import SCHEMA_VERSION

BUNDLE_FORMAT = "iropro-bundle"
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")


@dataclass
class Contents:
    """Everything one export holds or one import brings."""

    actions: List[ActionModel] = field(default_factory=list)
    demonstrations: List[Tuple[Demonstration, Dict[str, str]]] = field(default_factory=list)
    problems: List[Problem] = field(default_factory=list)
    plans: List[Solution] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)


def _write(path: str, text: str) -> None:
    """Write a whole file or nothing (a crash leaves the old file, never half a new one)."""
    tmp = f"{path}.partial"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _read(path: str) -> str:
    try:
        return yamlio.read_text(path)
    except yamlio.InputError as exc:
        raise CoreError(str(exc)) from None


# ---- PDDL -----------------------------------------------------------------------------------
def export_pddl(folder: str, domain: Domain, problems: List[Problem]) -> List[str]:
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise CoreError(f"{folder}: cannot create the folder: {exc.strerror}") from None
    files = [os.path.join(folder, "domain.pddl")]
    try:
        _write(files[0], pddl.write_domain(domain))
        for p in problems:
            q = Problem(p.name, domain.name, dict(p.objects), list(p.init), list(p.goal))
            path = os.path.join(folder, f"{p.name}.pddl")
            _write(path, pddl.write_problem(q))
            files.append(path)
    except OSError as exc:
        raise CoreError(f"{folder}: cannot write: {exc.strerror}") from None
    return files


def import_pddl(paths: List[str], vocabulary: Vocabulary) -> Contents:
    """Domain files give actions, problem files give problems (a domain file, if any, first)."""
    out = Contents()
    texts = [(p, _read(p)) for p in paths]
    domain = None
    for path, text in texts:
        if re.search(r"\(\s*domain\s", text, re.IGNORECASE) and \
                re.search(r"\(\s*define\s*\(\s*domain", text, re.IGNORECASE):
            try:
                domain, warnings = pddl.read_domain(text, path)
            except pddl.PddlError as exc:
                raise CoreError(str(exc)) from None
            out.warnings += warnings
            _check_vocabulary(domain, vocabulary, path)
            editor = ActionEditor(vocabulary)
            for a in domain.actions:
                problems = editor.problems(a)
                if problems:
                    raise CoreError(f"{path}: action '{a.name}': {'; '.join(problems)}")
                out.actions.append(a)
                out.warnings.append(f"{a.name} comes from PDDL and has no demonstrated motion: "
                                    f"demonstrate it before executing plans that use it")
    for path, text in texts:
        if not re.search(r"\(\s*define\s*\(\s*problem", text, re.IGNORECASE):
            if not re.search(r"\(\s*define\s*\(\s*domain", text, re.IGNORECASE):
                raise CoreError(f"{path}:1: neither a PDDL domain nor a PDDL problem")
            continue
        check = domain or Domain("iropro", vocabulary.types,
                                 list(vocabulary.predicates.values()))
        try:
            prob, warnings = pddl.read_problem(text, path, check)
        except pddl.PddlError as exc:
            raise CoreError(str(exc)) from None
        out.warnings += warnings
        for n, t in prob.objects.items():
            if t not in vocabulary.types:
                raise CoreError(f"{path}: object '{n}' has type '{t}', which the work cell does "
                                f"not know (known: {', '.join(vocabulary.types.depth_order())})")
        out.problems.append(prob)
        out.warnings.append(f"problem {prob.name} comes from PDDL and has no geometry: detect "
                            f"its initial state before executing a plan")
    return out


def _check_vocabulary(domain: Domain, vocabulary: Vocabulary, path: str) -> None:
    for t, parent in domain.types.parents.items():
        if t not in vocabulary.types:
            raise CoreError(f"{path}: type '{t}' is not a type of the work cell (known: "
                            f"{', '.join(vocabulary.types.depth_order())})")
        if parent is not None and vocabulary.types.parent(t) != parent:
            raise CoreError(f"{path}: type '{t}' is under '{parent}' here but under "
                            f"'{vocabulary.types.parent(t)}' in the work cell")
    for p in domain.predicates:
        if p.name not in vocabulary.predicates:
            raise CoreError(f"{path}: predicate '{p.name}' is not one of the work cell's "
                            f"({', '.join(vocabulary.predicates)})")
        if p.arity != vocabulary.predicates[p.name].arity:
            raise CoreError(f"{path}: predicate '{p.name}' takes "
                            f"{vocabulary.predicates[p.name].arity} arguments in the work cell, "
                            f"{p.arity} here")


# ---- JSON bundle ----------------------------------------------------------------------------
def bundle(domain: Domain, contents: Contents) -> dict:
    return {"format": BUNDLE_FORMAT, "schema_version": SCHEMA_VERSION, "domain": domain.name,
            "types": domain.types.parents,
            "predicates": {p.name: [t for _, t in p.params] for p in domain.predicates},
            "actions": [serialize.action_to(a) for a in contents.actions],
            "demonstrations": [serialize.demonstration_to(d, b)
                               for d, b in contents.demonstrations],
            "problems": [serialize.problem_to(p) for p in contents.problems],
            "plans": [serialize.solution_to(s) for s in contents.plans]}


def export_bundle(path: str, domain: Domain, contents: Contents) -> List[str]:
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        _write(path, json.dumps(bundle(domain, contents), indent=1) + "\n")
    except OSError as exc:
        raise CoreError(f"{path}: cannot write: {exc.strerror}") from None
    return [path]


def import_bundle(path: str, vocabulary: Vocabulary) -> Contents:
    doc = yamlio.load_text(_read(path), path)      # JSON is YAML: this gives line numbers
    d = doc.data
    if not isinstance(d, dict) or d.get("format") != BUNDLE_FORMAT:
        raise doc.error("format", f"not an iropro bundle (expected format: {BUNDLE_FORMAT})")
    version = d.get("schema_version")
    if not isinstance(version, int) or version > SCHEMA_VERSION:
        raise doc.error("schema_version", f"this iropro reads bundles up to version "
                                          f"{SCHEMA_VERSION}, got {version!r}")
    types = d.get("types", {})
    if not isinstance(types, dict):
        raise doc.error("types", "must be a mapping of type -> parent")
    for t, parent in types.items():
        if t not in vocabulary.types:
            raise doc.error(f"types.{t}", f"'{t}' is not a type of the work cell")
        if parent != vocabulary.types.parent(t):
            raise doc.error(f"types.{t}", f"parent '{parent}' differs from the work cell's "
                                          f"'{vocabulary.types.parent(t)}'")
    out = Contents()
    editor = ActionEditor(vocabulary)
    for i, a in enumerate(_list(doc, d, "actions")):
        action = serialize.action_from(doc, a, f"actions[{i}]")
        if not NAME_RE.match(action.name):
            raise doc.error(f"actions[{i}].name", f"'{action.name}' is not a valid action name")
        problems = editor.problems(action)
        if problems:
            raise doc.error(f"actions[{i}]", f"action '{action.name}': {'; '.join(problems)}")
        out.actions.append(action)
    names = {a.name for a in out.actions}
    for i, x in enumerate(_list(doc, d, "demonstrations")):
        demo, b = serialize.demonstration_from(doc, x, f"demonstrations[{i}]")
        if demo.action not in names:
            raise doc.error(f"demonstrations[{i}].action", f"no action '{demo.action}' in the "
                                                           f"bundle")
        out.demonstrations.append((demo, b))
    for i, x in enumerate(_list(doc, d, "problems")):
        prob = serialize.problem_from(doc, x, f"problems[{i}]")
        for n, t in prob.objects.items():
            if t not in vocabulary.types:
                raise doc.error(f"problems[{i}].objects", f"object '{n}' has unknown type '{t}'")
        for section, lits in (("init", prob.init), ("goal", prob.goal)):
            for lit in lits:
                try:
                    vocabulary.check(lit, prob.objects)
                except DomainError as exc:
                    raise doc.error(f"problems[{i}].{section}", str(exc)) from None
        out.problems.append(prob)
    pnames = {p.name for p in out.problems}
    for i, x in enumerate(_list(doc, d, "plans")):
        s = serialize.solution_from(doc, x, f"plans[{i}]")
        if s.problem not in pnames:
            raise doc.error(f"plans[{i}].problem", f"no problem '{s.problem}' in the bundle")
        out.plans.append(s)
    return out


def _list(doc, d, key):
    v = d.get(key, [])
    if not isinstance(v, list):
        raise doc.error(key, "must be a list")
    return v
