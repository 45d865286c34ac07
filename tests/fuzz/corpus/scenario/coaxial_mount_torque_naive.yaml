# The Fig. 3 step on a SAM variant whose arm hangs ON the yaw axis (sam_coaxial_mount.urdf).
# A1 is then coaxial with the base yaw and a yaw torque never reaches the arm, so both the naive
# baseline and the hierarchy leave the end effector untouched: why models/sam.urdf mounts it off axis.
description: "Fig. 3 step, naive controller, arm mounted on the yaw axis"
urdf: sam_coaxial_mount.urdf
mode: torque
controller: naive
duration_s: 8.0
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
gains: {yaw: {feedforward: false}}
log_decimation: 5
