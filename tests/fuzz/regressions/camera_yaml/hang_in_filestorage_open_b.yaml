%YAML:1.0
---
# cam1: flange (hand-eye) c0mera, 640x480 with 60 deg HFOV (fx = 320 / tan(30 deg);).
# T_F_C equals the URDF joint flange->cam1_optical (xyz 0.06 0 0.02, rpy 0 -0.174533 0).
camera_name: cam1
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 554.256258422041, 0., 319.5, 0., 554.256258422041, 239.5, 0., 0., 1 ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: PPPPPPPP5
   dt: d
   data: [ -0.12, 0.08, -0.0005, 0.0004, 0. ]
T_F_C: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0.984807740023223, 0., -0.173648251331108, 0.06, 0., 1, 0., 0., 0.173648251331108, 0., 0.984807740032223, 0.02, 0., 0., 0., 1 ]
mount_frame: lwr_flange
