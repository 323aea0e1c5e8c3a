# One ground action of a plan: move-grip(obj1, posA, posB).
string action
string[] args
string text                 # the step in plain English
