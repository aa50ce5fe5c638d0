# The phenome a Jasmine robot runs (version 1 bytes; fsa-evolve phenome decode reads them).
std_msgs/Header header
uint8 robot
uint8[] data
