# Thesis 7.4, table 7.1, task 6: rebuild the house on a different position, with what task 5
# taught, from the house where task 5 left it (often a little askew; the robot's model of it,
# checked by perception before the first step): a Tower of Hanoi in which each arm has the
# positions it reaches (the claw not posA, the cup not posC on the table).
scenario: rebuild-house
title: Rebuild the house of task 5 on a different position (claw and suction from the top)
source: thesis 7.4, table 7.1, task 6
requires: house
tasks:
  - name: rebuild-house
    title: the house moved to posM, piece by piece
    problem:
      name: benchmark
      initial: model                        # where task 5 left the house (thesis 7.4.1)
      after: house
      goal: [b1 is on posM, k1 is on b1, r1 is on k1]
    plan: {actions: [claw-top, suction-top]}   # piece by piece: claw-side takes no cube off a base
