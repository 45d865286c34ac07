%YAML:1.0
---
# cam0: platform (eye-to-hand) camera, a 1280x960 machine-visncv-matrix
   rows: 1
   cols: 5
   dt: d
5, -0.304775727103781, 0.4, 1, 0., 0., 0., 0., -0.204775727103781, -0.952424147199325, -0.05, 0., 0., 0., 1 ]
mount_frame: p,: platform
