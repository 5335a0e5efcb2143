# Corridor: a long, featureless corridor along WORLD X (walls at y = +-1.5 m, floor z = 0,
# ceiling z = 3 m). The end walls stay beyond LiDAR range, so LiDAR registration is
# degenerate along world x (the robot's forward axis). Posters on the walls are flat
# texture only (visual features without LiDAR geometry).
name: corridor_faults
seed: 37
duration: 60.0
world:
  type: corridor
  moving_objects: 0
trajectory:
  profile: ground
  shape: line               # straight along +x with a gentle sway
  speed: 1.0
  start_x: -30.0
  center_y: 0.0
  height: 0.3
  wobble: 1.0
imu:
  initial_gyro_bias: [0.001, 0.001, -0.001]
  initial_accel_bias: [0.03, 0.02, -0.05]
lidar:
  rings: 16
  max_range: 100.0
camera:
  mode: stereo
wheel:
  enabled: true
# Fault schedule: each fault is active for start <= t < end [s].
faults:
  - {kind: darkness,    sensor: camera, start: 10.0, end: 15.0, magnitude: 0.1}
  - {kind: dropout,     sensor: wheel,  start: 18.0, end: 20.0}
  - {kind: frozen,      sensor: lidar,  start: 22.0, end: 24.0}
  - {kind: fog,         sensor: lidar,  start: 30.0, end: 35.0, magnitude: 4.0}
  - {kind: noise_burst, sensor: wheel,  start: 40.0, end: 44.0, magnitude: 10.0}
  - {kind: time_offset, sensor: lidar,  start: 46.0, end: 50.0, magnitude: 0.03}
