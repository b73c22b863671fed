# Thesis Figures 22-24 as one table: every sensor pairing x IMU grade on the Ottawa survey
# (GPS until 3500 s, then 7300 s without). docs/studies.md (a).
name: ottawa-pairings-imu
base: ../ottawa_magnav_lidar.yaml
set: {error_budget: false}
vary:
  - sensors:
      gps_only: [gps, baro]
      magnav: [gps, baro, magnetometer]
      lidar: [gps, baro, doppler_lidar]
      both: [gps, baro, magnetometer, doppler_lidar]
  - key: state_blocks[ins].imu
    values: [hg9900, hg1700]
metrics:
  - {name: horiz_3s_end_m, quantity: horizontal_position, at: end, scale: 3}
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
  - {name: time_to_50m_s, quantity: horizontal_position, first_exceeds: 50, scale: 3}
  - {name: along_3s_end_m, quantity: along_track_position, at: end, scale: 3}
  - {name: cross_3s_end_m, quantity: cross_track_position, at: end, scale: 3}
  - {name: heading_rms_rad, quantity: heading, rms_between: [3500, end]}
requirements:
  - {metric: horiz_3s_max_after_outage_m, max: 50}
output: {dir: ../../out/ottawa-pairings-imu}
