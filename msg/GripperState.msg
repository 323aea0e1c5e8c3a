# What a gripper is doing now.
string KIND_CLAW=claw
string KIND_SUCTION=suction
std_msgs/Header header
string arm
string kind
float64 position            # claw: opening in percent (0 closed .. 100 open); suction: 100 on, 0 off
bool holding                # true when an object is grasped
string held_object          # its name when known (the simulator knows), else empty
