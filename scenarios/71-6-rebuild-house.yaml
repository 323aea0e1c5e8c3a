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
    teach:
      # The side grasp carries a pile of cubes (task 4), but a roof on the cube slides off
      # the tilted claw on the way: the person deletes claw-side, so the house is moved one
      # piece at a time with the two top actions (the thesis's Tower of Hanoi).
      - {delete_action: claw-side, note: a roof does not stay on a cube carried from the side}
    problem:
      name: benchmark
      initial: model
      after: house
      delete_facts: [posA is clear]
      goal: [b1 is on posM, k1 is on b1, r1 is on k1]
    # No perception check between steps: a base with a cube on it, turned a degree or two, is
    # sometimes seen as two unknown pieces, and the check would stop a plan that works. Each
    # step moves one object, so the model stays right; the goal is checked on the simulator's
    # ground truth.
    check_perception: false
