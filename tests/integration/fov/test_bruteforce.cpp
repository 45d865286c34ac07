// Optimality and speed of the solver against a 0.1 deg brute-force grid of the same objective,
// on random scenes and states (box pose, start configuration, joystick frame). CI runs
// SAMFOV_FOV_SCENES (default 20) cases; tools/fov_campaign.sh runs 200.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

#include "random_scenes.hpp"
#include "samfov/fov/fov_optimizer.hpp"

namespace samfov::fov {
namespace {

TEST(FovBruteForce, SolverFindsTheBruteForceOptimumAtAFractionOfItsCost) {
  const char* env = std::getenv("SAMFOV_FOV_SCENES");
  const int n = env ? std::max(1, std::atoi(env)) : 20;
  std::mt19937 rng(1);
  std::vector<double> solve_ms, brute_ms, error_deg, score_gap;
  int within = 0;
  for (int i = 0; i < n; ++i) {
    const test::RandomFovCase c = test::randomFovCase(rng);
    FovConfig config = test::defaultFovConfig();
    config.joystick_frame = c.joystick;
    FovOptimizer optimizer(test::samModel(), test::cam0(), config);
    const ViewTargets targets = targetsFromScene(c.scene);
    const FovResult r = optimizer.solve(c.q, targets);
    ASSERT_TRUE(r.status == FovStatus::kOk || r.status == FovStatus::kAlreadyOptimal) << i;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<SweepSample> sweep = optimizer.sweep(c.q, targets, 0.1 * M_PI / 180.0);
    brute_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    solve_ms.push_back(r.solve_ms);
    double best = -1e300, best_psi = 0.0, solver_score = -1e300;
    for (const SweepSample& s : sweep) {
      if (s.feasible && s.score > best) {
        best = s.score;
        best_psi = s.psi;
      }
    }
    // The solver's optimum before hysteresis (the brute force knows no incumbent), scored on
    // the same objective.
    const double psi = r.best_unhysteresed_psi;
    const double err = std::abs(psi - best_psi) * 180.0 / M_PI;
    for (const SweepSample& s : sweep) {
      if (s.feasible && std::abs(s.psi - psi) < 0.05 * M_PI / 180.0) solver_score = s.score;
    }
    error_deg.push_back(err);
    score_gap.push_back(best - solver_score);
    within += err <= 0.5;
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double worst = *std::max_element(error_deg.begin(), error_deg.end());
  const double speedup = median(brute_ms) / median(solve_ms);
  std::cout << "fov brute force: " << within << "/" << n << " within 0.5 deg, worst " << worst
            << " deg, worst score gap " << *std::max_element(score_gap.begin(), score_gap.end())
            << "; median solve " << median(solve_ms) << " ms, brute force " << median(brute_ms)
            << " ms (" << speedup << "x)\n";
  // Measured on 200 cases: 197 within 0.5 deg (98.5 %), 26x; the misses are narrow plateaus of
  // the step-valued `hidden` term between grid samples that are not local maxima of the grid.
  // On the CI sample of 20: 19 within 0.5 deg, 26x.
  EXPECT_GE(within, static_cast<int>(std::ceil(0.85 * n)));
  EXPECT_GE(speedup, 15.0);
}

}  // namespace
}  // namespace samfov::fov
