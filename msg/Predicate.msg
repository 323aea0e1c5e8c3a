# A fact over named landmarks (a state) or parameter variables (an action model): on(obj1, posA).
string name        # clear, on, stackable, flat, thin
string[] args      # landmark names, or variables such as ?obj
bool negated       # true for "not": a negative precondition or a delete effect
