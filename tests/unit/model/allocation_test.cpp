// The model algorithms are real-time code: they must not allocate (DESIGN.md, Conventions). This
// binary replaces the global operator new/delete with counting versions and runs every algorithm
// inside a counting window.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "unit/model/model_test_util.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* countedAlloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return countedAlloc(size); }
void* operator new[](std::size_t size) { return countedAlloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace samfov {
namespace {

/// Counts the allocations made while `fn` runs.
template <typename Fn>
long allocationsDuring(Fn&& fn) {
  g_allocations = 0;
  g_counting = true;
  fn();
  g_counting = false;
  return g_allocations.load();
}

TEST(AllocationTest, TheCounterSeesAnAllocation) {
  // Guards the test itself: a heap allocation inside the window is counted.
  const long n = allocationsDuring([] {
    int* volatile p = new int(3);
    delete p;
  });
  EXPECT_EQ(n, 1);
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
