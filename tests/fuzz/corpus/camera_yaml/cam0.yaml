%YAML:1.0
---
# cam0: platform (eye-to-hand) camera, a 1280x960 machine-vision camera with ~70 deg HFOV
# (fx = 640 / tan(35 deg)). Pixel convention: OpenCV's (centre of the top-left pixel = (0,0)).
# T_B_C equals the URDF joint platform->cam0_optical (xyz 0.40 0 -0.05, rpy -2.83189 0 1.5708).
camera_name: cam0
image_width: 1280
image_height: 960
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 914.014724314953, 0., 639.5, 0., 914.014724314953, 479.5, 0., 0., 1 ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.05, 0.0004, -0.0003, 0. ]
T_B_C: !!opencv-matrix
   rows: 4
   cols: 4
   dt: d
   data: [ 0., 0.952424147199325, -0.304775727103781, 0.4, 1, 0., 0., 0., 0., -0.304775727103781, -0.952424147199325, -0.05, 0., 0., 0., 1 ]
mount_frame: platform
