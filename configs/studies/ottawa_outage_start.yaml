# How the error at the end of the flight depends on when GPS is lost, per pairing (HG9900).
# docs/studies.md (c).
name: ottawa-outage-start
base: ../ottawa_magnav_lidar.yaml
set: {error_budget: false}
vary:
  - sensors:
      gps_only: [gps, baro]
      both: [gps, baro, magnetometer, doppler_lidar]
  - key: measurements[gps].active[0].to             # GPS outage start, s
    range: {from: 1000, to: 9000, steps: 9}
metrics:
  - {name: horiz_3s_end_m, quantity: horizontal_position, at: end, scale: 3}
  - {name: vel_h_1s_end_mps, quantity: horizontal_velocity, at: end}
output: {dir: ../../out/ottawa-outage-start}
