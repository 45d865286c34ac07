// The model algorithms are real-time code: they must not allocate (docs/architecture.md,
// Conventions). This binary replaces the global operator new/delete and malloc with counting
// versions (tests/common/counting_allocator.hpp) and runs every algorithm inside a counting window.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <utility>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "unit/model/model_test_util.hpp"

// Counting operator new and malloc (malloc not under ASan); this is the binary's one includer.
#include "common/counting_allocator.hpp"

namespace samfov {
namespace {

// Every window must see neither operator new nor malloc (Eigen's dynamic storage uses malloc).
template <typename Fn>
long allocationsDuring(Fn&& fn) {
  return test::allocationsDuring(std::forward<Fn>(fn)).total();
}

TEST(AllocationTest, TheCounterSeesAnAllocation) {
  // Guards the test itself: a heap allocation inside the window is counted.
  const test::AllocationCounts n = test::allocationsDuring([] {
    int* volatile p = new int(3);
    delete p;
  });
  EXPECT_EQ(n.new_calls, 1);
  if (test::kCountsMalloc) {
    EXPECT_EQ(n.malloc_calls, 1);  // operator new goes through malloc
  }
  // Eigen's dynamic storage calls malloc directly, past operator new.
  const test::AllocationCounts m = test::allocationsDuring([] {
    const Eigen::MatrixXd dynamic = Eigen::MatrixXd::Identity(8, 8);
    EXPECT_GT(dynamic.norm(), 0.0);
  });
  EXPECT_EQ(m.new_calls, 0);
  if (test::kCountsMalloc) {
    EXPECT_GE(m.malloc_calls, 1);
  }
}

TEST(AllocationTest, ModelAlgorithmsDoNotAllocate) {
  const RobotModel& model = test::samModel();
  RobotData data;
  std::mt19937 rng(3);
  const VectorN q = test::randomConfiguration(model, rng);
  const VectorN qd = test::randomVelocity(model, rng);
  const VectorN qdd = test::randomVelocity(model, rng);
  Matrix6N J, Jdot;
  double sink = 0.0;

  EXPECT_EQ(allocationsDuring([&] { forwardKinematics(model, data, q); }), 0);
  EXPECT_EQ(allocationsDuring([&] { forwardKinematics(model, data, q, qd); }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += framePose(model, data, model.ee_frame)(0, 3); }), 0);
  EXPECT_EQ(allocationsDuring([&] { frameBodyJacobian(model, data, model.ee_frame, J); }), 0);
  EXPECT_EQ(allocationsDuring([&] { frameBodyJacobianDot(model, data, model.ee_frame, Jdot); }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += frameBodyTwist(model, data, model.ee_frame)[0]; }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += computeMassMatrix(model, data, q)(0, 0); }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += rnea(model, data, q, qd, qdd)[0]; }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += computeGravity(model, data, q)[0]; }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += computeCoriolisMatrix(model, data, q, qd)(0, 1); }), 0);
  EXPECT_EQ(allocationsDuring([&] { computeAllTerms(model, data, q, qd); }), 0);
  EXPECT_EQ(allocationsDuring([&] { sink += mechanicalEnergy(model, data, q, qd); }), 0);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_TRUE(data.M.allFinite() && data.C.allFinite() && data.g.allFinite());
}

}  // namespace
}  // namespace samfov
