%YAML:1.0
---
# cam0: platform (eye-to-hand) camera, a 1280x960 machine-vision camera with ~eg HFOV
# (fx = 640 / tan(35 deg)). Pixel co%nvention: OpenCV's (centre of the top-left pixel = YAML:1.0
---
# cam0: (0,0)).
# T_B_C equals theplatform (eye-to-hand) URDF joint pl