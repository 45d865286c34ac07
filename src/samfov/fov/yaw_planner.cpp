#include "samfov/fov/yaw_planner.hpp"

#include <cmath>

namespace samfov::fov {

FovYawPlanner::FovYawPlanner(const RobotModel& model, const CameraModel& camera,
                             const FovConfig& config, const ShaperGains& shaper, double rate_hz)
    : optimizer_(model, camera, config),
      generator_(model, shaper),
      period_s_(rate_hz > 0.0 ? 1.0 / rate_hz : 0.1) {}

void FovYawPlanner::reset(const VectorN& q) {
  generator_.reset(q);
  planned_ = false;
  target_changes_ = 0;
  plans_ = 0;
  last_.reset();
}

bool FovYawPlanner::update(double t, const VectorN& q, const ViewTargets& targets) {
  if (planned_ && t + 1e-12 < next_plan_t_) return false;
  planned_ = true;
  next_plan_t_ = t + period_s_;
  ++plans_;
  last_ = optimizer_.solve(q, targets, generator_.target());
  if (last_->status == FovStatus::kOk) {
    const double before = generator_.target();
    const double after = generator_.setTarget(last_->psi_star, q);
    if (std::abs(after - before) > 1e-9) ++target_changes_;
  }
  return true;
}

}  // namespace samfov::fov
