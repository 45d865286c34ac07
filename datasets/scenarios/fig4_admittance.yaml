# Paper Fig. 4: velocity-controlled base through the admittance (21), same task gains and step as Fig. 3.
description: "Paper Fig. 4: velocity-controlled base through the admittance (21), same task gains and step as Fig. 3."
mode: admittance
controller: hierarchical
duration_s: 8.0
initial_q_deg: [0, 0, -20, 0, 40, 0, 60, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
admittance: {M: 7.2, D: 64.0}   # the paper's values
log_decimation: 5
