# A taught action: when it applies (typed parameters, preconditions), what it changes (effects),
# and how the robot does it (keyframes on one arm, relative to the parameters' landmarks).
string name
Parameter[] parameters
Predicate[] preconditions   # negated = must be false
Predicate[] effects         # negated = delete effect
string arm
Keyframe[] keyframes
