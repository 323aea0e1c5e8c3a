# A command for some joints of one limb (/robot/limb/<side>/joint_command). Modes other than
# position must be repeated faster than the limb's command timeout, or the limb falls back to
# holding its position.
int32 mode
float64[] command  # one value per name: rad, rad/s or N m, by mode
string[] names

int32 POSITION_MODE = 1
int32 VELOCITY_MODE = 2
int32 TORQUE_MODE = 3  # gravity compensation stays on: zero torques leave the arm free
int32 RAW_POSITION_MODE = 4
