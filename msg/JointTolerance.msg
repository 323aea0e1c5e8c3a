# Tolerance on one joint of a trajectory (same fields as control_msgs/JointTolerance).
string name
float64 position
float64 velocity
float64 acceleration
