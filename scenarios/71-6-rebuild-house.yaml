# Thesis 7.4, table 7.1, task 6: rebuild the house on a different position, with what task 5
# taught, from the house as task 5 built it. With posA out of the claw's reach, it is the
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
      delete_facts: [posA is clear]
      goal: [b1 is on posM, k1 is on b1, r1 is on k1]
