# Table 7.2, task 6: move a ROOF object - a new action, demonstrated with the claw (the roof's
# gable does not seal the suction cup).
scenario: move-roof
title: "User study task 6: move a ROOF object (create a new action with the claw)"
source: thesis 7.5.2, table 7.2, task 6
requires: no-cube-on-roof
tasks:
  - name: move-roof
    title: move-grip taught on the roof (posC to posM), then the roof to posB by plan
    scene:
      objects:
        - {name: r1, type: roof, at: posC, yaw: 1.5708}
    teach:
      # move-vacuum applies to any object since task 4, and the planner would choose it for the
      # roof, whose gable the cup cannot seal: only flat objects for the cup
      - {add_precondition: obj is flat, action: move-vacuum}
      - demonstrate: move-grip
        arm: left
        path:
          - {to: r1, offset: [0, 0, 0.10], grasp: top-turned}    # jaw across the roof's 4 cm
          - {to: r1, offset: [0, 0, -0.035], grasp: top-turned}
          - gripper: close
          - {to: posC, offset: [0, 0, 0.15], grasp: top-turned}
          - {to: posM, offset: [0, 0, 0.15], grasp: top-turned}
          - {to: posM, offset: [0, 0, 0.018], grasp: top-turned}
          - gripper: open
          - {to: posM, offset: [0, 0, 0.12], grasp: top-turned}
          - home
    problem:
      name: move-roof
      goal: [r1 is on posB]
