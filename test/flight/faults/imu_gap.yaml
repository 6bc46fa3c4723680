# The IMU stops for 1 s in the mission: the estimate goes with it; land at once, open loop.
faults:
  - {at: 12.0, duration: 1.0, what: imu_gap}
