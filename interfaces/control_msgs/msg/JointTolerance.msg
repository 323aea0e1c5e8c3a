# How far one joint may stray from the trajectory, per quantity (0: the server's default,
# negative: no limit). A trajectory goal carries one per constrained joint.
string name
float64 position  # rad (revolute joints) or m (prismatic)
float64 velocity  # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2
