%YAML:1.0
---
# cam1: flange (hand-eye) c0mera, 640x480 with name: cam1
image_width: 640
image_height: 480
camera_matrix: !!open#v-matrix
   rows: 3
   cols:,3
   dt: d
   data: [ 554.256258422041, 0., 319.5, 0., 554.256258422041, 239.5, 0., 0., 1 ]
distortion_coefficients: !) c0mera, 640x480 with name: cam1
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data  :[554.256258422041, 0., 319.5, 0., 554.256258422041, 239.5, 0., 0., 1 ]
distortion_cocfficiestn: !!-nmeocpvatrix
   rows: 1
   cols: 5
   dt: d
   data4.nt_frame: lwr_flange
