# OpenCV's sample board (datasets/third_party/opencv-chessboard-left): 9 x 6 inner corners.
type: chessboard
rows: 6          # inner corners per column
cols: 9          # inner corners per row
square_m: 0.025
