# ViSP's eye-to-hand target: one tag36h11, id 10, 0.048 m black border, on the end effector.
type: aprilgrid
rows: 1
cols: 1
tag_size_m: 0.048
spacing_ratio: 0.0
first_id: 10
