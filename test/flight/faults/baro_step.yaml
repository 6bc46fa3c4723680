# The barometer reads 12 Pa high for good (about 1 m low) in the mission: the estimated height
# jumps without the climb rate to match; the height is not trusted: land.
faults:
  - {at: 12.0, duration: 100.0, what: baro_step, magnitude_pa: 12}
