# Table 7.2, task 2 (practice): move the BASE to any position - a new problem, same action.
scenario: move-base-anywhere
title: "User study task 2: move a BASE object to any position (create a new problem)"
source: thesis 7.5.2, table 7.2, task 2
requires: move-base
tasks:
  - name: move-base-to-A
    title: the base from where task 1 left it (posM) to posA
    problem:
      name: move-base-anywhere
      initial: model
      after: move-base
      goal: [b1 is on posA]
    check_perception: true
