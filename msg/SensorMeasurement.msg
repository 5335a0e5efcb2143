# A front-end's measurement for the fusion nodelet.
# Relative (absolute == false): pose = T_body(t_start)_body(t_end), the body motion over
# [t_start, t_end] in the body frame at t_start. Absolute: pose = T_map_body(t_end).
# header.stamp = t_end, header.frame_id = the body frame (base_link).
uint8 KIND_IMU=0
uint8 KIND_LIDAR=1
uint8 KIND_STEREO=2
uint8 KIND_RGBD=3
uint8 KIND_ODOMETRY=4

std_msgs/Header header
string sensor_id
uint8 kind
time t_start
time t_end
bool absolute
bool valid                   # false: the front-end failed; pose carries no information
geometry_msgs/PoseWithCovariance pose   # covariance row-major (x y z rx ry rz)
SensorQuality quality
