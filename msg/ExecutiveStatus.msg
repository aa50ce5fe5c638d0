# The executive's state, published on every step (and latched at the end).
std_msgs/Header header
string fsa                # the FSA's file or parameter name
string state              # the current state ('' before start and after the end)
string skill
string last_outcome
uint32 step
uint32 budget
float64 elapsed           # seconds since the run started
bool running
string outcome            # the run's outcome once it ended
string reason             # why it ended so, if not by the FSA's own outcome ('aborted': what failed)
string blackboard         # what the skills share, as JSON: as the state is entered (at the end: as the FSA left it)
