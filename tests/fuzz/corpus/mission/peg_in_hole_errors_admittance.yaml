# The default mission with what the robot does not know: a 5 % mass error and 5 mm random COM
# shifts in the controller's model, joint measurement noise, image noise, and an extrinsic
# calibration error of cam0 and cam1 (0.3 deg, 2 mm, random directions from the seed).
# tools/mission_campaign.sh runs it over 10 seeds (--seed) per base mode.
description: "Peg-in-hole with model error, noise and calibration error (admittance base)"
scene: ../../models/scene.yaml
mode: admittance
controller: hierarchical
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
model_error: {mass_scale: 1.05, com_offset_random_m: 0.005}
noise: {q_std_rad: 2.0e-5, qd_std_rad_s: 2.0e-3}
cameras:
  cam0: {noise_std: 3.0}
  cam1: {noise_std: 3.0}
calibration_error: {rotation_deg: 0.3, translation_m: 0.002}
fov: {enabled: true, rate_hz: 10}
timeout_s: 75
seed: 1
video: false
