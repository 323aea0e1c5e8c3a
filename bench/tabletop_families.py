#!/usr/bin/env python3
"""Generated tabletop planning tasks in growing sizes, for bench/planner.py.

The domain is the one the teaching core produces for the thesis's two arms (appendix F: the
claw's move-grip for thin objects, the suction cup's move-vacuum for flat ones; on / clear /
stackable), on the thesis's four table positions posA, posB, posC, posM. Four families:

    towers        one tower of n cubes on posB, n = 4..12, from cubes scattered and stacked at
                  random
    multi-towers  two to four towers at once (6..16 cubes)
    hanoi         a stack of n discs moved from posA to posC keeping its order, a disc only on a
                  larger one (Hanoi with four pegs), n = 3..10
    blocks        blocks worlds of four stacks: four random stacks to four other random stacks,
                  n = 6..20 cubes (32 tasks in all)

Every task is made from a fixed seed: the same files every time. `python3
bench/tabletop_families.py OUT_DIR` writes domain.pddl and one problem file per task; the bench
imports `families()`.
"""
from __future__ import annotations

import os
import random
import sys
from typing import Dict, List, Tuple

POSITIONS = ["posA", "posB", "posC", "posM"]

DOMAIN = """(define (domain tabletop)
  (:requirements :strips :typing :negative-preconditions)
  (:types position object - element
          cube disc - object)
  (:predicates (clear ?e - element) (thin ?e - element) (flat ?e - element)
               (on ?o - object ?e - element) (stackable ?o - object ?e - element))
  (:action move-grip
    :parameters (?obj - object ?from - element ?to - element)
    :precondition (and (on ?obj ?from) (clear ?obj) (clear ?to) (not (clear ?from))
                       (thin ?obj) (stackable ?obj ?to))
    :effect (and (on ?obj ?to) (not (on ?obj ?from)) (not (clear ?to)) (clear ?from)))
  (:action move-vacuum
    :parameters (?obj - object ?from - element ?to - element)
    :precondition (and (on ?obj ?from) (clear ?obj) (clear ?to) (not (clear ?from))
                       (flat ?obj) (stackable ?obj ?to))
    :effect (and (on ?obj ?to) (not (on ?obj ?from)) (not (clear ?to)) (clear ?from))))
"""

# Which families and sizes took part in choosing the default configuration; the others are
# measured only (bench/planner.py reports both).
TUNING = {"towers", "blocks"}


def _problem(name: str, objects: List[Tuple[str, str]], on: Dict[str, str],
             goal: List[Tuple[str, str]], stackable) -> str:
    """objects: (name, type); on: object -> support; goal: (object, support) facts."""
    elements = POSITIONS + [o for o, _ in objects]
    init = [f"(on {o} {s})" for o, s in on.items()]
    supports = set(on.values())
    init += [f"(clear {e})" for e in elements if e not in supports]
    init += [f"(flat {p})" for p in POSITIONS]
    for o, t in objects:
        init += [f"(thin {o})", f"(flat {o})"]
        init += [f"(stackable {o} {e})" for e in elements if e != o and stackable(o, e)]
    objs = " ".join(POSITIONS) + " - position " + " ".join(f"{o} - {t}" for o, t in objects)
    lines = [f"(define (problem {name}) (:domain tabletop)", f"  (:objects {objs})", "  (:init"]
    lines += [f"    {f}" for f in init]
    lines += ["  )", "  (:goal (and " + " ".join(f"(on {o} {s})" for o, s in goal) + ")))"]
    return "\n".join(lines) + "\n"


def _random_stacks(rng: random.Random, cubes: List[str], stacks: int) -> Dict[str, str]:
    """Cubes in `stacks` non-empty piles on the first positions (all four for stacks=4)."""
    order = cubes[:]
    rng.shuffle(order)
    piles: List[List[str]] = [[] for _ in range(stacks)]
    for i, c in enumerate(order):
        piles[i if i < stacks else rng.randrange(stacks)].append(c)
    return _piles_on(piles, rng.sample(POSITIONS, stacks))


def _piles_on(piles: List[List[str]], positions: List[str]) -> Dict[str, str]:
    on = {}
    for pile, pos in zip(piles, positions):
        below = pos
        for c in pile:
            on[c] = below
            below = c
    return on


def _cube_rule(o, e):
    return True   # a cube on a position or on any other cube


def towers(n: int, seed: int):
    rng = random.Random(seed)
    cubes = [f"c{i}" for i in range(1, n + 1)]
    on = _random_stacks(rng, cubes, rng.randint(1, 4))
    order = cubes[:]
    rng.shuffle(order)
    goal = [(order[0], "posB")] + [(order[i], order[i - 1]) for i in range(1, n)]
    return _problem(f"tower-{n}", [(c, "cube") for c in cubes], on, goal, _cube_rule)


def multi_towers(n: int, k: int, seed: int):
    rng = random.Random(seed)
    cubes = [f"c{i}" for i in range(1, n + 1)]
    on = _random_stacks(rng, cubes, rng.randint(1, 4))
    order = cubes[:]
    rng.shuffle(order)
    goal = []
    size = n // k
    for t, pos in enumerate(rng.sample(POSITIONS, k)):
        part = order[t * size:(t + 1) * size] if t < k - 1 else order[t * size:]
        goal += [(part[0], pos)] + [(part[i], part[i - 1]) for i in range(1, len(part))]
    return _problem(f"towers-{k}x-{n}", [(c, "cube") for c in cubes], on, goal, _cube_rule)


def hanoi(n: int):
    discs = [f"d{i}" for i in range(1, n + 1)]           # d1 smallest
    size = {d: i for i, d in enumerate(discs)}
    on = _piles_on([list(reversed(discs))], ["posA"])    # largest at the bottom

    def rule(o, e):
        return e in POSITIONS or size[o] < size[e]
    goal = [(discs[-1], "posC")] + [(discs[i], discs[i + 1]) for i in range(n - 1)]
    return _problem(f"hanoi-{n}", [(d, "disc") for d in discs], on, goal, rule)


def blocks(n: int, seed: int):
    rng = random.Random(seed)
    cubes = [f"c{i}" for i in range(1, n + 1)]
    on = _random_stacks(rng, cubes, 4)
    goal_on = _random_stacks(rng, cubes, 4)
    goal = sorted(goal_on.items())
    return _problem(f"blocks4-{n}", [(c, "cube") for c in cubes], on, goal, _cube_rule)


def families() -> List[Tuple[str, str, int, str]]:
    """(family, task name, number of objects, problem text), smallest first in each family."""
    out = []
    for n in range(4, 13):
        out.append(("towers", f"tower-{n}", n, towers(n, 100 + n)))
    for n, k in ((6, 2), (8, 2), (9, 3), (12, 2), (12, 3), (14, 2), (16, 4)):
        out.append(("multi-towers", f"towers-{k}x-{n}", n, multi_towers(n, k, 200 + 10 * n + k)))
    for n in range(3, 11):
        out.append(("hanoi", f"hanoi-{n}", n, hanoi(n)))
    for n in range(6, 21, 2):
        out.append(("blocks", f"blocks4-{n}", n, blocks(n, 300 + n)))
    return out


def write(out_dir: str) -> List[Tuple[str, str, int, str]]:
    """Writes domain.pddl and <task>.pddl files; returns (family, name, objects, problem path)."""
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "domain.pddl"), "w") as f:
        f.write(DOMAIN)
    rows = []
    for family, name, n, text in families():
        path = os.path.join(out_dir, name + ".pddl")
        with open(path, "w") as f:
            f.write(text)
        rows.append((family, name, n, path))
    return rows


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: tabletop_families.py OUT_DIR", file=sys.stderr)
        sys.exit(2)
    for family, name, n, path in write(sys.argv[1]):
        print(f"{family:13s} {name:14s} {n:3d} objects  {path}")
