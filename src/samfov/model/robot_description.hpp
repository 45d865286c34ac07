#pragma once
/// @file
/// Which links of a URDF play the roles samfov needs (docs/architecture.md, Robot description).
/// A small YAML file next to the URDF, `<name>.robot.yaml` beside `<name>.urdf`:
///
///   urdf: sam.urdf                # relative to this file
///   frames:
///     tool_tip: tool_tip          # E, the point task 1 controls (required)
///     flange: lwr_flange          # F, where a hand-eye camera (mount_frame lwr_flange) sits
///     platform: platform          # B, the body the base yaw turns; an eye-to-hand camera's mount
///     arm_base: lwr_base          # A, the arm's first fixed link
///     cam0: cam0_optical          # optional: the URDF's own optical frames, for cross-checks
///     cam1: cam1_optical
///   joints: [base_yaw, a1, a2, e1, a3, a4, a5, a6]   # optional: the chain, in order
///
/// Every key of `frames` has SAM's link name as its default; a URDF without a description
/// file is read with those defaults.

#include <string>
#include <vector>

namespace samfov {

struct RobotDescription {
  std::string source_file;  // the description's path; empty for the built-in SAM defaults
  std::string urdf;         // the URDF, resolved relative to the description's folder
  std::string tool_tip = "tool_tip";
  std::string flange = "lwr_flange";
  std::string platform = "platform";
  std::string arm_base = "lwr_base";
  std::string cam0 = "cam0_optical";  // optional frames: absent links are not an error
  std::string cam1 = "cam1_optical";
  std::vector<std::string> joints;  // empty: any 8 revolute joints in one chain
};

/// Reads a robot description. Throws samfov::Error naming the file and the key on a missing
/// file, an unknown key, a missing `urdf`, a non-string frame or a `joints` list that is not 8
/// names.
RobotDescription loadRobotDescription(const std::string& path);

/// The description that goes with a URDF: `<stem>.robot.yaml` in the URDF's folder when it
/// exists (its `urdf` must name this URDF), else SAM's defaults with `urdf` = `urdf_path`.
RobotDescription robotDescriptionFor(const std::string& urdf_path);

}  // namespace samfov
