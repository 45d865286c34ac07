#include "samfov/sim/bullet_simulator.hpp"

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "samfov/core/error.hpp"

static_assert(
    sizeof(btScalar) == sizeof(double),
    "samfov::sim needs Bullet in double precision (bullet-float64, BT_USE_DOUBLE_PRECISION)");

namespace samfov {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxLatency = 32;
constexpr int kRing = kMaxLatency + 1;  // delay-line length
constexpr double kDegToRad = kPi / 180.0;
// The suspension's two intermediate links (the universal joint at S) are nearly massless.
constexpr double kJointLinkMass = 1e-3;     // kg
constexpr double kJointLinkInertia = 1e-6;  // kg m^2

btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion toBt(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
btTransform toBt(const Eigen::Isometry3d& T) {
  return btTransform(toBt(Eigen::Matrix3d(T.linear())), toBt(Eigen::Vector3d(T.translation())));
}

// Bullet wants each link's frame at its COM, along the principal axes of its inertia. Returns
// R_body_link (columns: principal axes in the body frame, right-handed) and the principal moments.
void principalAxes(const Eigen::Matrix3d& inertia_com, Eigen::Matrix3d* R_body_link,
                   Eigen::Vector3d* moments) {
  const Eigen::Matrix3d sym = 0.5 * (inertia_com + inertia_com.transpose());
  if (sym.isDiagonal(1e-15)) {  // keep the body axes when they already are principal
    *R_body_link = Eigen::Matrix3d::Identity();
    *moments = sym.diagonal();
    return;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  *R_body_link = eig.eigenvectors();
  *moments = eig.eigenvalues();
  if (R_body_link->determinant() < 0.0) R_body_link->col(2) *= -1.0;
}

void checkParams(const SimParams& p) {
  const std::string where = "SimParams";
  auto finite = [](double x) { return std::isfinite(x); };
  if (!(p.dt_s > 0.0) || !finite(p.dt_s)) throw Error(where, "dt_s: expected a finite value > 0");
  if (p.substeps < 1) throw Error(where, "substeps: expected an integer >= 1");
  if (!(p.linear_damping >= 0.0) || !(p.angular_damping >= 0.0) || !finite(p.linear_damping) ||
      !finite(p.angular_damping)) {
    throw Error(where, "linear_damping/angular_damping: expected finite values >= 0");
  }
  if (!(p.max_coordinate_velocity > 0.0) || !finite(p.max_coordinate_velocity)) {
    throw Error(where, "max_coordinate_velocity: expected a finite value > 0");
  }
  if (!(p.base_rate_gain_Nms >= 0.0) || !finite(p.base_rate_gain_Nms)) {
    throw Error(where, "base_rate_gain_Nms: expected a finite value >= 0");
  }
  if (!(p.base_torque_limit_Nm >= 0.0) || !finite(p.base_torque_limit_Nm)) {
    throw Error(where, "base_torque_limit_Nm: expected a finite value >= 0");
  }
  if (!p.coulomb_friction_Nm.allFinite() || (p.coulomb_friction_Nm.array() < 0.0).any()) {
    throw Error(where, "coulomb_friction_Nm: expected finite values >= 0");
  }
  if (!p.viscous_friction_Nms.allFinite() || (p.viscous_friction_Nms.array() < 0.0).any()) {
    throw Error(where, "viscous_friction_Nms: expected finite values >= 0");
  }
  if (!(p.contact_friction >= 0.0) || !finite(p.contact_friction)) {
    throw Error(where, "contact_friction: expected a finite value >= 0");
  }
  if (!(p.q_noise_std_rad >= 0.0) || !(p.qd_noise_std_rad_s >= 0.0) || !finite(p.q_noise_std_rad) ||
      !finite(p.qd_noise_std_rad_s)) {
    throw Error(where, "q_noise_std_rad/qd_noise_std_rad_s: expected finite values >= 0");
  }
  if (p.command_latency_periods < 0 || p.command_latency_periods > kMaxLatency ||
      p.measurement_latency_periods < 0 || p.measurement_latency_periods > kMaxLatency) {
    throw Error(where, "command/measurement_latency_periods: expected integers in [0, 32]");
  }
  if (!(p.q_quantum_rad >= 0.0) || !finite(p.q_quantum_rad)) {
    throw Error(where, "q_quantum_rad: expected a finite value >= 0");
  }
  if (!(p.base_torque_lag_s >= 0.0) || !finite(p.base_torque_lag_s)) {
    throw Error(where, "base_torque_lag_s: expected a finite value >= 0");
  }
  const SimParams::ElasticJoints& e = p.elastic;
  if (e.enabled && (!(e.stiffness_Nm_rad.array() > 0.0).all() || !e.stiffness_Nm_rad.allFinite() ||
                    !(e.torque_bandwidth_hz > 0.0) || !finite(e.torque_bandwidth_hz) ||
                    !(e.torque_damping_ratio >= 0.0) || !finite(e.torque_damping_ratio) ||
                    !(e.intrinsic_damping_Nms >= 0.0) || !finite(e.intrinsic_damping_Nms))) {
    throw Error(where, "elastic: expected stiffness and bandwidth > 0, damping >= 0 (finite)");
  }
  const SimParams::Suspension& c = p.suspension;
  for (double v : {c.torsion_stiffness_Nm_rad, c.torsion_damping_Nms, c.damper_stiffness_Nm_rad,
                   c.damper_damping_Nms, c.damper_force_limit_N}) {
    if (!(v >= 0.0) || !finite(v)) {
      throw Error(where, "suspension: expected finite stiffness, damping and force limit >= 0");
    }
  }
  if (!(c.cable_length_m > 0.0) || !finite(c.cable_length_m)) {
    throw Error(where, "suspension.cable_length_m: expected a finite value > 0");
  }
  for (double v : {p.imu_tilt_noise_std_rad, p.imu_tilt_bias_rad, p.imu_rate_noise_std_rad_s}) {
    if (!(v >= 0.0) || !finite(v)) throw Error(where, "imu_*: expected finite values >= 0");
  }
}

}  // namespace

void applyModelErrorFriction(const ModelError& error, SimParams& params) {
  for (int i = 1; i < kDof; ++i) {
    params.coulomb_friction_Nm[i] += error.friction;
    params.viscous_friction_Nms[i] += error.viscous_friction;
  }
}

VectorN lwrCoulombFrictionNm() {
  VectorN f;
  f << 0.0, 0.8, 0.8, 0.5, 0.5, 0.3, 0.2, 0.2;
  return f;
}

VectorN lwrViscousFrictionNms() {
  VectorN f;
  f << 0.0, 1.0, 1.0, 0.6, 0.6, 0.3, 0.2, 0.2;
  return f;
}

SimParams realisticSimParams() {
  SimParams p;
  p.command_latency_periods = 1;
  p.measurement_latency_periods = 0;
  p.coulomb_friction_Nm = lwrCoulombFrictionNm();
  p.viscous_friction_Nms = lwrViscousFrictionNms();
  p.q_quantum_rad = 2.0 * kPi / 1048576.0;
  p.qd_noise_std_rad_s = 2e-3;
  p.suspension.enabled = true;
  p.imu_tilt_noise_std_rad = 0.01 * kDegToRad;
  p.imu_tilt_bias_rad = 0.02 * kDegToRad;
  p.imu_rate_noise_std_rad_s = 0.05 * kDegToRad;
  p.base_torque_lag_s = 0.02;
  return p;
}

struct BulletSimulator::Impl {
  RobotModel model;
  SimParams params;
  double h = 0.0;  // physics substep, s
  // With the suspension, Bullet links 0 and 1 are the universal joint at S (roll, pitch) and
  // model joint i is Bullet link i + off.
  int off = 0;
  int links = kDof;
  Eigen::Vector3d p_W_S = Eigen::Vector3d::Zero();  // suspension point

  // Link frames: R_body_link[i] and the COM, to map between body (joint) frames and Bullet's
  // COM/principal-axes link frames.
  std::array<Eigen::Matrix3d, kDof> R_body_link;

  // Bullet objects, destroyed in reverse order of construction.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> friction_motors;
  // Position-limit constraints and the joint each one holds.
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limit_constraints;
  std::vector<int> limit_joints;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btCollisionObject>> static_objects;

  VectorN coulomb = VectorN::Zero();
  VectorN viscous = VectorN::Zero();
  VectorN effort = VectorN::Zero();
  VectorN velocity_limit = VectorN::Zero();

  // State
  VectorN q = VectorN::Zero();
  VectorN qd = VectorN::Zero();
  PlatformTiltState tilt;
  double yaw_rest = 0.0;  // cable twist is zero here (set by reset())
  long step_count = 0;
  VectorN applied = VectorN::Zero();
  bool base_saturated = false;
  unsigned limit_active_mask = 0;
  unsigned velocity_exceeded_mask = 0;
  long velocity_exceeded_count = 0;
  long nonfinite_commands = 0;
  bool healthy = true;

  // Command delay line: slot k % kRing holds the command written in period k.
  std::array<RobotCommand, kRing> command_ring;
  long last_write_step = -1;
  RobotCommand command;  // acting in the current period

  // Measurement delay line: slot k % kRing holds the measurement sampled at the end of period k.
  struct Measurement {
    VectorN q = VectorN::Zero();
    VectorN qd = VectorN::Zero();
    PlatformImu imu;
  };
  std::array<Measurement, kRing> measurement_ring;

  // Base propeller lag and elastic joints.
  double base_torque_lagged = 0.0;
  VectorN deflection = VectorN::Zero();       // delta = theta - q (arm rows)
  VectorN deflection_rate = VectorN::Zero();  // delta_dot
  VectorN elastic_torque = VectorN::Zero();   // tau_j
  VectorN qd_prev = VectorN::Zero();          // for the link acceleration of the elastic model

  // External force on a body (tests).
  int external_body = -1;
  Eigen::Vector3d external_force_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d external_point_body = Eigen::Vector3d::Zero();

  // Measurement noise (one sample per period); the IMU has its own generator.
  std::mt19937_64 rng;
  std::mt19937_64 imu_rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  double imu_bias_roll = 0.0, imu_bias_pitch = 0.0;

  Impl(const RobotModel& truth, const SimParams& p) : model(truth), params(p) {
    checkParams(params);
    h = params.dt_s / params.substeps;
    if (params.suspension.enabled) {
      off = 2;
      links = kDof + 2;
      const Eigen::Isometry3d& T_W_yaw = model.bodies[0].T_parent_joint;
      p_W_S = T_W_yaw.translation() +
              params.suspension.cable_length_m * (T_W_yaw.linear() * model.bodies[0].axis);
    } else {
      p_W_S = model.bodies[0].T_parent_joint.translation();
    }
    for (int i = 0; i < kDof; ++i) {
      coulomb[i] = params.coulomb_friction_Nm[i] + std::max(0.0, model.bodies[i].friction);
      viscous[i] = params.viscous_friction_Nms[i] + std::max(0.0, model.bodies[i].damping);
      effort[i] = model.bodies[i].limits.effort > 0.0 ? model.bodies[i].limits.effort
                                                      : std::numeric_limits<double>::infinity();
      velocity_limit[i] = model.bodies[i].limits.velocity > 0.0
                              ? model.bodies[i].limits.velocity
                              : std::numeric_limits<double>::infinity();
    }
    build();
  }

  ~Impl() {
    if (world) {
      for (auto& motor : friction_motors) world->removeMultiBodyConstraint(motor.get());
      for (auto& limit : limit_constraints) world->removeMultiBodyConstraint(limit.get());
      for (auto& collider : colliders) world->removeCollisionObject(collider.get());
      for (auto& object : static_objects) world->removeCollisionObject(object.get());
      if (body) world->removeMultiBody(body.get());
    }
  }

  void build() {
    collision_config = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), collision_config.get());
    world->setGravity(toBt(model.gravity_W));
    // The Coulomb-friction motors are coupled through the chain; give PGS enough iterations.
    world->getSolverInfo().m_numIterations = 50;

    // Fixed base at the world origin (the world is the URDF root link); the base's mass and
    // inertia do not matter when it is fixed.
    body = std::make_unique<btMultiBody>(links, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
    body->setBaseWorldTransform(btTransform::getIdentity());

    std::array<Eigen::Vector3d, kDof> moments;
    for (int i = 0; i < kDof; ++i)
      principalAxes(model.bodies[i].inertia_com, &R_body_link[i], &moments[i]);

    if (off == 2) {
      // Universal joint at S: roll about W x, then pitch about the rolled y. Both links sit at S
      // with the world's orientation at zero tilt.
      const btVector3 inertia(kJointLinkInertia, kJointLinkInertia, kJointLinkInertia);
      body->setupRevolute(0, kJointLinkMass, inertia, -1, btQuaternion::getIdentity(),
                          btVector3(1, 0, 0), toBt(p_W_S), btVector3(0, 0, 0), true);
      body->setupRevolute(1, kJointLinkMass, inertia, 0, btQuaternion::getIdentity(),
                          btVector3(0, 1, 0), btVector3(0, 0, 0), btVector3(0, 0, 0), true);
    }
    for (int i = 0; i < kDof; ++i) {
      const Body& b = model.bodies[i];
      const Eigen::Matrix3d& R_pj = b.T_parent_joint.linear();
      const Eigen::Vector3d& t_pj = b.T_parent_joint.translation();
      // Parent link frame (COM, principal axes) in the parent body frame; for i = 0 the world,
      // or the pitch link at S when suspended.
      Eigen::Matrix3d R_parentbody_parentlink = Eigen::Matrix3d::Identity();
      Eigen::Vector3d parent_com = Eigen::Vector3d::Zero();
      if (i > 0) {
        R_parentbody_parentlink = R_body_link[i - 1];
        parent_com = model.bodies[i - 1].com;
      } else if (off == 2) {
        parent_com = p_W_S;
      }
      const Eigen::Matrix3d R_parentlink_link =
          R_parentbody_parentlink.transpose() * R_pj * R_body_link[i];
      const btQuaternion rot_parent_to_this = toBt(Eigen::Matrix3d(R_parentlink_link.transpose()));
      const Eigen::Vector3d axis_link = R_body_link[i].transpose() * b.axis.normalized();
      const Eigen::Vector3d parent_com_to_pivot =
          R_parentbody_parentlink.transpose() * (t_pj - parent_com);
      const Eigen::Vector3d pivot_to_com = R_body_link[i].transpose() * b.com;
      body->setupRevolute(i + off, b.mass, toBt(moments[i]), i + off - 1, rot_parent_to_this,
                          toBt(axis_link), toBt(parent_com_to_pivot), toBt(pivot_to_com),
                          /*disableParentCollision=*/true);
    }
    body->finalizeMultiDof();

    // Bullet's defaults, set explicitly (SimParams documents them).
    body->setLinearDamping(params.linear_damping);
    body->setAngularDamping(params.angular_damping);
    body->setMaxCoordinateVelocity(params.max_coordinate_velocity);
    body->setHasSelfCollision(params.self_collision);
    body->setUseGyroTerm(true);
    body->setCanSleep(false);
    world->addMultiBody(body.get());
    addLinkColliders();

    for (int i = 0; i < kDof; ++i) {
      if (coulomb[i] <= 0.0) continue;
      auto motor =
          std::make_unique<btMultiBodyJointMotor>(body.get(), i + off, 0.0, coulomb[i] * h);
      world->addMultiBodyConstraint(motor.get());
      friction_motors.push_back(std::move(motor));
    }
    if (params.joint_position_limits) {
      for (int i = 0; i < kDof; ++i) {
        const JointLimits& lim = model.bodies[i].limits;
        if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper) || !(lim.lower < lim.upper)) {
          continue;
        }
        auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), i + off,
                                                                       lim.lower, lim.upper);
        world->addMultiBodyConstraint(limit.get());
        limit_constraints.push_back(std::move(limit));
        limit_joints.push_back(i);
      }
    }
  }

  // Every link carries its capsules (models/README: a URDF cylinder is a capsule) as a compound
  // shape in its COM frame, or a 1 cm sphere when it has none. Bullet's constraint solver finds a
  // multibody's constraints (here the friction motors) through its colliders' simulation
  // island, so the colliders exist even without self-collision. Filter: the links are in their
  // own group; with self_collision they collide with each other except parent/child pairs
  // (Bullet's btMultiBodyLinkCollider rule, disableParentCollision); otherwise with nothing.
  static constexpr int kRobotGroup = 1 << 6;  // past Bullet's predefined filter groups
  static constexpr int kSceneGroup = 1 << 7;

  void addLinkColliders() {
    const int mask = kSceneGroup | (params.self_collision ? kRobotGroup : 0);
    for (int i = 0; i < kDof; ++i) {
      Eigen::Isometry3d T_link_body = Eigen::Isometry3d::Identity();
      T_link_body.linear() = R_body_link[i].transpose();
      T_link_body.translation() = -(R_body_link[i].transpose() * model.bodies[i].com);
      auto compound = std::make_unique<btCompoundShape>();
      for (const Capsule& capsule : model.capsules) {
        if (capsule.body != i) continue;
        auto shape = std::make_unique<btCapsuleShapeZ>(capsule.radius, capsule.length);
        const Eigen::Isometry3d T_link_capsule = T_link_body * capsule.T_body_capsule;
        compound->addChildShape(toBt(T_link_capsule), shape.get());
        shapes.push_back(std::move(shape));
      }
      if (compound->getNumChildShapes() == 0) {
        auto sphere = std::make_unique<btSphereShape>(0.01);
        compound->addChildShape(btTransform::getIdentity(), sphere.get());
        shapes.push_back(std::move(sphere));
      }
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), i + off);
      collider->setCollisionShape(compound.get());
      collider->setActivationState(DISABLE_DEACTIVATION);
      collider->setFriction(params.contact_friction);
      collider->setRestitution(0.0);
      shapes.push_back(std::move(compound));
      world->addCollisionObject(collider.get(), kRobotGroup, mask);
      body->getLink(i + off).m_collider = collider.get();
      colliders.push_back(std::move(collider));
    }
    // The universal joint's links: a sphere each that collides with nothing (the constraint
    // solver's islands are built through colliders).
    for (int l = 0; l < off; ++l) {
      auto sphere = std::make_unique<btSphereShape>(0.01);
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), l);
      collider->setCollisionShape(sphere.get());
      collider->setActivationState(DISABLE_DEACTIVATION);
      shapes.push_back(std::move(sphere));
      world->addCollisionObject(collider.get(), kRobotGroup, 0);
      body->getLink(l).m_collider = collider.get();
      colliders.push_back(std::move(collider));
    }
  }

  btBoxShape* addBox(btCompoundShape* compound, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi, double yaw = 0.0,
                     const Eigen::Vector3d* center_override = nullptr) {
    const Eigen::Vector3d half = 0.5 * (hi - lo);
    if ((half.array() <= 1e-6).any()) return nullptr;
    auto box = std::make_unique<btBoxShape>(toBt(half));
    box->setMargin(0.0005);  // Bullet's 0.04 default would round a 3 cm hole away
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = center_override ? *center_override : Eigen::Vector3d(0.5 * (hi + lo));
    compound->addChildShape(toBt(T), box.get());
    btBoxShape* raw = box.get();
    shapes.push_back(std::move(box));
    return raw;
  }

  void addStaticObject(std::unique_ptr<btCollisionShape> shape, const Eigen::Isometry3d& T_W) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(toBt(T_W));
    object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    object->setFriction(params.contact_friction);
    object->setRestitution(0.0);
    world->addCollisionObject(object.get(), kSceneGroup, kRobotGroup);
    shapes.push_back(std::move(shape));
    static_objects.push_back(std::move(object));
  }

  void addScene(const Scene& scene) {
    addStaticObject(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), scene.floor_z_m),
                    Eigen::Isometry3d::Identity());
    // The box in its frame O (top-face centre, z up): four blocks around a square column that
    // holds the hole, a ring of tangent walls inside the column, and a block under the hole.
    auto compound = std::make_unique<btCompoundShape>();
    const Eigen::Vector3d size = scene.box_size_m;
    const double x0 = -0.5 * size.x(), x1 = 0.5 * size.x();
    const double y0 = -0.5 * size.y(), y1 = 0.5 * size.y();
    const double bottom = -size.z();
    const double radius = 0.5 * scene.hole_diameter_m;
    const double depth = std::min(scene.hole_depth_m, size.z());
    if (radius <= 0.0 || depth <= 0.0) {
      addBox(compound.get(), {x0, y0, bottom}, {x1, y1, 0.0});
    } else {
      constexpr int kWalls = 16;
      const double wall = 0.01;
      const double a = radius + wall;  // half side of the column
      const double hx = scene.hole_center_O.x(), hy = scene.hole_center_O.y();
      addBox(compound.get(), {x0, y0, bottom}, {hx - a, y1, 0.0});
      addBox(compound.get(), {hx + a, y0, bottom}, {x1, y1, 0.0});
      addBox(compound.get(), {hx - a, y0, bottom}, {hx + a, hy - a, 0.0});
      addBox(compound.get(), {hx - a, hy + a, bottom}, {hx + a, y1, 0.0});
      addBox(compound.get(), {hx - a, hy - a, bottom}, {hx + a, hy + a, -depth});
      const double half_width = a * std::tan(kPi / kWalls);
      for (int k = 0; k < kWalls; ++k) {
        const double angle = 2.0 * kPi * k / kWalls;
        const Eigen::Vector3d center(hx + (radius + 0.5 * wall) * std::cos(angle),
                                     hy + (radius + 0.5 * wall) * std::sin(angle), -0.5 * depth);
        addBox(compound.get(), Eigen::Vector3d(-0.5 * wall, -half_width, -0.5 * depth),
               Eigen::Vector3d(0.5 * wall, half_width, 0.5 * depth), angle, &center);
      }
    }
    addStaticObject(std::move(compound), scene.T_W_O);
  }

  int contacts() const {
    int count = 0;
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        if (manifold->getContactPoint(c).getDistance() <= 0.0) ++count;
      }
    }
    return count;
  }

  void updateKinematics() {
    btAlignedObjectArray<btQuaternion> world_to_local;
    btAlignedObjectArray<btVector3> local_origin;
    body->forwardKinematics(world_to_local, local_origin);
    body->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
  }

  void setState(const VectorN& q0, const VectorN& qd0) {
    for (int i = 0; i < kDof; ++i) {
      body->setJointPos(i + off, q0[i]);
      body->setJointVel(i + off, qd0[i]);
    }
    for (int l = 0; l < off; ++l) {
      body->setJointPos(l, 0.0);
      body->setJointVel(l, 0.0);
    }
    updateKinematics();
    if (off == 2) settleTilt();
    readState();
  }

  // Roll/pitch torques of the oscillation damper: clip(-K angle - D rate, +-F_max L).
  double damperTorque(double angle, double rate) const {
    const SimParams::Suspension& c = params.suspension;
    const double limit = c.damper_force_limit_N * c.cable_length_m;
    return std::clamp(-c.damper_stiffness_Nm_rad * angle - c.damper_damping_Nms * rate, -limit,
                      limit);
  }

  // The static tilt: Newton steps on gravity's moment about S plus the damper's levelling term.
  void settleTilt() {
    double total_mass = 0.0;
    for (int i = 0; i < kDof; ++i) total_mass += model.bodies[i].mass;
    const Eigen::Vector3d g = model.gravity_W;
    for (int iteration = 0; iteration < 50; ++iteration) {
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      double depth = 0.0;  // mass-weighted depth of the COM below S
      for (int i = 0; i < kDof; ++i) {
        const Eigen::Vector3d c = toEigen(body->localPosToWorld(i + off, btVector3(0, 0, 0)));
        moment += model.bodies[i].mass * (c - p_W_S).cross(g);
        depth += model.bodies[i].mass * (p_W_S.z() - c.z());
      }
      const double roll = body->getJointPos(0), pitch = body->getJointPos(1);
      const Eigen::Vector3d axis_pitch =
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY();
      const double tau_roll = moment.x() + damperTorque(roll, 0.0);
      const double tau_pitch = moment.dot(axis_pitch) + damperTorque(pitch, 0.0);
      const double stiffness =
          g.norm() * std::max(depth, 1e-3 * total_mass) + params.suspension.damper_stiffness_Nm_rad;
      body->setJointPos(0, roll + tau_roll / stiffness);
      body->setJointPos(1, pitch + tau_pitch / stiffness);
      updateKinematics();
      if (std::abs(tau_roll) + std::abs(tau_pitch) < 1e-12 * stiffness) break;
    }
  }

  void readState() {
    for (int i = 0; i < kDof; ++i) {
      q[i] = body->getJointPos(i + off);
      qd[i] = body->getJointVel(i + off);
    }
    if (off == 2) {
      tilt.roll = body->getJointPos(0);
      tilt.pitch = body->getJointPos(1);
      tilt.roll_rate = body->getJointVel(0);
      tilt.pitch_rate = body->getJointVel(1);
    }
  }

  // Samples the measurement of the current period into the delay line.
  void sampleMeasurement() {
    Measurement& m = measurement_ring[static_cast<std::size_t>(step_count % kRing)];
    for (int i = 0; i < kDof; ++i) m.q[i] = q[i] + params.q_noise_std_rad * normal(rng);
    for (int i = 0; i < kDof; ++i) m.qd[i] = qd[i] + params.qd_noise_std_rad_s * normal(rng);
    if (params.q_quantum_rad > 0.0) {
      for (int i = 0; i < kDof; ++i) {
        m.q[i] = params.q_quantum_rad * std::round(m.q[i] / params.q_quantum_rad);
      }
    }
    m.imu = PlatformImu();
    if (off == 2) {
      m.imu.valid = true;
      // The bias lives in the sensor (platform) frame: it turns with the yaw.
      const double c = std::cos(q[0]), s = std::sin(q[0]);
      const double bias_roll = c * imu_bias_roll - s * imu_bias_pitch;
      const double bias_pitch = s * imu_bias_roll + c * imu_bias_pitch;
      m.imu.roll = tilt.roll + bias_roll + params.imu_tilt_noise_std_rad * normal(imu_rng);
      m.imu.pitch = tilt.pitch + bias_pitch + params.imu_tilt_noise_std_rad * normal(imu_rng);
      m.imu.roll_rate = tilt.roll_rate + params.imu_rate_noise_std_rad_s * normal(imu_rng);
      m.imu.pitch_rate = tilt.pitch_rate + params.imu_rate_noise_std_rad_s * normal(imu_rng);
    }
  }

  const Measurement& delayedMeasurement() const {
    const long k = std::max(0L, step_count - params.measurement_latency_periods);
    return measurement_ring[static_cast<std::size_t>(k % kRing)];
  }

  void substep() {
    VectorN tau = command.tau;
    if (params.base_mode == BaseMode::kVelocity) {
      const double tau_b = params.base_rate_gain_Nms * (command.base_yaw_rate_ref - qd[0]);
      if (std::abs(tau_b) > params.base_torque_limit_Nm) base_saturated = true;
      const double tau_loop =
          std::clamp(tau_b, -params.base_torque_limit_Nm, params.base_torque_limit_Nm);
      if (params.base_torque_lag_s > 0.0) {
        base_torque_lagged +=
            std::min(1.0, h / params.base_torque_lag_s) * (tau_loop - base_torque_lagged);
        tau[0] = base_torque_lagged;
      } else {
        tau[0] = tau_loop;
      }
    }
    if (params.clip_to_effort_limits) {
      const int first = params.base_mode == BaseMode::kVelocity ? 1 : 0;
      for (int i = first; i < kDof; ++i) tau[i] = std::clamp(tau[i], -effort[i], effort[i]);
    }
    if (params.elastic.enabled) {
      // The torque loop and the spring (SimParams::ElasticJoints); link acceleration from the
      // last substep.
      const SimParams::ElasticJoints& e = params.elastic;
      const double omega = 2.0 * kPi * e.torque_bandwidth_hz;
      for (int i = 1; i < kDof; ++i) {
        const double K = e.stiffness_Nm_rad[i - 1];
        const double qdd = (qd[i] - qd_prev[i]) / h;
        const double accel = omega * omega * (tau[i] / K - deflection[i]) -
                             2.0 * e.torque_damping_ratio * omega * deflection_rate[i] - qdd;
        deflection_rate[i] += h * accel;
        deflection[i] += h * deflection_rate[i];
        elastic_torque[i] = K * deflection[i] + e.intrinsic_damping_Nms * deflection_rate[i];
        tau[i] = elastic_torque[i];
      }
    }
    tau -= viscous.cwiseProduct(qd);
    if (off == 2) {
      const SimParams::Suspension& c = params.suspension;
      tau[0] -= c.torsion_stiffness_Nm_rad * (q[0] - yaw_rest) + c.torsion_damping_Nms * qd[0];
    }
    applied = tau;
    qd_prev = qd;
    body->clearForcesAndTorques();
    for (int i = 0; i < kDof; ++i) body->addJointTorque(i + off, tau[i]);
    if (off == 2) {
      body->addJointTorque(0, damperTorque(tilt.roll, tilt.roll_rate));
      body->addJointTorque(1, damperTorque(tilt.pitch, tilt.pitch_rate));
    }
    if (external_body >= 0) {
      const int link = external_body + off;
      const Eigen::Vector3d p_W = toEigen(body->localPosToWorld(link, toBt(linkPoint())));
      const Eigen::Vector3d com_W = toEigen(body->localPosToWorld(link, btVector3(0, 0, 0)));
      body->addLinkForce(link, toBt(external_force_W));
      body->addLinkTorque(link, toBt(Eigen::Vector3d((p_W - com_W).cross(external_force_W))));
    }
    world->stepSimulation(h, 0, h);  // maxSubSteps = 0: exactly one internal step of h
    readState();
    for (std::size_t k = 0; k < limit_constraints.size(); ++k) {
      btMultiBodyJointLimitConstraint& limit = *limit_constraints[k];  // Bullet: non-const getter
      if (limit.getAppliedImpulse(0) != 0.0 || limit.getAppliedImpulse(1) != 0.0) {
        limit_active_mask |= 1u << limit_joints[k];
      }
    }
  }

  // The external force's point in Bullet's link frame (COM, principal axes).
  Eigen::Vector3d linkPoint() const {
    const int i = external_body;
    return R_body_link[i].transpose() * (external_point_body - model.bodies[i].com);
  }

  void checkVelocityLimits() {
    velocity_exceeded_mask = 0;
    for (int i = 0; i < kDof; ++i) {
      if (std::abs(qd[i]) > velocity_limit[i]) velocity_exceeded_mask |= 1u << i;
    }
    if (velocity_exceeded_mask != 0) ++velocity_exceeded_count;
  }
};

BulletSimulator::BulletSimulator(const RobotModel& truth, const SimParams& params)
    : impl_(std::make_unique<Impl>(truth, params)) {
  reset(VectorN::Zero());
}

BulletSimulator::~BulletSimulator() = default;

BaseMode BulletSimulator::baseMode() const { return impl_->params.base_mode; }
double BulletSimulator::period() const { return impl_->params.dt_s; }

RobotState BulletSimulator::read() {
  const Impl& s = *impl_;
  const Impl::Measurement& m = s.delayedMeasurement();
  RobotState state;
  state.time_s = time();
  state.q = m.q;
  state.qd = m.qd;
  state.imu = m.imu;
  state.base_rate_saturated = s.base_saturated;
  return state;
}

void BulletSimulator::write(const RobotCommand& command) {
  Impl& s = *impl_;
  RobotCommand clean = command;
  for (int i = 0; i < kDof; ++i) {
    if (!std::isfinite(clean.tau[i])) {
      clean.tau[i] = 0.0;
      ++s.nonfinite_commands;
    }
  }
  if (!std::isfinite(clean.base_yaw_rate_ref)) {
    clean.base_yaw_rate_ref = 0.0;
    ++s.nonfinite_commands;
  }
  if (s.last_write_step < 0) {
    // The first command: it was acting before the run (the robot was held), so it fills the
    // delay line, and the elastic joints start at its static deflection.
    s.command_ring.fill(clean);
    if (s.params.elastic.enabled) {
      for (int i = 1; i < kDof; ++i) {
        s.deflection[i] = clean.tau[i] / s.params.elastic.stiffness_Nm_rad[i - 1];
        s.elastic_torque[i] = clean.tau[i];
      }
    }
  }
  s.command_ring[static_cast<std::size_t>(s.step_count % kRing)] = clean;
  s.last_write_step = s.step_count;
}

void BulletSimulator::advance() {
  Impl& s = *impl_;
  if (!s.healthy) return;
  const auto slot = [](long k) { return static_cast<std::size_t>(((k % kRing) + kRing) % kRing); };
  if (s.last_write_step >= 0 && s.last_write_step < s.step_count) {
    s.command_ring[slot(s.step_count)] = s.command_ring[slot(s.step_count - 1)];  // hold
  }
  s.command = s.last_write_step >= 0
                  ? s.command_ring[slot(s.step_count - s.params.command_latency_periods)]
                  : RobotCommand();
  s.base_saturated = false;
  s.limit_active_mask = 0;
  for (int k = 0; k < s.params.substeps; ++k) s.substep();
  ++s.step_count;
  s.checkVelocityLimits();
  if (!s.q.allFinite() || !s.qd.allFinite()) s.healthy = false;
  s.sampleMeasurement();
}

void BulletSimulator::reset(const VectorN& q0, const VectorN& qd0) {
  Impl& s = *impl_;
  s.setState(q0, qd0);
  s.yaw_rest = q0[0];
  s.step_count = 0;
  s.command = RobotCommand();
  s.command_ring.fill(RobotCommand());
  s.last_write_step = -1;
  s.applied.setZero();
  s.base_saturated = false;
  s.base_torque_lagged = 0.0;
  s.deflection.setZero();
  s.deflection_rate.setZero();
  s.elastic_torque.setZero();
  s.qd_prev = s.qd;
  s.limit_active_mask = 0;
  s.velocity_exceeded_mask = 0;
  s.velocity_exceeded_count = 0;
  s.healthy = q0.allFinite() && qd0.allFinite();
  s.rng.seed(s.params.noise_seed);
  s.imu_rng.seed(s.params.imu_seed);
  s.normal.reset();
  std::uniform_int_distribution<int> sign(0, 1);
  s.imu_bias_roll = (sign(s.imu_rng) ? 1.0 : -1.0) * s.params.imu_tilt_bias_rad;
  s.imu_bias_pitch = (sign(s.imu_rng) ? 1.0 : -1.0) * s.params.imu_tilt_bias_rad;
  s.sampleMeasurement();
  s.measurement_ring.fill(s.measurement_ring[0]);
}

PlatformTiltState BulletSimulator::platformTilt() const { return impl_->tilt; }
Eigen::Vector3d BulletSimulator::suspensionPoint() const { return impl_->p_W_S; }

void BulletSimulator::setExternalForce(int body_index, const Eigen::Vector3d& f_W,
                                       const Eigen::Vector3d& p_body) {
  Impl& s = *impl_;
  if (body_index < 0 || body_index >= kDof || f_W.isZero(0.0) || !f_W.allFinite()) {
    s.external_body = -1;
    return;
  }
  s.external_body = body_index;
  s.external_force_W = f_W;
  s.external_point_body = p_body;
}

const VectorN& BulletSimulator::elasticJointTorque() const { return impl_->elastic_torque; }

void BulletSimulator::addStaticScene(const Scene& scene) { impl_->addScene(scene); }
int BulletSimulator::contactCount() const { return impl_->contacts(); }

const VectorN& BulletSimulator::trueQ() const { return impl_->q; }
const VectorN& BulletSimulator::trueQd() const { return impl_->qd; }

Eigen::Isometry3d BulletSimulator::trueBodyPose(int body_index) const {
  const Impl& s = *impl_;
  const int i = std::clamp(body_index, 0, kDof - 1);
  const Eigen::Matrix3d R_link_body = s.R_body_link[i].transpose();
  const Eigen::Vector3d p_link_bodyorigin = -(R_link_body * s.model.bodies[i].com);
  btMatrix3x3 R_local;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R_local[r][c] = R_link_body(r, c);
  const btMatrix3x3 R_W_body = s.body->localFrameToWorld(i + s.off, R_local);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R_W_body[r][c];
  T.translation() = toEigen(s.body->localPosToWorld(i + s.off, toBt(p_link_bodyorigin)));
  return T;
}

double BulletSimulator::time() const {
  return static_cast<double>(impl_->step_count) * impl_->params.dt_s;
}
const VectorN& BulletSimulator::appliedTorque() const { return impl_->applied; }
bool BulletSimulator::baseRateSaturated() const { return impl_->base_saturated; }
unsigned BulletSimulator::positionLimitActiveMask() const { return impl_->limit_active_mask; }
unsigned BulletSimulator::velocityLimitExceededMask() const {
  return impl_->velocity_exceeded_mask;
}
long BulletSimulator::velocityLimitExceededCount() const { return impl_->velocity_exceeded_count; }
long BulletSimulator::nonfiniteCommandCount() const { return impl_->nonfinite_commands; }
bool BulletSimulator::healthy() const { return impl_->healthy; }
const RobotModel& BulletSimulator::truthModel() const { return impl_->model; }
const SimParams& BulletSimulator::params() const { return impl_->params; }

}  // namespace samfov
