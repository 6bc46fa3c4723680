# The camera repeats its last frame for 3 s in the mission: the flow refuses the identical frames
# (no valid flow): hover after 1 s, the mission resumes when the camera moves again.
faults:
  - {at: 12.0, duration: 3.0, what: camera_frozen}
