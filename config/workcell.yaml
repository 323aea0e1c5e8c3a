# The thesis work cell, in Baxter's `base` frame (x forward, y left, z up), metres.
# Loaded by iropro.workcell; every node reads the cell from here (or from ~params that default to it).
frame: base

table:
  # The real cell's table top was a little below `base` (its perception measured it each session).
  # Fitted to the recordings in shared/data/demos (scripts/replay_demo): the suction cup touches
  # a 4 cm base with the table at -0.170 .. -0.181; the claw's fingertips go down to a table at
  # -0.190 .. -0.208 (the two arms disagree by ~2.5 cm). -0.18 takes the suction value, since a
  # cup must touch while a claw may grip higher; replay_demo re-fits it for each recording.
  height: -0.18
  center: [0.72, 0.0]
  size: [0.6, 1.2]        # x, y extent of the top
  thickness: 0.04

# Fixed table positions: landmarks that never move, each a flat pad lying on the table.
position_pad_size: [0.05, 0.05, 0.005]
positions:
  posA: [0.656, -0.33]
  posM: [0.656, -0.02]    # between A and C
  posC: [0.656, 0.25]
  posB: [0.76, -0.01]     # further from the robot

# Type hierarchy: each type names its parent; exactly one root.
types:
  element: null
  position: element
  object: element
  cube: object
  base: object
  roof: object

# Object types that perception can recognise, with their boxes (x, y, z) and default properties.
# launch/perception.launch's object_models repeats the sizes and shapes (a test checks that).
object_types:
  cube:
    size: [0.066, 0.066, 0.05]
    color: [0.85, 0.2, 0.2]
    properties: [flat, thin]      # claw and suction both work
  base:
    size: [0.04, 0.11, 0.04]
    color: [0.2, 0.4, 0.85]
    properties: [flat]            # suction only: too wide for the claw
  roof:
    size: [0.04, 0.067, 0.05]
    color: [0.2, 0.7, 0.3]
    properties: [thin]            # claw only: its top is not flat
    shape: gable                  # box (default) | gable: a ridge along y (perception reads it)

# Properties every table position has.
position_properties: [flat]

# Predicates of the iRoPro domain, with the English the GUI shows.
predicates:
  clear:
    params: [element]
    english: "{0} is clear"
    negated: "{0} is not clear"
    meaning: an element has nothing on top of it
  on:
    params: [object, element]
    english: "{0} is on {1}"
    negated: "{0} is not on {1}"
    meaning: an object is on an element
  stackable:
    params: [object, element]
    english: "{0} is stackable on {1}"
    negated: "{0} is not stackable on {1}"
    meaning: an object can be placed on an element
  flat:
    params: [element]
    english: "{0} is flat"
    negated: "{0} is not flat"
    meaning: an element has a flat top
  thin:
    params: [object]
    english: "{0} is thin"
    negated: "{0} is not thin"
    meaning: an object is thin enough for the claw

# What may stand on what (the house task's rules): an object type -> the types it may go on.
# Nothing goes on a roof.
stacking:
  base: [position]
  cube: [position, base]
  roof: [position, cube, base]

# Tabletop perception settings that worked on the real Kinect.
perception:
  crop_box: {x: [0.0, 1.0], y: [-0.65, 0.60], z: [-0.5, 2.0]}
  plane_max_angle_deg: 10.0
  table_min_points: 5000
  plane_inlier_distance: 0.03
  object_min_height: 0.025        # objects start this far above the table
  cluster_tolerance: 0.01
  cluster_min_points: 100
  cluster_max_points: 8000
  on_position_threshold: 0.07     # an object is on a position when its x-y centre is this close
  type_match_tolerance: 0.015     # max per-dimension error (sorted sizes) to accept a type

# The torso-mounted Kinect: base -> camera_link, and its OpenNI default intrinsics.
camera:
  parent: base
  frame: camera_link
  optical_frame: camera_rgb_optical_frame
  xyz: [0.189, 0.04, 0.775]
  ypr: [-0.014, 0.876, -0.014]    # yaw, pitch, roll
  width: 640
  height: 480
  fx: 525.0
  fy: 525.0
  cx: 319.5
  cy: 239.5

arms:
  left:
    gripper: claw                 # electric claw, extended narrow fingers; 0-100 % = 3.45-7.62 cm between the tips (docs/SIMULATOR.md)
    tool_frame: left_gripper
    start_position: [0.602, 0.761, 0.107]   # gripper pointing down
  right:
    gripper: suction              # vacuum cup: on or off
    tool_frame: right_gripper
    start_position: [0.666, -0.747, 0.180]
  speed_fraction: 0.7             # of the joint velocity limits, for execution
