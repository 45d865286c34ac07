// The peg-in-hole state machine on synthetic beliefs: the nominal sequence, the rim search, a
// jam with its retries, a lost target, and the global timeout. The "robot" here is a perfect
// follower of the reference, optionally blocked at a surface, so each rule is exercised alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "samfov/core/rotation.hpp"
#include "samfov/mission/peg_in_hole.hpp"

namespace samfov::mission {
namespace {

constexpr double kDt = 1e-3;
constexpr double kDepth = 0.06;
constexpr double kDiameter = 0.03;
constexpr double kK = 1000.0;

Eigen::Isometry3d holePose(const Eigen::Vector3d& p) {
  return makePose(Eigen::Matrix3d::Identity(), p);  // z up
}

TargetEstimate tracked(const Eigen::Isometry3d& T, int accepted = 10) {
  TargetEstimate e;
  e.status = TargetStatus::kTracking;
  e.T_W = T;
  e.confidence = 0.9;
  e.accepted = accepted;
  return e;
}

/// A tool that follows the reference exactly, except that its tip cannot go below `floor_z`
/// unless it is within `opening_radius` of the true hole axis (then below the hole's bottom).
struct FakeWorld {
  Eigen::Vector3d p_hole_true{0.35, 0.0, 0.30};
  double opening_radius = 0.0025;  // the peg fits when the tip is this close to the axis
  Eigen::Isometry3d tip =
      makePose(rotationFromRpy(M_PI, 0.0, 0.0), Eigen::Vector3d(0.35, 0.0, 0.37));

  void follow(const TaskReferences& refs) {
    Eigen::Vector3d p = refs.T_W_Ed.translation();
    const double lateral = (p - p_hole_true).head<2>().norm();
    const double floor_z = lateral <= opening_radius ? p_hole_true.z() - kDepth : p_hole_true.z();
    // Once inside, the walls keep the tip within the opening.
    if (tip.translation().z() < p_hole_true.z() - 0.002 && lateral > opening_radius) {
      p.head<2>() = tip.translation().head<2>();
    }
    p.z() = std::max(p.z(), floor_z);
    tip = makePose(refs.T_W_Ed.linear(), p);
  }
};

struct Harness {
  MissionSpec spec;
  FakeWorld world;
  std::unique_ptr<PegInHoleTask> task;
  TaskReferences refs;
  MissionInputs in;
  int cam1_updates = 0;
  double t = 0.0;

  Harness() {
    spec.timeout_s = 60.0;
    task = std::make_unique<PegInHoleTask>(spec, kK, kDepth, kDiameter, world.tip);
  }
  /// Runs until `until` (sim time) or the task finishes; the hole estimate is `hole_est`.
  void run(double until, const std::optional<Eigen::Isometry3d>& hole_est, bool box = true) {
    while (t < until && !task->finished()) {
      in.t = t;
      in.T_W_E = world.tip;
      in.box = box ? tracked(makePose(Eigen::Matrix3d::Identity(), world.p_hole_true))
                   : TargetEstimate{};
      in.hole = hole_est ? tracked(*hole_est) : TargetEstimate{};
      if (hole_est) cam1_updates += (std::lround(t / kDt) % 33 == 0) ? 1 : 0;
      in.cam1_hole_updates = cam1_updates;
      in.yaw_settled = true;
      in.fov_planned = true;
      task->update(in, refs);
      world.follow(refs);
      t += kDt;
    }
  }
};

TEST(PegInHoleTask, NominalSequenceReachesDone) {
  Harness h;
  h.run(40.0, holePose(h.world.p_hole_true));
  ASSERT_EQ(h.task->state(), MissionState::kDone) << h.task->failureReason();
  EXPECT_TRUE(h.task->succeeded());
  std::vector<MissionState> order;
  for (const MissionEvent& e : h.task->events()) {
    if (e.from != e.to) order.push_back(e.to);
    EXPECT_FALSE(e.reason.empty());
  }
  const std::vector<MissionState> expected{MissionState::kObserve,  MissionState::kFovAdjust,
                                           MissionState::kApproach, MissionState::kAlign,
                                           MissionState::kInsert,   MissionState::kVerify,
                                           MissionState::kRetract,  MissionState::kDone};
  EXPECT_EQ(order, expected);
  for (const MissionEvent& e : h.task->events())
    std::printf("%7.3f %s -> %s: %s\n", e.t, toString(e.from), toString(e.to), e.reason.c_str());
  EXPECT_EQ(h.task->retries(), 0);
  // Retracted above the mouth along the axis.
  EXPECT_NEAR(h.world.tip.translation().z(),
              h.world.p_hole_true.z() + h.spec.insertion.retract_height_m, 1e-6);
  // The peg points down the hole axis throughout the insertion.
  EXPECT_NEAR(h.world.tip.linear().col(2).z(), -1.0, 1e-9);
}

TEST(PegInHoleTask, SearchWaitsForATarget) {
  Harness h;
  h.run(2.0, std::nullopt, /*box=*/false);
  EXPECT_EQ(h.task->state(), MissionState::kSearch);
  EXPECT_TRUE(h.task->events().empty());
}

TEST(PegInHoleTask, HoleNeverSeenFailsWithAReason) {
  Harness h;
  h.run(40.0, std::nullopt, /*box=*/true);
  ASSERT_EQ(h.task->state(), MissionState::kFailed);
  EXPECT_NE(h.task->failureReason().find("not seen"), std::string::npos) << h.task->failureReason();
  EXPECT_FALSE(h.task->succeeded());
}

TEST(PegInHoleTask, RimLandingStartsTheProbingAndFindsTheHole) {
  Harness h;
  // The estimate is 2 mm off the true axis; the peg enters only within 0.8 mm of it (probes
  // every 1 mm then cover it).
  h.world.opening_radius = 0.0008;
  h.spec.insertion.search_pitch_m = 0.001;
  h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
  const Eigen::Vector3d wrong = h.world.p_hole_true + Eigen::Vector3d(0.002, 0.0, 0.0);
  h.run(60.0, holePose(wrong));
  ASSERT_EQ(h.task->state(), MissionState::kDone) << h.task->failureReason();
  bool probing = false, entered = false;
  for (const MissionEvent& e : h.task->events()) {
    probing |= e.reason.find("probing") != std::string::npos;
    entered |= e.reason.find("entered the hole") != std::string::npos;
  }
  EXPECT_TRUE(probing);
  EXPECT_TRUE(entered);
}

TEST(PegInHoleTask, RimLandingIsFoundWhateverTheEstimatesDepthError) {
  // The estimate is 2 mm off the axis and 4 mm too low: on the top face the tip believes it is
  // 4 mm deep. The landing must still be recognised from the stall, and the entry from the
  // descent below it.
  for (const double dz : {-0.004, 0.003}) {
    SCOPED_TRACE(dz);
    Harness h;
    h.world.opening_radius = 0.0008;
    h.spec.insertion.search_pitch_m = 0.001;
    h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
    const Eigen::Vector3d wrong = h.world.p_hole_true + Eigen::Vector3d(0.002, 0.0, dz);
    h.run(60.0, holePose(wrong));
    ASSERT_EQ(h.task->state(), MissionState::kDone) << h.task->failureReason();
    EXPECT_EQ(h.task->retries(), 0);
  }
}

TEST(PegInHoleTask, UnreachableHoleJamsRetriesAndFails) {
  Harness h;
  h.spec.insertion.max_retries = 2;
  h.spec.insertion.search_radius_m = 0.002;
  h.spec.timeout_s = 120.0;
  h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
  // The estimate is 8 mm off: beyond the probes' reach.
  const Eigen::Vector3d wrong = h.world.p_hole_true + Eigen::Vector3d(0.008, 0.0, 0.0);
  h.run(120.0, holePose(wrong));
  ASSERT_EQ(h.task->state(), MissionState::kFailed);
  EXPECT_EQ(h.task->retries(), 3);
  int back_offs = 0;
  for (const MissionEvent& e : h.task->events()) {
    if (e.from == MissionState::kInsert && e.to == MissionState::kAlign) ++back_offs;
  }
  EXPECT_EQ(back_offs, 2);
  EXPECT_NE(h.task->failureReason().find("probing"), std::string::npos) << h.task->failureReason();
  // The force never exceeded the limit: the reference leads the blocked tip by at most F/K.
  EXPECT_LE(h.task->axialForceEstimate(), h.spec.insertion.max_force_N + 1e-9);
  for (const MissionEvent& e : h.task->events())
    std::printf("%7.3f %s -> %s: %s\n", e.t, toString(e.from), toString(e.to), e.reason.c_str());
}

TEST(PegInHoleTask, LostHoleHoldsTheToolThenGivesUp) {
  Harness h;
  const Eigen::Isometry3d hole = holePose(h.world.p_hole_true);
  // Until the approach has started.
  while (h.task->state() != MissionState::kApproach && h.t < 10.0) h.run(h.t + kDt, hole);
  ASSERT_EQ(h.task->state(), MissionState::kApproach);
  h.run(h.t + 0.2, hole);
  const Eigen::Vector3d held = h.world.tip.translation();
  h.run(h.t + 1.0, std::nullopt);
  EXPECT_EQ(h.task->state(), MissionState::kApproach);  // holding, not failed yet
  EXPECT_LT((h.world.tip.translation() - held).norm(), 0.02);
  const Eigen::Vector3d still = h.world.tip.translation();
  h.run(h.t + 1.0, std::nullopt);
  EXPECT_LT((h.world.tip.translation() - still).norm(), 1e-9);  // held exactly
  h.run(h.t + h.spec.lost_timeout_s, std::nullopt);
  ASSERT_EQ(h.task->state(), MissionState::kFailed);
  EXPECT_NE(h.task->failureReason().find("lost"), std::string::npos);
}

TEST(PegInHoleTask, LostHoleReacquiredResumes) {
  Harness h;
  const Eigen::Isometry3d hole = holePose(h.world.p_hole_true);
  while (h.task->state() != MissionState::kApproach && h.t < 10.0) h.run(h.t + kDt, hole);
  h.run(h.t + 1.0, std::nullopt);
  h.run(60.0, hole);
  ASSERT_EQ(h.task->state(), MissionState::kDone) << h.task->failureReason();
  bool resumed = false;
  for (const MissionEvent& e : h.task->events())
    resumed |= e.reason.find("resuming") != std::string::npos;
  EXPECT_TRUE(resumed);
}

// In align, before the descent, the hole estimate jumps 60 mm (the tracker found cam0's
// calibration broken and now follows cam1): the tool moves above the new estimate and waits for
// cam1 there, instead of descending onto the box top where the old estimate was.
TEST(PegInHoleTask, AnEstimateThatMovesFarInAlignIsApproachedAgain) {
  Harness h;
  const Eigen::Vector3d wrong = h.world.p_hole_true + Eigen::Vector3d(0.05, -0.035, 0.0);
  while (h.task->state() != MissionState::kAlign && h.t < 20.0) h.run(h.t + kDt, holePose(wrong));
  ASSERT_EQ(h.task->state(), MissionState::kAlign);
  h.run(60.0, holePose(h.world.p_hole_true));
  ASSERT_EQ(h.task->state(), MissionState::kDone) << h.task->failureReason();
  int moved_events = 0;
  for (const MissionEvent& e : h.task->events())
    moved_events += e.reason.find("the hole estimate moved 61.0 mm") != std::string::npos;
  EXPECT_EQ(moved_events, 1);
  EXPECT_EQ(h.task->retries(), 0);  // no landing on the box top, no probing
}

// After a failed attempt the tool backs off with the peg still over the mouth, hiding it from
// cam1: a hole lost then must not stop the back-off (held in the hole, cam1 would never see it
// again); the lost timeout counts from the end of the move.
TEST(PegInHoleTask, BackingOffIsNotCutShortByTheHoleTheToolHides) {
  Harness h;
  h.spec.insertion.max_retries = 2;
  h.spec.insertion.search_radius_m = 0.002;
  h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
  const Eigen::Vector3d wrong = h.world.p_hole_true + Eigen::Vector3d(0.008, 0.0, 0.0);
  double until = 0.0;
  while (h.task->retries() == 0 && !h.task->finished()) h.run(until += 0.1, holePose(wrong));
  ASSERT_EQ(h.task->state(), MissionState::kAlign);
  const double retry_t = h.t;
  // The hole is not seen for 5 s (longer than lost_timeout_s 4 s; the back-off takes ~2.5 s).
  h.run(retry_t + 5.0, std::nullopt);
  EXPECT_FALSE(h.task->finished()) << h.task->failureReason();
  EXPECT_NEAR(h.world.tip.translation().z(), wrong.z() + h.spec.insertion.approach_height_m,
              1e-3);  // backed off all the way
  // Seen again: the attempt goes on.
  h.run(retry_t + 12.0, holePose(wrong));
  EXPECT_NE(h.task->state(), MissionState::kFailed) << h.task->failureReason();
}

// The global timeout after a verified insertion (while retracting) keeps the success.
TEST(PegInHoleTask, GlobalTimeoutWhileRetractingKeepsTheVerifiedInsertion) {
  Harness probe;
  while (probe.task->state() != MissionState::kRetract && !probe.task->finished())
    probe.run(probe.t + 0.01, holePose(probe.world.p_hole_true));
  ASSERT_EQ(probe.task->state(), MissionState::kRetract);
  Harness h;
  h.spec.timeout_s = probe.t + 0.2;
  h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
  h.run(60.0, holePose(h.world.p_hole_true));
  EXPECT_EQ(h.task->state(), MissionState::kDone);
  EXPECT_TRUE(h.task->succeeded());
  EXPECT_TRUE(h.task->failureReason().empty()) << h.task->failureReason();
  EXPECT_NE(h.task->events().back().reason.find("global timeout"), std::string::npos);
}

TEST(PegInHoleTask, GlobalTimeoutHoldsAndFails) {
  Harness h;
  h.spec.timeout_s = 3.0;
  h.task = std::make_unique<PegInHoleTask>(h.spec, kK, kDepth, kDiameter, h.world.tip);
  h.run(10.0, holePose(h.world.p_hole_true));
  ASSERT_EQ(h.task->state(), MissionState::kFailed);
  EXPECT_NE(h.task->failureReason().find("timeout"), std::string::npos);
  EXPECT_NEAR(h.t, 3.0, 2e-3);
}

}  // namespace
}  // namespace samfov::mission
