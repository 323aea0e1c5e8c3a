# Table 7.2, task 5: "Modify the existing move action so that Baxter would not stack the CUBE
# object if it is a ROOF (NO EXECUTION)". First the plan the generalised action allows (a cube
# on a roof), then the condition 'is stackable' that forbids it: no plan, and the hints say why.
scenario: no-cube-on-roof
title: "User study task 5: do not stack a CUBE on a ROOF (add the condition 'is stackable')"
source: thesis 7.5.2, table 7.2, task 5
requires: cube-on-base
tasks:
  - name: cube-on-roof-allowed
    title: without 'is stackable' the planner would put the cube on the roof
    scene:
      objects:
        - {name: k1, type: cube, at: posM}
        - {name: r1, type: roof, at: posB, yaw: 1.5708}
    problem:
      name: cube-on-roof
      goal: [k1 is on r1]
    execute: false                          # as in the study: look at the plan, do not run it
  - name: cube-on-roof-refused
    title: with 'obj is stackable on to' there is no plan
    teach:
      - {add_precondition: obj is stackable on to, action: move-vacuum}
    problem:
      name: cube-on-roof
      goal: [k1 is on r1]
    expect: no plan
    hint: "'k1 is stackable on r1' is not so"   # refused for the new condition, not for reach
