# Downward camera (PointGrey FireFly class), 640x480, ~70 deg horizontal FOV, no distortion.
# camera_calibration_parsers format. fx = fy = 320 / tan(35 deg).
image_width: 640
image_height: 480
camera_name: camera_down
camera_matrix:
  rows: 3
  cols: 3
  data: [457.0, 0.0, 319.5, 0.0, 457.0, 239.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [457.0, 0.0, 319.5, 0.0, 0.0, 457.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
