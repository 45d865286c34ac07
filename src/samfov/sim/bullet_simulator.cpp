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
}

}  // namespace

void applyModelErrorFriction(const ModelError& error, SimParams& params) {
  for (int i = 1; i < kDof; ++i) {
    params.coulomb_friction_Nm[i] = error.friction;
    params.viscous_friction_Nms[i] = error.viscous_friction;
  }
}

struct BulletSimulator::Impl {
  RobotModel model;
  SimParams params;
  double h = 0.0;  // physics substep, s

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
  long step_count = 0;
  RobotCommand command;
  VectorN applied = VectorN::Zero();
  bool base_saturated = false;
  unsigned limit_active_mask = 0;
  unsigned velocity_exceeded_mask = 0;
  long velocity_exceeded_count = 0;
  long nonfinite_commands = 0;
  bool healthy = true;

  // Measurement noise (one sample per period)
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  VectorN q_noise = VectorN::Zero();
  VectorN qd_noise = VectorN::Zero();

  Impl(const RobotModel& truth, const SimParams& p) : model(truth), params(p) {
    checkParams(params);
    h = params.dt_s / params.substeps;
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
    body = std::make_unique<btMultiBody>(kDof, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
    body->setBaseWorldTransform(btTransform::getIdentity());

    std::array<Eigen::Vector3d, kDof> moments;
    for (int i = 0; i < kDof; ++i)
      principalAxes(model.bodies[i].inertia_com, &R_body_link[i], &moments[i]);

    for (int i = 0; i < kDof; ++i) {
      const Body& b = model.bodies[i];
      const Eigen::Matrix3d& R_pj = b.T_parent_joint.linear();
      const Eigen::Vector3d& t_pj = b.T_parent_joint.translation();
      // Parent link frame (COM, principal axes) in the parent body frame; the world for i = 0.
      Eigen::Matrix3d R_parentbody_parentlink = Eigen::Matrix3d::Identity();
      Eigen::Vector3d parent_com = Eigen::Vector3d::Zero();
      if (i > 0) {
        R_parentbody_parentlink = R_body_link[i - 1];
        parent_com = model.bodies[i - 1].com;
      }
      const Eigen::Matrix3d R_parentlink_link =
          R_parentbody_parentlink.transpose() * R_pj * R_body_link[i];
      const btQuaternion rot_parent_to_this = toBt(Eigen::Matrix3d(R_parentlink_link.transpose()));
      const Eigen::Vector3d axis_link = R_body_link[i].transpose() * b.axis.normalized();
      const Eigen::Vector3d parent_com_to_pivot =
          R_parentbody_parentlink.transpose() * (t_pj - parent_com);
      const Eigen::Vector3d pivot_to_com = R_body_link[i].transpose() * b.com;
      body->setupRevolute(i, b.mass, toBt(moments[i]), i - 1, rot_parent_to_this, toBt(axis_link),
                          toBt(parent_com_to_pivot), toBt(pivot_to_com),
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
      auto motor = std::make_unique<btMultiBodyJointMotor>(body.get(), i, 0.0, coulomb[i] * h);
      world->addMultiBodyConstraint(motor.get());
      friction_motors.push_back(std::move(motor));
    }
    if (params.joint_position_limits) {
      for (int i = 0; i < kDof; ++i) {
        const JointLimits& lim = model.bodies[i].limits;
        if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper) || !(lim.lower < lim.upper)) {
          continue;
        }
        auto limit =
            std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), i, lim.lower, lim.upper);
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
      auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), i);
      collider->setCollisionShape(compound.get());
      collider->setActivationState(DISABLE_DEACTIVATION);
      collider->setFriction(params.contact_friction);
      collider->setRestitution(0.0);
      shapes.push_back(std::move(compound));
      world->addCollisionObject(collider.get(), kRobotGroup, mask);
      body->getLink(i).m_collider = collider.get();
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

  void setState(const VectorN& q0, const VectorN& qd0) {
    for (int i = 0; i < kDof; ++i) {
      body->setJointPos(i, q0[i]);
      body->setJointVel(i, qd0[i]);
    }
    btAlignedObjectArray<btQuaternion> world_to_local;
    btAlignedObjectArray<btVector3> local_origin;
    body->forwardKinematics(world_to_local, local_origin);
    body->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
    readState();
  }

  void readState() {
    for (int i = 0; i < kDof; ++i) {
      q[i] = body->getJointPos(i);
      qd[i] = body->getJointVel(i);
    }
  }

  void drawNoise() {
    for (int i = 0; i < kDof; ++i) q_noise[i] = params.q_noise_std_rad * normal(rng);
    for (int i = 0; i < kDof; ++i) qd_noise[i] = params.qd_noise_std_rad_s * normal(rng);
  }

  void substep() {
    VectorN tau = command.tau;
    if (params.base_mode == BaseMode::kVelocity) {
      const double tau_b = params.base_rate_gain_Nms * (command.base_yaw_rate_ref - qd[0]);
      if (std::abs(tau_b) > params.base_torque_limit_Nm) base_saturated = true;
      tau[0] = std::clamp(tau_b, -params.base_torque_limit_Nm, params.base_torque_limit_Nm);
    }
    if (params.clip_to_effort_limits) {
      const int first = params.base_mode == BaseMode::kVelocity ? 1 : 0;
      for (int i = first; i < kDof; ++i) tau[i] = std::clamp(tau[i], -effort[i], effort[i]);
    }
    tau -= viscous.cwiseProduct(qd);
    applied = tau;
    body->clearForcesAndTorques();
    for (int i = 0; i < kDof; ++i) body->addJointTorque(i, tau[i]);
    world->stepSimulation(h, 0, h);  // maxSubSteps = 0: exactly one internal step of h
    readState();
    for (std::size_t k = 0; k < limit_constraints.size(); ++k) {
      btMultiBodyJointLimitConstraint& limit = *limit_constraints[k];  // Bullet: non-const getter
      if (limit.getAppliedImpulse(0) != 0.0 || limit.getAppliedImpulse(1) != 0.0) {
        limit_active_mask |= 1u << limit_joints[k];
      }
    }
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
  RobotState state;
  state.time_s = time();
  state.q = impl_->q + impl_->q_noise;
  state.qd = impl_->qd + impl_->qd_noise;
  state.base_rate_saturated = impl_->base_saturated;
  return state;
}

void BulletSimulator::write(const RobotCommand& command) {
  Impl& s = *impl_;
  s.command = command;
  for (int i = 0; i < kDof; ++i) {
    if (!std::isfinite(s.command.tau[i])) {
      s.command.tau[i] = 0.0;
      ++s.nonfinite_commands;
    }
  }
  if (!std::isfinite(s.command.base_yaw_rate_ref)) {
    s.command.base_yaw_rate_ref = 0.0;
    ++s.nonfinite_commands;
  }
}

void BulletSimulator::advance() {
  Impl& s = *impl_;
  if (!s.healthy) return;
  s.base_saturated = false;
  s.limit_active_mask = 0;
  for (int k = 0; k < s.params.substeps; ++k) s.substep();
  ++s.step_count;
  s.checkVelocityLimits();
  if (!s.q.allFinite() || !s.qd.allFinite()) s.healthy = false;
  s.drawNoise();
}

void BulletSimulator::reset(const VectorN& q0, const VectorN& qd0) {
  Impl& s = *impl_;
  s.setState(q0, qd0);
  s.step_count = 0;
  s.command = RobotCommand();
  s.applied.setZero();
  s.base_saturated = false;
  s.limit_active_mask = 0;
  s.velocity_exceeded_mask = 0;
  s.velocity_exceeded_count = 0;
  s.healthy = q0.allFinite() && qd0.allFinite();
  s.rng.seed(s.params.noise_seed);
  s.normal.reset();
  s.drawNoise();
}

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
  const btMatrix3x3 R_W_body = s.body->localFrameToWorld(i, R_local);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R_W_body[r][c];
  T.translation() = toEigen(s.body->localPosToWorld(i, toBt(p_link_bodyorigin)));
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
