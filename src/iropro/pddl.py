"""PDDL text for iropro domains and problems: written for the planner, read back for import.

The writer emits the STRIPS subset our planner reads (typing, negative preconditions). The
reader accepts what the writer writes plus the habits of the thesis's appendix F: a goal that is a
bare list of facts without `and`, and negated facts in :init (meaningless under the closed world,
so they are dropped with a warning). read(write(x)) == x for everything PDDL can express; the
keyframes and the arm of an action live in the database, not in PDDL.
"""
from __future__ import annotations

import re
from typing import Dict, List, Optional, Tuple

from .domain import (ActionModel, Domain, Parameter, Predicate, PredicateDef, Problem,
                     TypeHierarchy, DomainError)


class PddlError(ValueError):
    def __init__(self, source, line, col, message):
        self.source, self.line, self.col, self.message = source, line, col, message
        super().__init__(f"{source}:{line}:{col}: {message}")


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------
def _literal_block(literals: List[Predicate], indent: str) -> str:
    if not literals:
        return "()"
    if len(literals) == 1:
        return literals[0].pddl()
    inner = ("\n" + indent + "     ").join(literal.pddl() for literal in literals)
    return f"(and {inner})"


def _typed_list(pairs: List[Tuple[str, str]]) -> str:
    """'?a ?b - t1 ?c - t2' keeping order, grouping neighbours of one type."""
    out, i = [], 0
    while i < len(pairs):
        j = i
        while j < len(pairs) and pairs[j][1] == pairs[i][1]:
            j += 1
        out.append(" ".join(n for n, _ in pairs[i:j]) + " - " + pairs[i][1])
        i = j
    return " ".join(out)


def write_domain(domain: Domain) -> str:
    lines = [f"(define (domain {domain.name})",
             f"  (:requirements {' '.join(domain.requirements)})",
             "  (:types"]
    types = domain.types
    for parent in types.depth_order():
        kids = types.children(parent)
        if kids:
            lines.append(f"    {' '.join(kids)} - {parent}")
    if not types.children(types.root):
        lines.append(f"    {types.root}")
    lines[-1] += ")"
    if domain.constants:
        lines.append(f"  (:constants {_typed_list(list(domain.constants.items()))})")
    lines.append("  (:predicates")
    for p in domain.predicates:
        lines.append(f"    ({p.name}{' ' + _typed_list(list(p.params)) if p.params else ''})")
    lines[-1] += ")"
    for a in domain.actions:
        params = _typed_list([(p.name, p.type) for p in a.parameters])
        lines += [f"  (:action {a.name}",
                  f"    :parameters ({params})",
                  f"    :precondition {_literal_block(a.preconditions, '    ')}",
                  f"    :effect {_literal_block(a.effects, '    ')})"]
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def write_problem(problem: Problem) -> str:
    groups: Dict[str, List[str]] = {}
    for name, t in problem.objects.items():
        groups.setdefault(t, []).append(name)
    lines = [f"(define (problem {problem.name})",
             f"  (:domain {problem.domain})",
             "  (:objects"]
    for t, names in groups.items():
        lines.append(f"    {' '.join(names)} - {t}")
    lines[-1] += ")"
    lines.append("  (:init")
    for f in problem.init:
        lines.append(f"    {f.pddl()}")
    lines[-1] += ")"
    goal = " ".join(g.pddl() for g in problem.goal)
    lines.append(f"  (:goal (and {goal})))")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------
class _Tok:
    __slots__ = ("text", "line", "col")

    def __init__(self, text, line, col):
        self.text, self.line, self.col = text, line, col


class _List(list):
    """A parenthesised list that remembers where it opened."""
    line = 0
    col = 0


def _tokenize(text: str, source: str) -> List[_Tok]:
    toks = []
    for ln, line in enumerate(text.splitlines(), 1):
        line = line.split(";", 1)[0]
        for m in re.finditer(r"[()]|[^\s()]+", line):
            toks.append(_Tok(m.group(0), ln, m.start() + 1))
    return toks


def _parse_sexprs(text: str, source: str) -> List[_List]:
    stack: List[_List] = []
    top: List = []
    for t in _tokenize(text, source):
        if t.text == "(":
            lst = _List()
            lst.line, lst.col = t.line, t.col
            (stack[-1] if stack else top).append(lst)
            stack.append(lst)
        elif t.text == ")":
            if not stack:
                raise PddlError(source, t.line, t.col, "unbalanced ')': nothing is open here")
            stack.pop()
        else:
            if not stack:
                raise PddlError(source, t.line, t.col, f"'{t.text}' outside of any '(...)'")
            stack[-1].append(t)
    if stack:
        s = stack[-1]
        raise PddlError(source, s.line, s.col, "unbalanced '(': this list is never closed")
    return top


def _word(x) -> Optional[str]:
    return x.text if isinstance(x, _Tok) else None


def _where(x):
    return (x.line, x.col)


class _Reader:
    def __init__(self, source):
        self.source = source
        self.warnings: List[str] = []

    def err(self, x, msg):
        line, col = _where(x)
        return PddlError(self.source, line, col, msg)

    def warn(self, x, msg):
        line, col = _where(x)
        self.warnings.append(f"{self.source}:{line}:{col}: warning: {msg}")

    def expect_word(self, lst, i, what):
        if i >= len(lst) or _word(lst[i]) is None:
            at = lst[i] if i < len(lst) else lst
            raise self.err(at, f"expected {what}")
        return lst[i].text

    def typed_list(self, items, what, default="object") -> List[Tuple[str, str, object]]:
        """Parse 'a b - t c' into [(a, t), (b, t), (c, default)] with positions."""
        out, pending = [], []
        i = 0
        while i < len(items):
            w = _word(items[i])
            if w is None:
                raise self.err(items[i], f"expected a {what} name, got a list")
            if w == "-":
                if i + 1 >= len(items) or _word(items[i + 1]) is None:
                    raise self.err(items[i], "expected a type name after '-'")
                if not pending:
                    raise self.err(items[i], f"'-' with no {what} before it")
                t = items[i + 1].text
                out += [(n, t, tok) for n, tok in pending]
                pending = []
                i += 2
                continue
            pending.append((w, items[i]))
            i += 1
        out += [(n, default, tok) for n, tok in pending]
        return out

    def literal(self, x, allowed_vars=None) -> Predicate:
        if not isinstance(x, _List) or not x:
            raise self.err(x, "expected a literal such as (on ?obj ?to)")
        head = _word(x[0])
        if head is not None and head.lower() == "not":
            if len(x) != 2 or not isinstance(x[1], _List):
                raise self.err(x, "expected (not (predicate args...))")
            return self.literal(x[1], allowed_vars).negate()
        if head is None:
            raise self.err(x, "expected a predicate name")
        args = []
        for a in x[1:]:
            w = _word(a)
            if w is None:
                raise self.err(a, "nested lists are not allowed in a STRIPS literal")
            if allowed_vars is not None and w.startswith("?") and w not in allowed_vars:
                raise self.err(a, f"unknown variable '{w}'")
            args.append(w)
        return Predicate(head, tuple(args))

    def conjunction(self, x, allowed_vars=None, bare_list_ok=False) -> List[Predicate]:
        if not isinstance(x, _List):
            raise self.err(x, "expected a list of literals")
        if not x:
            return []
        head = _word(x[0])
        if head is not None and head.lower() == "and":
            return [self.literal(y, allowed_vars) for y in x[1:]]
        if head is None and bare_list_ok:
            return [self.literal(y, allowed_vars) for y in x]
        return [self.literal(x, allowed_vars)]

    def sections(self, form, kind):
        if (not isinstance(form, _List) or len(form) < 2
                or (_word(form[0]) or "").lower() != "define"):
            raise self.err(form, f"expected (define ({kind} NAME) ...)")
        header = form[1]
        if not isinstance(header, _List) or len(header) != 2 or \
                (_word(header[0]) or "").lower() != kind or _word(header[1]) is None:
            raise self.err(header, f"expected ({kind} NAME)")
        return header[1].text, form[2:]


def read_domain(text: str, source: str = "<domain>") -> Tuple[Domain, List[str]]:
    """Parse a domain; returns (domain, warnings). Raises PddlError with line and column."""
    r = _Reader(source)
    forms = _parse_sexprs(text, source)
    if len(forms) != 1:
        raise PddlError(source, 1, 1,
                        f"expected one (define (domain ...)), found {len(forms)} forms")
    name, body = r.sections(forms[0], "domain")
    requirements: Tuple[str, ...] = ()
    parents: Dict[str, Optional[str]] = {}
    constants: Dict[str, str] = {}
    predicates: List[PredicateDef] = []
    actions: List[ActionModel] = []
    for sec in body:
        key = (_word(sec[0]) if isinstance(sec, _List) and sec else None) or ""
        k = key.lower()
        if k == ":requirements":
            requirements = tuple(t.text for t in sec[1:])
        elif k == ":types":
            # A type listed without '-' has no declared parent: it is a root here (iropro
            # declares its root 'element' that way); several roots are joined under 'object'.
            for n, t, tok in r.typed_list(sec[1:], "type", default=None):
                if n in parents and parents[n] is not None:
                    raise r.err(tok, f"type '{n}' declared twice")
                # 'element position - element' makes element its own parent: it is the root
                parents[n] = None if t == n else t
            for t in list(parents.values()):
                if t is not None and t not in parents:
                    parents[t] = None
        elif k == ":constants":
            for n, t, tok in r.typed_list(sec[1:], "constant"):
                constants[n] = t
        elif k == ":predicates":
            for p in sec[1:]:
                if not isinstance(p, _List) or not p or _word(p[0]) is None:
                    raise r.err(p, "expected (predicate ?arg - type ...)")
                params = tuple((n, t) for n, t, _ in r.typed_list(p[1:], "variable"))
                if any(q.name == p[0].text for q in predicates):
                    raise r.err(p, f"predicate '{p[0].text}' declared twice")
                predicates.append(PredicateDef(p[0].text, params))
        elif k == ":action":
            actions.append(_read_action(r, sec, {p.name: p for p in predicates}))
        else:
            raise r.err(sec if not isinstance(sec, _List) or not sec else sec[0],
                        f"unknown domain section '{key}'")
    # Normalise a hierarchy with several roots under PDDL's implicit 'object'.
    roots = [t for t, p in parents.items() if p is None]
    if len(roots) > 1 and "object" not in parents:
        for t in roots:
            parents[t] = "object"
        parents["object"] = None
    try:
        types = TypeHierarchy(parents or {"object": None})
    except DomainError as exc:
        raise PddlError(source, forms[0].line, forms[0].col, str(exc)) from None
    for p in predicates:
        for _, t in p.params:
            if t not in types:
                raise PddlError(source, forms[0].line, forms[0].col,
                                f"predicate '{p.name}' uses unknown type '{t}'")
    for a in actions:
        for prm in a.parameters:
            if prm.type not in types:
                raise PddlError(source, forms[0].line, forms[0].col,
                                f"action '{a.name}': parameter {prm.name} has unknown type "
                                f"'{prm.type}'")
    dom = Domain(name, types, predicates, actions, constants, requirements)
    return dom, r.warnings


def _read_action(r: _Reader, sec, predicates) -> ActionModel:
    name = r.expect_word(sec, 1, "an action name")
    fields = {}
    i = 2
    while i < len(sec):
        key = _word(sec[i])
        if key is None or not key.startswith(":"):
            raise r.err(sec[i], f"action '{name}': expected :parameters, :precondition or :effect")
        if i + 1 >= len(sec):
            raise r.err(sec[i], f"action '{name}': {key} has no value")
        fields[key.lower()] = sec[i + 1]
        i += 2
    params: List[Parameter] = []
    if ":parameters" in fields:
        plist = fields[":parameters"]
        if not isinstance(plist, _List):
            raise r.err(plist, f"action '{name}': :parameters must be a list")
        for n, t, tok in r.typed_list(plist, "parameter"):
            if not n.startswith("?"):
                raise r.err(tok, f"action '{name}': parameter '{n}' must start with '?'")
            if any(p.name == n for p in params):
                raise r.err(tok, f"action '{name}': parameter '{n}' declared twice")
            params.append(Parameter(n, t))
    allowed = {p.name for p in params}
    pre = r.conjunction(fields[":precondition"], allowed) if ":precondition" in fields else []
    eff = r.conjunction(fields[":effect"], allowed) if ":effect" in fields else []
    located = ([(lit, fields[":precondition"]) for lit in pre]
               + [(lit, fields[":effect"]) for lit in eff])
    for lit, where in located:
        d = predicates.get(lit.name)
        if d is None:
            raise r.err(where, f"action '{name}': unknown predicate '{lit.name}'")
        if d.arity != len(lit.args):
            raise r.err(where, f"action '{name}': '{lit.name}' takes {d.arity} arguments, "
                               f"got {len(lit.args)}")
    return ActionModel(name, params, pre, eff)


def read_problem(text: str, source: str = "<problem>",
                 domain: Optional[Domain] = None) -> Tuple[Problem, List[str]]:
    """Parse a problem; with a domain, objects, predicates and arities are checked too."""
    r = _Reader(source)
    forms = _parse_sexprs(text, source)
    if len(forms) != 1:
        raise PddlError(source, 1, 1,
                        f"expected one (define (problem ...)), found {len(forms)} forms")
    name, body = r.sections(forms[0], "problem")
    prob = Problem(name)
    goal_form = None
    for sec in body:
        key = (_word(sec[0]) if isinstance(sec, _List) and sec else None) or ""
        k = key.lower()
        if k == ":domain":
            prob.domain = r.expect_word(sec, 1, "a domain name")
        elif k == ":objects":
            for n, t, tok in r.typed_list(sec[1:], "object"):
                if n in prob.objects:
                    raise r.err(tok, f"object '{n}' declared twice")
                prob.objects[n] = t
        elif k == ":init":
            for x in sec[1:]:
                lit = r.literal(x)
                if lit.negated:
                    r.warn(x, f"negated initial fact {lit.pddl()} ignored: under the closed "
                              f"world everything not listed is already false")
                    continue
                if any(a.startswith("?") for a in lit.args):
                    raise r.err(x, f"initial fact {lit.pddl()} is not ground")
                prob.init.append(lit)
        elif k == ":goal":
            goal_form = sec
            if len(sec) == 2:
                prob.goal = r.conjunction(sec[1])
            elif len(sec) > 2:
                r.warn(sec, "goal is a list of facts without (and ...); read as their conjunction")
                prob.goal = [r.literal(x) for x in sec[1:]]
        else:
            raise r.err(sec if not isinstance(sec, _List) or not sec else sec[0],
                        f"unknown problem section '{key}'")
    if goal_form is None:
        raise PddlError(source, forms[0].line, forms[0].col, "problem has no :goal")
    if domain is not None:
        known = dict(domain.constants)
        known.update(prob.objects)
        preds = {p.name: p for p in domain.predicates}
        for n, t in prob.objects.items():
            if t not in domain.types:
                raise PddlError(source, forms[0].line, forms[0].col,
                                f"object '{n}' has unknown type '{t}'")
        for lit in prob.init + prob.goal:
            d = preds.get(lit.name)
            if d is None:
                raise PddlError(source, forms[0].line, forms[0].col,
                                f"unknown predicate '{lit.name}' in {lit.pddl()}")
            if d.arity != len(lit.args):
                raise PddlError(source, forms[0].line, forms[0].col,
                                f"'{lit.name}' takes {d.arity} arguments: {lit.pddl()}")
            for a in lit.args:
                if a not in known:
                    raise PddlError(source, forms[0].line, forms[0].col,
                                    f"unknown object '{a}' in {lit.pddl()}")
    return prob, r.warnings
