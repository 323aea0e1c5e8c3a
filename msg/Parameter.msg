# A typed parameter of an action model, e.g. ?obj - cube.
string name
string type
