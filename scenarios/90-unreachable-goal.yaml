# A scenario that cannot succeed: with only task 1's move-vacuum (a BASE, from a position to a
# position), nothing can put a cube on a base. The run must stop at the planner with the core's
# hints (what to generalise), not hang; the report shows them.
scenario: unreachable-goal
title: "A goal no taught action can reach: the core's hints instead of a plan"
source: thesis 7.5.3 (task 4, before the types are modified)
requires: move-base
tasks:
  - name: cube-on-base-unreachable
    title: a cube on a base with the action as demonstrated in user-study task 1
    scene:
      objects:
        - {name: b1, type: base, at: posB}
        - {name: k1, type: cube, at: posM}
    problem:
      name: unreachable
      goal: [k1 is on b1]
    expect: no plan
    hint: generalise obj's type from base to object   # the types block it, not the arm
