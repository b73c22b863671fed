# The largest magnetometer (MagNav) sigma that keeps 3-sigma horizontal <= 50 m after the GPS
# outage (GPS + baro + magnetometer, HG9900). docs/studies.md (b).
name: ottawa-magnetometer-sigma-search
base: ../ottawa_magnav_lidar.yaml
set: {error_budget: false}
vary:
  - sensors:
      magnav: [gps, baro, magnetometer]
metrics:
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
requirements:
  - {metric: horiz_3s_max_after_outage_m, max: 50}
search: {key: 'measurements[magnetometer].sigma', range: [1, 1000], tolerance: 0.02, log: true}
