# Thesis 7.4, table 7.1, task 5: the house (a Tower of Hanoi of BASE, CUBE and ROOF). The third
# demonstrated action, suction-top, on the right arm; both top actions generalised to any
# object, with 'obj is thin' for the claw (cube, roof), 'obj is flat' for the suction cup (cube,
# base) and 'obj is stackable on to' for the house's rules (nothing on a roof, no base on top).
scenario: house
title: Build a house of BASE, CUBE and ROOF (claw and suction from the top)
source: thesis 7.4, table 7.1, task 5
requires: move-tower
tasks:
  - name: house
    title: base, cube and roof stacked on posB
    scene:
      objects:
        - {name: b0, type: base, at: posA}
    teach:
      - demonstrate: suction-top
        arm: right                          # the vacuum cup
        path:
          - {to: b0, offset: [0, 0, 0.10]}
          - {to: b0, offset: [0, 0, -0.002], tolerance: 0.0015}   # press the cup onto the top
          - gripper: close
          - {to: posA, offset: [0, 0, 0.15]}
          - {to: posM, offset: [0, 0, 0.15]}
          - {to: posM, offset: [0, 0, 0.052]}                     # let go 1 cm above the pad
          - gripper: open
          - {to: posM, offset: [0, 0, 0.15]}
          - home
      - {add_precondition: obj is clear, action: suction-top}
      - {add_precondition: obj is flat, action: suction-top}
      - {change_type: obj, action: suction-top, type: object}
      - {change_type: from, action: suction-top, type: element}
      - {change_type: to, action: suction-top, type: element}
      - {add_precondition: obj is stackable on to, action: suction-top}
      - {change_type: obj, action: claw-top, type: object}
      - {add_precondition: obj is thin, action: claw-top}
      - {add_precondition: obj is stackable on to, action: claw-top}
      - scene:
          objects:
            - {name: b1, type: base, at: posA}
            - {name: k1, type: cube, at: posM}
            - {name: r1, type: roof, at: posC, yaw: 1.5708}
    problem:
      name: benchmark
      goal: [b1 is on posB, k1 is on b1, r1 is on k1]
