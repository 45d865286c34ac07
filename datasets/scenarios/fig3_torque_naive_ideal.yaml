# Fig. 3 step with the naive baseline (EE impedance + joint-space yaw PD, no null-space projection).
description: "Fig. 3 step with the naive baseline (EE impedance + joint-space yaw PD, no null-space projection). Idealised loop (sim: {ideal: true}), the figures before issue 10."
mode: torque
controller: naive
duration_s: 8.0
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
# The paper's pure yaw regulation (19) of the shaped reference, no rate/acceleration feed-forward
# (with it, both base modes just track the shaper and look alike).
gains:
  yaw: {feedforward: false}
  # the gains of the idealised figures (before the delay-margin retune) and no observer
  ee: {K_O: [60, 60, 60], K_D: [120, 90, 100, 6, 8, 0.3]}
  observer: {enabled: false}
# the idealised loop: no latency, friction, quantisation, noise or suspension
sim: {ideal: true}
log_decimation: 5
