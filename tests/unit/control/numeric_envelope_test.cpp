// The controllers' numeric envelope (issue 14): random states inside and at the joint limits
// with velocities up to the limits, near-singular configurations, and NaN / Inf / huge entries in
// the state and the references. For every step of both controllers in both base modes: a finite
// command within the effort limits (and, with a velocity-controlled base, a finite yaw-rate
// reference within the base's velocity limit), a documented status (the safe command for a
// non-finite input), and no allocation. Gains are checked where they enter (construction).
//
// The test runs a sample; SAMFOV_ENVELOPE_STATES=1000000 (tools/control_envelope.sh) runs the
// million states the README reports.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "control_test_util.hpp"
#include "samfov/control/controller_gains_io.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"

// Counting operator new and malloc; this is the binary's one includer.
#include "common/counting_allocator.hpp"

namespace samfov {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

long statesToRun() {
  const char* env = std::getenv("SAMFOV_ENVELOPE_STATES");
  const long n = env ? std::strtol(env, nullptr, 10) : 0;
  return n > 0 ? n : 20000;
}

/// What the envelope saw; every counter of a violation must stay 0.
struct Tally {
  long steps = 0;
  long nonfinite_command = 0;
  long over_effort = 0;
  long over_rate = 0;
  long unknown_status = 0;
  long nonfinite_input_not_safe = 0;
  long status_count[kControlStatusCount] = {};
};

class Envelope {
 public:
  Envelope(const RobotModel& model, unsigned seed)
      : model_(model), rng_(seed), lower_(model.lowerLimits()), upper_(model.upperLimits()) {}

  /// A configuration inside the limits; each joint sits exactly at a limit with probability 5 %.
  VectorN randomQ() {
    VectorN q;
    for (int i = 0; i < kDof; ++i) {
      const double u = uniform_(rng_);
      if (u < 0.025) {
        q[i] = lower_[i];
      } else if (u < 0.05) {
        q[i] = upper_[i];
      } else {
        q[i] = lower_[i] + (upper_[i] - lower_[i]) * uniform_(rng_);
      }
    }
    return q;
  }
  VectorN randomQd() {
    VectorN qd;
    const VectorN v = model_.velocityLimits();
    for (int i = 0; i < kDof; ++i) qd[i] = v[i] * (2.0 * uniform_(rng_) - 1.0);
    return qd;
  }
  /// References near the current tool-tip pose (up to 0.3 m, 60 deg off), with moderate
  /// feed-forward terms and a yaw target anywhere in the yaw joint's range.
  TaskReferences randomReferences(const VectorN& q) {
    TaskReferences r = holdCurrentReferences(model_, data_, q);
    Eigen::Vector3d dp = Eigen::Vector3d::Random() * 0.3 * uniform_(rng_);
    r.T_W_Ed.translation() += dp;
    const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
    r.T_W_Ed.linear() =
        r.T_W_Ed.linear() * Eigen::AngleAxisd(1.05 * uniform_(rng_), axis).toRotationMatrix();
    r.V_d = Vector6::Random() * uniform_(rng_);
    r.Vdot_d = Vector6::Random() * 5.0 * uniform_(rng_);
    r.yaw_d = lower_[0] + (upper_[0] - lower_[0]) * uniform_(rng_);
    r.yaw_rate_d = 0.5 * (2.0 * uniform_(rng_) - 1.0);
    r.yaw_accel_d = 1.0 * (2.0 * uniform_(rng_) - 1.0);
    r.contact = uniform_(rng_) < 0.2;
    return r;
  }
  /// With probability 30 % an IMU reading of up to 3 deg of tilt.
  PlatformImu randomImu() {
    PlatformImu imu;
    if (uniform_(rng_) < 0.3) {
      imu.valid = true;
      imu.roll = 0.05 * (2.0 * uniform_(rng_) - 1.0);
      imu.pitch = 0.05 * (2.0 * uniform_(rng_) - 1.0);
      imu.roll_rate = 0.1 * (2.0 * uniform_(rng_) - 1.0);
      imu.pitch_rate = 0.1 * (2.0 * uniform_(rng_) - 1.0);
    }
    return imu;
  }
  /// One of NaN, +-Inf, +-1e300, +-1e12 (huge but finite).
  double badValue() {
    const double values[] = {kNan, kInf, -kInf, 1e300, -1e300, 1e12, -1e12};
    return values[static_cast<int>(uniform_(rng_) * 7.0) % 7];
  }
  /// Corrupts one entry of the state or the references (probability 10 % per step).
  bool maybeCorrupt(RobotState& s, TaskReferences& r) {
    if (uniform_(rng_) >= 0.1) return false;
    const int where = static_cast<int>(uniform_(rng_) * 9.0) % 9;
    const int i = static_cast<int>(uniform_(rng_) * kDof) % kDof;
    const double v = badValue();
    switch (where) {
      case 0:
        s.q[i] = v;
        break;
      case 1:
        s.qd[i] = v;
        break;
      case 2:
        r.T_W_Ed.translation()[i % 3] = v;
        break;
      case 3:
        r.T_W_Ed.linear()(i % 3, (i + 1) % 3) = v;
        break;
      case 4:
        r.V_d[i % 6] = v;
        break;
      case 5:
        r.Vdot_d[i % 6] = v;
        break;
      case 6:
        r.yaw_d = v;
        break;
      case 7:
        r.yaw_rate_d = v;
        break;
      default:
        s.imu.valid = true;
        s.imu.roll = v;
        break;
    }
    return true;
  }
  double uniform() { return uniform_(rng_); }

 private:
  const RobotModel& model_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  RobotData data_;
  VectorN lower_, upper_;
};

/// The inputs whose non-finite entries must give the safe command. A non-finite IMU reading is
/// not one of them: it counts as no IMU for that period (PlatformImu).
bool hasNonFinite(const RobotState& s, const TaskReferences& r) {
  return !s.q.allFinite() || !s.qd.allFinite() || !r.T_W_Ed.matrix().allFinite() ||
         !r.V_d.allFinite() || !r.Vdot_d.allFinite() || !std::isfinite(r.yaw_d) ||
         !std::isfinite(r.yaw_rate_d) || !std::isfinite(r.yaw_accel_d);
}

void check(const RobotModel& model, BaseMode mode, const RobotCommand& c, ControlStatus status,
           bool nonfinite_input, Tally& t) {
  ++t.steps;
  const int code = static_cast<int>(status);
  if (code < 0 || code >= kControlStatusCount) {
    ++t.unknown_status;
    return;
  }
  ++t.status_count[code];
  if (!c.tau.allFinite() || !std::isfinite(c.base_yaw_rate_ref)) ++t.nonfinite_command;
  const VectorN limits = model.effortLimits();
  for (int j = mode == BaseMode::kVelocity ? 1 : 0; j < kDof; ++j) {
    if (!(std::abs(c.tau[j]) <= limits[j] * (1.0 + 1e-12))) ++t.over_effort;
  }
  if (mode == BaseMode::kVelocity &&
      !(std::abs(c.base_yaw_rate_ref) <= model.bodies[0].limits.velocity * (1.0 + 1e-12))) {
    ++t.over_rate;
  }
  if (nonfinite_input && status != ControlStatus::kSafeNonFiniteInput) {
    ++t.nonfinite_input_not_safe;
  }
}

std::string describe(const Tally& t) {
  std::string s = std::to_string(t.steps) + " steps:";
  for (int k = 0; k < kControlStatusCount; ++k) {
    s += std::string(" ") + toString(static_cast<ControlStatus>(k)) + "=" +
         std::to_string(t.status_count[k]);
  }
  return s;
}

void expectClean(const Tally& t, const std::string& what) {
  EXPECT_EQ(t.nonfinite_command, 0) << what;
  EXPECT_EQ(t.over_effort, 0) << what;
  EXPECT_EQ(t.over_rate, 0) << what;
  EXPECT_EQ(t.unknown_status, 0) << what;
  EXPECT_EQ(t.nonfinite_input_not_safe, 0) << what;
}

/// Runs `states` random steps through the four controllers (hierarchical and naive, torque and
/// velocity base), counting allocations over the steps (not over the sampling).
void runEnvelope(const RobotModel& model, long states, unsigned seed, const std::string& name) {
  const ControllerGains gains;
  HierarchicalController h_torque(model, gains, BaseMode::kTorque);
  HierarchicalController h_velocity(model, gains, BaseMode::kVelocity);
  NaiveController n_torque(model, gains, BaseMode::kTorque);
  NaiveController n_velocity(model, gains, BaseMode::kVelocity);
  Envelope env(model, seed);
  Tally tally[4];
  long allocations = 0;
  RobotCommand command;
  for (long k = 0; k < states; ++k) {
    RobotState state;
    state.time_s = 1e-3 * static_cast<double>(k);
    state.q = env.randomQ();
    state.qd = env.randomQd();
    state.imu = env.randomImu();
    state.base_rate_saturated = env.uniform() < 0.05;
    TaskReferences refs = env.randomReferences(state.q);
    env.maybeCorrupt(state, refs);
    const bool bad = hasNonFinite(state, refs);
    ControlStatus s[4];
    const auto counts = test::allocationsDuring([&] {
      s[0] = h_torque.step(state, refs, command);
      check(model, BaseMode::kTorque, command, s[0], bad, tally[0]);
      s[1] = h_velocity.step(state, refs, command);
      check(model, BaseMode::kVelocity, command, s[1], bad, tally[1]);
      s[2] = n_torque.step(state, refs, command);
      check(model, BaseMode::kTorque, command, s[2], bad, tally[2]);
      s[3] = n_velocity.step(state, refs, command);
      check(model, BaseMode::kVelocity, command, s[3], bad, tally[3]);
    });
    allocations += counts.total();
    if (k % 997 == 0) {  // now and then from a reset, as after a restart
      h_torque.reset(state);
      h_velocity.reset(state);
      n_torque.reset(state);
      n_velocity.reset(state);
    }
  }
  const char* names[4] = {"hierarchical/torque", "hierarchical/velocity", "naive/torque",
                          "naive/velocity"};
  for (int c = 0; c < 4; ++c) {
    const std::string what = name + " " + names[c] + ": " + describe(tally[c]);
    std::printf("envelope %s\n", what.c_str());
    expectClean(tally[c], what);
  }
  EXPECT_EQ(allocations, 0) << name;
}

TEST(NumericEnvelope, RandomStatesAtAndInsideTheLimits) {
  runEnvelope(test::samModel(), statesToRun(), 20261219u, "sam");
}

// A1 coaxial with the base yaw (datasets/scenarios/sam_coaxial_mount.urdf): the yaw and A1 are
// the same axis, so the hierarchy's yaw task and the tool task compete for one direction.
TEST(NumericEnvelope, CoaxialMountRandomStates) {
  const RobotModel coaxial =
      loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/sam_coaxial_mount.urdf");
  runEnvelope(coaxial, statesToRun() / 4, 7u, "coaxial");
}

// Near-singular configurations, approached to within 1e-12 rad: the straight arm (J_3^aug loses
// rank), the wrist singularity (A5 = 0: A4 and A6 aligned), an elbow at 0 with the shoulder
// straight; with velocities and far references.
TEST(NumericEnvelope, NearSingularConfigurations) {
  const RobotModel& model = test::samModel();
  const ControllerGains gains;
  Envelope env(model, 99u);
  Tally tally[2];
  for (BaseMode mode : {BaseMode::kTorque, BaseMode::kVelocity}) {
    HierarchicalController h(model, gains, mode);
    NaiveController n(model, gains, mode);
    RobotCommand command;
    for (int k = 0; k < 3000; ++k) {
      VectorN q = env.randomQ();
      const int kind = k % 3;
      const double eps = std::pow(10.0, -12.0 * env.uniform());
      if (kind == 0) q.tail<7>().setConstant(0.0);  // straight-hanging arm
      if (kind == 1) q[6] = 0.0;                    // wrist: A5 = 0
      if (kind == 2) q[2] = q[4] = 0.0;             // shoulder and elbow straight
      q[1 + k % 7] += eps;
      RobotState state;
      state.q = q;
      state.qd = env.randomQd() * env.uniform();
      TaskReferences refs = env.randomReferences(q);
      const int m = mode == BaseMode::kTorque ? 0 : 1;
      check(model, mode, command, h.step(state, refs, command), false, tally[m]);
      check(model, mode, command, n.step(state, refs, command), false, tally[m]);
    }
  }
  for (const Tally& t : tally) {
    std::printf("envelope near-singular: %s\n", describe(t).c_str());
    expectClean(t, "near-singular " + describe(t));
  }
  // The straight arm is caught by the rank-loss fallback, not passed through.
  EXPECT_GT(tally[0].status_count[static_cast<int>(ControlStatus::kSafeRankLoss)], 0);
}

// A non-finite IMU reading counts as no IMU for that period: the command equals the one without
// an IMU, not the safe fallback (robot_interface.hpp, PlatformImu).
TEST(NumericEnvelope, NonFiniteImuIsNoImu) {
  const RobotModel& model = test::samModel();
  RobotData data;
  const VectorN q = test::bentConfiguration();
  const TaskReferences refs = holdCurrentReferences(model, data, q);
  for (BaseMode mode : {BaseMode::kTorque, BaseMode::kVelocity}) {
    for (double bad : {kNan, kInf}) {
      HierarchicalController with_bad(model, ControllerGains{}, mode);
      HierarchicalController without(model, ControllerGains{}, mode);
      RobotState state;
      state.q = q;
      RobotCommand a, b;
      const ControlStatus s_without = without.step(state, refs, b);
      state.imu.valid = true;
      state.imu.pitch = bad;
      const ControlStatus s_bad = with_bad.step(state, refs, a);
      EXPECT_EQ(s_bad, s_without);
      EXPECT_FALSE(isSafeFallback(s_bad));
      EXPECT_LT((a.tau - b.tau).norm(), 1e-12);
    }
  }
}

// Gains enter at construction and setGains (non-real-time): a non-finite or negative gain is an
// error there, naming the field, so step() never sees one.
TEST(NumericEnvelope, BadGainsAreRefusedWhereTheyEnter) {
  const RobotModel& model = test::samModel();
  auto expectRefused = [&](ControllerGains g, const char* field) {
    try {
      HierarchicalController h(model, g, BaseMode::kTorque);
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    try {
      NaiveController n(model, g, BaseMode::kVelocity);
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    HierarchicalController h(model, ControllerGains{}, BaseMode::kTorque);
    EXPECT_THROW(h.setGains(g), Error) << field;
  };
  ControllerGains g;
  g.ee.K_P[1] = kNan;
  expectRefused(g, "ee.K_P");
  g = ControllerGains{};
  g.ee.K_D[4] = -1.0;
  expectRefused(g, "ee.K_D");
  g = ControllerGains{};
  g.yaw.K_O = kInf;
  expectRefused(g, "yaw.K_O");
  g = ControllerGains{};
  g.admittance.inertia = 0.0;
  expectRefused(g, "admittance.M");
  g = ControllerGains{};
  g.safety.safe_damping[3] = kNan;
  expectRefused(g, "safety.safe_damping");
  g = ControllerGains{};
  g.safety.effort_scale = 1e300;
  expectRefused(g, "safety.effort_scale");
  g = ControllerGains{};
  g.observer.limit_Nm[0] = -2.0;
  expectRefused(g, "observer.limit_Nm");
  g = ControllerGains{};
  g.platform.p_W_S[2] = kNan;
  expectRefused(g, "platform.p_W_S");
  EXPECT_THROW(HierarchicalController(model, ControllerGains{}, BaseMode::kTorque, 0.0), Error);
  EXPECT_THROW(NaiveController(model, ControllerGains{}, BaseMode::kTorque, kNan), Error);
}

}  // namespace
}  // namespace samfov
