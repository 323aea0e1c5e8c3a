# Thesis 7.4, table 7.1, task 3: rebuild task 2's tower on a different position. As in the
# thesis, it continues from the robot's model of where task 2 left the cubes (no detection).
scenario: rebuild-tower
title: Rebuild the tower of task 2 on a different position (claw from the top)
source: thesis 7.4, table 7.1, task 3
requires: tower-of-four
tasks:
  - name: rebuild-tower
    title: the tower of four, rebuilt on posC
    problem:
      name: benchmark
      initial: model                        # where tower-4 left the cubes (thesis 7.4.1)
      after: tower-4
      goal: [c1 is on posC, c2 is on c1, c3 is on c2, c4 is on c3]
