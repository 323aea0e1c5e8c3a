# The latest tabletop segmentation.
uint8 OK=0
uint8 NO_CLOUD=1          # nothing received on the input topic in time
uint8 EMPTY_CLOUD=2       # a cloud with no points
uint8 NO_VALID_POINTS=3   # points, but none finite inside the crop box
uint8 NO_PLANE=4          # no horizontal plane with enough points
uint8 NO_OBJECTS=5        # a table with nothing on it (the table is still reported)
uint8 TF_ERROR=6          # the cloud's frame cannot be transformed to the target frame

std_msgs/Header header
uint8 status
string message            # what went wrong, or a one-line summary
Landmark table            # size = extent of the table plane, pose = its centre at the table height
Landmark[] objects
float64 seconds           # time spent in the pipeline
int32[] supported_by      # per object: index in objects of the object it rests on, -1 = the table
string[] notes            # per object: why it is this type (or unknown), from what was seen
