# Default gains of samfov's hierarchical whole-body controller (samfov::control) and of the naive
# baseline, which uses the same task gains. Read by loadControllerGains(); every key is optional
# (a missing key keeps the built-in default, which equals the value below) and an unknown key is
# an error. Units are SI unless the key says deg. Task-space vectors are linear first [v; w] in
# the tool-tip frame E (stiffness diagonals in the desired frame Ed).
ee:                        # task 1: SE(3) quaternion impedance of the tool tip, eq. (18)
  K_P: [1000, 1000, 1000]  # N/m, translational stiffness (paper: ~1000)
  K_O: [60, 60, 25]        # Nm/rad, rotational stiffness (paper: ~60); 25 about the peg axis (z),
                           # whose inertia is tiny, so that mode stays stable with 3 periods of delay
  # N s/m (3), N m s/rad (3), chosen with tools/delay_margin.py: the sampled closed loop
  # Lambda_1 x'' = -K x - D x' at the default bent pose q_deg = [0, 0, -16.2, 0, 68.3, 0, 84.5, 0]
  # (full 6x6 Lambda_1, diag ~ 8.5, 3.8, 3.3 kg and 0.13, 0.30, 7.4e-4 kg m^2, with its x-ry and
  # y-rx coupling) with the force applied 0..6 control periods late (FRI latency), zero-order
  # held. These are stable up to 3 periods of delay, and with 1 period for K_D x 0.35 .. 2. The
  # previous [120, 90, 100, 6, 8, 0.3] was unstable with 1 period (spectral radius 1.018).
  K_D: [80, 60, 66, 1.5, 2, 0.12]
  feedforward: true        # Lambda_1 Vdot_ref + mu_11 V_ref (Dietrich & Ott 2020 tracking)
yaw:                       # task 2: base-yaw regulation, eq. (19); damping acts on nu_2
  K_O: 40                  # Nm/rad
  K_D: 26                  # Nm s/rad (near critical for Lambda_2 ~ 4.2 kg m^2 in torque mode)
  feedforward: true        # Lambda_2 yaw_accel_d + mu_22 nu_2,d of the shaped reference
elbow:                     # task 3: damping of E1 (q[3]), eq. (20)
  K_D: 3                   # Nm s/rad (paper: ~3)
  limit_margin_deg: 10     # inside this distance to an E1 limit a spring pushes back
  limit_stiffness: 50      # Nm/rad
admittance:                # velocity-controlled base, eq. (21)
  M: 7.2                   # kg m^2 (paper)
  D: 64                    # kg m^2/s (paper)
  # measured_rate: M qdd_b,des = tau_b - D qd_b (what the decoupling's model (22) assumes; a
  # deviation from the paper). commanded_rate: the paper's (21), D on qd_b,des (a lagging inner
  # loop then leaks into the EE). See datasets/scenarios/README.md for the measured comparison.
  damping_on: measured_rate
safety:
  safe_damping: [20, 10, 10, 5, 5, 3, 1, 1]  # Nm s/rad, safe command tau = g - D qd
  rank_loss_threshold: 1.0e-7  # normalised conditioning of J_3^aug below which: safe command
  damping_threshold: 1.0e-4    # below this the task inverses Lambda_i are damped (default q: 8e-4)
  damping_max: 1.0e-2          # relative damping at zero conditioning
  effort_scale: 1.0            # torque limits = effort_scale * URDF effort limits
shaper:                    # minimum-jerk set-point shaping of the yaw reference
  max_rate_deg_s: 28.64788975654116     # 0.5 rad/s
  max_accel_deg_s2: 57.29577951308232   # 1.0 rad/s^2
  min_duration_s: 0.5
  joint_limit_margin_deg: 10  # A1 margin kept when clamping yaw targets
observer:                  # model-error compensation (beyond the paper): momentum observer
  enabled: true            # r = K_I (M qd - int(tau + C^T qd - g + r) dt); the controllers add -r
  gain: 200                # K_I, 1/s; removes most of the joint friction's effect during motion
  limit_Nm: [10, 10, 12, 8, 8, 4, 3, 2]  # per-joint bound of the compensation
  delay_periods: 1         # command + measurement latency (samfov sim sets it from the truth)
platform:                  # the suspended platform's IMU
  use_imu: true            # hold the tool in W: references and gravity turned by the measured tilt
  imu_filter_time_s: 0.2   # complementary filter (gyro integrated, angle pulls back with this tau)
  suspension_point_m: [0, 0, 2.6]  # S in W (samfov sim sets it from the truth's cable length)
