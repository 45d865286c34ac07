# Paper Fig. 3: torque-controlled base, nominal model, 50 deg base-yaw step at 1 s; the tool tip is held.
description: "Paper Fig. 3: torque-controlled base, nominal model, 50 deg base-yaw step at 1 s; the tool tip is held. Without the platform IMU (the paper's assumption): what the swing costs."
mode: torque
controller: hierarchical
duration_s: 8.0
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]   # bent: the straight-hanging arm is singular
base_yaw_target_deg: 50
yaw_step_at_s: 1.0
# The paper's pure yaw regulation (19) of the shaped reference, no rate/acceleration feed-forward
# (with it, both base modes just track the shaper and look alike).
gains:
  yaw: {feedforward: false}
  # the paper's assumption: no IMU, the tool is held in the tilted platform's frame
  platform: {use_imu: false}
log_decimation: 5
