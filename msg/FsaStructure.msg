# An FSA's structure, so a tool can draw it (as smach_viewer does for SMACH): one entry per
# state, transitions as parallel lists of outcome and target.
std_msgs/Header header
string fsa
string start
string[] outcomes
FsaStateInfo[] states
FsaMachine[] machines      # the machines of the fsa: skills its states call, at any depth, each once
