# A set of landmarks observed or known at one time.
std_msgs/Header header
Landmark[] landmarks
