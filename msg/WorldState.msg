# The symbolic state the robot believes: landmarks plus the facts that hold (closed world).
std_msgs/Header header
Landmark[] landmarks
Predicate[] facts
string[] fact_reasons   # parallel to facts: why each fact was derived, in plain English (may be empty)
