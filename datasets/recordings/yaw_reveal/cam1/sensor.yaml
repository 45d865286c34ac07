# General sensor definitions.
sensor_type: camera
comment: cam1 on lwr_flange, samfov closed-loop recording

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [0.9848077400232231, 0.0, -0.17364825133110795, 0.06,
         0.0, 1.0, 0.0, 0.0,
         0.17364825133110795, 0.0, 0.9848077400232231, 0.02,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 2
resolution: [640, 480]
camera_model: pinhole
intrinsics: [554.256258422041, 554.256258422041, 319.5, 239.5] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.12, 0.08, -0.0005, 0.0004]

# samfov (ignored by ASL readers): the camera's name, the body of T_BS (platform or
# lwr_flange), OpenCV's k3, and in simulated recordings the true extrinsics.
camera_name: cam1
mount_frame: lwr_flange
T_BS_true:
  cols: 4
  rows: 4
  data: [0.9848077400232231, 0.0, -0.17364825133110795, 0.06,
         0.0, 1.0, 0.0, 0.0,
         0.17364825133110795, 0.0, 0.9848077400232231, 0.02,
         0.0, 0.0, 0.0, 1.0]
