# The speed benchmark of studies (docs/studies.md "Speed"): 64 Ottawa covariance cases.
name: ottawa-grid64
base: ../../configs/ottawa_magnav_lidar.yaml
set: {error_budget: false}
vary:
  - sensors:
      gps_only: [gps, baro]
      magnav: [gps, baro, magnetometer]
      lidar: [gps, baro, doppler_lidar]
      both: [gps, baro, magnetometer, doppler_lidar]
  - key: state_blocks[ins].imu
    values: [hg9900, hg1700]
  - key: measurements[doppler_lidar].sigma
    range: {from: 0.003, to: 0.3, steps: 8, log: true}
metrics:
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
  - {name: along_3s_end_m, quantity: along_track_position, at: end, scale: 3}
requirements:
  - {metric: horiz_3s_max_after_outage_m, max: 50}
