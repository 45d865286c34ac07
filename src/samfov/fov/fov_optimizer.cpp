#include "samfov/fov/fov_optimizer.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

namespace samfov::fov {
namespace {

ArmPredictorOptions predictorOptions(const FovConfig& c) {
  ArmPredictorOptions o;
  o.max_step_rad = c.predictor_step_rad;
  o.limit_margin_rad = c.joint_limit_margin_rad;
  return o;
}

/// Smooth residuals at yaw psi, the arm interpolated inside the grid.
struct YawResiduals {
  std::function<bool(double, VectorN*)> arm;
  ViewObjective* objective;
  double psi_reference;

  bool operator()(double const* const* parameters, double* residuals) const {
    VectorN q;
    if (!arm(parameters[0][0], &q)) return false;
    objective->residuals(q, psi_reference, residuals);
    return true;
  }
};

}  // namespace

const char* toString(FovStatus status) {
  switch (status) {
    case FovStatus::kOk:
      return "ok";
    case FovStatus::kAlreadyOptimal:
      return "already_optimal";
    case FovStatus::kInfeasible:
      return "infeasible";
    case FovStatus::kNoTarget:
      return "no_target";
  }
  return "unknown";
}

FovOptimizer::FovOptimizer(const RobotModel& model, const CameraModel& camera,
                           const FovConfig& config)
    : config_(config),
      predictor_(model, predictorOptions(config)),
      objective_(model, camera, config) {}

FovOptimizer::~FovOptimizer() = default;

std::vector<SweepSample> FovOptimizer::continuation(const VectorN& q, double step,
                                                    int* predictions) {
  const RobotModel& model = objective_.model();
  const double lo = std::max(config_.yaw_min_rad, model.bodies[0].limits.lower);
  const double hi = std::min(config_.yaw_max_rad, model.bodies[0].limits.upper);
  const int count = std::max(2, static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1);
  std::vector<SweepSample> samples(count);
  for (int i = 0; i < count; ++i) {
    samples[i].psi = (i == count - 1) ? hi : lo + i * step;
  }
  predictor_.reset(q);
  const double psi0 = q[0];
  // Upwards from the current yaw, then downwards; each sample continues from its neighbour.
  for (int direction : {+1, -1}) {
    VectorN q_prev = q;
    for (int j = 0; j < count; ++j) {
      const int i = direction > 0 ? j : count - 1 - j;
      SweepSample& s = samples[i];
      if ((direction > 0) != (s.psi >= psi0)) continue;
      ++*predictions;
      const ArmPrediction p = predictor_.predictFrom(q_prev, s.psi);
      if (!p.ok()) break;  // this sample and every one beyond it are out of reach
      if (!predictor_.flowDirection(p.q, &s.dq_dpsi)) break;
      s.feasible = true;
      s.q = p.q;
      q_prev = p.q;
    }
  }
  return samples;
}

ArmPrediction FovOptimizer::interpolate(const std::vector<SweepSample>& grid, double psi) {
  const int n = static_cast<int>(grid.size());
  int j = 0;
  while (j + 2 < n && grid[j + 1].psi < psi) ++j;
  const SweepSample &a = grid[j], &b = grid[j + 1];
  if (a.feasible && b.feasible) {
    const double h = b.psi - a.psi, t = (psi - a.psi) / h, t2 = t * t, t3 = t2 * t;
    VectorN q = (2 * t3 - 3 * t2 + 1) * a.q + (t3 - 2 * t2 + t) * h * a.dq_dpsi +
                (-2 * t3 + 3 * t2) * b.q + (t3 - t2) * h * b.dq_dpsi;
    q[0] = psi;
    return predictor_.hold(q);
  }
  if (a.feasible) return predictor_.predictFrom(a.q, psi);
  if (b.feasible) return predictor_.predictFrom(b.q, psi);
  return ArmPrediction{};
}

std::vector<SweepSample> FovOptimizer::sweep(const VectorN& q, const ViewTargets& targets,
                                             double step_rad) {
  objective_.setTargets(targets);
  int predictions = 0;
  std::vector<SweepSample> samples = continuation(q, step_rad, &predictions);
  ViewEvaluation view;
  for (SweepSample& s : samples) {
    if (!s.feasible) continue;
    objective_.evaluate(s.q, q[0], &view, false);
    s.score = view.score;
    s.terms = view.terms;
  }
  return samples;
}

FovResult FovOptimizer::solve(const VectorN& q, const ViewTargets& targets,
                              std::optional<double> incumbent) {
  const auto t0 = std::chrono::steady_clock::now();
  const long evaluations0 = objective_.evaluationCount();
  FovResult result;
  result.psi_star = q[0];
  result.q_star = q;
  result.psi_incumbent = incumbent.value_or(q[0]);
  objective_.setTargets(targets);
  auto finish = [&](FovResult& r) {
    r.evaluations = static_cast<int>(objective_.evaluationCount() - evaluations0);
    r.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const double psi0 = q[0];
  objective_.evaluate(q, psi0, &result.view_current);
  result.view_star = result.view_current;
  result.score_incumbent = result.view_current.score;
  if (objective_.features().empty()) {
    result.status = FovStatus::kNoTarget;
    return finish(result);
  }

  // 1. Coarse grid by continuation.
  const RobotModel& model = objective_.model();
  const double lo = std::max(config_.yaw_min_rad, model.bodies[0].limits.lower);
  const double hi = std::min(config_.yaw_max_rad, model.bodies[0].limits.upper);
  const double spacing = (hi - lo) / std::max(1, config_.grid_samples - 1);
  std::vector<SweepSample> grid = continuation(q, spacing, &result.predictions);
  ViewEvaluation view;
  bool any_feasible = false;
  result.feasible_lower = result.feasible_upper = psi0;
  for (SweepSample& s : grid) {
    if (!s.feasible) continue;
    any_feasible = true;
    objective_.evaluate(s.q, psi0, &view, false);
    s.score = view.score;
    result.feasible_lower = std::min(result.feasible_lower, s.psi);
    result.feasible_upper = std::max(result.feasible_upper, s.psi);
  }
  predictor_.reset(q);
  const ArmPrediction at_current = predictor_.predict(psi0);
  ++result.predictions;
  if (!any_feasible && !at_current.ok()) {
    result.status = FovStatus::kInfeasible;
    return finish(result);
  }

  // 2. Candidates: the grid's local maxima, best first, then the current yaw.
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(grid.size()); ++i) {
    if (!grid[i].feasible) continue;
    const bool left_ok = i == 0 || !grid[i - 1].feasible || grid[i - 1].score <= grid[i].score;
    const bool right_ok = i + 1 == static_cast<int>(grid.size()) || !grid[i + 1].feasible ||
                          grid[i + 1].score < grid[i].score;
    if (left_ok && right_ok) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return grid[a].score > grid[b].score; });
  if (static_cast<int>(order.size()) > config_.refine_candidates)
    order.resize(std::max(1, config_.refine_candidates));

  double best_psi = psi0, best_score = result.view_current.score;
  VectorN best_q = q;
  for (int i : order) {
    if (grid[i].score > best_score) {
      best_score = grid[i].score;
      best_psi = grid[i].psi;
      best_q = grid[i].q;
    }
  }

  // 3. Around each candidate: a scan over its two grid cells, then Ceres on the smooth
  //    residuals around the best scan sample.
  const int n = static_cast<int>(grid.size());
  for (int i : order) {
    const SweepSample& g = grid[i];
    const double scan_lo = (i > 0 && grid[i - 1].feasible) ? grid[i - 1].psi : g.psi;
    const double scan_hi = (i + 1 < n && grid[i + 1].feasible) ? grid[i + 1].psi : g.psi;
    double cand_psi = g.psi, cand_score = g.score;
    VectorN cand_q = g.q;
    const int steps = static_cast<int>(std::ceil((scan_hi - scan_lo) / config_.fine_step_rad));
    for (int k = 1; k < steps; ++k) {
      const double psi = scan_lo + (scan_hi - scan_lo) * k / steps;
      ++result.predictions;
      const ArmPrediction p = interpolate(grid, psi);
      if (!p.ok()) continue;
      objective_.evaluate(p.q, psi0, &view, false);
      if (view.score > cand_score) {
        cand_score = view.score;
        cand_psi = psi;
        cand_q = p.q;
      }
    }
    if (config_.refine_max_iterations > 0) {
      // Keep the finite-difference probe inside the feasible range (a probe past the base limit
      // would fail the prediction).
      constexpr double kInside = 1e-4;  // rad
      const double step = (scan_hi - scan_lo) / std::max(1, steps);
      const double lower = std::max(std::max(cand_psi - step, scan_lo), lo + kInside);
      const double upper = std::min(std::min(cand_psi + step, scan_hi), hi - kInside);
      double psi = std::min(std::max(cand_psi, lower), upper);
      if (upper > lower) {
        auto arm = [&](double x, VectorN* q_out) {
          ++result.predictions;
          const ArmPrediction p = interpolate(grid, x);
          *q_out = p.q;
          return p.ok();
        };
        ceres::Problem problem;
        auto* cost = new ceres::DynamicNumericDiffCostFunction<YawResiduals, ceres::CENTRAL>(
            new YawResiduals{arm, &objective_, psi0});
        cost->AddParameterBlock(1);
        cost->SetNumResiduals(objective_.residualCount());
        problem.AddResidualBlock(cost, nullptr, &psi);
        problem.SetParameterLowerBound(&psi, 0, lower);
        problem.SetParameterUpperBound(&psi, 0, upper);
        ceres::Solver::Options options;
        options.linear_solver_type = ceres::DENSE_QR;
        options.max_num_iterations = config_.refine_max_iterations;
        options.function_tolerance = 1e-8;
        options.gradient_tolerance = 1e-12;
        options.parameter_tolerance = 1e-6;
        options.num_threads = 1;
        options.logging_type = ceres::SILENT;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        if (std::isfinite(psi) && psi != cand_psi) {
          ++result.predictions;
          const ArmPrediction p = interpolate(grid, psi);
          if (p.ok()) {
            objective_.evaluate(p.q, psi0, &view, false);
            if (view.score > cand_score) {
              cand_score = view.score;
              cand_psi = psi;
              cand_q = p.q;
            }
          }
        }
      }
    }
    if (cand_score > best_score) {
      best_score = cand_score;
      best_psi = cand_psi;
      best_q = cand_q;
    }
  }
  result.best_unhysteresed_psi = best_psi;

  // 4. Hysteresis against the incumbent yaw.
  ViewEvaluation incumbent_view = result.view_current;
  bool incumbent_ok = true;
  VectorN q_incumbent = q;
  if (result.psi_incumbent != psi0) {
    predictor_.reset(q);
    const ArmPrediction p = predictor_.predict(result.psi_incumbent);
    ++result.predictions;
    incumbent_ok = p.ok();
    if (incumbent_ok) {
      q_incumbent = p.q;
      objective_.evaluate(p.q, psi0, &incumbent_view, false, false);
    }
  } else {
    incumbent_ok = at_current.ok();
    objective_.evaluate(q, psi0, &incumbent_view, false, false);
  }
  result.score_incumbent = incumbent_view.score;
  const bool keep = incumbent_ok && (best_score < incumbent_view.score + config_.hysteresis ||
                                     std::abs(best_psi - result.psi_incumbent) < 1e-3);
  if (keep) {
    result.status = FovStatus::kAlreadyOptimal;
    result.psi_star = result.psi_incumbent;
    result.q_star = q_incumbent;
    objective_.evaluate(q_incumbent, psi0, &result.view_star);
  } else {
    result.status = FovStatus::kOk;
    result.psi_star = best_psi;
    result.q_star = best_q;
    objective_.evaluate(best_q, psi0, &result.view_star);
  }
  return finish(result);
}

}  // namespace samfov::fov
