#!/usr/bin/env python3
"""Writes shared_insertion.csv: a scripted operator for `samfov teleop` in the world frame
(datasets/teleop/README.md). One row per 50 ms (every row is an input event)."""
import sys

# (start_s, end_s, {column: value}) segments; anything not named is 0.
SEGMENTS = [
    (0.0, 1.0, {}),                                          # deadman released: the FoV optimizer starts
    (1.0, 1.5, {"deadman": 1}),
    (1.5, 3.5, {"deadman": 1, "left_y": 1.0, "trigger_right": 0.5}),   # away (+y) and up
    (3.5, 4.5, {"deadman": 1}),
    (4.5, 6.5, {"deadman": 1, "left_y": -1.0, "trigger_left": 0.5}),   # back over the hole
    (6.5, 8.0, {"deadman": 1}),                              # the fixture captures the peg
    (8.0, 13.5, {"deadman": 1, "trigger_left": 0.5}),        # down into the hole, 25 mm/s
    (13.5, 15.0, {"deadman": 1}),
    (15.0, 16.0, {}),                                        # deadman released
]
COLUMNS = ["deadman", "left_x", "left_y", "right_x", "right_y", "trigger_left", "trigger_right"]

def main(path):
    with open(path, "w") as f:
        f.write("# shared_insertion.csv: written by make_shared_insertion.py; run with --frame world\n")
        f.write("t [s]," + ",".join(COLUMNS) + "\n")
        t = 0.0
        step = 0.05
        end = SEGMENTS[-1][1]
        while t <= end + 1e-9:
            values = next((v for a, b, v in SEGMENTS if a - 1e-9 <= t < b - 1e-9), {})
            f.write(f"{t:.2f}," + ",".join(f"{values.get(c, 0):g}" for c in COLUMNS) + "\n")
            t = round(t + step, 6)

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "shared_insertion.csv")
