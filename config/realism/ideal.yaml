# The ideal twin of the first rounds: every realism part off (zero latency, the design model
# flown, white AHRS noise, pinhole camera with a 4-frame noise table, planar laser, simple baro,
# true calibration, still air). sim.launch realism:=ideal vehicle defaults to paper.
profile: ideal
