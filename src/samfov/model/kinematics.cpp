#include "samfov/model/kinematics.hpp"

#include "samfov/core/spatial.hpp"

namespace samfov {
namespace {

// World spatial motion vector (angular first, at W's origin) -> linear-first twist of the point
// p_W, in the axes R_W_f: [R^T (v_O + w x p); R^T w].
inline Vector6 toFrameTwist(const Vector6& m, const Eigen::Matrix3d& R_W_f,
                            const Eigen::Vector3d& p_W) {
  Vector6 out;
  const Eigen::Vector3d w = m.head<3>();
  out.head<3>() = R_W_f.transpose() * (m.tail<3>() + w.cross(p_W));
  out.tail<3>() = R_W_f.transpose() * w;
  return out;
}

// v x m (Featherstone's crm(v) m) without forming the 6x6 matrix; v = [w; u], m = [mw; mv].
inline Vector6 motionCross(const Vector6& v, const Vector6& m) {
  Vector6 out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

inline void placeBodies(const RobotModel& model, RobotData& data, const VectorN& q) {
  for (int i = 0; i < kDof; ++i) {
    const Body& body = model.bodies[i];
    const Eigen::Isometry3d T_W_parent =
        i == 0 ? Eigen::Isometry3d::Identity() : data.T_W_body[i - 1];
    Eigen::Isometry3d T_joint = Eigen::Isometry3d::Identity();
    T_joint.linear() = Eigen::AngleAxisd(q[i], body.axis).toRotationMatrix();
    data.T_W_body[i] = T_W_parent * body.T_parent_joint * T_joint;
    const Eigen::Matrix3d R = data.T_W_body[i].linear();
    const Eigen::Vector3d p = data.T_W_body[i].translation();
    const Eigen::Vector3d axis_W = R * body.axis;
    data.S[i].head<3>() = axis_W;
    data.S[i].tail<3>() = p.cross(axis_W);
    data.I[i] = spatialInertia(body.mass, data.T_W_body[i] * body.com,
                               R * body.inertia_com * R.transpose());
  }
}

}  // namespace

void forwardKinematics(const RobotModel& model, RobotData& data, const VectorN& q) noexcept {
  placeBodies(model, data, q);
  for (int i = 0; i < kDof; ++i) {
    data.v[i].setZero();
    data.Sdot[i].setZero();
  }
}

void forwardKinematics(const RobotModel& model, RobotData& data, const VectorN& q,
                       const VectorN& qd) noexcept {
  placeBodies(model, data, q);
  Vector6 v_parent = Vector6::Zero();
  for (int i = 0; i < kDof; ++i) {
    data.v[i] = v_parent + data.S[i] * qd[i];
    data.Sdot[i] = motionCross(data.v[i], data.S[i]);
    v_parent = data.v[i];
  }
}

Eigen::Isometry3d framePose(const RobotModel& model, const RobotData& data, int frame) noexcept {
  const Frame& f = model.frames[frame];
  if (f.body < 0) return f.T_body_frame;
  return data.T_W_body[f.body] * f.T_body_frame;
}

void frameBodyJacobian(const RobotModel& model, const RobotData& data, int frame,
                       Matrix6N& J) noexcept {
  J.setZero();
  const int body = model.frames[frame].body;
  const Eigen::Isometry3d T_W_f = framePose(model, data, frame);
  for (int j = 0; j <= body; ++j) {
    J.col(j) = toFrameTwist(data.S[j], T_W_f.linear(), T_W_f.translation());
  }
}

void frameBodyJacobianDot(const RobotModel& model, const RobotData& data, int frame,
                          Matrix6N& Jdot) noexcept {
  // J = X S with X the world-to-frame map; Xdot = -X crm(v_body), so column j of Jdot is
  // X (Sdot_j - crm(v_body) S_j) = X crm(v_j - v_body) S_j.
  Jdot.setZero();
  const int body = model.frames[frame].body;
  if (body < 0) return;
  const Eigen::Isometry3d T_W_f = framePose(model, data, frame);
  for (int j = 0; j <= body; ++j) {
    const Vector6 col = motionCross(data.v[j] - data.v[body], data.S[j]);
    Jdot.col(j) = toFrameTwist(col, T_W_f.linear(), T_W_f.translation());
  }
}

Vector6 frameBodyTwist(const RobotModel& model, const RobotData& data, int frame) noexcept {
  const int body = model.frames[frame].body;
  if (body < 0) return Vector6::Zero();
  const Eigen::Isometry3d T_W_f = framePose(model, data, frame);
  return toFrameTwist(data.v[body], T_W_f.linear(), T_W_f.translation());
}

Vector6 bodyPoseError(const Eigen::Isometry3d& T_W_current,
                      const Eigen::Isometry3d& T_W_target) noexcept {
  const Eigen::Isometry3d T = T_W_current.inverse() * T_W_target;
  Vector6 e;
  e.head<3>() = T.translation();
  const Eigen::AngleAxisd aa(T.linear());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace samfov
