# Something the robot can refer to: a fixed table position or a perceived object.
# Poses are in the frame named by pose.header.frame_id, normally `base` (REP 103: x forward, y left, z up).
string KIND_POSITION=position
string KIND_OBJECT=object

string name                    # unique in a scene: posA, obj1, ...
string kind                    # KIND_POSITION or KIND_OBJECT
string type                    # a type of the workcell hierarchy (position, cube, base, roof) or "unknown"
geometry_msgs/PoseStamped pose # box centre and orientation (yaw about z for perceived objects)
geometry_msgs/Vector3 size     # box extents along the pose's x, y, z axes, metres
std_msgs/ColorRGBA color       # mean colour when perceived, the type's colour otherwise
uint32 point_count             # points in the perceived cluster; 0 for positions and simulated truth
