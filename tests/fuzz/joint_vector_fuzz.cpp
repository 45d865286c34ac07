// The CLI's --q / --qd text (tools/samfov/cli_util.cpp, parseJointVector), then the joint-limit
// check against SAM's URDF. The first byte picks --deg.
#include "cli_util.hpp"
#include "fuzz_util.hpp"
#include "samfov/model/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const samfov::RobotModel model =
      samfov::loadUrdf(std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf");
  if (size == 0) return 0;
  const bool degrees = (data[0] & 1) != 0;
  return samfov::fuzz::guarded([&] {
    const samfov::VectorN q =
        samfov::cli::parseJointVector(samfov::fuzz::asString(data + 1, size - 1), "--q", degrees);
    samfov::cli::checkJointLimits(model, q, "--q", degrees, false);
  });
}
