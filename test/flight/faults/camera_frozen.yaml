# The camera repeats its last frame for 3 s in the mission: the flow disagrees with the estimate
# (derotation of a still image gives wild velocities); the velocity is not trusted: land level.
faults:
  - {at: 12.0, duration: 3.0, what: camera_frozen}
