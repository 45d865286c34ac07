#include "cli_util.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <vector>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov::cli {
namespace {
constexpr double kMaxJointValue = 1e6;
}  // namespace

VectorN parseJointVector(const std::string& text, const std::string& what, bool degrees) {
  std::string normalized = text;
  for (char& c : normalized) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(normalized);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) {
      throw Error(what, "'" + token + "' is not a number");
    }
    if (!std::isfinite(value)) throw Error(what, "'" + token + "' is not finite");
    // Finite but huge (1e308) overflows the dynamics to inf: no joint turns a million rad (or
    // deg, or per second).
    if (std::abs(value) > kMaxJointValue) {
      throw Error(what, "'" + token + "' is out of range (expected |value| <= 1e6)");
    }
    values.push_back(value);
  }
  if (values.size() != static_cast<std::size_t>(kDof)) {
    throw Error(
        what, "expected " + std::to_string(kDof) + " values, got " + std::to_string(values.size()));
  }
  VectorN q;
  for (int i = 0; i < kDof; ++i) q[i] = degrees ? values[i] * M_PI / 180.0 : values[i];
  return q;
}

void checkJointLimits(const RobotModel& model, const VectorN& q, const std::string& what,
                      bool degrees, bool allow_outside) {
  const int joint = firstJointOutsideLimits(model, q);
  if (joint < 0) return;
  std::string message = jointLimitMessage(model, q, joint);
  if (!degrees && firstJointOutsideLimits(model, q * (M_PI / 180.0)) < 0) {
    message += "; these look like degrees: add --deg";
  }
  if (!allow_outside) {
    throw Error(what, message + " (--allow-outside-limits to use it anyway)");
  }
  std::cerr << "samfov: warning: " << what << ": " << message << "\n";
}

VectorN scenarioInitialQ(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  if (!root.has("initial_q_deg")) root.fail("missing initial_q_deg (8 joint angles in degrees)");
  const std::vector<double> values = root["initial_q_deg"].asDoubles(kDof);
  VectorN q;
  for (int i = 0; i < kDof; ++i) q[i] = values[i] * M_PI / 180.0;
  return q;
}

}  // namespace samfov::cli
