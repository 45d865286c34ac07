#pragma once
/// @file
/// The parser of POST /api/input bodies, a free function so that the fuzz target
/// (tests/fuzz/input_json_fuzz.cpp) and the unit tests reach it without a server.

#include <string>
#include <string_view>

#include "samfov/operator_input/operator_input.hpp"

namespace samfov::teleop {

/// Parses `{"axes": {"left_x": 0.5, ...}, "buttons": {"deadman": true, ...}}` with the names of
/// kAxisNames and kButtonNames. Both objects and every name in them are optional (missing = 0 or
/// released). Sticks must be finite numbers in [-1, 1], triggers in [0, 1], buttons booleans.
/// Anything else (not JSON, not an object, an unknown key, a wrong type, out of range) returns
/// false with a one-line reason in *error and leaves *out untouched: a half-applied command
/// could move the robot in a way nobody sent.
bool parseInputJson(std::string_view body, OperatorInput* out, std::string* error);

}  // namespace samfov::teleop
