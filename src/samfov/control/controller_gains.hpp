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
  /// About the peg axis (z) the inertia is tiny (7.4e-4 kg m^2): 25 keeps that mode stable up to 3
  /// periods of delay (tools/delay_margin.py; 60 would allow only 2).
  Eigen::Vector3d K_O = Eigen::Vector3d(60.0, 60.0, 25.0);
  /// Damping of the body-twist error [v; w] (linear first, E axes): N s/m, N m s/rad. Chosen with
  /// tools/delay_margin.py: the sampled closed loop Lambda_1 x'' = -K x - D x' at the default bent
  /// pose (full 6x6 Lambda_1, its x-ry and y-rx coupling included) with the force applied 0..6
  /// periods late, zero-order held. These gains keep it stable up to 3 periods of delay, and at
  /// 1 period for K_D scaled by 0.35..2; the old [120, 90, 100, 6, 8, 0.3] was unstable with
  /// 1 period (rho 1.018; the 500 Hz A5 chatter) and only half of it was stable.
  Vector6 K_D = (Vector6() << 80.0, 60.0, 66.0, 1.5, 2.0, 0.12).finished();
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

/// Which rate the admittance's damping acts on.
enum class AdmittanceDamping {
  kMeasuredRate,   // M_adm qdd_b,des + D_adm qd_b = tau_b (the measured rate; our default)
  kCommandedRate,  // M_adm qdd_b,des + D_adm qd_b,des = tau_b (the paper's (21) as written)
};

/// Velocity-controlled base: the admittance (21) turns tau_b into the yaw-rate reference
/// qd_b,des (why the default damps the measured rate: control_internal::admittanceAcceleration).
struct AdmittanceGains {
  double inertia = 7.2;   // M_adm, kg m^2 (paper)
  double damping = 64.0;  // D_adm, kg m^2/s (paper)
  AdmittanceDamping damping_on = AdmittanceDamping::kMeasuredRate;
};

/// Model-error compensation beyond the paper: a momentum-based disturbance observer (De Luca &
/// Mattone 2003; Haddadin et al. 2017), r = K_I (M qd - int(tau + C^T qd - g + r) dt - p_0),
/// with the controller's own M, C, g; r estimates tau_d in M qdd + C qd + g = tau + tau_d (the
/// gravity and friction model error, the cable torsion) as a first-order low-pass of bandwidth
/// K_I. The controllers add -clip(r, +-limit). Row 0 (the base) is observed only with a torque
/// base. In contact (TaskReferences::contact) the estimate is frozen at its free-motion value,
/// so contact forces reach the tool as the impedance intends.
struct ObserverGains {
  bool enabled = true;
  /// K_I, 1/s (the estimate's bandwidth): 200 removes most of the LWR-like Coulomb friction's
  /// effect on the tool during the Fig. 3 step (25: 0.9 mm, 100: 0.76 mm, 200: 0.46 mm, 500:
  /// 0.52 mm); the qd noise it passes grows with it.
  double gain = 200.0;
  /// Per-joint bound of the compensation, Nm: above the model error it is meant for (10 % mass
  /// and 1 cm COM shifts, joint friction, cable torsion), far below the effort limits.
  VectorN limit_Nm = (VectorN() << 10.0, 10.0, 12.0, 8.0, 8.0, 4.0, 3.0, 2.0).finished();
  /// Control periods between a command and the measurement of the period it acted in (command
  /// plus measurement latency): the torque paired with the momentum change.
  int delay_periods = 1;
};

/// The platform's IMU (a suspended platform tilts): with use_imu the controllers express the
/// references (given in W) in their model's untilted suspension frame S, tilting them about the
/// suspension point p_W_S by the measured roll and pitch (with the tilt rate's twist as
/// feed-forward), and turn gravity into S, so the tool is held in W. Without it the tool is held
/// in the tilted platform's frame (the paper's assumption).
struct PlatformGains {
  bool use_imu = true;
  /// Complementary filter of the IMU's tilt: the rate is integrated and the angle pulls the
  /// estimate back with this time constant, s (0: the raw angle). The pendulum swings at ~0.4 Hz;
  /// the raw angle's noise (0.01 deg at ~2.5 m from S) would shake the reference by ~0.4 mm.
  double imu_filter_time_s = 0.2;
  Eigen::Vector3d p_W_S = Eigen::Vector3d(0.0, 0.0, 2.6);  // suspension point, m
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
  ObserverGains observer;
  PlatformGains platform;
};

/// Throws samfov::Error naming the first invalid field by its YAML path (e.g. "ee.K_D", the keys
/// of models/controller/default_gains.yaml): every gain finite; stiffnesses, dampings, limits and
/// margins >= 0; admittance.M, observer.gain and the shaper's rate and acceleration > 0;
/// safety.effort_scale in (0, 1]; the thresholds in (0, 1). The controllers call it where gains
/// enter (constructor, setGains; non-real-time), so step() never sees a bad gain.
void validateControllerGains(const ControllerGains& gains);

}  // namespace samfov
