# Table 7.2, task 7: stack a ROOF on a CUBE - modify move-grip's types.
scenario: roof-on-cube
title: "User study task 7: stack a ROOF on a CUBE (modify types)"
source: thesis 7.5.2, table 7.2, task 7
requires: move-roof
tasks:
  - name: roof-on-cube
    title: move-grip's destination generalised from position to element
    scene:
      objects:
        - {name: k1, type: cube, at: posB}
        - {name: r1, type: roof, at: posC, yaw: 1.5708}
    teach:
      - {change_type: to, action: move-grip, type: element}
    problem:
      name: roof-on-cube
      goal: [r1 is on k1]
