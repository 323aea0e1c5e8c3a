# One digital input or output, e.g. a cuff button (/robot/digital_io/<name>/state).
int8 state
bool isInputOnly

int8 OFF = 0
int8 ON = 1
int8 PRESSED = 1
int8 UNPRESSED = 0
