# The largest magnetometer (MagNav) sigma that keeps 3-sigma horizontal <= 50 m after the GPS
# outage (HG9900): with GPS + baro + magnetometer, and with a Doppler LiDAR of 0.2 m/s added
# (worse than the 0.131 m/s that meets the requirement alone). Zipped: the LiDAR sigma of the
# magnav pairing is unused. docs/studies.md (b).
name: ottawa-magnetometer-sigma-search
base: ../ottawa_magnav_lidar.yaml
set: {error_budget: false}
combine: zip
vary:
  - sensors:
      magnav: [gps, baro, magnetometer]
      magnav_lidar: [gps, baro, magnetometer, doppler_lidar]
  - key: measurements[doppler_lidar].sigma
    values: [0.2, 0.2]
metrics:
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
requirements:
  - {metric: horiz_3s_max_after_outage_m, max: 50}
search: {key: 'measurements[magnetometer].sigma', range: [0.01, 100], tolerance: 0.02, log: true}
output: {dir: ../../out/ottawa-magnetometer-sigma-search}
