# Every laser beam blocked for 2 s in the mission: stop and hover, resume when it clears.
faults:
  - {at: 12.0, duration: 2.0, what: laser_blocked}
