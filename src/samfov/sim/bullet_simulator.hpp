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
};

/// Copies ModelError's truth friction (Coulomb, viscous) onto the arm joints q[1..7] of params.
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
  /// Measured state: the true state plus this period's noise sample (idempotent within a period).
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

  /// Sets the true state, time 0, zero command, and re-seeds the noise.
  void reset(const VectorN& q0, const VectorN& qd0 = VectorN::Zero());

  const VectorN& trueQ() const;
  const VectorN& trueQd() const;
  /// True pose T_W_body of body i (its joint frame), read back from Bullet's link transform.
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
