# The default mission: from the scenarios' start configuration the peg hangs 7 cm above the hole,
# and from cam0 the forearm and wrist hide the hole (models/scene.yaml). The FoV optimizer must
# turn the base so that cam0 sees the hole; then the tool approaches, aligns with cam1's close
# view, and inserts the peg (25 mm) into the 30 mm hole. Keys: datasets/missions/README.md.
description: "Autonomous peg-in-hole, torque-controlled base: the hole starts hidden from cam0 by the arm"
scene: ../../models/scene.yaml
mode: torque
controller: hierarchical
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
fov: {enabled: true, rate_hz: 10}
camera_rate_hz: 30
timeout_s: 60
seed: 1
log_decimation: 10
