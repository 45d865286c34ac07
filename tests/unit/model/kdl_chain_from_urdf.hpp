#pragma once
/// @file
/// An independent peer for the model tests and benchmarks: a KDL::Chain built straight from the
/// urdfdom parse of a URDF, the way kdl_parser does it (Debian's kdl_parser needs ROS 2's ament).
/// One KDL segment per URDF link on the path root -> tip, with KDL's own fixed joints for the
/// fixed URDF joints, so KDL itself handles the fixed links on the chain. Fixed branches off the
/// path (the cameras) cannot be chain segments; their inertia is added to the carrying segment
/// with KDL's own rigid-body-inertia algebra (Frame * RigidBodyInertia, operator+).

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace samfov::test {

inline KDL::Frame toKdl(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

/// The link's own <inertial>, referred to the link frame.
inline KDL::RigidBodyInertia ownInertia(const urdf::Link& link) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  const KDL::RigidBodyInertia at_com(
      in.mass, KDL::Vector::Zero(),
      KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
  return toKdl(in.origin) * at_com;
}

/// The inertia of a link plus everything rigidly attached below it, except `skip_child`.
inline KDL::RigidBodyInertia rigidSubtreeInertia(const urdf::ModelInterface& urdf,
                                                 const urdf::Link& link,
                                                 const std::string& skip_child) {
  KDL::RigidBodyInertia total = ownInertia(link);
  for (const urdf::JointSharedPtr& joint : link.child_joints) {
    if (joint->child_link_name == skip_child) continue;
    if (joint->type != urdf::Joint::FIXED) {
      throw std::runtime_error("kdl peer: moving branch at joint " + joint->name);
    }
    const urdf::LinkConstSharedPtr child = urdf.getLink(joint->child_link_name);
    total = total +
            toKdl(joint->parent_to_joint_origin_transform) * rigidSubtreeInertia(urdf, *child, "");
  }
  return total;
}

struct KdlPeer {
  KDL::Chain chain;
  std::string root_link;
  std::vector<std::string> link_path;  // root (excluded) .. tip, one per segment
};

/// Builds the chain from the URDF's root link to `tip_link`.
inline KdlPeer kdlChainFromUrdfFile(const std::string& path, const std::string& tip_link) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text.str());
  if (!urdf) throw std::runtime_error("kdl peer: cannot parse " + path);

  std::vector<urdf::LinkConstSharedPtr> path_links;  // tip .. first child of the root
  urdf::LinkConstSharedPtr link = urdf->getLink(tip_link);
  if (!link) throw std::runtime_error("kdl peer: no link " + tip_link);
  while (link->getParent()) {
    path_links.push_back(link);
    link = link->getParent();
  }
  std::reverse(path_links.begin(), path_links.end());

  KdlPeer peer;
  peer.root_link = link->name;
  if (ownInertia(*link).getMass() != 0.0) {
    throw std::runtime_error("kdl peer: the root link must carry no inertia");
  }
  for (std::size_t k = 0; k < path_links.size(); ++k) {
    const urdf::Link& child = *path_links[k];
    const urdf::Joint& joint = *child.parent_joint;
    const KDL::Frame T_parent_joint = toKdl(joint.parent_to_joint_origin_transform);
    KDL::Joint kdl_joint(joint.name, KDL::Joint::Fixed);
    if (joint.type == urdf::Joint::REVOLUTE) {
      const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
      kdl_joint =
          KDL::Joint(joint.name, T_parent_joint.p, T_parent_joint.M * axis, KDL::Joint::RotAxis);
    } else if (joint.type != urdf::Joint::FIXED) {
      throw std::runtime_error("kdl peer: unsupported joint " + joint.name);
    }
    const std::string next = k + 1 < path_links.size() ? path_links[k + 1]->name : "";
    peer.chain.addSegment(KDL::Segment(child.name, kdl_joint, T_parent_joint,
                                       rigidSubtreeInertia(*urdf, child, next)));
    peer.link_path.push_back(child.name);
  }
  return peer;
}

}  // namespace samfov::test
