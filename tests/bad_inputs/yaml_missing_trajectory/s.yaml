name: x
state_blocks:
  - plugin: fogm
    sigma: 1
    tau: 1
