// Segment distance and the occlusion oracle against independent peers: dense sampling, Bullet's
// own GJK distance query, and Bullet ray tests against hand-placed shapes.
#include <gtest/gtest.h>

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <btBulletCollisionCommon.h>

#include <random>

#include "fov_test_util.hpp"
#include "samfov/fov/occlusion_oracle.hpp"
#include "samfov/fov/segment_distance.hpp"

namespace samfov::fov {
namespace {

using Eigen::Vector3d;

Vector3d randomPoint(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(SegmentDistance, NeverAboveDenseSamplingAndWithinItsResolution) {
  std::mt19937 rng(7);
  double worst_gap = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vector3d p0 = randomPoint(rng, 1), p1 = randomPoint(rng, 1), q0 = randomPoint(rng, 1),
                   q1 = trial % 10 == 0 ? q0 + 0.3 * (p1 - p0) : randomPoint(rng, 1);  // parallel
    const SegmentClosestPoints c = closestPointsOfSegments(p0, p1, q0, q1);
    EXPECT_NEAR(c.distance, (c.p - c.q).norm(), 1e-15);
    double sampled = 1e9;
    const int n = 400;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        sampled = std::min(sampled, ((p0 + (p1 - p0) * i / n) - (q0 + (q1 - q0) * j / n)).norm());
      }
    }
    EXPECT_LE(c.distance, sampled + 1e-12) << trial;
    worst_gap = std::max(worst_gap, sampled - c.distance);
  }
  // Grid spacing is at most 2*sqrt(3)/400 = 0.0087 per segment; the sampled minimum can exceed
  // the true one by at most about half of that.
  EXPECT_LT(worst_gap, 0.005);
}

TEST(SegmentDistance, DegenerateSegmentsArePoints) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), p(0.5, 2, 0);
  EXPECT_NEAR(closestPointsOfSegments(a, b, p, p).distance, 2.0, 1e-15);
  EXPECT_NEAR(closestPointsOfSegments(p, p, a, b).distance, 2.0, 1e-15);
  EXPECT_NEAR(closestPointsOfSegments(p, p, a, a).distance, std::sqrt(4.25), 1e-15);
  EXPECT_NEAR(closestPointsOfSegments(a, b, Vector3d(2, 1, 0), Vector3d(3, 1, 0)).distance,
              std::sqrt(2.0), 1e-15);
}

// Bullet's GJK closest-point query between a capsule and a thin capsule around the sight line.
double bulletSegmentCapsuleDistance(const Vector3d& a, const Vector3d& b, const Vector3d& c0,
                                    const Vector3d& c1, double radius) {
  auto frameAlong = [](const Vector3d& p0, const Vector3d& p1) {
    const Vector3d z = (p1 - p0).normalized();
    const Eigen::Quaterniond rot = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), z);
    const Vector3d m = 0.5 * (p0 + p1);
    return btTransform(btQuaternion(rot.x(), rot.y(), rot.z(), rot.w()),
                       btVector3(m.x(), m.y(), m.z()));
  };
  constexpr double kThin = 1e-5;
  btCapsuleShapeZ sight(kThin, (b - a).norm());
  btCapsuleShapeZ capsule(radius, (c1 - c0).norm());
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(&sight, &capsule, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = frameAlong(a, b);
  input.m_transformB = frameAlong(c0, c1);
  btPointCollector out;
  gjk.getClosestPoints(input, out, nullptr);
  return out.m_distance + kThin;
}

TEST(SegmentDistance, CapsuleClearanceMatchesBulletsDistanceQuery) {
  std::mt19937 rng(11);
  double worst = 0.0;
  int separated = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vector3d a = randomPoint(rng, 1), b = randomPoint(rng, 1), c0 = randomPoint(rng, 0.5),
                   c1 = randomPoint(rng, 0.5);
    const double radius = 0.02 + 0.1 * std::uniform_real_distribution<double>(0, 1)(rng);
    const double ours = capsuleClearance(a, b, c0, c1, radius);
    if (ours < 1e-3) continue;  // penetration: Bullet's EPA depth is a different measure
    ++separated;
    const double bullet = bulletSegmentCapsuleDistance(a, b, c0, c1, radius);
    worst = std::max(worst, std::abs(ours - bullet));
  }
  EXPECT_GT(separated, 200);
  // Measured 4e-7 m (GJK's tolerance); the bound sits a few times above.
  EXPECT_LT(worst, 5e-6) << "worst |ours - Bullet| over " << separated << " separated pairs";
}

// The occlusion oracle with one hand-placed capsule fixed in W: Bullet ray tests and the
// analytic clearance agree on which sight lines it hides.
TEST(OcclusionOracle, RayTestsAgreeWithTheAnalyticClearance) {
  RobotModel model = test::samModel();
  model.capsules.clear();
  Capsule c;
  c.link_name = "post";
  c.body = -1;  // in W
  c.T_body_capsule = Eigen::Isometry3d(Eigen::Translation3d(0.2, 0.0, 0.9));
  c.radius = 0.03;
  c.length = 0.1;
  model.capsules.push_back(c);
  OcclusionOracle oracle(model);
  oracle.setConfiguration(test::startQ());
  std::mt19937 rng(3);
  int hidden = 0, disagreements = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d camera(0.4, 0.0, 1.55);
    const Vector3d feature = Vector3d(0.0, 0.0, 0.3) + randomPoint(rng, 0.12);
    int nearest = -1;
    const double clearance = oracle.clearance(camera, feature, &nearest);
    EXPECT_EQ(nearest, 0);
    const RayHit hit = oracle.firstHit(camera, feature);
    const bool occluded = hit.shape >= 0;
    if (occluded) {
      EXPECT_EQ(oracle.shapeName(hit.shape), "post");
      ++hidden;
    }
    // Away from grazing sight lines (1 mm), the two must agree.
    if (std::abs(clearance) > 1e-3 && occluded != (clearance < 0.0)) {
      ++disagreements;
      if (disagreements < 5)
        ADD_FAILURE() << "clearance " << clearance << " hit " << hit.shape << " fraction "
                      << hit.fraction;
    }
  }
  EXPECT_GT(hidden, 100);
  EXPECT_LT(hidden, 1900);
  EXPECT_EQ(disagreements, 0);
}

TEST(OcclusionOracle, NamesTheArmLinkThatHidesTheHoleAtTheStart) {
  const RobotModel& model = test::samModel();
  const Scene scene = test::defaultScene();
  OcclusionOracle oracle(model);
  oracle.setTargetBox(scene.T_W_O, scene.box_size_m);
  oracle.setConfiguration(test::startQ());
  const Vector3d camera = Vector3d(0.4, 0.0, 1.55);  // cam0's centre at yaw 0 (URDF)
  const RayHit hit = oracle.firstHit(camera, scene.T_W_H().translation());
  ASSERT_GE(hit.shape, 0);
  const std::string name = oracle.shapeName(hit.shape);
  EXPECT_TRUE(name.rfind("lwr_link_", 0) == 0 || name == "tool") << name;
  // A tag on the box's bottom face is hidden by the box itself.
  const Vector3d bottom = scene.T_W_O * Vector3d(0.18, -0.13, -scene.box_size_m.z());
  const RayHit self = oracle.firstHit(camera, bottom);
  ASSERT_GE(self.shape, 0);
  EXPECT_EQ(oracle.shapeName(self.shape), "box");
}

}  // namespace
}  // namespace samfov::fov

namespace samfov::fov {
namespace {

// The culled ray test answers exactly as the plain Bullet ray test, on random sight lines at
// random arm configurations (the culling is an exact shortcut, not an approximation).
TEST(OcclusionOracle, CulledRayTestEqualsThePlainOne) {
  const RobotModel& model = test::samModel();
  const Scene scene = test::defaultScene();
  OcclusionOracle oracle(model);
  oracle.setTargetBox(scene.T_W_O, scene.box_size_m);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  int hits = 0, culled_differs = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    if (trial % 100 == 0) {
      VectorN q = test::startQ();
      for (int i = 0; i < kDof; ++i) q[i] += 2.0 * u(rng);
      oracle.setConfiguration(q);
    }
    const Eigen::Vector3d camera(u(rng), u(rng), 1.2 + u(rng));
    // Points on the box's top face and sides.
    Eigen::Vector3d p_O(u(rng) * 0.5, u(rng) * 0.375, 0.0);
    Eigen::Vector3d n_O = Eigen::Vector3d::UnitZ();
    if (trial % 3 == 1) {
      p_O = Eigen::Vector3d(0.2, u(rng) * 0.375, -0.15 + u(rng) * 0.375);  // the +x face
      n_O = Eigen::Vector3d::UnitX();
    }
    const Eigen::Vector3d p_W = scene.T_W_O * p_O, n_W = scene.T_W_O.linear() * n_O;
    // A ray that starts or ends inside a shape is not a sight line (Bullet reports no hit for
    // it); the camera and the targets are never inside the arm.
    if (oracle.clearance(camera, camera, nullptr) < 0.0 ||
        oracle.clearance(p_W, p_W, nullptr) < 0.0)
      continue;
    const RayHit plain = oracle.firstHit(camera, p_W);
    int nearest = -1;
    const double clearance = oracle.clearance(camera, p_W, &nearest);
    const RayHit culled =
        oracle.firstHitCulled(camera, p_W, n_W.dot(camera - p_W) > 0.0, clearance, nearest);
    hits += plain.shape >= 0;
    if ((plain.shape >= 0) != (culled.shape >= 0)) {
      ++culled_differs;
      ADD_FAILURE() << "clearance " << clearance << " plain " << plain.shape << " culled "
                    << culled.shape << " facing " << (n_W.dot(camera - p_W) > 0.0) << " trial "
                    << trial;
    }
  }
  EXPECT_GT(hits, 300);
  EXPECT_EQ(culled_differs, 0);
}

}  // namespace
}  // namespace samfov::fov
