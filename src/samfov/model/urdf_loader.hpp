#pragma once
/// @file
/// URDF -> RobotModel. The actuated (revolute) joints must form one chain from the root link;
/// fixed branches become frames and their inertia is lumped onto the carrying body.

#include <string>

#include "samfov/model/robot_description.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Loads a robot: a URDF file (with the robot description beside it, `<stem>.robot.yaml`, or
/// SAM's default frame names), or a robot description `*.yaml` that names its URDF.
/// Throws samfov::Error naming the file and the element on a missing file, malformed XML, a
/// joint type other than revolute or fixed, actuated joints that do not form one chain of exactly
/// kDof joints (or not the description's `joints`), a moving link without <inertial>, a missing
/// <limit>, or a missing link for one of the description's required frames.
RobotModel loadUrdf(const std::string& path);
/// Same, from URDF text; `name` stands in for the file name in messages.
RobotModel loadUrdfString(const std::string& xml, const std::string& name,
                          const RobotDescription& description = RobotDescription());

/// models/sam.urdf of samfov's data folder (core/resources.hpp: the source tree or an install).
std::string defaultUrdfPath();
/// The models/ folder of samfov's data folder (dataPath("models")).
std::string modelsDir();

}  // namespace samfov
