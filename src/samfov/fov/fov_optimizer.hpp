#pragma once
/// @file
/// The FoV optimizer: the base yaw psi* that gives cam0 the best view of the targets while the
/// controller holds the tool tip (ViewObjective), with the arm configuration it predicts there
/// (ArmPredictor).
///
/// The landscape is not convex (occlusions switch on and off, the joystick mapping turns with
/// the yaw), so: a coarse grid over the feasible yaw range with the full objective (Bullet ray
/// tests included), reached by continuation of the arm predictor from the current yaw outwards
/// (a grid yaw is infeasible once the arm cannot follow, and so is every yaw beyond it). Around
/// the best few grid local maxima, a scan at fine_step over the two neighbouring cells (the
/// `hidden` term steps where a sight line crosses a link, which no gradient sees), with the arm
/// interpolated between the grid's predictions (cubic Hermite in q and dq/dpsi, then the held-pose
/// corrector); then a Ceres refinement (psi the one parameter, bounded to +-fine_step around the
/// best scan sample, the predictor inside) on the smooth residuals. A refined yaw is kept only
/// if the full objective agrees that it is better. Hysteresis: the yaw moves only if psi* beats
/// the incumbent yaw (the current target, else the current yaw) by FovConfig::hysteresis.
///
/// Single-threaded and deterministic: the same inputs give the same psi*, bit for bit. Call
/// solve() from a 10 Hz loop; it allocates (features, Ceres), so keep it off the 1 kHz thread.

#include <optional>
#include <vector>

#include "samfov/fov/arm_predictor.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/fov/view_objective.hpp"
#include "samfov/fov/view_targets.hpp"

namespace samfov::fov {

enum class FovStatus {
  kOk,              // psi* differs from the incumbent and beats it by the hysteresis margin
  kAlreadyOptimal,  // the incumbent is within the hysteresis margin of the best: keep it
  kInfeasible,      // no yaw (not even the current one) keeps the tool with the arm in limits
  kNoTarget,        // nothing to look at
};
const char* toString(FovStatus status);

struct SweepSample {
  double psi = 0.0;
  bool feasible = false;
  double score = 0.0;
  ViewTerms terms;
  VectorN q = VectorN::Zero();        // the predicted configuration
  VectorN dq_dpsi = VectorN::Zero();  // the predictor's flow there (for interpolation)
};

struct FovResult {
  FovStatus status = FovStatus::kNoTarget;
  double psi_star = 0.0;
  VectorN q_star = VectorN::Zero();
  ViewEvaluation view_star;     // at psi*
  ViewEvaluation view_current;  // at the current yaw and configuration
  double psi_incumbent = 0.0;   // the yaw the hysteresis compared against
  double score_incumbent = 0.0;
  double best_unhysteresed_psi = 0.0;  // the optimum before hysteresis
  double feasible_lower = 0.0;         // feasible yaw interval found by the continuation
  double feasible_upper = 0.0;
  int evaluations = 0;  // objective evaluations (full and residual-only)
  int predictions = 0;  // arm predictor calls
  double solve_ms = 0.0;
};

class FovOptimizer {
 public:
  FovOptimizer(const RobotModel& model, const CameraModel& camera, const FovConfig& config);
  ~FovOptimizer();

  /// Best yaw for the targets from configuration q. `incumbent`: the yaw target in force (for
  /// the hysteresis); unset: q[0].
  FovResult solve(const VectorN& q, const ViewTargets& targets,
                  std::optional<double> incumbent = std::nullopt);

  /// The full objective every `step_rad` over the feasible range (continuation from q), for
  /// plots and brute-force checks. Infeasible samples have feasible = false.
  std::vector<SweepSample> sweep(const VectorN& q, const ViewTargets& targets, double step_rad);

  ViewObjective& objective() { return objective_; }
  ArmPredictor& predictor() { return predictor_; }
  const FovConfig& config() const { return config_; }

 private:
  /// Yaws in [lo, hi] spaced by `step` (lo and hi included), each predicted by continuation
  /// from q; returns them sorted with feasibility.
  std::vector<SweepSample> continuation(const VectorN& q, double step, int* predictions);
  /// The predicted configuration at psi inside the grid (Hermite between the two feasible
  /// samples around it, then the corrector; RK4 from the one feasible neighbour otherwise).
  ArmPrediction interpolate(const std::vector<SweepSample>& grid, double psi);

  FovConfig config_;
  ArmPredictor predictor_;
  ViewObjective objective_;
};

}  // namespace samfov::fov
