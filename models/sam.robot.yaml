# SAM's robot description: which links of sam.urdf play the roles samfov needs
# (docs/architecture.md, Robot description; README, "Your own robot and camera").
# loadUrdf("sam.urdf") reads this file because it sits beside the URDF with the same stem;
# `--urdf models/sam.robot.yaml` works as well.
urdf: sam.urdf
frames:
  tool_tip: tool_tip      # E: the tool-tip point task 1 controls (the peg's tip)
  flange: lwr_flange      # F: the LWR4+ flange; cam1 (hand-eye, mount_frame lwr_flange) sits here
  platform: platform      # B: the platform the base yaw turns; cam0 (mount_frame platform) sits here
  arm_base: lwr_base      # A: the arm's base link on the platform
  cam0: cam0_optical      # the URDF's optical frames (optional; calib/cam*.yaml reproduce them)
  cam1: cam1_optical
# The 8 revolute joints in chain order: the base yaw, then the arm's A1 A2 E1 A3 A4 A5 A6.
joints: [base_yaw, a1, a2, e1, a3, a4, a5, a6]
