// Rotation helpers and Featherstone spatial algebra, checked against their definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "samfov/core/rotation.hpp"
#include "samfov/core/spatial.hpp"

namespace samfov {
namespace {

std::mt19937 rng(11);

Eigen::Vector3d randomVector(double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}
Vector6 randomVector6() {
  Vector6 v;
  v << randomVector(), randomVector();
  return v;
}
Eigen::Quaterniond randomQuaternion() { return Eigen::Quaterniond::UnitRandom(); }

TEST(RotationTest, RpyIsFixedAxisXYZAndRoundTrips) {
  for (int s = 0; s < 200; ++s) {
    std::uniform_real_distribution<double> angle(-3.1, 3.1), pitch(-1.5, 1.5);
    const double r = angle(rng), p = pitch(rng), y = angle(rng);
    const Eigen::Matrix3d R = rotationFromRpy(r, p, y);
    // URDF: rotate about fixed X by roll, then fixed Y by pitch, then fixed Z by yaw.
    const Eigen::Vector3d v = randomVector();
    const Eigen::Vector3d stepwise = Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
                                     (Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                                      (Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()) * v));
    EXPECT_LT((R * v - stepwise).norm(), 1e-12);
    EXPECT_LT((rpyFromRotation(R) - Eigen::Vector3d(r, p, y)).norm(), 1e-9);
  }
}

TEST(RotationTest, ThetaURoundTripAndAngle) {
  for (int s = 0; s < 200; ++s) {
    Eigen::Vector3d tu = randomVector(1.0);
    if (tu.norm() > 1.0) tu.normalize();
    tu *= 3.0;  // angles up to 3 rad
    const Eigen::Matrix3d R = rotationFromThetaU(tu);
    EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_LT((thetaUFromRotation(R) - tu).norm(), 1e-9);
    EXPECT_NEAR(rotationAngle(R), tu.norm(), 1e-9);
  }
  EXPECT_EQ(rotationFromThetaU(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  // Small angles keep full relative precision.
  const Eigen::Matrix3d tiny = rotationFromThetaU(Eigen::Vector3d(1e-10, 0, 0));
  EXPECT_NEAR(rotationAngle(tiny), 1e-10, 1e-20);
  EXPECT_NEAR(rotationAngle(rotationFromThetaU(Eigen::Vector3d(0, M_PI, 0))), M_PI, 1e-12);
}

TEST(RotationTest, QuaternionAlignmentAndError) {
  for (int s = 0; s < 200; ++s) {
    const Eigen::Quaterniond qd = randomQuaternion();
    const Eigen::Quaterniond q = randomQuaternion();
    const Eigen::Quaterniond a = alignedQuaternion(q, qd);
    EXPECT_GE(a.dot(qd), 0.0);
    EXPECT_LT((a.toRotationMatrix() - q.toRotationMatrix()).norm(), 1e-12);
    const Eigen::Quaterniond e = orientationError(qd, q);
    EXPECT_GE(e.w(), 0.0);
    // R_e = R_d^T R
    EXPECT_LT(
        (e.toRotationMatrix() - qd.toRotationMatrix().transpose() * q.toRotationMatrix()).norm(),
        1e-12);
    // The sign of the inputs does not matter.
    const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_LT((orientationError(qd, minus_q).coeffs() - e.coeffs()).norm(), 1e-12);
  }
}

TEST(RotationTest, AdjointMapsTwistsBetweenFrames) {
  // A body twist V_b = [v; w] of a point at b's origin; in frame a the same motion has
  // w_a = R w_b and the velocity of a's origin v_a = R v_b + p x (R w_b) (rigid-body field).
  for (int s = 0; s < 100; ++s) {
    const Eigen::Isometry3d T_a_b = makePose(randomQuaternion().toRotationMatrix(), randomVector());
    const Vector6 V_b = randomVector6();
    const Vector6 V_a = adjointLinearFirst(T_a_b) * V_b;
    const Eigen::Matrix3d R = T_a_b.linear();
    const Eigen::Vector3d p = T_a_b.translation();
    const Eigen::Vector3d w_a = R * V_b.tail<3>();
    EXPECT_LT((V_a.tail<3>() - w_a).norm(), 1e-12);
    EXPECT_LT((V_a.head<3>() - (R * V_b.head<3>() + p.cross(w_a))).norm(), 1e-12);
    // Composition: Ad(T1 T2) = Ad(T1) Ad(T2).
    const Eigen::Isometry3d T2 = makePose(randomQuaternion().toRotationMatrix(), randomVector());
    EXPECT_LT((adjointLinearFirst(T_a_b * T2) - adjointLinearFirst(T_a_b) * adjointLinearFirst(T2))
                  .norm(),
              1e-12);
  }
}

TEST(SpatialTest, CrossProductsMatchTheirDefinitions) {
  for (int s = 0; s < 100; ++s) {
    const Eigen::Vector3d a = randomVector(), b = randomVector();
    EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
    const Vector6 v = randomVector6(), m = randomVector6(), f = randomVector6();
    const Eigen::Vector3d w = v.head<3>(), u = v.tail<3>();
    // v x m = [w x m_w; w x m_v + u x m_w]
    Vector6 vxm;
    vxm << w.cross(m.head<3>()), w.cross(m.tail<3>()) + u.cross(m.head<3>());
    EXPECT_LT((crm(v) * m - vxm).norm(), 1e-14);
    // v x* f = [w x n + u x g; w x g]
    Vector6 vxf;
    vxf << w.cross(f.head<3>()) + u.cross(f.tail<3>()), w.cross(f.tail<3>());
    EXPECT_LT((crf(v) * f - vxf).norm(), 1e-14);
    EXPECT_LT((crf(v) + crm(v).transpose()).norm(), 1e-15);
    EXPECT_LT((icrf(f) * v - crf(v) * f).norm(), 1e-14);
    // Power of a force on a motion is invariant: (v x m) . f + m . (v x* f) = 0.
    EXPECT_NEAR((crm(v) * m).dot(f) + m.dot(crf(v) * f), 0.0, 1e-13);
  }
}

TEST(SpatialTest, InertiaGivesTheKineticEnergyAndMomentum) {
  for (int s = 0; s < 100; ++s) {
    const double mass = 0.5 + std::abs(randomVector().x()) * 3.0;
    const Eigen::Vector3d com = randomVector();
    const Eigen::Matrix3d Rb = randomQuaternion().toRotationMatrix();
    const Eigen::Vector3d diag(0.01 + std::abs(com.x()), 0.02 + std::abs(com.y()), 0.03);
    const Eigen::Matrix3d Ic = Rb * diag.asDiagonal() * Rb.transpose();
    const Matrix6 I = spatialInertia(mass, com, Ic);
    EXPECT_LT((I - I.transpose()).norm(), 1e-14);
    const Vector6 v = randomVector6();
    const Eigen::Vector3d w = v.head<3>();
    const Eigen::Vector3d v_com = v.tail<3>() + w.cross(com);
    EXPECT_NEAR(0.5 * v.dot(I * v), 0.5 * mass * v_com.squaredNorm() + 0.5 * w.dot(Ic * w), 1e-12);
    // Linear momentum m v_com; angular momentum about the origin c x m v_com + Ic w.
    const Vector6 h = I * v;
    EXPECT_LT((h.tail<3>() - mass * v_com).norm(), 1e-12);
    EXPECT_LT((h.head<3>() - (com.cross(mass * v_com) + Ic * w)).norm(), 1e-12);
  }
}

TEST(SpatialTest, SwapLinearAngularIsItsOwnInverse) {
  const Vector6 v = randomVector6();
  const Vector6 s = swapLinearAngular(v);
  EXPECT_EQ(s.head<3>(), v.tail<3>());
  EXPECT_EQ(s.tail<3>(), v.head<3>());
  EXPECT_EQ(swapLinearAngular(s), v);
  Matrix6N J = Matrix6N::Random();
  EXPECT_EQ(swapLinearAngular(swapLinearAngular(J)), J);
}

}  // namespace
}  // namespace samfov
