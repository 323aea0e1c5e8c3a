# Both arms in one plan: the cubes on posA, posM and posC each move one place on (posA to posM,
# posM to posC, posC to posA) with posB free. The cube for posA must change hands (the claw
# does not reach posA, the cup not posC on the table); the shortest plan uses posB as the
# place to set a cube down meanwhile and takes four moves.
scenario: three-cube-cycle
title: "Two arms, one plan: three cubes moved one place on in a cycle, posB free"
source: issue 13 (reach-aware planning over both arms, short plans)
requires: hand-over
tasks:
  - name: cycle
    title: posA -> posM -> posC -> posA, with posB to set a cube down on the way
    scene:
      objects:
        - {name: c1, type: cube, at: posA}
        - {name: c2, type: cube, at: posM}
        - {name: c3, type: cube, at: posC}
    problem:
      name: cycle
      goal: [c1 is on posM, c2 is on posC, c3 is on posA]
    plan: {max_steps: 4, actions: [claw-top, suction-top]}
