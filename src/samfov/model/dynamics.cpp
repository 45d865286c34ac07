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

// v x* f (Featherstone's crf(v) f) without forming the 6x6 matrix; v = [w; u], f = [n; g].
inline Vector6 forceCross(const Vector6& v, const Vector6& f) {
  Vector6 out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

// w x each column of M: skew(w) * M without the multiplications by zero.
inline Eigen::Matrix3d crossColumns(const Eigen::Vector3d& w, const Eigen::Matrix3d& M) {
  Eigen::Matrix3d out;
  for (int k = 0; k < 3; ++k) out.col(k) = w.cross(M.col(k));
  return out;
}

// crf(v) I for a rigid-body spatial inertia I = [A, m [c]x; -m [c]x, m 1] (spatialInertia), by
// blocks with crf(v) = [[w]x, [u]x; 0, [w]x]:
//   crf(v) I = [[w]x A - [u]x m[c]x, [w]x m[c]x + m [u]x; -[w]x m[c]x, m [w]x].
inline Matrix6 forceCrossInertia(const Vector6& v, const Matrix6& I) {
  const Eigen::Vector3d w = v.head<3>();
  const Eigen::Vector3d u = v.tail<3>();
  const double mass = I(5, 5);
  const Eigen::Matrix3d mcx = I.topRightCorner<3, 3>();
  const Eigen::Matrix3d w_mcx = crossColumns(w, mcx);
  Matrix6 X;
  X.topLeftCorner<3, 3>() = crossColumns(w, I.topLeftCorner<3, 3>()) - crossColumns(u, mcx);
  X.topRightCorner<3, 3>() = w_mcx + mass * skew(u);
  X.bottomLeftCorner<3, 3>() = -w_mcx;
  X.bottomRightCorner<3, 3>() = mass * skew(w);
  return X;
}

// Echeandia & Wensing 2021, Alg. 1, for a serial chain in world-frame spatial quantities.
// With X_i = crf(v_i) I_i and I_i symmetric, -I_i crm(v_i) = X_i^T, so
//   B_i = 1/2 [X_i + X_i^T + icrf(I_i v_i)],
// and since icrf is linear, the subtree sum is Bc_b = 1/2 [Xc_b + Xc_b^T + icrf(hc_b)] with
// Xc_b, hc_b the sums of X_i, I_i v_i over i >= b. icrf(h)^T = -icrf(h) and icrf(h) S = crf(S) h
// give Bc_b S = P + Q and Bc_b^T S = P - Q with P = 1/2 (Xc_b + Xc_b^T) S, Q = 1/2 crf(S) hc_b.
// Then for a <= b:
//   C_ab = S_a . (Ic_b Sdot_b + Bc_b S_b),   C_ba = (Ic_b S_b) . Sdot_a + (Bc_b^T S_b) . S_a,
// so only matrix-vector products per body and 6-vector dot products per pair remain.
inline void coriolisFromKinematics(RobotData& data) {
  Matrix6 Xc = Matrix6::Zero();
  Vector6 hc = Vector6::Zero();
  for (int b = kDof - 1; b >= 0; --b) {
    Xc += forceCrossInertia(data.v[b], data.I[b]);
    hc.noalias() += data.I[b] * data.v[b];
    const Vector6& S = data.S[b];
    const Matrix6 Xc_sym = Xc + Xc.transpose();
    Vector6 P;
    P.noalias() = 0.5 * Xc_sym * S;
    const Vector6 Q = 0.5 * forceCross(S, hc);
    Vector6 F_col;  // Ic_b Sdot_b + Bc_b S_b: column b above the diagonal
    F_col.noalias() = data.Ic[b] * data.Sdot[b];
    F_col += P + Q;
    Vector6 IcS;  // Ic_b S_b
    IcS.noalias() = data.Ic[b] * S;
    const Vector6 BcT_S = P - Q;
    for (int a = 0; a <= b; ++a) {
      data.C(a, b) = data.S[a].dot(F_col);
      if (a != b) data.C(b, a) = IcS.dot(data.Sdot[a]) + BcT_S.dot(data.S[a]);
    }
  }
}

}  // namespace

const MatrixN& computeMassMatrix(const RobotModel& model, RobotData& data,
                                 const VectorN& q) noexcept {
  forwardKinematics(model, data, q);
  compositeInertias(data);
  massMatrixFromComposite(data);
  return data.M;
}

const VectorN& rnea(const RobotModel& model, RobotData& data, const VectorN& q, const VectorN& qd,
                    const VectorN& qdd) noexcept {
  forwardKinematics(model, data, q, qd);
  Vector6 a_parent = gravityAcceleration(model);
  for (int i = 0; i < kDof; ++i) {
    data.a[i] = a_parent + data.S[i] * qdd[i] + data.Sdot[i] * qd[i];
    const Vector6 h = data.I[i] * data.v[i];
    data.f[i].noalias() = data.I[i] * data.a[i];
    data.f[i] += forceCross(data.v[i], h);
    a_parent = data.a[i];
  }
  for (int i = kDof - 1; i >= 0; --i) {
    data.tau[i] = data.S[i].dot(data.f[i]);
    if (i > 0) data.f[i - 1] += data.f[i];
  }
  return data.tau;
}

const VectorN& computeGravity(const RobotModel& model, RobotData& data, const VectorN& q) noexcept {
  forwardKinematics(model, data, q);
  compositeInertias(data);
  gravityFromComposite(model, data);
  return data.g;
}

const MatrixN& computeCoriolisMatrix(const RobotModel& model, RobotData& data, const VectorN& q,
                                     const VectorN& qd) noexcept {
  forwardKinematics(model, data, q, qd);
  compositeInertias(data);
  coriolisFromKinematics(data);
  return data.C;
}

void computeAllTerms(const RobotModel& model, RobotData& data, const VectorN& q,
                     const VectorN& qd) noexcept {
  forwardKinematics(model, data, q, qd);
  compositeInertias(data);
  massMatrixFromComposite(data);
  gravityFromComposite(model, data);
  coriolisFromKinematics(data);
}

double mechanicalEnergy(const RobotModel& model, RobotData& data, const VectorN& q,
                        const VectorN& qd) noexcept {
  computeMassMatrix(model, data, q);
  double potential = 0.0;
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d com_W = data.T_W_body[i] * model.bodies[i].com;
    potential -= model.bodies[i].mass * model.gravity_W.dot(com_W);
  }
  return 0.5 * qd.dot(data.M * qd) + potential;
}

}  // namespace samfov
