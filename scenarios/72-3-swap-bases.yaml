# Table 7.2, task 3: swap two BASE objects; the main task is adding the condition 'is clear'.
# (The study did not execute it; here the robot does, checked by perception after each step.)
scenario: swap-bases
title: "User study task 3: swap two BASE objects (add the condition 'is clear')"
source: thesis 7.5.2, table 7.2, task 3; appendix F study-task3-swap
requires: move-base-anywhere
tasks:
  - name: swap-bases
    title: two bases swap places; the planner finds the detour
    scene:
      objects:
        - {name: b1, type: base, at: posA}
        - {name: b2, type: base, at: posB}
    teach:
      - {add_precondition: obj is clear, action: move-vacuum}
    problem:
      name: swap
      goal: [b1 is on posB, b2 is on posA]
    check_perception: true
