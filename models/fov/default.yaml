# FoV optimizer configuration (samfov fov --config, samfov::fov::loadFovConfig). Every key is
# optional (the value shown is the default); an unknown key is an error that names it.
#
# The objective is a cost in separate terms (reported one by one); the score is minus their sum,
# higher is better, 0 the best possible. Each term is a mean over its items (features, tags,
# joints) times its weight, so a weight means the same for any number of tags or rim points.
# h() is a C1 hinge: 0 while a quantity is comfortably inside its margin, quadratic near it,
# linear beyond.
weights:
  hidden: 10.0              # what cam0 cannot see, as the mean over the targets of the fraction
                            # lost: tags not wholly visible (one hidden corner and the detector
                            # loses the tag), hole rim/centre points hidden (arm/peg/platform/box
                            # ray hit, out of the image, behind the camera); a step function
  clearance: 2.0            # h(1 - clearance / clearance_safe_m) per sight line: the smooth
                            # counterpart of `hidden` (negative clearance inside a capsule)
  in_frame: 5.0             # h(1 - margin / in_frame_px) per feature, distorted pixels
  viewing_angle: 1.0        # (1 - cos) per tag: a tag seen edge-on is useless even when visible
  image_size: 0.5           # h(1 - size / ref) for the box and for the hole
  joystick_orthogonal: 1.0  # cos of the angle between the joystick axes' image directions
  joystick_aligned: 1.0     # joystick x -> image right, y -> image up
  joystick_handedness: 2.0  # h(a x b): a mirrored ("controls inverted") mapping
  joint_limits: 1.0         # h(1 - margin / joint_safe_deg) per joint of the predicted arm
  yaw_change: 0.05          # (psi - psi_current)^2, rad^2: prefer a short turn
features:
  hole_rim_points: 16       # points on the hole's mouth circle (plus its centre)
margins:
  visible_clearance_m: 0.01 # `hidden` counts a visible feature as seen only with this clearance
  visible_margin_px: 10.0   # from every link and this margin to the image border (robustness)
  clearance_safe_m: 0.05    # sight lines closer than this to a link capsule start to cost
  in_frame_px: 40.0         # features closer than this to the image border start to cost
  box_size_ref_px: 300.0    # box top-face image diagonal below which the view is "small"
  hole_size_ref_px: 40.0    # hole image diameter below which the view is "small"
  joint_safe_deg: 20.0      # a joint closer than this to a limit starts to cost
  joint_limit_deg: 2.865    # a predicted joint closer than this to a limit makes the yaw infeasible
  hinge_smoothing: 0.2      # width of the hinge's quadratic zone (normalised units)
joystick:
  frame: world              # world: W's x, y (the operator on the ground); base: the platform's;
                            # camera: cam0's x and -y (image right and up; teleop's camera frame)
solver:
  grid_samples: 72          # coarse grid over [yaw_min_deg, yaw_max_deg] (full objective); 5 deg
                            # cells catch the 3-5 deg windows where one more tag is wholly seen
                            # (36: 4 of 100 random scenes off the brute-force optimum, 72: 2)
  refine_candidates: 2      # best grid local maxima refined: a scan, then Ceres
  fine_step_deg: 0.5        # the scan's step over the candidate's two grid cells
  refine_max_iterations: 5  # Ceres iterations per candidate (each costs 3 evaluations)
  yaw_min_deg: -180.0       # searched range, intersected with the base joint limits
  yaw_max_deg: 180.0
  hysteresis: 0.6           # a new optimum must beat the incumbent's score by this much: about
                            # two hole points' `hidden` steps (0.5 * 10 / 17 each in the default
                            # scene), since the peg covers and uncovers rim points as anything moves
predictor:
  step_deg: 10.5            # largest RK4 continuation step of the arm predictor (yaw); 0.025 deg
                            # worst joint error against 0.1 deg steps over +-150 deg
