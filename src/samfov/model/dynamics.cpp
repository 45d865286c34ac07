#include "samfov/model/dynamics.hpp"

#include "samfov/core/spatial.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {
namespace {

// Spatial acceleration of the world that stands in for gravity (Featherstone's trick).
inline Vector6 gravityAcceleration(const RobotModel& model) {
  Vector6 a0;
  a0.head<3>().setZero();
  a0.tail<3>() = -model.gravity_W;
  return a0;
}

inline void compositeInertias(RobotData& data) {
  data.Ic[kDof - 1] = data.I[kDof - 1];
  for (int i = kDof - 2; i >= 0; --i) data.Ic[i] = data.I[i] + data.Ic[i + 1];
}

inline void massMatrixFromComposite(RobotData& data) {
  for (int j = 0; j < kDof; ++j) {
    const Vector6 F = data.Ic[j] * data.S[j];
    for (int i = 0; i <= j; ++i) {
      data.M(i, j) = data.S[i].dot(F);
      data.M(j, i) = data.M(i, j);
    }
  }
}

inline void gravityFromComposite(const RobotModel& model, RobotData& data) {
  const Vector6 a0 = gravityAcceleration(model);
  for (int i = 0; i < kDof; ++i) data.g[i] = data.S[i].dot(data.Ic[i] * a0);
}

// Echeandia & Wensing 2021, Alg. 1, for a serial chain in world-frame spatial quantities.
inline void coriolisFromKinematics(RobotData& data) {
  for (int i = 0; i < kDof; ++i) {
    const Vector6 h = data.I[i] * data.v[i];
    data.B[i] = 0.5 * (crf(data.v[i]) * data.I[i] - data.I[i] * crm(data.v[i]) + icrf(h));
  }
  data.Bc[kDof - 1] = data.B[kDof - 1];
  for (int i = kDof - 2; i >= 0; --i) data.Bc[i] = data.B[i] + data.Bc[i + 1];
  for (int b = 0; b < kDof; ++b) {
    const Vector6 F1 = data.Ic[b] * data.Sdot[b] + data.Bc[b] * data.S[b];
    for (int a = 0; a <= b; ++a) {
      data.C(a, b) = data.S[a].dot(F1);
      if (a != b) {
        data.C(b, a) = data.S[b].dot(data.Ic[b] * data.Sdot[a] + data.Bc[b] * data.S[a]);
      }
    }
  }
}

}  // namespace

const MatrixN& computeMassMatrix(const RobotModel& model, RobotData& data, const VectorN& q) {
  forwardKinematics(model, data, q);
  compositeInertias(data);
  massMatrixFromComposite(data);
  return data.M;
}

const VectorN& rnea(const RobotModel& model, RobotData& data, const VectorN& q, const VectorN& qd,
                    const VectorN& qdd) {
  forwardKinematics(model, data, q, qd);
  Vector6 a_parent = gravityAcceleration(model);
  for (int i = 0; i < kDof; ++i) {
    data.a[i] = a_parent + data.S[i] * qdd[i] + data.Sdot[i] * qd[i];
    const Vector6 h = data.I[i] * data.v[i];
    data.f[i] = data.I[i] * data.a[i] + crf(data.v[i]) * h;
    a_parent = data.a[i];
  }
  for (int i = kDof - 1; i >= 0; --i) {
    data.tau[i] = data.S[i].dot(data.f[i]);
    if (i > 0) data.f[i - 1] += data.f[i];
  }
  return data.tau;
}

const VectorN& computeGravity(const RobotModel& model, RobotData& data, const VectorN& q) {
  forwardKinematics(model, data, q);
  compositeInertias(data);
  gravityFromComposite(model, data);
  return data.g;
}

const MatrixN& computeCoriolisMatrix(const RobotModel& model, RobotData& data, const VectorN& q,
                                     const VectorN& qd) {
  forwardKinematics(model, data, q, qd);
  compositeInertias(data);
  coriolisFromKinematics(data);
  return data.C;
}

void computeAllTerms(const RobotModel& model, RobotData& data, const VectorN& q,
                     const VectorN& qd) {
  forwardKinematics(model, data, q, qd);
  compositeInertias(data);
  massMatrixFromComposite(data);
  gravityFromComposite(model, data);
  coriolisFromKinematics(data);
}

double mechanicalEnergy(const RobotModel& model, RobotData& data, const VectorN& q,
                        const VectorN& qd) {
  computeMassMatrix(model, data, q);
  double potential = 0.0;
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d com_W = data.T_W_body[i] * model.bodies[i].com;
    potential -= model.bodies[i].mass * model.gravity_W.dot(com_W);
  }
  return 0.5 * qd.dot(data.M * qd) + potential;
}

}  // namespace samfov
