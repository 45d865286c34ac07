#pragma once
/// @file
/// The libapriltag tag families samfov knows, in one table shared by the detector and the
/// renderer (which draws tags from the family's own bit patterns). No apriltag header here.

#include <memory>
#include <string>

struct apriltag_family;  // libapriltag's apriltag_family_t

namespace samfov {

using AprilTagFamilyPtr = std::unique_ptr<apriltag_family, void (*)(apriltag_family*)>;

/// Creates the family with this name (e.g. "tag36h11"); an empty pointer if the name is not one
/// of supportedAprilTagFamilies() (declared in apriltag_detector.hpp).
AprilTagFamilyPtr createAprilTagFamily(const std::string& name);

}  // namespace samfov
