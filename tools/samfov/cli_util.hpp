#pragma once
/// @file
/// Small argument parsers shared by the subcommands.

#include <string>

#include "samfov/core/types.hpp"

namespace samfov::cli {

/// Parses exactly kDof whitespace- or comma-separated finite numbers; `what` names the option in
/// the error (e.g. "--q"). Scales by pi/180 when `degrees`.
VectorN parseJointVector(const std::string& text, const std::string& what, bool degrees);

}  // namespace samfov::cli
