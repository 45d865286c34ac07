#pragma once
/// @file
/// Small argument parsers shared by the subcommands.

#include <string>

#include "samfov/core/types.hpp"

namespace samfov::cli {

/// Parses exactly kDof whitespace- or comma-separated finite numbers; `what` names the option in
/// the error (e.g. "--q"). Scales by pi/180 when `degrees`.
VectorN parseJointVector(const std::string& text, const std::string& what, bool degrees);

/// A scenario file's `initial_q_deg` (the rest of a scenario belongs to `samfov sim`), in rad.
VectorN scenarioInitialQ(const std::string& path);

}  // namespace samfov::cli
