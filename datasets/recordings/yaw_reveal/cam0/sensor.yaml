# General sensor definitions.
sensor_type: camera
comment: cam0 on platform, samfov closed-loop recording

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [0.0, 0.952424147199325, -0.304775727103781, 0.4,
         1.0, 0.0, 0.0, 0.0,
         0.0, -0.304775727103781, -0.952424147199325, -0.05,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 2
resolution: [1280, 960]
camera_model: pinhole
intrinsics: [914.014724314953, 914.014724314953, 639.5, 479.5] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.08, 0.05, 0.0004, -0.0003]

# samfov (ignored by ASL readers): the camera's name, the body of T_BS (platform or
# lwr_flange), OpenCV's k3, and in simulated recordings the true extrinsics.
camera_name: cam0
mount_frame: platform
T_BS_true:
  cols: 4
  rows: 4
  data: [0.0, 0.952424147199325, -0.304775727103781, 0.4,
         1.0, 0.0, 0.0, 0.0,
         0.0, -0.304775727103781, -0.952424147199325, -0.05,
         0.0, 0.0, 0.0, 1.0]
