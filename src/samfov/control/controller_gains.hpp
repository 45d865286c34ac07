#pragma once
/// @file
/// Gains and limits of the hierarchical controller (and of the naive baseline, which uses the
/// same task gains). Defaults are documented here and in models/controller/default_gains.yaml;
/// loadControllerGains (controller_gains_io.hpp) reads them from YAML.

#include "samfov/core/types.hpp"

namespace samfov {

/// Task 1: SE(3) quaternion impedance of the tool tip, eq. (18).
struct EeTaskGains {
  /// Translational stiffness, diagonal in the desired frame Ed's axes, N/m.
  Eigen::Vector3d K_P = Eigen::Vector3d::Constant(1000.0);
  /// Rotational stiffness, diagonal in Ed's axes, Nm/rad (m = -K_O sin(theta) axis for small K).
  Eigen::Vector3d K_O = Eigen::Vector3d::Constant(60.0);
  /// Damping of the body-twist error [v; w] (linear first, E axes): N s/m, N m s/rad. Chosen
  /// from the closed-loop poles of Lambda_1 at the default bent configuration (diag Lambda_1 ~
  /// 10.8, 4.1, 5.0 kg; 0.15, 0.39, 7.4e-4 kg m^2): every mode damped (zeta >= 0.45) and the
  /// fastest pole ~ -1000/s, so a 1 kHz loop stays stable. The tiny inertia about the peg axis
  /// needs the small z-rotation damping; 4 Nms/rad there would put a pole at -5500/s.
  Vector6 K_D = (Vector6() << 120.0, 90.0, 100.0, 6.0, 8.0, 0.3).finished();
  /// Use the tracking feed-forward Lambda_1 Vdot_ref + mu_11 V_ref (Dietrich & Ott 2020).
  bool feedforward = true;
};

/// Task 2: base-yaw regulation, eq. (19); damping opposes the decoupled velocity nu_2.
struct YawTaskGains {
  double K_O = 40.0;  // Nm/rad
  double K_D = 26.0;  // Nm s/rad
  /// Feed-forward Lambda_2 yaw_accel_d + mu_22 nu_2,d of the shaped yaw reference. Turn off to
  /// reproduce the paper's pure regulation (Fig. 3 and 4).
  bool feedforward = true;
};

/// Task 3: damping of the elbow E1 (q[3]), eq. (20), plus a repulsive joint-limit margin.
struct ElbowTaskGains {
  double K_D = 3.0;  // Nm s/rad
  /// Inside this distance to an E1 limit a spring pushes back (the lowest task keeps the margin).
  double limit_margin_rad = 0.17453292519943295;  // 10 deg
  double limit_stiffness = 50.0;                  // Nm/rad
};

/// Velocity-controlled base: the admittance (21) M_adm qdd_b,des + D_adm qd_b = tau_b, damping on
/// the measured rate qd_b (why: control_internal::admittanceAcceleration).
struct AdmittanceGains {
  double inertia = 7.2;   // M_adm, kg m^2 (paper)
  double damping = 64.0;  // D_adm, kg m^2/s (paper)
};

/// Safety: the fallback, singularity handling and torque limits.
struct SafetyGains {
  /// Joint damping of the safe command tau = g - D qd, Nm s/rad (index 0: base yaw).
  VectorN safe_damping = (VectorN() << 20.0, 10.0, 10.0, 5.0, 5.0, 3.0, 1.0, 1.0).finished();
  /// Rank-loss threshold on the normalised conditioning of J_3^aug, the minimum over the tasks
  /// of: for task 1, the smallest Cholesky pivot of J1 M^-1 J1^T over its largest diagonal entry
  /// (linear rows scaled by 1/0.5 m); for tasks 2 and 3, the fraction of the row's M^-1-norm left
  /// after projecting out the higher-priority rows (sin^2 of the angle). Default configuration
  /// ~8e-4; it falls like the square of the bend towards the straight arm (0). Below: safe command.
  double rank_loss_threshold = 1e-7;
  /// Below this conditioning the task inverses Lambda_i (never the projectors) are damped.
  double damping_threshold = 1e-4;
  /// Largest relative damping added to Lambda_i^-1 (reached at zero conditioning).
  double damping_max = 1e-2;
  /// Torque limits as a fraction of the URDF effort limits.
  double effort_scale = 1.0;
};

/// Set-point shaping of the yaw reference (minimum jerk with rate and acceleration limits).
struct ShaperGains {
  double max_rate = 0.5;      // rad/s
  double max_accel = 1.0;     // rad/s^2
  double min_duration = 0.5;  // s
  /// Keep A1 this far from its limits when clamping yaw targets (A1 turns back by the yaw).
  double joint_limit_margin_rad = 0.17453292519943295;  // 10 deg
};

struct ControllerGains {
  EeTaskGains ee;
  YawTaskGains yaw;
  ElbowTaskGains elbow;
  AdmittanceGains admittance;
  SafetyGains safety;
  ShaperGains shaper;
};

}  // namespace samfov
