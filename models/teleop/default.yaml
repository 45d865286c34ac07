# samfov teleop: the operator console's settings (src/samfov/teleop/teleop_config.hpp).
# Every key is optional; a missing key keeps the default shown here.

# Frame of the operator's axes: world (W's x, y, z: fixed on the ground), base (the platform's:
# turns with the yaw), camera (cam0's right, up and towards-the-camera: stick up moves the tool
# up in cam0's image whatever the yaw). The cycle_frame button changes it during a session.
twist_frame: camera
# Who drives the base yaw at the start: fov (the FoV optimizer) or operator (the right stick's x
# with the yaw taken). The take_yaw button hands it over and back.
yaw: fov
# No input event for this long: the input is stale, the tool decelerates and holds (s). A game
# controller reports continuously; the web page sends at 20 Hz; a script row is one event.
input_timeout_s: 0.25
limits:
  linear_speed_m_s: 0.05      # full stick
  angular_speed_rad_s: 0.25   # full stick
  linear_accel_m_s2: 0.25     # and the smooth stop's deceleration: 5 mm from full speed
  angular_accel_rad_s2: 1.0
  yaw_rate_rad_s: 0.2         # the operator's yaw, full stick
  yaw_accel_rad_s2: 0.5
  max_lead_m: 0.015           # the reference stays this close to the believed tip: in contact
                              # the push is about K_P times this (15 N with the default gains)
# The tool tip stays in this box in W (m); the reference slows to stop at its faces.
workspace:
  min_m: [-0.2, -0.8, 0.15]
  max_m: [1.2, 0.8, 1.6]
# Assistance near the tracked hole: pulls the peg's axis onto the hole's axis.
fixture:
  enabled: true
  capture_radius_m: 0.03      # acts within this distance of the hole's axis
  capture_height_m: 0.08      # ... and this height above its mouth
  lateral_gain_1_s: 3.0       # lateral pull, m/s per m of offset
  angular_gain_1_s: 3.0       # rotation onto the axis, rad/s per rad
  max_speed_m_s: 0.02         # of the lateral pull
