# Thesis 7.4, table 7.1, task 1: build a tower of three cubes with the claw from the top.
# The first of the three demonstrated actions of the system evaluation (claw-top); generalised
# the way the thesis did: 'obj is clear' added, the places generalised from position to element.
scenario: tower-of-three
title: Build a tower with 3 cubes (claw from the top)
source: thesis 7.4, table 7.1, task 1
tasks:
  - name: tower-3
    title: build a tower of three cubes on posB
    scene:                       # the table the person teaches on: one cube on posC
      objects:
        - {name: c0, type: cube, at: posC}
    teach:
      - demonstrate: claw-top
        arm: left                # the claw
        path:
          - {to: c0, offset: [0, 0, 0.10], grasp: top-turned}     # above the cube
          - {to: c0, offset: [0, 0, -0.035], grasp: top-turned}   # fingers around it
          - gripper: close
          - {to: posC, offset: [0, 0, 0.15], grasp: top-turned}   # lift it
          - {to: posM, offset: [0, 0, 0.15], grasp: top-turned}   # carry it over posM
          - {to: posM, offset: [0, 0, 0.018], grasp: top-turned}  # set it down
          - gripper: open
          - {to: posM, offset: [0, 0, 0.12], grasp: top-turned}   # back up
          - home
      - add_precondition: obj is clear      # never pick up a cube with something on it
        action: claw-top
      - change_type: from
        action: claw-top
        type: element                        # take cubes from other cubes too
      - change_type: to
        action: claw-top
        type: element                        # and put them on cubes
      - scene:                               # the person sets the table for the task
          objects:
            - {name: c1, type: cube, at: posB}
            - {name: c2, type: cube, at: posM}
            - {name: c3, type: cube, at: posC}
    problem:
      name: benchmark                        # one problem, reused for every task (thesis 7.4.1)
      goal: [c2 is on c1, c3 is on c2]
    final: [c1 is on posB]
