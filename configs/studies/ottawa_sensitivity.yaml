# Which spec to buy down first: d(post-outage 3-sigma horizontal error)/d ln(p) for every sensor
# sigma, the map bias model, the IMU error parameters (HG9900 as a map) and the P0 entries.
# docs/studies.md (d).
name: ottawa-sensitivity
base: ../ottawa_magnav_lidar.yaml
set:
  error_budget: false
  state_blocks[ins].imu:                      # the hg9900 preset, written out
    accel_random_walk_sigma: 1.96133e-4
    gyro_random_walk_sigma: 5.817764173314432e-7
    accel_bias_sigma: 2.4516625e-4
    accel_bias_tau: 3600
    gyro_bias_sigma: 1.454441043328608e-8
    gyro_bias_tau: 3600
metrics:
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
  - {name: horiz_3s_end_m, quantity: horizontal_position, at: end, scale: 3}
sensitivity:
  relative_step: 0.05
  keys:
    - measurements[gps].sigma
    - measurements[baro].sigma
    - measurements[magnetometer].sigma
    - measurements[doppler_lidar].sigma
    - state_blocks[map_bias].sigma
    - state_blocks[map_bias].tau
    - state_blocks[ins].imu.accel_random_walk_sigma
    - state_blocks[ins].imu.gyro_random_walk_sigma
    - state_blocks[ins].imu.accel_bias_sigma
    - state_blocks[ins].imu.gyro_bias_sigma
    - state_blocks[ins].initial_sigma.position
    - state_blocks[ins].initial_sigma.velocity
    - state_blocks[ins].initial_sigma.tilt
    - state_blocks[ins].initial_sigma.accel_bias
    - state_blocks[ins].initial_sigma.gyro_bias
output: {dir: ../../out/ottawa-sensitivity}
