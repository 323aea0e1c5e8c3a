# Table 7.2, task 8: build a house (BASE, CUBE, ROOF) - "navigate autonomously". What the
# participants ended with (appendix F's move-vacuum and move-grip): the claw only for thin
# objects, the cup only for flat ones, both only where the object may stand, never from under
# something.
scenario: build-house
title: "User study task 8: build a house of BASE, CUBE and ROOF (both grippers)"
source: thesis 7.5.2, table 7.2, task 8; appendix F domain
requires: roof-on-cube
tasks:
  - name: build-house
    title: base on posB, the cube on it, the roof on top
    scene:
      objects:
        - {name: b1, type: base, at: posA}
        - {name: k1, type: cube, at: posM}
        - {name: r1, type: roof, at: posC, yaw: 1.5708}
    teach:
      - {change_type: obj, action: move-grip, type: object}
      - {change_type: from, action: move-grip, type: element}
      - {add_precondition: obj is thin, action: move-grip}
      - {add_precondition: obj is clear, action: move-grip}
      - {add_precondition: obj is stackable on to, action: move-grip}
      - {change_type: from, action: move-vacuum, type: element}
    problem:
      name: house
      goal: [b1 is on posB, k1 is on b1, r1 is on k1]
