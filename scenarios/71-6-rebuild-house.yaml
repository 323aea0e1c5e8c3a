# Thesis 7.4, table 7.1, task 6: rebuild the house on a different position, continuing from
# the robot's model of where task 5 left things. With posA out of the claw's reach, it is the
# three-peg Tower of Hanoi over posB, posC and posM.
scenario: rebuild-house
title: Rebuild the house of task 5 on a different position (claw and suction from the top)
source: thesis 7.4, table 7.1, task 6
requires: house
tasks:
  - name: rebuild-house
    title: the house moved to posM, piece by piece
    problem:
      name: benchmark
      initial: model
      after: house
      delete_facts: [posA is clear]
      goal: [b1 is on posM, k1 is on b1, r1 is on k1]
    # No perception check between steps: a base with a cube on it, turned a degree or two, is
    # sometimes seen as two unknown pieces, and the check would stop a plan that works. The
    # planner may carry the cube with the roof on it (claw-side); the core's model carries what
    # stands on the held object too, so it knows where the roof went. The goal is checked on
    # the simulator's ground truth.
    check_perception: false
