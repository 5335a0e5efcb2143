uint8 MODE_NORMAL=0
uint8 MODE_DEGRADED=1
uint8 MODE_CONSERVATIVE=2     # propagation only: the sensors left cannot observe the state
std_msgs/Header header
uint8 mode
SensorHealthStatus[] sensors
