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
  /// Coulomb friction coefficient between a link and the scene (Bullet's default collider
  /// friction, 0.5; Bullet multiplies two colliders' coefficients, so the scene's colliders carry
  /// 1 and link-link contacts with self-collision get its square); restitution is 0. Two friction
  /// rows per contact point, solved as a cone (isotropic; without the second row Bullet's
  /// multibody contacts had friction along one arbitrary tangent only). Measured
  /// (tests/unit/sim/peg_hole_contact_test.cpp): the peg pushed down by 20 N sticks under 6 N
  /// sideways (travel < 1e-9 m in 1 s, friction -6.000 N) and slides under 14 N (12 N along the
  /// diagonal) against 10.0 N of friction.
  double contact_friction = 0.5;
  /// Link-scene contacts are compliant: per contact point a spring-damper in Bullet's implicit
  /// soft-contact form (ERP = h k / (h k + d), CFM = 1 / (h k + d)). Rigid contacts share a
  /// face's load among its points arbitrarily, so a flat peg end stood on one point at a time and
  /// rocked (+-1 N of lateral force noise, creeping 1 mm/s under 0.6 mu N); with these values the
  /// flat peg stands on its 6 rim points (6e6 N/m: 1.7 um under 10 N) and holds still, and a
  /// point's time constant d / k is 1 ms.
  double contact_stiffness_N_m = 1e6;
  double contact_damping_N_s_m = 1e3;
  /// The peg: the capsule on the tool tip's body that ends at the tool tip (models/sam.urdf's
  /// 25 mm "aluminium cylinder", 0.12 m, read as a capsule with a hemispherical tip). With
  /// flat_peg it collides as the real peg, a flat-ended cylinder: a btCylinderShape of the
  /// capsule's radius and full length (edges rounded by 0.5 mm, end faces 0.2 mm recessed) and a
  /// ring of 6 spheres of 0.5 mm on the tip's rim, flush with the tip (Bullet's GJK gives one
  /// contact point per convex pair, so a bare cylinder end rests on one wandering point; on a
  /// face the peg stands on the ring). false: the capsule, whose 12.5 mm round tip centres itself
  /// in any hole its tip point is over (a chamfer then does nothing).
  bool flat_peg = true;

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

/// The contact wrench that the colliders touching one body (the scene; other links with
/// self-collision) apply ON that body, averaged over the last control period: the sum over the
/// body's contact points of the solver's normal and two friction impulses, divided by dt_s.
/// Sign: the force on the body, e.g. a peg pushed down onto the box top reads force_W.z() > 0.
struct ContactWrench {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();   // N, world axes
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();  // N m, world axes, about point_W
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();   // the reference point, at the period's end
  double normal_force_N = 0.0;  // the normal impulses alone / dt_s (>= 0; friction excluded)
  double peak_force_N = 0.0;    // the largest |force| of one substep within the period (impacts)
  int points = 0;               // most points pushing (normal impulse > 0) in one substep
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
  /// colliders; the link capsules (and the peg, SimParams::flat_peg) then touch them. The round
  /// hole is a 16-sided socket: 16 convex sectors around the bore, a regular 16-gon of inscribed
  /// radius hole_diameter_m / 2 (the radial clearance is the nominal one towards a flat; towards
  /// a corner the peg meets the two flats beside it: 1.02 mm for 1 mm in the 27 mm bore), open at
  /// the top face, hole_depth_m deep, on the box's z axis; with hole_chamfer_m > 0 its top
  /// chamfer_m is a 45 deg 16-sided funnel widening to radius + chamfer at the top face. Every
  /// scene piece collides with its exact faces (Bullet's margin, 0.5 mm, lies inside them and only
  /// rounds edges; the 4 cm default would close a 3 cm hole). Measured: the vertical 25 mm peg in
  /// the 27 mm bore touches from 1.005 mm off the axis towards a flat and from 1.03 mm towards a
  /// corner, not at 1.00 / 1.02 mm (tests/unit/sim/peg_hole_contact_test.cpp). Call once, before
  /// stepping; throws samfov::Error unless 0 <= chamfer < depth and the mouth lies inside the
  /// box's top face.
  ///
  /// Cost of one 1 ms period (4 substeps; bench_sim BM_SimPeriodPegContact, CPU-time medians on
  /// the shared 2-core machine): 0.02 ms free, 0.03 ms with the peg above the hole, 0.20 ms with
  /// it pressed on the top face, 0.78 ms pressed on the bottom and the wall of the 27 mm bore
  /// (the solver's 50 iterations over the contact points' normal and cone-friction rows).
  void addStaticScene(const Scene& scene);
  /// Contact points (penetration <= 0) between any two colliders after the last substep.
  int contactCount() const;
  /// The contact wrench on body `body` (0..kDof-1; the peg is on the tool tip's body) over the
  /// last control period, the torque about the body point p_body (body frame; e.g. the tool tip's
  /// T_body_frame translation). Zero before the first advance() and after reset(). Throws
  /// samfov::Error for a body index out of range.
  ContactWrench contactWrenchOnBody(int body,
                                    const Eigen::Vector3d& p_body = Eigen::Vector3d::Zero()) const;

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
