# 60 s of simulated time with measurement noise after the Fig. 3 step: the loop must stay bounded.
description: "60 s of simulated time with measurement noise after the Fig. 3 step: the loop must stay bounded."
mode: torque
controller: hierarchical
duration_s: 60.0
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
# The paper's pure yaw regulation (19) of the shaped reference, no rate/acceleration feed-forward
# (with it, both base modes just track the shaper and look alike).
gains: {yaw: {feedforward: false}}
noise: {q_std_rad: 1.0e-5, qd_std_rad_s: 1.0e-3, seed: 1}   # encoder-like measurement noise
log_decimation: 50
