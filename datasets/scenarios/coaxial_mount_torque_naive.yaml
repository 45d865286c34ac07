# The Fig. 3 step on a SAM variant whose arm is mounted 0.15 m off the yaw axis
# (sam_offset_mount.urdf). On the shipped model the arm hangs coaxially on the yaw axis and a yaw
# torque never reaches it, so only this variant shows why the hierarchy is needed.
description: "Fig. 3 step, naive controller, arm mounted 0.15 m off the yaw axis"
urdf: sam_offset_mount.urdf
mode: torque
controller: naive
duration_s: 8.0
initial_q_deg: [0, 0, -20, 0, 40, 0, 60, 0]
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
gains: {yaw: {feedforward: false}}
log_decimation: 5
