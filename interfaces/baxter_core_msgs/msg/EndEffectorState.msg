# What one end effector is doing (/robot/end_effector/<side>_gripper/state).
time timestamp  # when this state was measured
uint32 id  # hardware id: commands must carry it

# The flags below take three values.
uint8 STATE_FALSE = 0
uint8 STATE_TRUE = 1
uint8 STATE_UNKNOWN = 2

uint8 enabled
uint8 calibrated
uint8 ready  # can take another command
uint8 moving
uint8 gripping  # holding something (the move stopped on an object, or the cup sealed)
uint8 missed  # a grip or move ended at the end of travel without an object
uint8 error
uint8 reverse

float32 position  # percent of the full stroke: 0 closed, 100 open
float32 POSITION_CLOSED = 0.0
float32 POSITION_OPEN = 100.0

float32 force  # percent of the largest force
float32 FORCE_MIN = 0.0
float32 FORCE_MAX = 100.0

string state  # JSON with what else the hardware reports (suction: vacuum, sucking, blowing)

string command  # the last command handled, its sender and sequence
string command_sender
uint32 command_sequence
