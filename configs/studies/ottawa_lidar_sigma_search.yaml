# The largest Doppler LiDAR sigma that keeps 3-sigma horizontal <= 50 m after the GPS outage
# (GPS + baro + LiDAR, HG9900). docs/studies.md (b).
name: ottawa-lidar-sigma-search
base: ../ottawa_magnav_lidar.yaml
set: {error_budget: false}
vary:
  - sensors:
      lidar: [gps, baro, doppler_lidar]
metrics:
  - {name: horiz_3s_max_after_outage_m, quantity: horizontal_position, max_between: [3500, end], scale: 3}
requirements:
  - {metric: horiz_3s_max_after_outage_m, max: 50}
search: {key: 'measurements[doppler_lidar].sigma', range: [0.003, 3], tolerance: 0.02, log: true}
output: {dir: ../../out/ottawa-lidar-sigma-search}
