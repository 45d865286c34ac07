#include "samfov/model/robot_model.hpp"

#include <cmath>
#include <cstdio>

#include "samfov/core/error.hpp"

namespace samfov {

int RobotModel::findFrame(const std::string& frame_name) const {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == frame_name) return static_cast<int>(i);
  }
  return -1;
}

int RobotModel::frameId(const std::string& frame_name) const {
  const int id = findFrame(frame_name);
  if (id < 0) throw Error(source_file, "no link named '" + frame_name + "'");
  return id;
}

double RobotModel::totalMass() const {
  double mass = 0.0;
  for (const Body& b : bodies) mass += b.mass;
  return mass;
}

VectorN RobotModel::lowerLimits() const {
  VectorN v;
  for (int i = 0; i < kDof; ++i) v[i] = bodies[i].limits.lower;
  return v;
}
VectorN RobotModel::upperLimits() const {
  VectorN v;
  for (int i = 0; i < kDof; ++i) v[i] = bodies[i].limits.upper;
  return v;
}
VectorN RobotModel::effortLimits() const {
  VectorN v;
  for (int i = 0; i < kDof; ++i) v[i] = bodies[i].limits.effort;
  return v;
}
VectorN RobotModel::velocityLimits() const {
  VectorN v;
  for (int i = 0; i < kDof; ++i) v[i] = bodies[i].limits.velocity;
  return v;
}

int firstJointOutsideLimits(const RobotModel& model, const VectorN& q) {
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& lim = model.bodies[i].limits;
    if (!(q[i] >= lim.lower && q[i] <= lim.upper)) return i;
  }
  return -1;
}

std::string jointLimitMessage(const RobotModel& model, const VectorN& q, int joint) {
  constexpr double kRadToDeg = 180.0 / M_PI;
  const JointLimits& lim = model.bodies[joint].limits;
  char text[160];
  std::snprintf(text, sizeof(text),
                "at %.6g deg is outside its limits [%.6g, %.6g] deg (inclusive)",
                q[joint] * kRadToDeg, lim.lower * kRadToDeg, lim.upper * kRadToDeg);
  return "joint " + std::to_string(joint) + " '" + model.bodies[joint].joint_name + "' " + text;
}

}  // namespace samfov
