# The shelf node's current inference: what the placed objects show, what the user specified,
# and the most likely arrangements (thesis 6.2.3-6.2.4). Latched on /shelf/arrangements.
uint8 OK=0               # objects on the board, proposals follow from them
uint8 EMPTY=1            # nothing on the board yet: proposals from the prior and specification
uint8 BAD_PLACEMENT=2    # an object is off the board, overlaps another or floats: see message
uint8 CONFLICT=3         # the specification contradicts the placements: see message

std_msgs/Header header
uint8 status
string message
string[] placed                 # objects on the board, in placement order (first = grid anchor)
string[] bad_objects            # with BAD_PLACEMENT: the objects at fault
ShelfArrangement observed       # tau_M (rows/columns/stacks as counted; probability, rank unused)
ShelfArrangement specified      # the direct specification S (UNSET where not specified)
ShelfArrangement[] proposals    # the top four, best first
bool has_selection
ShelfArrangement selected       # the proposal the user picked, if has_selection
bool confirmed                  # the goal has been confirmed (see ~confirm)
