# The shelf-arrangement cell (docs/SHELF.md): the shelf board of config/shelf.yaml (`board:`,
# top at the table's -0.18 + 0.02) lying on the table to the robot's left of posC, and a supply
# of cubes fed one at a time at posC (a new one appears once the last has been taken away).
boards:
  - name: shelf
    center: [0.68, 0.45]
    size: [0.38, 0.24]
    thickness: 0.02
supply:
  type: cube
  at: posC
  count: 12
  prefix: cube
