# Thesis 7.5.2, table 7.2, task 1 (practice): move a BASE object. The study's sheet: "Program
# Baxter to move the BASE from position B to position M" - create a new action and demonstrate
# it. Then the robot does it by itself: the base back on posB, a problem, its plan executed.
scenario: move-base
title: "User study task 1: move a BASE object (create a new action, demonstrate it)"
source: thesis 7.5.2, table 7.2, task 1 (appendix E task sheets)
tasks:
  - name: move-base
    title: the robot moves the base from posB to posM with the action it was shown
    scene:
      objects:
        - {name: b1, type: base, at: posB}
    teach:
      - demonstrate: move-vacuum
        arm: right                          # the vacuum cup: a base is flat, too wide for the claw
        path:
          - {to: b1, offset: [0, 0, 0.10]}
          - {to: b1, offset: [0, 0, -0.002], tolerance: 0.0015}
          - gripper: close
          - {to: posB, offset: [0, 0, 0.15]}
          - {to: posM, offset: [0, 0, 0.15]}
          - {to: posM, offset: [0, 0, 0.052]}
          - gripper: open
          - {to: posM, offset: [0, 0, 0.15]}
          - home
      - scene:                              # the base back where it was
          objects:
            - {name: b1, type: base, at: posB}
    problem:
      name: move-base
      goal: [b1 is on posM]
    check_perception: true
