# One step taken by the executive, at any depth: from a state, by an outcome, to a state or
# an outcome. A step of an FSA run by an fsa: state names the fsa: states that lead to it.
std_msgs/Header header
string fsa            # the file (or parameter) of the machine the state is in
string[] path         # the fsa: states that lead to that machine, outermost first; empty at the top
string from_state
string outcome
string to
uint32 step           # the step's number in its own machine, from 1
string blackboard     # what the skills share, as JSON, after the step's skill
