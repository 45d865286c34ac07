// URDF text -> loadUrdfString, then kinematics and dynamics at q = 0 on whatever loads (a model
// the loader accepts must be one the real-time code can run on).
#include "fuzz_util.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const samfov::RobotModel model =
        samfov::loadUrdfString(samfov::fuzz::asString(data, size), "fuzz.urdf");
    samfov::RobotData rd;
    const samfov::VectorN q = samfov::VectorN::Zero();
    samfov::forwardKinematics(model, rd, q);
    samfov::computeMassMatrix(model, rd, q);
    samfov::computeGravity(model, rd, q);
  });
}
