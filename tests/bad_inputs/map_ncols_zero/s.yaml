name: mag
trajectory:
  file: truth.csv
  duration: 50
state_blocks:
  - plugin: pinson15_ned
    label: ins
    imu: hg9900
  - plugin: fogm
    label: map_bias
    sigma: 10.0
    tau: 600
measurements:
  - plugin: magnetic_anomaly
    label: mag
    map: map.asc
    sigma: 10.0
    bias_block: map_bias
output:
  plots: false
