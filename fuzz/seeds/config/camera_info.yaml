image_width: 640
image_height: 480
camera_name: event_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [800, 0, 319.5, 0, 800, 239.5, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.08, 0.02, 0, 0, 0]
