# Outdoor park: handheld rig (full 6-DoF) walking a loop over rolling ground, through a
# tree alley (shadow passage), past benches, lamp posts and a few buildings; sun + sky.
name: outdoor_park_faults
seed: 23
duration: 60.0
world:
  type: outdoor_park
  moving_objects: 4
  moving_speed: 1.0
trajectory:
  profile: handheld
  shape: loop
  speed: 1.2
  radius_x: 18.0
  radius_y: 12.0
  height: 1.4
  wobble: 1.0
  attitude_amplitude: 0.15
imu:
  rate: 200.0
  initial_gyro_bias: [-0.001, 0.002, -0.002]
  initial_accel_bias: [-0.04, 0.05, 0.03]
lidar:
  rings: 16
  columns: 1800
camera:
  mode: stereo
  rate: 20.0
wheel:
  enabled: false            # handheld: no wheels
extrinsics:
  imu:    {xyz: [0.0, 0.0, -0.05], rpy_deg: [0, 0, 0]}
  lidar:  {xyz: [0.0, 0.0, 0.15], rpy_deg: [0, 0, 0]}
  camera: {xyz: [0.10, 0.06, 0.0], rpy_deg: [-90, 0, -90]}
# Fault schedule: each fault is active for start <= t < end [s].
faults:
  - {kind: fog,         sensor: lidar,  start: 10.0, end: 16.0, magnitude: 6.0}
  - {kind: blur,        sensor: camera, start: 18.0, end: 21.0, magnitude: 4.0}
  - {kind: glare,       sensor: camera, start: 24.0, end: 27.0, magnitude: 1.0}
  - {kind: dropout,     sensor: camera, start: 30.0, end: 33.0}
  - {kind: crowd,       sensor: world,  start: 36.0, end: 44.0, magnitude: 20}
  - {kind: noise_burst, sensor: lidar,  start: 46.0, end: 49.0, magnitude: 5.0}
  - {kind: dropout,     sensor: imu,    start: 52.0, end: 52.5}
