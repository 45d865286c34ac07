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
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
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
  if (!(p.contact_stiffness_N_m > 0.0) || !finite(p.contact_stiffness_N_m) ||
      !(p.contact_damping_N_s_m >= 0.0) || !finite(p.contact_damping_N_s_m)) {
    throw Error(where,
                "contact_stiffness_N_m/contact_damping_N_s_m: expected finite values > 0 "
                "and >= 0");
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

// The vertices of the convex hull of `vertices` with every face moved inwards by `inset`
// (brute force over vertex and plane triples, for the socket's pieces of at most 10 vertices;
// Bullet's btGeometryUtil has centimetre tolerances, too coarse for millimetre pieces).
std::vector<Eigen::Vector3d> shrinkHull(const std::vector<Eigen::Vector3d>& vertices,
                                        const Eigen::Vector3d& inside, double inset) {
  const double tol = 1e-12;
  const std::size_t n = vertices.size();
  std::vector<Eigen::Vector4d> planes;  // n . x <= d, |n| = 1
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        Eigen::Vector3d normal = (vertices[j] - vertices[i]).cross(vertices[k] - vertices[i]);
        if (normal.norm() < 1e-12) continue;
        normal.normalize();
        if (normal.dot(inside - vertices[i]) > 0.0) normal = -normal;
        const double d = normal.dot(vertices[i]);
        bool supporting = true;
        for (const Eigen::Vector3d& v : vertices)
          supporting = supporting && normal.dot(v) <= d + tol;
        bool known = false;
        for (const Eigen::Vector4d& p : planes)
          known = known || p.head<3>().dot(normal) > 1.0 - 1e-9;
        if (supporting && !known)
          planes.emplace_back(normal.x(), normal.y(), normal.z(), d - inset);
      }
    }
  }
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    for (std::size_t j = i + 1; j < planes.size(); ++j) {
      for (std::size_t k = j + 1; k < planes.size(); ++k) {
        Eigen::Matrix3d A;
        A << planes[i].head<3>().transpose(), planes[j].head<3>().transpose(),
            planes[k].head<3>().transpose();
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Eigen::Vector3d x =
            A.partialPivLu().solve(Eigen::Vector3d(planes[i][3], planes[j][3], planes[k][3]));
        bool inner = true;
        for (const Eigen::Vector4d& p : planes) inner = inner && p.head<3>().dot(x) <= p[3] + tol;
        bool known = false;
        for (const Eigen::Vector3d& v : out) known = known || (v - x).norm() < 1e-9;
        if (inner && !known) out.push_back(x);
      }
    }
  }
  return out;
}

// A link's collision shape. Bullet keeps contact points (and gives them solver rows) while the
// two surfaces are closer than the contact breaking threshold, by default 2 % of the shape's
// bounding radius: 1.3 mm for the peg, so that a centred peg in the 27 mm bore (1 mm clearance)
// fed about 20 idle rows to the solver. The threshold here is absolute.
class LinkCompoundShape final : public btCompoundShape {
 public:
  explicit LinkCompoundShape(double breaking_threshold) : threshold_(breaking_threshold) {}
  btScalar getContactBreakingThreshold(btScalar /*factor*/) const override { return threshold_; }

 private:
  double threshold_;
};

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

  // Contact wrenches per body, accumulated over the substeps of the current period: impulses
  // and their moments about the W origin; the largest substep force; the touching points.
  struct ContactAccumulator {
    Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // sum of p_W x impulse
    double normal_impulse = 0.0;
    double peak_force = 0.0;
    int points = 0;
  };
  std::array<ContactAccumulator, kDof> contact_sum;   // the period being stepped
  std::array<ContactAccumulator, kDof> contact_last;  // the last complete period
  double contact_period_s = 0.0;                      // its length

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
    // Isotropic Coulomb friction: Bullet's multibody contacts otherwise get ONE friction row per
    // point along an arbitrary tangent (btPlaneSpace1), so a push along the other tangent slides
    // freely.
    world->getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;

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

  // Every link carries its capsules (models/README: a URDF cylinder is a capsule; the peg is
  // flat-ended, SimParams::flat_peg) as a compound shape in its COM frame, or a 1 cm sphere when
  // it has none. Bullet's constraint solver finds a multibody's constraints (here the friction
  // motors) through its colliders' simulation island, so the colliders exist even without
  // self-collision. Filter: the links are in their
  // own group; with self_collision they collide with each other except parent/child pairs
  // (Bullet's btMultiBodyLinkCollider rule, disableParentCollision); otherwise with nothing.
  static constexpr int kRobotGroup = 1 << 6;  // past Bullet's predefined filter groups
  static constexpr int kSceneGroup = 1 << 7;
  // Contact breaking threshold of the links' colliders (LinkCompoundShape): contact points
  // live, and get solver rows, while the surfaces are within 0.5 mm, so a contact approaching at
  // up to 2 m/s is caught one substep early.
  static constexpr double kContactBreakingThreshold = 0.0005;

  // The flat-ended peg (SimParams::flat_peg), in the capsule's frame: a cylinder of the capsule's
  // radius and full length, whose end faces stand kPegRecess_m back from the capsule's ends, and
  // on the tip's end face a ring of kPegRimSpheres spheres of radius kPegEdge_m touching the end
  // plane and the cylinder's side. On a face the peg stands on the spheres: Bullet's GJK gives one
  // contact point per convex pair, so a bare cylinder end rests on one wandering point and rocks;
  // the ring is a stable polygon of points (its edge reads as a 0.5 mm round). The cylinder's
  // edges are rounded by its margin, kPegEdge_m too.
  static constexpr int kPegRimSpheres = 6;
  static constexpr double kPegEdge_m = 0.0005;
  static constexpr double kPegRecess_m = 0.0002;
  void addFlatPeg(btCompoundShape* compound, const Capsule& capsule,
                  const Eigen::Isometry3d& T_link_capsule, double tip_side) {
    const double r = capsule.radius;
    const double half = 0.5 * capsule.length + r;
    auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(r, r, half - kPegRecess_m));
    cylinder->setMargin(kPegEdge_m);  // btCylinderShape keeps its outer size: inside
    compound->addChildShape(toBt(T_link_capsule), cylinder.get());
    shapes.push_back(std::move(cylinder));
    for (int k = 0; k < kPegRimSpheres; ++k) {
      const double angle = 2.0 * kPi * (k + 0.5) / kPegRimSpheres;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() =
          Eigen::Vector3d((r - kPegEdge_m) * std::cos(angle), (r - kPegEdge_m) * std::sin(angle),
                          tip_side * (half - kPegEdge_m));
      auto sphere = std::make_unique<btSphereShape>(kPegEdge_m);
      compound->addChildShape(toBt(Eigen::Isometry3d(T_link_capsule * T)), sphere.get());
      shapes.push_back(std::move(sphere));
    }
  }

  // The peg: a capsule on the tool tip's body whose end (segment end + radius) is the tool tip.
  // Returns the tip's side along the capsule's z axis (+1 or -1), or 0 for another capsule.
  double pegTipSide(const Capsule& capsule) const {
    if (model.ee_frame < 0) return 0.0;
    const Frame& tip = model.frames[static_cast<std::size_t>(model.ee_frame)];
    if (capsule.body != tip.body) return 0.0;
    const Eigen::Vector3d p = capsule.T_body_capsule.inverse() * tip.T_body_frame.translation();
    const double end = 0.5 * capsule.length + capsule.radius;
    if (std::hypot(p.x(), p.y()) > 1e-4 || std::abs(std::abs(p.z()) - end) > 1e-4) return 0.0;
    return p.z() > 0.0 ? 1.0 : -1.0;
  }

  void addLinkColliders() {
    const int mask = kSceneGroup | (params.self_collision ? kRobotGroup : 0);
    for (int i = 0; i < kDof; ++i) {
      Eigen::Isometry3d T_link_body = Eigen::Isometry3d::Identity();
      T_link_body.linear() = R_body_link[i].transpose();
      T_link_body.translation() = -(R_body_link[i].transpose() * model.bodies[i].com);
      auto compound = std::make_unique<LinkCompoundShape>(kContactBreakingThreshold);
      for (const Capsule& capsule : model.capsules) {
        if (capsule.body != i) continue;
        const Eigen::Isometry3d T_link_capsule = T_link_body * capsule.T_body_capsule;
        const double tip_side = params.flat_peg ? pegTipSide(capsule) : 0.0;
        if (tip_side != 0.0) {
          addFlatPeg(compound.get(), capsule, T_link_capsule, tip_side);
          continue;
        }
        auto shape = std::make_unique<btCapsuleShapeZ>(capsule.radius, capsule.length);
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

  // Collision margin of the scene's convex pieces, inside their faces (btBoxShape keeps its
  // half extents; the hulls are shrunk by it): exact faces, edges rounded by it. Bullet's 0.04 m
  // default would round a 3 cm hole away.
  static constexpr double kSceneMargin = 0.0005;

  btBoxShape* addBox(btCompoundShape* compound, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi, double yaw = 0.0,
                     const Eigen::Vector3d* center_override = nullptr) {
    const Eigen::Vector3d half = 0.5 * (hi - lo);
    if ((half.array() <= 1e-6).any()) return nullptr;
    auto box = std::make_unique<btBoxShape>(toBt(half));
    box->setMargin(kSceneMargin);  // btBoxShape keeps its half extents: the margin is inside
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
    // Bullet multiplies the two colliders' coefficients: the scene's 1 makes the link-scene
    // friction SimParams::contact_friction (link-link contacts get its square).
    object->setFriction(1.0);
    object->setContactStiffnessAndDamping(params.contact_stiffness_N_m,
                                          params.contact_damping_N_s_m);
    object->setRestitution(0.0);
    world->addCollisionObject(object.get(), kSceneGroup, kRobotGroup);
    shapes.push_back(std::move(shape));
    static_objects.push_back(std::move(object));
  }

  // A convex piece of the socket: the hull of `vertices` (box frame O), shrunk by the collision
  // margin so that hull + margin (what Bullet collides) has the given faces, edges rounded by it.
  void addHull(btCompoundShape* compound, const std::vector<Eigen::Vector3d>& vertices) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& v : vertices) centroid += v;
    centroid /= static_cast<double>(vertices.size());
    auto hull = std::make_unique<btConvexHullShape>();
    for (const Eigen::Vector3d& v : shrinkHull(vertices, centroid, kSceneMargin)) {
      hull->addPoint(toBt(Eigen::Vector3d(v - centroid)), false);
    }
    hull->setMargin(kSceneMargin);
    hull->recalcLocalAabb();  // after the margin: the cached AABB includes it
    btTransform T = btTransform::getIdentity();
    T.setOrigin(toBt(centroid));
    compound->addChildShape(T, hull.get());
    shapes.push_back(std::move(hull));
  }

  void addScene(const Scene& scene) {
    addStaticObject(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), scene.floor_z_m),
                    Eigen::Isometry3d::Identity());
    // The box in its frame O (top-face centre, z up): four blocks around a square column that
    // holds the hole, the socket's 16 convex sectors filling the column around the bore, and a
    // block under the hole.
    auto compound = std::make_unique<btCompoundShape>();
    const Eigen::Vector3d size = scene.box_size_m;
    const double x0 = -0.5 * size.x(), x1 = 0.5 * size.x();
    const double y0 = -0.5 * size.y(), y1 = 0.5 * size.y();
    const double bottom = -size.z();
    const double radius = 0.5 * scene.hole_diameter_m;
    const double depth = std::min(scene.hole_depth_m, size.z());
    const double chamfer = scene.hole_chamfer_m;
    if (radius <= 0.0 || depth <= 0.0) {
      addBox(compound.get(), {x0, y0, bottom}, {x1, y1, 0.0});
    } else {
      const double hx = scene.hole_center_O.x(), hy = scene.hole_center_O.y();
      const double room = std::min({x1 - hx, hx - x0, y1 - hy, hy - y0});
      if (!std::isfinite(chamfer) || chamfer < 0.0 || chamfer >= depth ||
          radius + chamfer >= room) {
        throw Error("BulletSimulator::addStaticScene",
                    "hole: expected 0 <= chamfer < depth and the mouth inside the box top");
      }
      const double a = std::min(radius + chamfer + 0.01, room);  // half side of the column
      addBox(compound.get(), {x0, y0, bottom}, {hx - a, y1, 0.0});
      addBox(compound.get(), {hx + a, y0, bottom}, {x1, y1, 0.0});
      addBox(compound.get(), {hx - a, y0, bottom}, {hx + a, hy - a, 0.0});
      addBox(compound.get(), {hx - a, hy + a, bottom}, {hx + a, y1, 0.0});
      addBox(compound.get(), {hx - a, hy - a, bottom}, {hx + a, hy + a, -depth});
      // Sector k spans the angles theta_k +- pi/16 about the hole's axis: inside, a chord of the
      // regular 16-gon whose inscribed radius is the bore's (below the chamfer) or grows by 1 mm
      // per mm upwards (the chamfer); outside, the column's square (and its corner when the
      // sector holds one).
      constexpr int kSectors = 16;
      const double half = kPi / kSectors;
      const Eigen::Vector2d c(hx, hy);
      const auto ray = [](double phi) { return Eigen::Vector2d(std::cos(phi), std::sin(phi)); };
      for (int k = 0; k < kSectors; ++k) {
        const double theta = 2.0 * half * k;
        std::vector<Eigen::Vector2d> outer;
        for (double phi : {theta - half, theta + half}) {
          const Eigen::Vector2d u = ray(phi);
          outer.push_back(c + a / std::max(std::abs(u.x()), std::abs(u.y())) * u);
        }
        for (const Eigen::Vector2d& corner : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1),
                                              Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1)}) {
          const double off_axis =
              std::remainder(std::atan2(corner.y(), corner.x()) - theta, 2.0 * kPi);
          if (std::abs(off_axis) < half) outer.push_back(c + a * corner);
        }
        const auto chord = [&](double inscribed, double z, std::vector<Eigen::Vector3d>* v) {
          for (double phi : {theta - half, theta + half}) {
            const Eigen::Vector2d p = c + inscribed / std::cos(half) * ray(phi);
            v->emplace_back(p.x(), p.y(), z);
          }
        };
        const auto square = [&](double z, std::vector<Eigen::Vector3d>* v) {
          for (const Eigen::Vector2d& p : outer) v->emplace_back(p.x(), p.y(), z);
        };
        std::vector<Eigen::Vector3d> wall;  // the bore, from the bottom up to the chamfer
        chord(radius, -depth, &wall);
        chord(radius, -chamfer, &wall);
        square(-depth, &wall);
        square(-chamfer, &wall);
        addHull(compound.get(), wall);
        if (chamfer > 0.0) {
          std::vector<Eigen::Vector3d> bevel;
          chord(radius, -chamfer, &bevel);
          chord(radius + chamfer, 0.0, &bevel);
          square(-chamfer, &bevel);
          square(0.0, &bevel);
          addHull(compound.get(), bevel);
        }
      }
    }
    addStaticObject(std::move(compound), scene.T_W_O);
  }

  // Model body index of a collider, or -1 (the scene, the universal joint's links).
  int colliderBody(const btCollisionObject* object) const {
    const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(object);
    if (collider == nullptr || collider->m_multiBody != body.get()) return -1;
    const int i = collider->m_link - off;
    return i >= 0 && i < kDof ? i : -1;
  }

  // Adds this substep's contact impulses to contact_sum. The impulse on body A of a manifold
  // point is n lambda_n + t1 lambda_1 + t2 lambda_2 (n = normal on B, pointing from B to A; the
  // friction rows' directions t1, t2), at its point on A; B gets the opposite at its point.
  void accumulateContacts() {
    std::array<Eigen::Vector3d, kDof> step_impulse;
    step_impulse.fill(Eigen::Vector3d::Zero());
    std::array<int, kDof> step_points{};
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      const int body_a = colliderBody(manifold->getBody0());
      const int body_b = colliderBody(manifold->getBody1());
      if (body_a < 0 && body_b < 0) continue;
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& cp = manifold->getContactPoint(c);
        const Eigen::Vector3d impulse =
            toEigen(cp.m_normalWorldOnB * cp.m_appliedImpulse +
                    cp.m_lateralFrictionDir1 * cp.m_appliedImpulseLateral1 +
                    cp.m_lateralFrictionDir2 * cp.m_appliedImpulseLateral2);
        const bool touching = cp.m_appliedImpulse > 0.0;
        for (const auto& [index, sign, point] :
             {std::tuple{body_a, 1.0, cp.getPositionWorldOnA()},
              std::tuple{body_b, -1.0, cp.getPositionWorldOnB()}}) {
          if (index < 0) continue;
          ContactAccumulator& a = contact_sum[static_cast<std::size_t>(index)];
          a.impulse += sign * impulse;
          a.moment += toEigen(point).cross(sign * impulse);
          a.normal_impulse += cp.m_appliedImpulse;
          if (touching) ++step_points[static_cast<std::size_t>(index)];
          step_impulse[static_cast<std::size_t>(index)] += sign * impulse;
        }
      }
    }
    for (int i = 0; i < kDof; ++i) {
      ContactAccumulator& a = contact_sum[static_cast<std::size_t>(i)];
      a.peak_force = std::max(a.peak_force, step_impulse[static_cast<std::size_t>(i)].norm() / h);
      a.points = std::max(a.points, step_points[static_cast<std::size_t>(i)]);
    }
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
    accumulateContacts();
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
  s.contact_sum.fill(Impl::ContactAccumulator());
  for (int k = 0; k < s.params.substeps; ++k) s.substep();
  s.contact_last = s.contact_sum;
  s.contact_period_s = s.params.dt_s;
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
  s.contact_sum.fill(Impl::ContactAccumulator());
  s.contact_last.fill(Impl::ContactAccumulator());
  s.contact_period_s = 0.0;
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

ContactWrench BulletSimulator::contactWrenchOnBody(int body_index,
                                                   const Eigen::Vector3d& p_body) const {
  const Impl& s = *impl_;
  if (body_index < 0 || body_index >= kDof) {
    throw Error("BulletSimulator::contactWrenchOnBody", "body " + std::to_string(body_index) +
                                                            " out of range [0, " +
                                                            std::to_string(kDof - 1) + "]");
  }
  const Impl::ContactAccumulator& a = s.contact_last[static_cast<std::size_t>(body_index)];
  ContactWrench w;
  w.point_W = trueBodyPose(body_index) * p_body;
  w.points = a.points;
  if (s.contact_period_s <= 0.0) return w;
  w.force_W = a.impulse / s.contact_period_s;
  w.torque_W = (a.moment - w.point_W.cross(a.impulse)) / s.contact_period_s;
  w.normal_force_N = a.normal_impulse / s.contact_period_s;
  w.peak_force_N = a.peak_force;
  return w;
}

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
