#pragma once
/// @file
/// RobotModel: the constant description of SAM's kinematic chain and inertia (Pinocchio's Model).
/// It is built once at an I/O boundary (loadUrdf) and then only read by real-time algorithms,
/// which keep their scratch space in a RobotData.

#include <array>
#include <string>
#include <vector>

#include "samfov/core/types.hpp"

namespace samfov {

struct JointLimits {
  double lower = 0.0;     // rad
  double upper = 0.0;     // rad
  double effort = 0.0;    // Nm
  double velocity = 0.0;  // rad/s
};

/// One moving body: the link after actuated joint i, with every fixed child lumped onto it.
/// The body frame is the joint frame (URDF's child-link frame of the joint).
struct Body {
  std::string joint_name;
  std::string link_name;
  Eigen::Isometry3d T_parent_joint = Eigen::Isometry3d::Identity();  // at q = 0, in parent body
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();                   // unit, in the body frame
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // in the body frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about the COM, body axes
  JointLimits limits;
  double damping = 0.0;   // URDF <dynamics damping>, Nm s/rad
  double friction = 0.0;  // URDF <dynamics friction>, Nm
};

/// A frame rigidly attached to a body (or to the world when body == -1).
struct Frame {
  std::string name;  // the URDF link name
  int body = -1;
  Eigen::Isometry3d T_body_frame = Eigen::Isometry3d::Identity();
};

/// A collision capsule: a segment along its local z axis, centred at the origin of
/// T_body_capsule, of straight length `length`, swept by a sphere of `radius`.
/// In the URDF a <collision><cylinder radius length> is read as this capsule (see models/README).
struct Capsule {
  std::string link_name;
  int body = -1;
  Eigen::Isometry3d T_body_capsule = Eigen::Isometry3d::Identity();
  double radius = 0.0;
  double length = 0.0;
};

struct RobotModel {
  std::string name;
  std::string source_file;
  std::string root_link;  // the URDF link the chain hangs from (the world)
  std::array<Body, kDof> bodies;
  std::vector<Frame> frames;  // every URDF link appears here by name
  std::vector<Capsule> capsules;
  Eigen::Vector3d gravity_W{0.0, 0.0, -9.81};

  // Frames the rest of samfov uses, resolved at load time from the robot description
  // (robot_description.hpp; SAM's link names in quotes). Indices into `frames`.
  int ee_frame = -1;             // tool tip E, "tool_tip"
  int flange_frame = -1;         // flange F, "lwr_flange"
  int platform_frame = -1;       // platform B, "platform"
  int arm_base_frame = -1;       // arm base A, "lwr_base"
  int cam0_frame = -1;           // "cam0_optical" (C0), -1 if the URDF has none
  int cam1_frame = -1;           // "cam1_optical" (C1), -1 if the URDF has none
  std::string description_file;  // the robot description used; empty for SAM's defaults

  /// Index of the frame with this name, or -1.
  int findFrame(const std::string& name) const;
  /// Index of the frame with this name; throws samfov::Error if absent (setup only).
  int frameId(const std::string& name) const;
  double totalMass() const;
  VectorN lowerLimits() const;
  VectorN upperLimits() const;
  VectorN effortLimits() const;
  VectorN velocityLimits() const;
};

/// The first joint of q outside its position limits, lower <= q[i] <= upper (inclusive, as the
/// URDF's <limit> reads), or -1 when all are inside. A NaN is outside.
int firstJointOutsideLimits(const RobotModel& model, const VectorN& q);

/// "joint 3 'e1' at 200 deg is outside its limits [-120, 120] deg (inclusive)", for messages.
std::string jointLimitMessage(const RobotModel& model, const VectorN& q, int joint);

}  // namespace samfov
