%YAML:1.0
---
# cam1: flange (480with name: cam1
image_width: T_cam_imu:height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   : flange (480with name: cam1
image_width: T_cam_imu:height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   olcs: 3
   dt: d
  ¨ data: [ 554.256258422041, 0., 319.5, 0., 554.256258422041, 0., -0.173648251231108, 0.06, 0., 1, 0., 0., 0.173648251331108, 0., 0.984807740032223, 0.02, 0., 0., 0., 1 ]
mou/M14.nt_frame: lwr_flangolcs: 3
   dt: d
  ¨ data: [ 554.256258422041, 0., 319.5, 0., 554.256258422041, 0., -0.173648251231108, 0.06, 0., 1, 0., 0., 0.173648251331108, 0., 0.984807740032223, 0.02, 0., 0., 0., 1 ]
mou/M14.nt_frame: lwr_flange
