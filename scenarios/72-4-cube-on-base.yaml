# Table 7.2, task 4: stack a CUBE on a BASE; the main task is modifying the parameter types
# (70 % of the participants first wanted a new action instead).
scenario: cube-on-base
title: "User study task 4: stack a CUBE on a BASE (modify types)"
source: thesis 7.5.2, table 7.2, task 4
requires: swap-bases
tasks:
  - name: cube-on-base
    title: move-vacuum generalised to any object onto any element
    scene:
      objects:
        - {name: b1, type: base, at: posB}
        - {name: k1, type: cube, at: posM}
    teach:
      - {change_type: obj, action: move-vacuum, type: object}
      - {change_type: to, action: move-vacuum, type: element}
    problem:
      name: cube-on-base
      goal: [k1 is on b1]
