# The tight-clearance variant: the 25 mm peg into a 27 mm hole (1 mm radial clearance) with a
# 2 mm chamfer (models/scene_tight.yaml). The hole estimates are good to a millimetre or two, so
# the peg may land on the chamfer or the rim: the probing search finds the opening.
description: "Autonomous peg-in-hole, tight clearance (1 mm radial, chamfered): the rim search"
scene: ../../models/scene_tight.yaml
mode: torque
controller: hierarchical
initial_q_deg: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
fov: {enabled: true, rate_hz: 10}
timeout_s: 75
seed: 1
