# Paper Fig. 4: velocity-controlled base through the admittance (21), same task gains and step as Fig. 3.
description: "Paper Fig. 4: velocity-controlled base through the admittance (21), same task gains and step as Fig. 3. Idealised loop (sim: {ideal: true}), the figures before issue 10."
mode: admittance
controller: hierarchical
duration_s: 14.0   # the admittance base settles in ~10 s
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
admittance: {M: 7.2, D: 64.0}   # the paper's values
log_decimation: 5
