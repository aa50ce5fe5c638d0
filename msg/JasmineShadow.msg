# A candidate automaton run on one real robot's live sensor stream (the bridge's ~shadow):
# the state it is in, the instruction it would perform, and the CalcFitness_CollAvoid it
# would score on these real readings (open loop: the real robot's own automaton moves it).
std_msgs/Header header
uint8 robot
uint8 state
uint8 instruction
uint8 param
int32 fitness
