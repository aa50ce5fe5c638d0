# A Jasmine robot's own fitness (CalcFitness_CollAvoid, a signed 16-bit value on the robot).
std_msgs/Header header
uint8 robot
int32 fitness
