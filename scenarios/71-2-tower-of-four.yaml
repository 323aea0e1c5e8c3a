# Thesis 7.4, table 7.1, task 2: a tower of four cubes, with claw-top as task 1 left it.
scenario: tower-of-four
title: Build a tower with 4 cubes (claw from the top)
source: thesis 7.4, table 7.1, task 2
requires: tower-of-three
tasks:
  - name: tower-4
    title: build a tower of four cubes on posB
    scene:
      objects:                              # the fourth cube starts on the third (the claw's
        - {name: c1, type: cube, at: posB}  # arm reaches three positions: posM, posC, posB)
        - {name: c2, type: cube, at: posM}
        - {name: c3, type: cube, at: posC}
        - {name: c4, type: cube, on: c3}
    problem:
      name: benchmark
      goal: [c2 is on c1, c3 is on c2, c4 is on c3]
    final: [c1 is on posB]
