std_msgs/Header header
SensorWeight[] sensors
