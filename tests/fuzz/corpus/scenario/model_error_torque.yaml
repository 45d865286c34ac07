# Fig. 3 step with a wrong controller model: masses +10 %, every link COM off by 1 cm (random direction, seed 1).
description: "Fig. 3 step with a wrong controller model: masses +10 %, every link COM off by 1 cm (random direction, seed 1)."
mode: torque
controller: hierarchical
duration_s: 8.0
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
# The paper's pure yaw regulation (19) of the shaped reference, no rate/acceleration feed-forward
# (with it, both base modes just track the shaper and look alike).
gains: {yaw: {feedforward: false}}
model_error: {mass_scale: 1.1, com_offset_random_m: 0.01, seed: 1}   # +10 % mass, 1 cm COM shift per link
log_decimation: 5
