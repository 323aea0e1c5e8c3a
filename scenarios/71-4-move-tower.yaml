# Thesis 7.4, table 7.1, task 4: build a tower and move it without taking it apart. The second
# demonstrated action, claw-side: the claw grips the bottom cube of a pile from the side and
# carries the pile. Its precondition is 'obj is not clear' instead of 'obj is clear' (thesis
# 7.4.2: "not included when picking an object from the side to allow moving a pile").
scenario: move-tower
title: Build a tower and move it without taking it apart (claw from the top and from the side)
source: thesis 7.4, table 7.1, task 4
requires: rebuild-tower
tasks:
  - name: build-tower
    title: build a tower of three cubes on posB (claw-top)
    scene:                                  # the person teaches on a pile of two
      objects:
        - {name: d1, type: cube, at: posC}
        - {name: d2, type: cube, on: d1}
    teach:
      - demonstrate: claw-side
        arm: left
        path:                               # tool point at the bottom cube's mid-height
          - {to: d1, offset: [-0.12, 0, -0.025], grasp: side}   # in front of the pile
          - {to: d1, offset: [0.008, 0, -0.025], grasp: side}   # fingers around the bottom cube
          - gripper: close
          - {to: posC, offset: [0.008, 0, 0.08], grasp: side}   # lift the pile 6 cm
          - {to: posM, offset: [0.008, 0, 0.08], grasp: side}   # carry it over posM
          - {to: posM, offset: [0.008, 0, 0.023], grasp: side}  # set it down
          - gripper: open
          - {to: posM, offset: [-0.12, 0, 0.023], grasp: side}  # pull back out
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
      delete_facts: [posA is clear]
      goal: [c2 is on c1, c3 is on c2]
    final: [c1 is on posB]
  - name: move-tower
    title: move the tower to posM in one piece (claw-side)
    problem:
      name: benchmark
      initial: model
      after: build-tower
      delete_facts: [posA is clear]
      goal: [c1 is on posM, c2 is on c1, c3 is on c2]
