#pragma once
/// @file
/// URDF -> RobotModel. The actuated (revolute) joints must form one chain from the root link;
/// fixed branches become frames and their inertia is lumped onto the carrying body.

#include <string>

#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Loads a URDF file. Throws samfov::Error naming the file and the element on a missing file,
/// malformed XML, a joint type other than revolute or fixed, actuated joints that do not form one
/// chain of exactly kDof joints, a moving link without <inertial>, or a missing <limit>.
RobotModel loadUrdf(const std::string& path);
/// Same, from URDF text; `name` stands in for the file name in messages.
RobotModel loadUrdfString(const std::string& xml, const std::string& name);

/// models/sam.urdf of this source tree (a compile-time path, for tools and tests).
std::string defaultUrdfPath();
/// The models/ folder of this source tree.
std::string modelsDir();

}  // namespace samfov
