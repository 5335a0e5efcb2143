# Indoor hall: ground robot driving a loop between pillars, shiny racks and crates;
# ceiling lights of very different strength (strong lighting gradient along world x).
name: indoor_hall_faults
seed: 11
duration: 60.0
ground_truth_rate: 100.0
world:
  type: indoor_hall
  moving_objects: 3        # people / carts walking back and forth
  moving_speed: 0.8
  clearance: 1.0
trajectory:
  profile: ground          # ground | handheld
  shape: loop              # loop | line
  speed: 1.0
  radius_x: 12.0
  radius_y: 8.0
  center_x: 0.0
  center_y: 0.0
  height: 0.3              # base_link above the floor [m]
  wobble: 1.0
imu:
  rate: 200.0
  gyro_noise_density: 0.005     # rad/s/sqrt(Hz)
  accel_noise_density: 0.05     # m/s^2/sqrt(Hz)
  gyro_bias_walk: 1.0e-5
  accel_bias_walk: 1.0e-3
  initial_gyro_bias: [0.002, -0.001, 0.0015]
  initial_accel_bias: [0.05, -0.03, 0.04]
lidar:
  rate: 10.0
  rings: 16
  columns: 1800
  min_elevation_deg: -15.0
  max_elevation_deg: 15.0
  min_range: 0.5
  max_range: 100.0
  range_noise: 0.02
camera:
  mode: stereo             # stereo | rgbd
  rate: 20.0
  width: 640
  height: 480
  fx: 400.0
  fy: 400.0
  baseline: 0.12
  pixel_noise: 2.0
  threads: 2
wheel:
  rate: 50.0
  linear_noise: 0.02
  angular_noise: 0.01
  slip: 0.02
extrinsics:
  imu:    {xyz: [-0.05, 0.0, 0.10], rpy_deg: [0, 0, 0]}
  lidar:  {xyz: [0.0, 0.0, 0.40], rpy_deg: [0, 0, 0]}
  camera: {xyz: [0.20, 0.06, 0.25], rpy_deg: [-90, 0, -90]}   # optical: z fwd, x right, y down
# Fault schedule: each fault is active for start <= t < end [s].
faults:
  - {kind: darkness,    sensor: camera, start: 8.0,  end: 12.0, magnitude: 0.12}
  - {kind: glare,       sensor: camera, start: 15.0, end: 17.0, magnitude: 0.8}
  - {kind: dropout,     sensor: lidar,  start: 20.0, end: 23.0}
  - {kind: frozen,      sensor: camera, start: 26.0, end: 28.0}
  - {kind: noise_burst, sensor: imu,    start: 30.0, end: 32.0, magnitude: 20.0}
  - {kind: bias_jump,   sensor: imu,    start: 34.0, end: 40.0, magnitude: 0.3}
  - {kind: crowd,       sensor: world,  start: 42.0, end: 50.0, magnitude: 15}
  - {kind: occlusion,   sensor: camera, start: 52.0, end: 55.0, magnitude: 0.5}
  - {kind: time_offset, sensor: camera, start: 56.0, end: 58.0, magnitude: 0.05}
