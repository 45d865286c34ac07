// FoV optimizer: the solve (prediction included) against its brute-force peer (the same
// objective every 0.1 deg), and the parts: one arm prediction step, one objective evaluation.
#include <benchmark/benchmark.h>

#include "samfov/fov/fov_optimizer.hpp"
#include "unit/fov/fov_test_util.hpp"

namespace samfov::fov {
namespace {

struct Fixture {
  FovOptimizer optimizer{test::samModel(), test::cam0(), test::defaultFovConfig()};
  ViewTargets targets = targetsFromScene(test::defaultScene());
  VectorN q = test::startQ();
};

void BM_FovSolve(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) benchmark::DoNotOptimize(f.optimizer.solve(f.q, f.targets).psi_star);
}
BENCHMARK(BM_FovSolve)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_FovBruteForce01Deg(benchmark::State& state) {
  Fixture f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.optimizer.sweep(f.q, f.targets, 0.1 * M_PI / 180.0).size());
  }
}
BENCHMARK(BM_FovBruteForce01Deg)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

void BM_ArmPredict10Deg(benchmark::State& state) {
  ArmPredictor predictor(test::samModel());
  predictor.reset(test::startQ());
  for (auto _ : state) benchmark::DoNotOptimize(predictor.predict(0.18).q[1]);
}
BENCHMARK(BM_ArmPredict10Deg)->Unit(benchmark::kMicrosecond);

void BM_ViewEvaluate(benchmark::State& state) {
  ViewObjective objective(test::samModel(), test::cam0(), test::defaultFovConfig());
  objective.setTargets(targetsFromScene(test::defaultScene()));
  ViewEvaluation view;
  const bool exact = state.range(0) != 0;
  for (auto _ : state) {
    objective.evaluate(test::startQ(), 0.0, &view, exact);
    benchmark::DoNotOptimize(view.score);
  }
}
BENCHMARK(BM_ViewEvaluate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace samfov::fov

BENCHMARK_MAIN();
