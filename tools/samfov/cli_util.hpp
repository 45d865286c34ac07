#pragma once
/// @file
/// Small argument parsers shared by the subcommands.

#include <string>

#include "samfov/core/types.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov::cli {

/// Parses exactly kDof whitespace- or comma-separated finite numbers (|x| <= 1e6); `what` names the
/// option in the error (e.g. "--q"). Scales by pi/180 when `degrees`.
VectorN parseJointVector(const std::string& text, const std::string& what, bool degrees);

/// Refuses a joint vector outside the model's limits (inclusive): throws samfov::Error naming
/// `what` and the joint, with a hint when the values look like degrees given without --deg.
/// With `allow_outside`, prints the same message as a warning on stderr and returns.
void checkJointLimits(const RobotModel& model, const VectorN& q, const std::string& what,
                      bool degrees, bool allow_outside);

/// The help text of every command's --allow-outside-limits flag.
inline constexpr const char* kAllowOutsideLimitsHelp =
    "accept --q outside the URDF's joint limits (a warning instead of an error)";

/// A scenario file's `initial_q_deg` (the rest of a scenario belongs to `samfov sim`), in rad.
VectorN scenarioInitialQ(const std::string& path);

}  // namespace samfov::cli
