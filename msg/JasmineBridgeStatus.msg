# The serial link of the Jasmine bridge: whether it is up and what its frame parser saw.
std_msgs/Header header
string port
bool connected
uint32 reconnects        # times the port was opened again after it went down
uint32 frames_good
uint32 frames_bad_crc    # dropped: CRC mismatch
uint32 frames_truncated  # dropped: cut short by the next frame or by the line going down
uint32 frames_malformed  # dropped: bad escape or impossible length
uint32 robots_seen
string last_error
