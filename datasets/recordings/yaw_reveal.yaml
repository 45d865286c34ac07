# The scenario of the shipped recording datasets/recordings/yaw_reveal/ (datasets/README.md):
# from the default start, where the forearm hides the hole and tags 2 and 3 from cam0, the base
# turns towards -110 deg (the yaw the FoV optimizer picks in the peg-in-hole mission) with the
# tool tip held: tag 3 comes into view, the arm then hides tag 0, and cam0 sees the hole.
# Keys: datasets/scenarios/README.md.
description: "Recording: base yaw 0 -> -110 deg from the start pose, tool held; cam0's view of tags and hole changes as the arm moves"
mode: torque
controller: hierarchical
duration_s: 4.6
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
base_yaw_target_deg: -110
yaw_step_at_s: 0.0
log_decimation: 10
