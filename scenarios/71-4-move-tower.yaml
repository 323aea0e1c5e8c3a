# Thesis 7.4, table 7.1, task 4: build a tower and move it without taking it apart. The second
# demonstrated action, claw-side: the claw grips a cube from the side (shown on a single cube)
# and so can carry whatever stands on it. Its precondition is 'obj is not clear' instead of 'obj is clear' (thesis
# 7.4.2: "not included when picking an object from the side to allow moving a pile").
scenario: move-tower
title: Build a tower and move it without taking it apart (claw from the top and from the side)
source: thesis 7.4, table 7.1, task 4
requires: rebuild-tower
tasks:
  - name: build-tower
    title: build a tower of three cubes on posB (claw-top)
    scene:                                  # the person teaches on one cube, moving it from
      objects:                              # posB to posM (see the note at the end)
        - {name: d1, type: cube, at: posB}
    teach:
      - demonstrate: claw-side
        arm: left
        path:                               # from the left, tilted 40 deg down, the tool point
          - {to: d1, offset: [0, 0.097, 0.042], grasp: side}    # 1.5 cm above the bottom
          - {to: d1, offset: [0, 0.005, -0.035], grasp: side, step: 0.004}  # slide the jaw on
          - gripper: close
          - {to: posB, offset: [0, 0.005, 0.07], grasp: side}   # lift 6 cm
          - {to: posM, offset: [0, 0.005, 0.07], grasp: side}   # carry it over posM
          - {to: posM, offset: [0, 0.005, 0.013], grasp: side}  # set it down
          - gripper: open
          - {to: posM, offset: [0, 0.097, 0.09], grasp: side}   # slide back out
          - home
      - add_precondition: obj is not clear  # only piles: a single cube goes by claw-top
        action: claw-side
      - scene:
          objects:
            - {name: c1, type: cube, at: posB}
            - {name: c2, type: cube, at: posM}
            - {name: c3, type: cube, at: posC}
    problem:
      name: benchmark
      goal: [c2 is on c1, c3 is on c2]
    final: [c1 is on posB]
  - name: move-tower
    title: move the tower to posM in one piece (claw-side)
    problem:
      name: benchmark
      initial: model
      after: build-tower
      goal: [c1 is on posM, c2 is on c1, c3 is on c2]
# Note: the core names a detected object after the nearest place it last saw an object of that
# type; the cubes of task 3 were last seen on posC, so a cube shown moving from posC would be
# taken for one of them at its new place and the demonstration would make no sense (reported).
# From posB to posM the cube stays nearest to where the demonstration started.
