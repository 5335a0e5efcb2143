# Health of one sensor: h = l1 std(z) + l2 d(innovation)/dt + l3 dropouts.
uint8 HEALTHY=0
uint8 DEGRADED=1
uint8 FAILED=2
uint8 RECOVERING=3
string sensor_id
uint8 state
float64 health               # h (lower is healthier)
float64 std_term             # l1 * std(z over T)
float64 innovation_rate_term # l2 * rate of innovation change
float64 dropout_term         # l3 * dropout count
int32 dropouts
float64 last_stamp_age       # [s] since the sensor's last measurement
