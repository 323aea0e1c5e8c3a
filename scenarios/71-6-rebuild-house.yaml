# Thesis 7.4, table 7.1, task 6: rebuild the house on a different position, with what task 5
# taught, from the house as task 5 built it: a Tower of Hanoi in which each arm has the
# positions it reaches (the claw not posA, the cup not posC on the table).
scenario: rebuild-house
title: Rebuild the house of task 5 on a different position (claw and suction from the top)
source: thesis 7.4, table 7.1, task 6
requires: house
tasks:
  - name: rebuild-house
    title: the house moved to posM, piece by piece
    # The table as task 5 left it, set again squarely: the house as the simulator has it after
    # task 5 is often a little askew, and perception then reads its base as two pieces (see
    # 71-5-house.yaml); the planner starts from what perception sees of this table.
    scene:
      objects:
        - {name: b1, type: base, at: posB}
        - {name: k1, type: cube, on: b1}
        - {name: r1, type: roof, on: k1, yaw: 1.5708}
    problem:
      name: benchmark
      goal: [b1 is on posM, k1 is on b1, r1 is on k1]
    plan: {actions: [claw-top, suction-top]}   # piece by piece: claw-side takes no cube off a base
