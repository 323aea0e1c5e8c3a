# The state of the robot as a whole (/robot/state).
bool ready    # enabled and able to move (not homing, not stopped)
bool enabled  # the motors are powered
bool stopped  # an e-stop is in force
bool error    # some part of the robot reports an error

# Which way the e-stop button is.
uint8 estop_button
uint8 ESTOP_BUTTON_UNPRESSED = 0  # not pressed, robot not stopped by it
uint8 ESTOP_BUTTON_PRESSED = 1
uint8 ESTOP_BUTTON_UNKNOWN = 2  # stopped by something other than the button
uint8 ESTOP_BUTTON_RELEASED = 3  # released, but the robot has not been reset yet

# Why the robot is stopped (when stopped is true).
uint8 estop_source
uint8 ESTOP_SOURCE_NONE = 0
uint8 ESTOP_SOURCE_USER = 1  # the red button
uint8 ESTOP_SOURCE_UNKNOWN = 2
uint8 ESTOP_SOURCE_FAULT = 3  # a joint controller faulted
uint8 ESTOP_SOURCE_BRAIN = 4  # the controllers lost the main computer's heartbeat
