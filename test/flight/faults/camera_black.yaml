# The camera goes black for 3 s in the mission: no flow; hover level at height, then resume.
faults:
  - {at: 12.0, duration: 3.0, what: camera_black}
