# samfov's own AprilTag grid: 6 x 6 standard tag36h11 (ids 0..35, row-major from the top-left),
# 0.04 m black borders, 0.012 m gaps. Print it from makeTargetTexture (calibration_target.hpp).
type: aprilgrid
rows: 6
cols: 6
tag_size_m: 0.04
spacing_ratio: 0.3
first_id: 0
