# One step of a demonstrated action: a gripper pose relative to a landmark, or a gripper command.
string ARM_LEFT=left
string ARM_RIGHT=right
uint8 KIND_POSE=0
uint8 KIND_GRIPPER=1
string GRIPPER_OPEN=open     # claw opens / suction switches off: releases what it holds
string GRIPPER_CLOSE=close   # claw closes / suction switches on: grasps

string arm
uint8 kind
string reference             # for KIND_POSE: an action parameter (?obj) or landmark name; "base" = absolute
geometry_msgs/Pose pose      # for KIND_POSE: gripper (tool frame) pose in the reference landmark's frame
float64[] joint_seed         # for KIND_POSE: arm joints when the pose was saved (s0 s1 e0 e1 w0 w1 w2), may be empty
string gripper_command       # for KIND_GRIPPER: GRIPPER_OPEN or GRIPPER_CLOSE
float64 gripper_position     # for KIND_GRIPPER on a claw: opening in percent (0 closed .. 100 open)
