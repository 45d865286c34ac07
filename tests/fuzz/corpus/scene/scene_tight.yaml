# The tight peg-in-hole variant of models/scene.yaml (identical but for the hole): a 27 mm bore,
# 1 mm radial clearance for the 25 mm peg of models/sam.urdf, with a 2 mm 45 deg chamfer at the
# mouth (31 mm across at the top face). A vertical peg within 1 mm of the axis enters without
# touching; its flat end lands on the chamfer within 1 + 2 = 3 mm and on the top face beyond
# (tests/unit/sim/peg_hole_contact_test.cpp).
#
# The workspace of the default SAM scene. Lengths in metres, angles in degrees.
#
# Frames (docs/architecture.md, Conventions): W world (z up, floor at z = floor.z_m); O box, at
# the centre of the box's TOP face, z up out of the face, x along the box's length; H hole, at the
# centre of the hole's mouth, z up (out of the box, opposite to the insertion direction).
# Tag frames follow libapriltag's estimate_tag_pose: origin at the tag centre, x to the right and
# y down as the tag is read, z INTO the tag face. (ViSP's tag frame is this one rotated 180 deg
# about x.) A tag lying face up on the top face therefore has rpy_deg [180, 0, yaw].
#
# Default geometry: at the default start configuration (datasets/scenarios, q_deg [0, 0, -16.2, 0,
# 68.3, 0, 84.5, 0]) the peg hangs 7 cm above the hole, so from cam0 the forearm and wrist hide the
# hole; yawing the base by about 60 deg or more (the arm reconfigured so the end effector stays)
# moves cam0 round to the side, where it sees the hole and the tags.
family: tag36h11
floor:
  z_m: 0.0
  size_m: [6.0, 6.0]
box:
  size_m: [0.40, 0.30, 0.30]          # x, y, z; the top face is at T_W_O's z
  T_W_O: {xyz: [0.35, 0.0, 0.30], rpy_deg: [0, 0, 0]}
hole:
  center_O: [0.0, 0.0, 0.0]           # the mouth, on the top face
  diameter_m: 0.027
  depth_m: 0.060
  rim_width_m: 0.006                  # the visible rim drawn around the mouth
  chamfer_m: 0.002                    # optional, default 0: width of a 45 deg chamfer at the
                                      # mouth (mouth radius diameter_m / 2 + chamfer_m, down to
                                      # the bore chamfer_m below the top face); 0 <= chamfer_m <
                                      # depth_m and < the box margin around the hole
tags:
  - {id: 0, size_m: 0.080, T_O_tag: {xyz: [0.125, 0.085, 0.0], rpy_deg: [180, 0, 0]}}
  - {id: 1, size_m: 0.080, T_O_tag: {xyz: [0.125, -0.085, 0.0], rpy_deg: [180, 0, 0]}}
  - {id: 2, size_m: 0.080, T_O_tag: {xyz: [-0.125, 0.085, 0.0], rpy_deg: [180, 0, 0]}}
  - {id: 3, size_m: 0.080, T_O_tag: {xyz: [-0.125, -0.085, 0.0], rpy_deg: [180, 0, 0]}}
