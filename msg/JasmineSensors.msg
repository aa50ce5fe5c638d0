# One reading of a Jasmine robot's six IR proximity sensors (h1 ahead, then every 60 degrees
# counter-clockwise; 0 nothing seen, 255 touching), as its base station relayed it.
std_msgs/Header header
uint8 robot
uint8[6] values
