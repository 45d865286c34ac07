#pragma once
/// @file
/// Helpers shared by the controllers (not part of the public API): finiteness checks, the
/// priority saturation and the safe command. Allocation-free, never throw.

#include "samfov/control/robot_interface.hpp"
#include "samfov/control/task_references.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov::control_internal {

bool referencesFinite(const TaskReferences& references);

/// Priority saturation. tau = fixed + sum_i s_i tau_task[i], i = 0 (highest) .. count-1. Finds the
/// largest scales, lowest priority first: s_{count-1} in [0, 1] is reduced until the limits hold;
/// if they cannot hold with it at 0, it stays 0 and the next higher task is scaled, and so on.
/// Rows below `first_row` are not checked (the velocity base's admittance input). Returns false
/// if even all-zero scales violate a limit (clipping is then needed).
bool priorityScales(const VectorN& fixed, const VectorN* tau_task, int count, const VectorN& limits,
                    int first_row, double* scales);
inline bool priorityScales(const VectorN& fixed, const VectorN (&tau_task)[3],
                           const VectorN& limits, int first_row, double (&scales)[3]) {
  return priorityScales(fixed, tau_task, 3, limits, first_row, scales);
}

/// Clips joint by joint to [-limits, limits]; returns true if any joint was clipped.
bool clipToLimits(const VectorN& limits, VectorN& tau);

/// Gravity compensation plus joint damping, g(q) - D qd. A non-finite q falls back to
/// `last_gravity`; non-finite qd entries contribute no damping.
VectorN safeTorque(const RobotModel& model, RobotData& data, const RobotState& state,
                   const VectorN& damping, const VectorN& last_gravity);

}  // namespace samfov::control_internal
