# One transition taken by the executive: from a state, by an outcome, to a state or an outcome.
std_msgs/Header header
string from_state
string outcome
string to
uint32 step
