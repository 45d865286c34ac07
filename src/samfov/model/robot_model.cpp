#include "samfov/model/robot_model.hpp"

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

}  // namespace samfov
