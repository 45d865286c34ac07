#pragma once
/// @file
/// BulletSimulator: the truth. SAM's 8-DoF chain as a double-precision Bullet btMultiBody (fixed
/// base at the world, 8 revolute links) built from a RobotModel, stepped at the control period
/// with a fixed number of physics substeps, behind the same RobotInterface a hardware driver
/// would implement. No Bullet header leaks out of this file (pimpl).
///
/// Per physics substep h = dt / substeps, the applied joint torque is
///   tau_applied = clip(command, effort limits)      (arm joints; base in BaseMode::kTorque)
///   tau_base    = clip(K_v (qd_b,ref - qd_b), +-tau_b,max)   (base in BaseMode::kVelocity)
///   tau_applied -= viscous * qd                     (truth friction, explicit)
/// and Coulomb friction acts as a velocity constraint (a btMultiBodyJointMotor with target
/// velocity 0 and force bound `coulomb`), so sticking is exact and does not chatter.
/// Bullet integrates semi-implicit (symplectic) Euler: qd += h qdd(q, qd); q += h qd.
///
/// SimParams' defaults are the idealised loop (no latency, no friction, rigid joints, the base a
/// revolute joint fixed to the world), on which the model identities are tested;
/// realisticSimParams() is the truth every scenario runs on unless it says `sim: {ideal: true}`:
/// FRI-like command latency, LWR-like joint friction, encoder quantisation, velocity noise and the
/// cable-suspended platform with its IMU (datasets/scenarios/README.md).

#include <cstdint>
#include <memory>

#include "samfov/control/robot_interface.hpp"
#include "samfov/model/model_error.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"

namespace samfov {

struct SimParams {
  BaseMode base_mode = BaseMode::kTorque;
  /// Control period, s: one advance() call.
  double dt_s = 1e-3;
  /// Physics substeps per control period (h = dt_s / substeps). With 4 (h = 0.25 ms) a free
  /// 10 s swing's energy drifts by at most 0.8 % of its peak kinetic energy (1 substep: 1.2 %,
  /// 2: 2.6 %, 8: 0.36 %; tests/unit/sim/bullet_simulator_test.cpp), and 4 kHz keeps contacts
  /// and the Coulomb-friction constraints well resolved.
  int substeps = 4;
  /// Bullet's btMultiBody link damping (Bullet's default is 0.04 for both, which drains energy);
  /// 0 makes the simulator follow M qdd + C qd + g = tau exactly.
  double linear_damping = 0.0;
  double angular_damping = 0.0;
  /// Bullet clamps every joint rate to this, rad/s (Bullet's default, 100).
  double max_coordinate_velocity = 100.0;
  /// Self-collision between links (their capsules). Filter: a link never collides with its
  /// parent or child (Bullet's disableParentCollision), only with links two or more joints away.
  bool self_collision = false;
  /// Contact friction coefficient of every collider (Bullet's default 0.5); restitution is 0.
  double contact_friction = 0.5;

  /// Base inner velocity loop (BaseMode::kVelocity), like SAM's propeller yaw controller:
  /// tau_b = clip(K_v (rate_ref - qd_b), +-base_torque_limit). Closed loop is first order with
  /// time constant M_bb / K_v while unsaturated and the arm is held (M_bb = 6.0 kg m^2 at
  /// the tests' bent pose: 30 ms).
  double base_rate_gain_Nms = 200.0;
  double base_torque_limit_Nm = 60.0;

  /// Commanded torques are clipped to the model's effort limits (the actuators' capability).
  bool clip_to_effort_limits = true;

  /// Joint position limits from the model's (URDF) [lower, upper], for every joint whose range is
  /// finite and non-empty (the base yaw's +-pi included): one btMultiBodyJointLimitConstraint per
  /// joint, a unilateral velocity constraint solved with the other constraints (PGS, 50
  /// iterations) in every physics substep (h = dt_s / substeps, 0.25 ms by default). It acts only
  /// when the joint would cross its limit within the substep, so away from the limits the motion
  /// is bit-identical to the unlimited one; a stop is inelastic (restitution 0). Measured
  /// (tests/unit/sim/joint_limit_test.cpp): A2 driven into its limit by 20 Nm arrives at 1.5 rad/s,
  /// overshoots by 0.5-1.5e-4 rad and then rests on the limit within 1e-15 rad.
  bool joint_position_limits = true;

  /// Truth joint friction, added to the URDF's <dynamics friction/damping> of the truth model.
  VectorN coulomb_friction_Nm = VectorN::Zero();
  VectorN viscous_friction_Nms = VectorN::Zero();

  /// Gaussian measurement noise on read()'s q and qd (std), drawn once per control period from
  /// a generator seeded with `noise_seed` at construction and at every reset().
  double q_noise_std_rad = 0.0;
  double qd_noise_std_rad_s = 0.0;
  std::uint64_t noise_seed = 0;

  /// Loop latency, in control periods, as a delay line inside the RobotInterface. A command
  /// written at period k acts during period k + command_latency_periods (KUKA FRI: at least 1);
  /// until the first command is due, the first command written acts (the robot was held before
  /// the run). read() at period k returns the measurement (q, qd, IMU) sampled at period
  /// k - measurement_latency_periods (its time_s stays the current time). At most 32 each.
  int command_latency_periods = 0;
  int measurement_latency_periods = 0;
  /// Encoder quantisation of the measured q, rad (0: none): q_meas = quantum * round(q / quantum).
  double q_quantum_rad = 0.0;

  /// Propeller torque lag of the base's inner velocity loop (BaseMode::kVelocity): the loop's
  /// torque reaches the base through a first-order lag of this time constant, s (0: none), so
  /// the closed rate loop is second order.
  double base_torque_lag_s = 0.0;

  /// Series-elastic arm joints (off by default): the LWR4+ is a flexible-joint robot with an
  /// inner joint-torque loop. Per arm joint, the link sees tau_j = K delta + D_j delta_dot of the
  /// deflection delta = theta - q, and the torque loop (apparent motor inertia B = K / omega^2)
  /// gives  delta_dd = omega^2 (tau_cmd / K - delta) - 2 zeta omega delta_d - q_dd:
  /// with the link clamped, tau_j follows tau_cmd as a second-order low-pass of bandwidth omega.
  /// Measured (README): with 80 Hz the Fig. 3 step turns the tool by 4.9 deg about the peg axis
  /// (the controller's observer and wrist impedance against the A6 loop's lag); 200 Hz is as rigid.
  struct ElasticJoints {
    bool enabled = false;
    /// Joint stiffness K per arm joint (A1, A2, E1, A3, A4, A5, A6), Nm/rad. Assumed values of
    /// the order published for the DLR LWR III / KUKA LWR4+ (harmonic drive plus torque sensor).
    Eigen::Matrix<double, 7, 1> stiffness_Nm_rad =
        (Eigen::Matrix<double, 7, 1>() << 15000, 15000, 10000, 10000, 6000, 3000, 3000).finished();
    double torque_bandwidth_hz = 80.0;   // omega / 2 pi of the clamped-link torque loop
    double torque_damping_ratio = 0.7;   // zeta
    double intrinsic_damping_Nms = 2.0;  // D_j, the joint's own damping of the deflection
  } elastic;

  /// The cable-suspended platform (off in SimParams, on in realisticSimParams()). The platform
  /// hangs from a suspension point S = yaw-joint origin + cable_length_m along the yaw axis,
  /// through a universal joint (roll about W x, then pitch about the rolled y; the yaw joint
  /// turns about the tilted cable axis, R_W_B = Rx(roll) Ry(pitch) Rz(yaw)). The cables twist:
  /// tau_yaw -= torsion_stiffness (yaw - yaw at reset()) + torsion_damping yaw_rate. An
  /// oscillation-damping controller (the platform's propellers, as the paper assumes) pushes the
  /// platform horizontally: tau_roll/pitch = clip(-K angle - D rate, +-force_limit * cable_length),
  /// from the true tilt. reset() starts the platform at the static tilt of its configuration
  /// (0.90 deg roll, 0.54 deg pitch at the scenarios' default q; the Fig. 3 step changes it by
  /// 0.95 deg as the arm's COM moves around the yaw axis).
  struct Suspension {
    bool enabled = false;
    double cable_length_m = 1.0;            // S to the yaw-joint origin (assumed for SAM)
    double torsion_stiffness_Nm_rad = 2.0;  // cable twist about the yaw axis (assumed)
    double torsion_damping_Nms = 0.5;
    double damper_stiffness_Nm_rad = 300.0;  // the propellers' levelling term
    double damper_damping_Nms = 300.0;       // the oscillation damping
    double damper_force_limit_N = 40.0;      // horizontal propeller force per axis
  } suspension;

  /// The platform's IMU (only with the suspension): measured roll and pitch (the suspension
  /// angles) and their rates, each with white Gaussian noise per control period and a constant
  /// bias per axis (+-tilt_bias_rad, signs drawn from imu_seed). Subject to the measurement
  /// latency.
  double imu_tilt_noise_std_rad = 0.0;
  double imu_tilt_bias_rad = 0.0;
  double imu_rate_noise_std_rad_s = 0.0;
  std::uint64_t imu_seed = 7;
};

/// The realistic truth, documented value by value:
///   command_latency_periods 1 (FRI's one cycle), measurement_latency_periods 0;
///   joint friction (arm): Coulomb lwrCoulombFrictionNm(), viscous lwrViscousFrictionNms();
///   q_quantum_rad 2 pi / 2^20 (a 20-bit encoder turn); qd noise 2e-3 rad/s (the LWR's filtered
///   velocity, about 0.1 deg/s);
///   suspension on (SimParams::Suspension defaults); IMU noise 0.01 deg, bias 0.02 deg, rate
///   noise 0.05 deg/s (a calibrated industrial MEMS unit);
///   base_torque_lag_s 0.02 (propeller spin-up); elastic joints off (optional).
SimParams realisticSimParams();
/// LWR-like joint friction, A1..A6 (joints q[1..7]): the residual friction the joint-torque loop
/// does not hide, Nm: 0.8, 0.8, 0.5, 0.5, 0.3, 0.2, 0.2 (assumed magnitudes, of the order of the
/// identified LWR4+ values of Jubien et al. 2014, scaled by joint size). Index 0 (base) is 0.
VectorN lwrCoulombFrictionNm();
/// LWR-like viscous friction, Nm s/rad: 1.0, 1.0, 0.6, 0.6, 0.3, 0.2, 0.2 on q[1..7].
VectorN lwrViscousFrictionNms();

/// Roll and pitch of the suspended platform (the suspension angles) and their rates.
struct PlatformTiltState {
  double roll = 0.0, pitch = 0.0;            // rad
  double roll_rate = 0.0, pitch_rate = 0.0;  // rad/s
};

/// Adds ModelError's truth friction (Coulomb, viscous) to the arm joints q[1..7] of params
/// (on top of what params already has, e.g. realisticSimParams()' LWR friction).
void applyModelErrorFriction(const ModelError& error, SimParams& params);

class BulletSimulator final : public RobotInterface {
 public:
  /// Builds the multibody from `truth` (copied). Throws samfov::Error on invalid params
  /// (dt_s <= 0, substeps < 1, negative gains/noise, non-finite values).
  BulletSimulator(const RobotModel& truth, const SimParams& params);
  ~BulletSimulator() override;
  BulletSimulator(const BulletSimulator&) = delete;
  BulletSimulator& operator=(const BulletSimulator&) = delete;

  BaseMode baseMode() const override;
  double period() const override;
  /// Measured state: the true state (delayed by measurement_latency_periods, quantised) plus this
  /// period's noise sample, and the IMU's tilt when suspended (idempotent within a period).
  RobotState read() override;
  /// Stores the command for the next advance(). Non-finite entries are replaced by 0 and counted.
  void write(const RobotCommand& command) override;
  /// Steps physics by one period (substeps of dt_s / substeps), then draws new noise.
  void advance() override;

  /// Adds the scene's floor (a plane at floor_z_m) and the box with its hole as static
  /// colliders; the link capsules (incl. the peg on the last body) then touch them. The round
  /// hole is a 16-sided socket of tangent walls (inscribed radius = hole_diameter_m / 2), open at
  /// the top face, hole_depth_m deep; its axis is the box's z axis. Call once, before stepping.
  void addStaticScene(const Scene& scene);
  /// Contact points (penetration <= 0) between any two colliders after the last substep.
  int contactCount() const;

  /// Sets the true state, time 0, zero command, and re-seeds the noise. With the suspension, the
  /// platform starts at rest at the static tilt of q0 and the cables are untwisted at q0[0].
  void reset(const VectorN& q0, const VectorN& qd0 = VectorN::Zero());

  /// True roll/pitch of the suspended platform (zero when not suspended).
  PlatformTiltState platformTilt() const;
  /// The suspension point S in W (the yaw joint's origin without suspension).
  Eigen::Vector3d suspensionPoint() const;
  /// A force f_W (N, world axes) on body `body` at the point p_body (body frame), applied in
  /// every substep until changed (tests: a contact force on the tool). Zero clears it.
  void setExternalForce(int body, const Eigen::Vector3d& f_W, const Eigen::Vector3d& p_body);
  /// Joint torques of the elastic joints tau_j (arm rows; zero when rigid).
  const VectorN& elasticJointTorque() const;

  const VectorN& trueQ() const;
  const VectorN& trueQd() const;
  /// True pose T_W_body of body i (its joint frame), read back from Bullet's link transform
  /// (with the suspension, the tilt included).
  Eigen::Isometry3d trueBodyPose(int body) const;
  double time() const;
  /// Joint torques applied in the last substep (after clipping, incl. the base loop's torque and
  /// viscous friction; Coulomb friction is a constraint and not included).
  const VectorN& appliedTorque() const;
  /// The base loop hit its torque limit in the last period (BaseMode::kVelocity).
  bool baseRateSaturated() const;
  /// Bit i set: joint i's position-limit constraint pushed (a non-zero impulse) in some substep
  /// of the last period (SimParams::joint_position_limits).
  unsigned positionLimitActiveMask() const;
  /// Bit i set: |qd_i| exceeded the model's velocity limit at the end of the last period. The
  /// simulator does not enforce velocity limits (the actuators' torque limits bound them); it
  /// flags and counts the violations.
  unsigned velocityLimitExceededMask() const;
  /// Control periods since reset() that ended with any joint over its velocity limit.
  long velocityLimitExceededCount() const;
  /// Number of command entries that were non-finite (replaced by 0) since construction.
  long nonfiniteCommandCount() const;
  /// False once the physics state became non-finite; advance() then does nothing.
  bool healthy() const;

  const RobotModel& truthModel() const;
  const SimParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov
