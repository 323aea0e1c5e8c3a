# What the GUI last told the user (its status panel), published on /iropro_gui/status (latched)
# every time it says something, so scripts and tests can follow a click to its outcome.
string LEVEL_INFO=info
string LEVEL_OK=ok               # done
string LEVEL_WARNING=warning     # done, with warnings in details
string LEVEL_REFUSED=refused     # not done: nothing was changed
string LEVEL_BUSY=busy           # working on it; another status follows

std_msgs/Header header
uint32 number                    # counts up with every status
string level
string text
string[] details
string source                    # what caused it: "<marker>/<menu entry id>", "drag/<arm>", ""
