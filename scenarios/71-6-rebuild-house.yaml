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
    # Perception checks the table after every step and, when it agrees with the robot's model,
    # the model takes perception's poses. The planner may carry the cube with the roof on it
    # (claw-side), and the core's model moves only the object in the hand: without the check it
    # would look for the roof where the cube was (reported).
    check_perception: true
