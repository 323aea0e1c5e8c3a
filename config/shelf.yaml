# Shelf-arrangement goals (thesis chapter 6): the model's bounds and priors, the estimation
# tolerances, the shelf board in the work cell, and the settings of the teaching-strategy study.
# Loaded by iropro.shelf.config (errors say file:line: field). launch/shelf.launch also loads it
# as the shelf node's ~params, so any value can be overridden there.

# tau = (n rows, m columns, s stacks, d^n row gap, d^m column gap), bounded as in thesis 6.2.3.
bounds:
  rows: 2          # n: 1, or 2 = "as many rows as fit" (rows are depth, front to back)
  columns: 7       # m: 1..7 (columns are width, left to right)
  stacks: 5        # s: 1..5, where 5 = "five or more" (the ">4" column of table 6.2)

# P(tau) = P(m, s) * P(n) * P(d^n) * P(d^m); a gap's factor is 1 where it is irrelevant (one row or
# one column). Every number below, and why it was chosen, is in docs/SHELF.md.
prior:
  # Table 6.2, in percent of the 3,949 shelf images: one line per number of columns (1..7),
  # one value per number of stacks (1, 2, 3, 4, >4).
  columns_by_stacks:
    - [49.4, 4.4, 0.7, 0.2, 2.3]    # 1 column
    - [29.6, 3.4, 0.4, 0.0, 1.4]    # 2 columns
    - [5.8, 0.5, 0.0, 0.0, 0.0]     # 3
    - [1.3, 0.2, 0.0, 0.0, 0.1]     # 4
    - [0.1, 0.0, 0.0, 0.0, 0.0]     # 5
    - [0.0, 0.0, 0.0, 0.0, 0.0]     # 6
    - [0.0, 0.0, 0.0, 0.0, 0.0]     # 7
  # What a cell printed as 0% gets, in percent: the table rounds to 0.1%, so "0%" means under
  # 0.05%; a small positive value keeps such goals teachable (rankable, specifiable) and still
  # ranks them below every cell that was observed.
  zero_cell: 0.01
  # The coders never saw the number of rows (they assumed "as many as possible" for every image),
  # so the data says nothing about n: uniform. Ties then go to n = 1 (smaller first).
  rows: [0.5, 0.5]                  # P(n=1), P(n=2)
  # Gaps were not coded in table 6.2; the text only gives a lower bound (">= 0.26% left space"):
  # uniform, and ties go to touching (smaller first), which is what most shelves show.
  row_gap: [0.5, 0.5]               # P(touching), P(apart)
  column_gap: [0.5, 0.5]

# The arrangement distribution the strategy study averages over: the non-zero cells of table 6.2,
# all with n = 2 (as the images were coded), touching except for this share of each cell, which is
# split between a row gap and a column gap (thesis 6.2.1: "at least 0.26% ... left space").
dataset:
  apart_share: 0.0026

# Estimating tau_M from the placed objects (thesis 6.2.3), metres.
estimation:
  align_tolerance: 0.02       # centres closer than this along x (y) are in the same row (column)
  touch_tolerance: 0.012      # a clearance up to this between neighbours counts as touching
  level_tolerance: 0.012      # a bottom this close to the board (a top) rests on it
  overlap_tolerance: 0.008    # boxes may interpenetrate this much (perception noise)
  edge_tolerance: 0.01        # an object may hang this far over the board's edge

# The shelf board: a plank lying on the table to the robot's left of posC (y 0.25), so that the
# left arm (claw) reaches all of it and it leaves posA, posM, posC and posB free. Base frame.
# Its x axis (depth, rows) points away from the robot, y (width, columns) to the robot's left.
board:
  center: [0.68, 0.45]        # x 0.49..0.87, y 0.33..0.57 (the table spans y -0.6..0.6)
  yaw: 0.0                    # the shelf is orthogonal to the robot (thesis 6.2.2)
  size: [0.38, 0.24]          # depth, width: 4 cubes apart (0.354) deep, 3 touching (0.198) wide
  thickness: 0.02
  top: -0.16                  # table top (workcell.yaml: -0.18) + thickness
  clearance: 0.03             # between objects that do not touch, when not read from a demo
  use_demonstrated_spacing: true   # apart: keep the spacing the user showed, when shown
  many_stacks: 5              # s = 5 ("five or more") is built as this many levels
  preview_object_size: [0.066, 0.066, 0.05]   # proposals drawn before anything is placed (cube)

# The teaching-strategy study (rosrun iropro shelf_strategies, thesis 6.3.1-6.3.2).
study:
  rows_fit: 2                 # rows a naive demonstration fills when n = 2 ("as many as fit")
  object_size: [0.066, 0.066, 0.05]
  examples:                   # learning curves drawn (figure 6.5 style): n, m, s, dn, dm
                              # (a gap without a second row/column is ignored)
    - [2, 1, 1, 0, 0]
    - [2, 2, 1, 0, 1]
    - [2, 3, 2, 0, 0]
    - [2, 4, 5, 0, 0]
