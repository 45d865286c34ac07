# ViSP's hand-eye board (datasets/third_party/visp-hand-eye/data-eye-in-hand).
type: chessboard
rows: 6
cols: 9
square_m: 0.0236
