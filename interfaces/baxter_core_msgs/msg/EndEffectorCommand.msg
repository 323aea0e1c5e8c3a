# A command for one end effector (/robot/end_effector/<side>_gripper/command).
# String constants take the whole rest of their line, so their notes are above them.
uint32 id  # the end effector's hardware id, as its state reports it
string command  # one of the CMD_ values
# no_op, set, configure (args: parameters), reboot, reset, calibrate, clear_calibration,
# prepare_to_grip, grip, release, go (args: electric {"position": 0-100}, suction
# {"grip_attempt_seconds": s}), stop
string CMD_NO_OP = no_op
string CMD_SET = set
string CMD_CONFIGURE = configure
string CMD_REBOOT = reboot
string CMD_RESET = reset
string CMD_CALIBRATE = calibrate
string CMD_CLEAR_CALIBRATION = clear_calibration
string CMD_PREPARE_TO_GRIP = prepare_to_grip
string CMD_GRIP = grip
string CMD_RELEASE = release
string CMD_GO = go
string CMD_STOP = stop
string args  # JSON object with the command's arguments
string sender  # who sent it; echoed in the state once handled
uint32 sequence  # the sender's count; echoed in the state once handled
