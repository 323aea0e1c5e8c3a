# Both arms in one plan: a cube from posC to posA. The claw does not reach posA and the
# suction cup does not reach posC on the table, so no single action can carry it there: the
# planner hands it over through a place both reach, with what table 7.1 taught (claw-top and
# suction-top, both for any object). Nothing new is taught; the base stays where it is.
scenario: hand-over
title: "Two arms, one plan: a cube handed over from posC to posA"
source: issue 13 (reach-aware planning over both arms)
requires: rebuild-house
tasks:
  - name: hand-over
    title: the cube from posC to posA, through a position both arms reach
    scene:
      objects:
        - {name: k1, type: cube, at: posC}
        - {name: b1, type: base, at: posM}
    problem:
      name: hand-over
      goal: [k1 is on posA]
    plan: {max_steps: 2, actions: [claw-top, suction-top], unmoved: [b1]}
    final: [b1 is on posM]
