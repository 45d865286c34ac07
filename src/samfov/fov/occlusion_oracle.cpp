#include "samfov/fov/occlusion_oracle.hpp"

#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>
#include <btBulletCollisionCommon.h>

#include <limits>

#include "samfov/fov/segment_distance.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"

namespace samfov::fov {
namespace {

btTransform toBullet(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  btMatrix3x3 basis(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                    R(2, 2));
  const Eigen::Vector3d& p = T.translation();
  return btTransform(basis, btVector3(p.x(), p.y(), p.z()));
}

btVector3 toBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

}  // namespace

struct OcclusionOracle::Impl {
  struct RobotShape {
    std::string name;
    int body = -1;
    Eigen::Isometry3d T_body_shape = Eigen::Isometry3d::Identity();
    bool is_capsule = true;
    double radius = 0.0, length = 0.0;
    Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c1 = Eigen::Vector3d::Zero();  // world axis
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btCollisionObject> object;
  };

  const RobotModel& model;
  OcclusionOptions options;
  RobotData data;
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  std::vector<RobotShape> shapes;  // capsules first, then the platform, then the box
  int capsule_count = 0;
  int platform_index = -1;
  int box_index = -1;

  Impl(const RobotModel& m, const OcclusionOptions& o) : model(m), options(o) {}

  void addObject(RobotShape& s, int index) {
    s.object = std::make_unique<btCollisionObject>();
    s.object->setCollisionShape(s.shape.get());
    s.object->setUserIndex(index);
    world.addCollisionObject(s.object.get());
  }
};

OcclusionOracle::OcclusionOracle(const RobotModel& model, const OcclusionOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {
  Impl& m = *impl_;
  for (const Capsule& c : model.capsules) {
    Impl::RobotShape s;
    s.name = c.link_name;
    s.body = c.body;
    s.T_body_shape = c.T_body_capsule;
    s.radius = c.radius;
    s.length = c.length;
    s.shape = std::make_unique<btCapsuleShapeZ>(c.radius, c.length);
    m.shapes.push_back(std::move(s));
  }
  m.capsule_count = static_cast<int>(m.shapes.size());
  if (model.platform_frame >= 0 && (options.platform_size_m.array() > 0.0).all()) {
    Impl::RobotShape s;
    s.name = "platform";
    const Frame& f = model.frames[model.platform_frame];
    s.body = f.body;
    s.T_body_shape = f.T_body_frame * Eigen::Translation3d(options.platform_center_B);
    s.is_capsule = false;
    auto box = std::make_unique<btBoxShape>(toBullet(0.5 * options.platform_size_m));
    box->setMargin(0.0005);
    s.shape = std::move(box);
    m.platform_index = static_cast<int>(m.shapes.size());
    m.shapes.push_back(std::move(s));
  }
  for (int i = 0; i < static_cast<int>(m.shapes.size()); ++i) m.addObject(m.shapes[i], i);
  setConfiguration(VectorN::Zero());
}

OcclusionOracle::~OcclusionOracle() {
  for (auto& s : impl_->shapes) {
    if (s.object) impl_->world.removeCollisionObject(s.object.get());
  }
}

void OcclusionOracle::setTargetBox(const std::optional<Eigen::Isometry3d>& T_W_O,
                                   const Eigen::Vector3d& size_m) {
  Impl& m = *impl_;
  if (m.box_index >= 0) {
    m.world.removeCollisionObject(m.shapes[m.box_index].object.get());
    m.shapes.pop_back();
    m.box_index = -1;
  }
  if (!T_W_O || !(size_m.array() > 0.0).all()) return;
  Impl::RobotShape s;
  s.name = "box";
  s.body = -2;  // static, in W
  // O is at the top-face centre; the box extends size_z below it.
  s.T_body_shape = *T_W_O * Eigen::Translation3d(0.0, 0.0, -0.5 * size_m.z());
  s.is_capsule = false;
  auto box = std::make_unique<btBoxShape>(toBullet(0.5 * size_m));
  box->setMargin(0.0005);
  s.shape = std::move(box);
  m.box_index = static_cast<int>(m.shapes.size());
  m.shapes.push_back(std::move(s));
  m.addObject(m.shapes.back(), m.box_index);
  m.shapes.back().object->setWorldTransform(toBullet(m.shapes.back().T_body_shape));
  m.world.updateSingleAabb(m.shapes.back().object.get());
}

void OcclusionOracle::setConfiguration(const VectorN& q) {
  Impl& m = *impl_;
  forwardKinematics(m.model, m.data, q);
  for (auto& s : m.shapes) {
    if (s.body == -2) continue;
    const Eigen::Isometry3d T_W_shape =
        (s.body >= 0 ? m.data.T_W_body[s.body] : Eigen::Isometry3d::Identity()) * s.T_body_shape;
    if (s.is_capsule) {
      s.c0 = T_W_shape * Eigen::Vector3d(0.0, 0.0, -0.5 * s.length);
      s.c1 = T_W_shape * Eigen::Vector3d(0.0, 0.0, 0.5 * s.length);
    }
    s.object->setWorldTransform(toBullet(T_W_shape));
    m.world.updateSingleAabb(s.object.get());
  }
}

RayHit OcclusionOracle::firstHit(const Eigen::Vector3d& p_W_camera,
                                 const Eigen::Vector3d& p_W_feature) const {
  const Eigen::Vector3d d = p_W_feature - p_W_camera;
  const double length = d.norm();
  RayHit hit;
  if (!(length > impl_->options.feature_standoff_m)) return hit;
  const Eigen::Vector3d end = p_W_feature - (impl_->options.feature_standoff_m / length) * d;
  const btVector3 from = toBullet(p_W_camera), to = toBullet(end);
  btCollisionWorld::ClosestRayResultCallback callback(from, to);
  // Bullet's default ray test against convex shapes (btSubsimplexConvexCast) misses sight lines
  // that cross a capsule near its axis (measured: 86 of 2000 random lines through a capsule, up
  // to 2 cm inside it); the GJK convex cast does not (tests/unit/fov/test_geometry.cpp).
  callback.m_flags |= btTriangleRaycastCallback::kF_UseGjkConvexCastRaytest;
  impl_->world.rayTest(from, to, callback);
  if (callback.hasHit() && callback.m_collisionObject) {
    hit.shape = callback.m_collisionObject->getUserIndex();
    hit.fraction = callback.m_closestHitFraction;
  }
  return hit;
}

RayHit OcclusionOracle::firstHitCulled(const Eigen::Vector3d& p_W_camera,
                                       const Eigen::Vector3d& p_W_feature,
                                       bool surface_faces_camera, double capsule_clearance_m,
                                       int nearest_capsule) const {
  // Deep inside a capsule the line is certainly blocked (by it, or by a shape in front of it).
  if (capsule_clearance_m < -kCullMarginM && nearest_capsule >= 0)
    return RayHit{nearest_capsule, 0.5};
  bool may_hit =
      !(capsule_clearance_m > kCullMarginM) || (!surface_faces_camera && impl_->box_index >= 0);
  if (!may_hit && impl_->platform_index >= 0) {
    btVector3 lo, hi;
    impl_->shapes[impl_->platform_index].object->getCollisionShape()->getAabb(
        impl_->shapes[impl_->platform_index].object->getWorldTransform(), lo, hi);
    const Eigen::Vector3d a = p_W_camera.cwiseMin(p_W_feature),
                          b = p_W_camera.cwiseMax(p_W_feature);
    may_hit = a.x() <= hi.x() && b.x() >= lo.x() && a.y() <= hi.y() && b.y() >= lo.y() &&
              a.z() <= hi.z() && b.z() >= lo.z();
  }
  return may_hit ? firstHit(p_W_camera, p_W_feature) : RayHit{};
}

double OcclusionOracle::clearance(const Eigen::Vector3d& p_W_camera,
                                  const Eigen::Vector3d& p_W_feature, int* shape) const {
  double best = std::numeric_limits<double>::infinity();
  int best_shape = -1;
  for (int i = 0; i < impl_->capsule_count; ++i) {
    const auto& s = impl_->shapes[i];
    const double c = capsuleClearance(p_W_camera, p_W_feature, s.c0, s.c1, s.radius);
    if (c < best) {
      best = c;
      best_shape = i;
    }
  }
  if (shape) *shape = best_shape;
  return best;
}

int OcclusionOracle::shapeCount() const { return static_cast<int>(impl_->shapes.size()); }

const std::string& OcclusionOracle::shapeName(int shape) const {
  static const std::string none;
  if (shape < 0 || shape >= shapeCount()) return none;
  return impl_->shapes[shape].name;
}

int OcclusionOracle::capsuleCount() const { return impl_->capsule_count; }

void OcclusionOracle::capsule(int i, Eigen::Vector3d* c0, Eigen::Vector3d* c1,
                              double* radius) const {
  const auto& s = impl_->shapes[i];
  *c0 = s.c0;
  *c1 = s.c1;
  *radius = s.radius;
}

}  // namespace samfov::fov
