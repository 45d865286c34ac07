# Fig. 4 step with the naive baseline (no null-space projection, no tau_comp).
description: "Fig. 4 step with the naive baseline (no null-space projection, no tau_comp)."
mode: admittance
controller: naive
duration_s: 8.0
initial_q_deg: [0, 0, -20, 0, 40, 0, 60, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
admittance: {M: 7.2, D: 64.0}
log_decimation: 5
