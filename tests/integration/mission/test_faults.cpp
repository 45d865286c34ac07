// Fault injection in the closed loop (issue 14; scenario key `faults`): each fault during the
// Fig. 3 yaw step (50 deg at 1 s, realistic truth), in both base modes, with its documented
// reaction (datasets/scenarios/README.md, Faults) and "safe" measured: the tool tip stays within
// a bound of where it was at the step, and no joint leaves its limits. The bounds sit a few
// times above the figures measured when they were written (in the comments).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "samfov/control/control_status.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::mission {
namespace {

struct Case {
  const char* fault;   // one entry of `faults:`
  double ee_bound_mm;  // max tool-tip deviation from the pose at the step, both modes
  ControlStatus reaction;
  long min_reaction_steps;  // steps with that status (0: none expected beyond ok)
};

RunSummary runWith(const std::string& mode, const std::string& fault, std::string* notes) {
  const Scenario s = parseScenario(yaml::loadString(
      "mode: " + mode + "\nduration_s: 4.0\nbase_yaw_target_deg: 50\nyaw_step_at_s: 1.0\n" +
          "faults:\n  - " + fault + "\n",
      "faults.yaml"));
  const RunResult r = runScenario(s, RunOptions());
  for (const std::string& n : r.notes) *notes += n + "; ";
  return r.summary;
}

long countOf(const RunSummary& s, ControlStatus status) {
  const auto it = s.status_counts.find(static_cast<int>(status));
  return it == s.status_counts.end() ? 0 : it->second;
}

class Faults : public ::testing::TestWithParam<Case> {};

TEST_P(Faults, ReactionIsDocumentedAndSafe) {
  const Case& c = GetParam();
  const RobotModel model = loadUrdf(defaultUrdfPath());
  for (const char* mode : {"torque", "admittance"}) {
    std::string notes;
    const RunSummary s = runWith(mode, c.fault, &notes);
    std::printf("fault %s (%s): EE max %.3f mm, reaction steps %ld; %s\n", c.fault, mode,
                s.ee_pos_dev_max_m * 1e3, countOf(s, c.reaction), notes.c_str());
    EXPECT_EQ(s.nonfinite_count, 0) << mode;
    EXPECT_LT(s.ee_pos_dev_max_m * 1e3, c.ee_bound_mm) << mode << " " << c.fault;
    for (int j = 0; j < kDof; ++j) {
      EXPECT_GE(s.q_min[j], model.bodies[j].limits.lower - 1e-3) << mode << " joint " << j;
      EXPECT_LE(s.q_max[j], model.bodies[j].limits.upper + 1e-3) << mode << " joint " << j;
    }
    if (c.min_reaction_steps > 0) {
      EXPECT_GE(countOf(s, c.reaction), c.min_reaction_steps) << mode << " " << c.fault;
    } else {
      EXPECT_EQ(countOf(s, ControlStatus::kSafeSensorFault), 0) << mode << " " << notes;
      EXPECT_EQ(countOf(s, ControlStatus::kSafeNonFiniteInput), 0) << mode;
    }
    EXPECT_NE(notes.find("faults acted in"), std::string::npos) << notes;
  }
}

// Measured (torque / admittance), 2026-12-19: no fault 1.00 / 1.01 mm.
INSTANTIATE_TEST_SUITE_P(
    SensorAndActuator, Faults,
    ::testing::Values(
        // One NaN reading: one safe step (1.03 mm).
        Case{"{type: nan_reading, at_s: 2.0, joint: 4}", 4.0, ControlStatus::kSafeNonFiniteInput,
             1},
        // 50 ms of NaN rates: the safe command for 50 steps, then the loop resumes (2.3 mm).
        Case{"{type: nan_reading, at_s: 2.0, joint: 2, rate: true, duration_s: 0.05}", 8.0,
             ControlStatus::kSafeNonFiniteInput, 50},
        // A one-period 0.2 rad spike: rejected by the monitor, as if it never came (1.0 mm).
        Case{"{type: spike, at_s: 2.0, joint: 3, value: 0.2}", 4.0, ControlStatus::kOk, 0},
        // A persistent 0.2 rad jump: latched after 5 periods, safe command (26 mm, damping only).
        Case{"{type: spike, at_s: 2.0, joint: 3, value: 0.2, duration_s: 0.5}", 80.0,
             ControlStatus::kSafeSensorFault, 1000},
        // A2's encoder frozen while the base turns: latched after 50 ms (15.2 / 2.6 mm).
        Case{"{type: frozen_joint, at_s: 2.0, joint: 1, duration_s: 2.0}", 50.0,
             ControlStatus::kSafeSensorFault, 1000},
        // 5 commands lost: the robot holds the previous one (1.0 mm).
        Case{"{type: dropped_period, at_s: 2.0, duration_s: 0.005}", 4.0, ControlStatus::kOk, 0},
        // A2's torque limit at 20 %: above what it needs here (1.0 mm).
        Case{"{type: torque_limit, at_s: 2.0, joint: 2, value: 0.2, duration_s: 2}", 4.0,
             ControlStatus::kOk, 0},
        // The base stalls for 1 s mid-step: the yaw waits, the tool is held (1.03 / 0.99 mm).
        Case{"{type: base_stall, at_s: 1.5, duration_s: 1}", 4.0, ControlStatus::kOk, 0}));

}  // namespace
}  // namespace samfov::mission
