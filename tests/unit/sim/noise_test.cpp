// Measurement noise on read(): Gaussian statistics, independence from the truth, determinism.

#include <gtest/gtest.h>

#include <cmath>

#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

SimParams noisyParams(std::uint64_t seed) {
  SimParams params;
  params.q_noise_std_rad = 1e-3;
  params.qd_noise_std_rad_s = 2e-2;
  params.noise_seed = seed;
  return params;
}

// The arm hangs still in zero gravity, so every deviation of read() from the truth is noise.
RobotModel still() {
  RobotModel model = simtest::samModel();
  model.gravity_W.setZero();
  return model;
}

TEST(SimNoise, GaussianWithTheConfiguredStd) {
  const SimParams params = noisyParams(42);
  BulletSimulator sim(still(), params);
  sim.reset(simtest::bentPose());
  const int n = 20000;
  VectorN sum_q = VectorN::Zero(), sum_q2 = VectorN::Zero();
  VectorN sum_qd = VectorN::Zero(), sum_qd2 = VectorN::Zero();
  double cross = 0.0;  // correlation of q noise of joint 1 with the next period's
  double previous = 0.0;
  for (int k = 0; k < n; ++k) {
    const RobotState s = sim.read();
    const VectorN eq = s.q - sim.trueQ();
    const VectorN eqd = s.qd - sim.trueQd();
    sum_q += eq;
    sum_q2 += eq.cwiseAbs2();
    sum_qd += eqd;
    sum_qd2 += eqd.cwiseAbs2();
    cross += eq[1] * previous;
    previous = eq[1];
    sim.advance();
  }
  for (int i = 0; i < kDof; ++i) {
    const double mean_q = sum_q[i] / n, std_q = std::sqrt(sum_q2[i] / n - mean_q * mean_q);
    const double mean_qd = sum_qd[i] / n, std_qd = std::sqrt(sum_qd2[i] / n - mean_qd * mean_qd);
    // 20000 samples: the std's standard error is std / sqrt(2n) = 0.5 %; the mean's 0.7 % of std.
    EXPECT_NEAR(std_q, params.q_noise_std_rad, 0.03 * params.q_noise_std_rad) << "joint " << i;
    EXPECT_NEAR(std_qd, params.qd_noise_std_rad_s, 0.03 * params.qd_noise_std_rad_s);
    EXPECT_LT(std::abs(mean_q), 0.04 * params.q_noise_std_rad);
    EXPECT_LT(std::abs(mean_qd), 0.04 * params.qd_noise_std_rad_s);
  }
  const double lag1 = cross / n / (params.q_noise_std_rad * params.q_noise_std_rad);
  EXPECT_LT(std::abs(lag1), 0.04);  // white: a fresh sample per period
}

TEST(SimNoise, DeterministicForASeedAndIdempotentWithinAPeriod) {
  BulletSimulator a(simtest::samModel(), noisyParams(5));
  BulletSimulator b(simtest::samModel(), noisyParams(5));
  BulletSimulator c(simtest::samModel(), noisyParams(6));
  a.reset(simtest::bentPose());
  b.reset(simtest::bentPose());
  c.reset(simtest::bentPose());
  bool c_differs = false;
  for (int k = 0; k < 200; ++k) {
    const RobotState sa = a.read();
    EXPECT_EQ(sa.q, a.read().q);  // same period, same sample
    const RobotState sb = b.read();
    ASSERT_EQ(sa.q, sb.q);
    ASSERT_EQ(sa.qd, sb.qd);
    c_differs = c_differs || (c.read().q != sa.q);
    a.advance();
    b.advance();
    c.advance();
  }
  EXPECT_TRUE(c_differs);
  // reset() re-seeds: the sequence repeats.
  BulletSimulator d(simtest::samModel(), noisyParams(5));
  d.reset(simtest::bentPose());
  const VectorN first = d.read().q;
  for (int k = 0; k < 10; ++k) d.advance();
  d.reset(simtest::bentPose());
  EXPECT_EQ(d.read().q, first);
}

TEST(SimNoise, ZeroStdReadsTheTruth) {
  BulletSimulator sim(simtest::samModel(), SimParams());
  sim.reset(simtest::bentPose());
  for (int k = 0; k < 50; ++k) sim.advance();
  EXPECT_EQ(sim.read().q, sim.trueQ());
  EXPECT_EQ(sim.read().qd, sim.trueQd());
}

}  // namespace
}  // namespace samfov
