#include "samfov/control/control_internal.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/model/dynamics.hpp"

namespace samfov::control_internal {

bool referencesFinite(const TaskReferences& r) {
  return r.T_W_Ed.matrix().allFinite() && r.V_d.allFinite() && r.Vdot_d.allFinite() &&
         std::isfinite(r.yaw_d) && std::isfinite(r.yaw_rate_d) && std::isfinite(r.yaw_accel_d);
}

namespace {

// Largest s in [0, 1] with |base + s d| <= limit on the checked rows; -1 if base itself violates.
double largestFeasibleScale(const VectorN& base, const VectorN& d, const VectorN& limits,
                            int first_row) {
  double s = 1.0;
  for (int j = first_row; j < kDof; ++j) {
    const double L = limits[j];
    if (std::abs(base[j]) > L) return -1.0;
    if (d[j] > 0.0) {
      s = std::min(s, (L - base[j]) / d[j]);
    } else if (d[j] < 0.0) {
      s = std::min(s, (L + base[j]) / -d[j]);
    }
  }
  return std::max(s, 0.0);
}

}  // namespace

bool priorityScales(const VectorN& fixed, const VectorN* tau_task, int count, const VectorN& limits,
                    int first_row, double* scales) {
  // Try, from the lowest priority up, keeping all higher tasks at full scale.
  for (int k = count - 1; k >= 0; --k) {
    VectorN base = fixed;
    for (int i = 0; i < k; ++i) base += tau_task[i];
    const double s = largestFeasibleScale(base, tau_task[k], limits, first_row);
    if (s >= 0.0) {
      for (int i = 0; i < k; ++i) scales[i] = 1.0;
      scales[k] = s;
      for (int i = k + 1; i < count; ++i) scales[i] = 0.0;
      return true;
    }
  }
  for (int i = 0; i < count; ++i) scales[i] = 0.0;
  return false;
}

bool clipToLimits(const VectorN& limits, VectorN& tau) {
  bool clipped = false;
  for (int j = 0; j < kDof; ++j) {
    if (std::abs(tau[j]) > limits[j]) {
      tau[j] = std::clamp(tau[j], -limits[j], limits[j]);
      clipped = true;
    }
  }
  return clipped;
}

VectorN safeTorque(const RobotModel& model, RobotData& data, const RobotState& state,
                   const VectorN& damping, const VectorN& last_gravity) {
  VectorN tau = last_gravity;
  if (state.q.allFinite()) tau = computeGravity(model, data, state.q);
  if (!tau.allFinite()) tau.setZero();
  for (int j = 0; j < kDof; ++j) {
    if (std::isfinite(state.qd[j])) tau[j] -= damping[j] * state.qd[j];
  }
  return tau;
}

}  // namespace samfov::control_internal
