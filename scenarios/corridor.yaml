# Corridor: a long, featureless corridor along WORLD X (walls at y = +-1.5 m, floor z = 0,
# ceiling z = 3 m). The end walls stay beyond LiDAR range, so LiDAR registration is
# degenerate along world x (the robot's forward axis). Posters on the walls are flat
# texture only (visual features without LiDAR geometry).
name: corridor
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
