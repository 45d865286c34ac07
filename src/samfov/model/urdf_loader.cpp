#include "samfov/model/urdf_loader.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "samfov/core/error.hpp"
#include "samfov/core/input_file.hpp"
#include "samfov/core/resources.hpp"

namespace samfov {
namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

// Accumulates the inertia of rigidly joined links about a body's origin, then splits it into
// mass, COM and inertia about the COM (parallel-axis theorem).
struct InertiaSum {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();

  void add(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I_c) {
    mass += m;
    first_moment += m * c;
    inertia_origin += I_c + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  void writeTo(Body& body) const {
    body.mass = mass;
    body.com = mass > 0.0 ? Eigen::Vector3d(first_moment / mass) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d& c = body.com;
    body.inertia_com =
        inertia_origin - mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
};

class ChainBuilder {
 public:
  ChainBuilder(const urdf::ModelInterface& urdf, const std::string& file,
               const RobotDescription& desc)
      : urdf_(urdf), file_(file), desc_(desc) {}

  RobotModel build() {
    model_.name = urdf_.getName();
    model_.source_file = file_;
    const urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw Error(file_, "URDF has no root link");
    model_.root_link = root->name;
    visit(*root, -1, Eigen::Isometry3d::Identity());
    if (num_bodies_ != kDof) {
      std::string found;
      for (int i = 0; i < num_bodies_; ++i) found += " " + model_.bodies[i].joint_name;
      throw Error(file_, "<joint type=\"revolute\">: expected " + std::to_string(kDof) +
                             " in one chain (base yaw + 7 arm joints), found " +
                             std::to_string(num_bodies_) + (found.empty() ? "" : ":" + found));
    }
    for (int i = 0; i < kDof; ++i) {
      if (!has_inertial_[i]) {
        throw Error(file_, "link '" + model_.bodies[i].link_name +
                               "': missing <inertial> (every link moved by a joint needs one)");
      }
      inertia_[i].writeTo(model_.bodies[i]);
      const Body& b = model_.bodies[i];
      if (!(b.mass > 0.0)) {
        throw Error(file_, "link '" + b.link_name + "': mass must be positive");
      }
      if (!std::isfinite(b.mass) || !b.com.allFinite() || !b.inertia_com.allFinite()) {
        throw Error(file_, "link '" + b.link_name +
                               "': the inertia of the links it carries is not finite (too large)");
      }
    }
    if (!desc_.joints.empty()) {
      for (int i = 0; i < kDof; ++i) {
        if (model_.bodies[i].joint_name != desc_.joints[i]) {
          throw Error(file_, "joint " + std::to_string(i) + " of the chain is '" +
                                 model_.bodies[i].joint_name + "', but " + descriptionName() +
                                 " lists '" + desc_.joints[i] + "' (joints: chain order)");
        }
      }
    }
    model_.ee_frame = requiredFrame("tool_tip", desc_.tool_tip);
    model_.flange_frame = requiredFrame("flange", desc_.flange);
    model_.platform_frame = requiredFrame("platform", desc_.platform);
    model_.arm_base_frame = requiredFrame("arm_base", desc_.arm_base);
    model_.cam0_frame = model_.findFrame(desc_.cam0);
    model_.cam1_frame = model_.findFrame(desc_.cam1);
    model_.description_file = desc_.source_file;
    return model_;
  }

 private:
  std::string descriptionName() const {
    if (!desc_.source_file.empty()) return desc_.source_file;
    const std::filesystem::path urdf(file_);
    return "SAM's default names; no " + urdf.stem().string() +
           ".robot.yaml beside the URDF to rename them";
  }

  int requiredFrame(const char* role, const std::string& link) {
    const int frame = model_.findFrame(link);
    if (frame < 0) {
      throw Error(file_, std::string("no link '") + link + "' for the frame '" + role + "' (" +
                             descriptionName() + ", frames." + role +
                             ": name the link that plays this role)");
    }
    return frame;
  }

  void visit(const urdf::Link& link, int body, const Eigen::Isometry3d& T_body_link) {
    model_.frames.push_back({link.name, body, T_body_link});
    if (body >= 0) {
      addInertia(link, body, T_body_link);
      addCapsules(link, body, T_body_link);
    }
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      if (!child) throw Error(file_, "joint '" + joint->name + "': unknown child link");
      const Eigen::Isometry3d T_body_joint =
          T_body_link * toIsometry(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        visit(*child, body, T_body_joint);
      } else if (joint->type == urdf::Joint::REVOLUTE) {
        const int new_body = addBody(*joint, *child, body, T_body_joint);
        visit(*child, new_body, Eigen::Isometry3d::Identity());
      } else {
        throw Error(file_, "joint '" + joint->name +
                               "': unsupported joint type (samfov supports revolute and fixed)");
      }
    }
  }

  int addBody(const urdf::Joint& joint, const urdf::Link& child, int parent_body,
              const Eigen::Isometry3d& T_parent_joint) {
    if (parent_body != num_bodies_ - 1) {
      throw Error(file_, "joint '" + joint.name +
                             "': the revolute joints do not form one chain (a branch starts here)");
    }
    if (num_bodies_ >= kDof) {
      throw Error(file_, "joint '" + joint.name + "': more than " + std::to_string(kDof) +
                             " revolute joints");
    }
    Body& b = model_.bodies[num_bodies_];
    b.joint_name = joint.name;
    b.link_name = child.name;
    b.T_parent_joint = T_parent_joint;
    if (!T_parent_joint.matrix().allFinite()) {
      throw Error(file_, "joint '" + joint.name + "': <origin>: expected finite numbers");
    }
    b.axis = {joint.axis.x, joint.axis.y, joint.axis.z};
    if (b.axis.norm() < 1e-9) throw Error(file_, "joint '" + joint.name + "': zero <axis>");
    b.axis.normalize();
    if (!joint.limits) throw Error(file_, "joint '" + joint.name + "': missing <limit>");
    b.limits = {joint.limits->lower, joint.limits->upper, joint.limits->effort,
                joint.limits->velocity};
    if (!(b.limits.lower < b.limits.upper) || !(b.limits.effort > 0.0) ||
        !(b.limits.velocity > 0.0) || !std::isfinite(b.limits.lower) ||
        !std::isfinite(b.limits.upper) || !std::isfinite(b.limits.effort) ||
        !std::isfinite(b.limits.velocity)) {
      throw Error(file_, "joint '" + joint.name +
                             "': <limit> needs lower < upper and positive effort and velocity");
    }
    if (joint.dynamics) {
      b.damping = joint.dynamics->damping;
      b.friction = joint.dynamics->friction;
    }
    has_inertial_[num_bodies_] = static_cast<bool>(child.inertial);
    return num_bodies_++;
  }

  void addInertia(const urdf::Link& link, int body, const Eigen::Isometry3d& T_body_link) {
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    const Eigen::Isometry3d T_body_inertial = T_body_link * toIsometry(in.origin);
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Matrix3d R = T_body_inertial.linear();
    checkInertial(link.name, in.mass, I);
    if (!T_body_inertial.matrix().allFinite()) {
      throw Error(file_, "link '" + link.name + "': <inertial><origin>: expected finite numbers");
    }
    inertia_[body].add(in.mass, T_body_inertial.translation(), R * I * R.transpose());
  }

  // A rigid body's mass is finite and >= 0, and its inertia about the COM is a physical one: its
  // principal moments are finite and >= 0 (> 0 with a mass: positive definite) and each is at
  // most the sum of the other two (the triangle inequality).
  void checkInertial(const std::string& link, double mass, const Eigen::Matrix3d& I) const {
    const std::string where = "link '" + link + "': <inertial>: ";
    if (!std::isfinite(mass) || mass < 0.0) {
      throw Error(file_, where + "<mass value>: expected a finite number >= 0, got " +
                             std::to_string(mass));
    }
    if (!I.allFinite()) throw Error(file_, where + "<inertia>: expected finite numbers");
    const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    const double tolerance = 1e-9 * std::max(1.0, moments.cwiseAbs().maxCoeff());
    std::ostringstream text;
    text << " (principal moments " << moments[0] << ", " << moments[1] << ", " << moments[2] << ")";
    const std::string values = text.str();
    if (mass > 0.0 ? !(moments.minCoeff() > 0.0) : moments.minCoeff() < -tolerance) {
      throw Error(file_, where + "<inertia>: expected a positive " +
                             std::string(mass > 0.0 ? "definite" : "semi-definite") + " tensor" +
                             values);
    }
    for (int k = 0; k < 3; ++k) {
      if (moments[k] > moments[(k + 1) % 3] + moments[(k + 2) % 3] + tolerance) {
        throw Error(file_, where +
                               "<inertia>: not a rigid body's: a principal moment exceeds the sum "
                               "of the other two (triangle inequality)" +
                               values);
      }
    }
  }

  void addCapsules(const urdf::Link& link, int body, const Eigen::Isometry3d& T_body_link) {
    for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
      if (!collision || !collision->geometry) continue;
      if (collision->geometry->type != urdf::Geometry::CYLINDER) continue;
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision->geometry);
      if (!std::isfinite(cylinder.radius) || !std::isfinite(cylinder.length) ||
          cylinder.radius < 0.0 || cylinder.length < 0.0) {
        throw Error(file_, "link '" + link.name +
                               "': <collision><cylinder>: expected finite radius and length >= 0");
      }
      model_.capsules.push_back({link.name, body, T_body_link * toIsometry(collision->origin),
                                 cylinder.radius, cylinder.length});
    }
  }

  const urdf::ModelInterface& urdf_;
  std::string file_;
  RobotDescription desc_;
  RobotModel model_;
  int num_bodies_ = 0;
  std::array<InertiaSum, kDof> inertia_;
  std::array<bool, kDof> has_inertial_{};
};

// Keeps the first error urdfdom logs, on one line.
class UrdfdomMessages : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    std::string line = text;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    if (first_error.empty()) {
      first_error = line;
    } else if (first_error.find("Link [") == std::string::npos &&
               first_error.find("Joint [") == std::string::npos &&
               (line.find("Link [") != std::string::npos ||
                line.find("Joint [") != std::string::npos)) {
      first_error += " (" + line + ")";  // the element, which the first message may not name
    }
  }
  std::string first_error;
};

// The deepest element nesting loadUrdfString accepts. urdfdom's XML parser recurses once per
// level and overflows the stack (a segfault) on a few ten thousand; a URDF needs a handful.
constexpr int kMaxXmlDepth = 100;

// The element nesting depth of `xml`, counted without parsing (comments, CDATA, processing
// instructions and declarations skipped); stops counting past `limit`.
int xmlNestingDepth(const std::string& xml, int limit) {
  int depth = 0, deepest = 0;
  for (std::size_t i = xml.find('<'); i != std::string::npos && deepest <= limit;
       i = xml.find('<', i + 1)) {
    const auto skipTo = [&](const char* end) {
      const std::size_t at = xml.find(end, i);
      return at == std::string::npos ? xml.size() : at;
    };
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skipTo("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skipTo("]]>");
    } else if (xml.compare(i, 2, "<?") == 0 || xml.compare(i, 2, "<!") == 0) {
      i = skipTo(">");
    } else if (xml.compare(i, 2, "</") == 0) {
      --depth;
    } else {
      const std::size_t close = xml.find('>', i);
      if (close == std::string::npos) break;
      if (xml[close - 1] != '/') deepest = std::max(deepest, ++depth);
      i = close;
    }
    if (i >= xml.size()) break;
  }
  return deepest;
}

}  // namespace

RobotModel loadUrdfString(const std::string& xml, const std::string& name,
                          const RobotDescription& description) {
  // urdfdom reports why a parse failed (e.g. "Joint [a2] is of type REVOLUTE but it does not
  // specify limits") only through console_bridge. Collect that instead of printing it, so the one
  // error line names the file and the element.
  if (xmlNestingDepth(xml, kMaxXmlDepth) > kMaxXmlDepth) {
    throw Error(name, "malformed URDF: elements nested deeper than " +
                          std::to_string(kMaxXmlDepth) + " levels");
  }
  UrdfdomMessages messages;
  const console_bridge::LogLevel previous_level = console_bridge::getLogLevel();
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
  console_bridge::useOutputHandler(&messages);
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  console_bridge::setLogLevel(previous_level);
  // urdfdom may log an error (e.g. "Inertial: mass [nan] is not a float") and still return a
  // model with the field left at zero: any logged error is an error.
  if (!urdf || !messages.first_error.empty()) {
    throw Error(name, "malformed URDF: " + (messages.first_error.empty()
                                                ? std::string("urdfdom could not parse it")
                                                : messages.first_error));
  }
  return ChainBuilder(*urdf, name, description).build();
}

RobotModel loadUrdf(const std::string& path) {
  const bool is_description = path.size() > 5 && path.compare(path.size() - 5, 5, ".yaml") == 0;
  const RobotDescription description =
      is_description ? loadRobotDescription(path) : robotDescriptionFor(path);
  requireReadableFile(description.urdf,
                      is_description ? "URDF file (urdf: of " + path + ")" : "URDF file");
  std::ifstream in(description.urdf);
  if (!in) {
    throw Error(description.urdf, is_description ? "cannot open URDF file (urdf: of " + path + ")"
                                                 : std::string("cannot open URDF file"));
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return loadUrdfString(ss.str(), description.urdf, description);
}

std::string modelsDir() { return dataPath("models"); }

std::string defaultUrdfPath() { return modelsDir() + "/sam.urdf"; }

}  // namespace samfov
