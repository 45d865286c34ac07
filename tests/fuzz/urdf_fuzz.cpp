// URDF text -> loadUrdfString, then the model's invariants and kinematics and dynamics at q = 0
// on whatever loads: a model the loader accepts must be one the real-time code can run on, so an
// accepted non-finite or unphysical number is a bug (reported as a crash), not a rejection.
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "fuzz_util.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace {

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "urdf_fuzz: the loader accepted %s\n", what);
  __builtin_trap();
}

void checkModel(const samfov::RobotModel& model) {
  for (const samfov::Body& b : model.bodies) {
    require(b.T_parent_joint.matrix().allFinite() && b.axis.allFinite(), "a non-finite origin");
    require(std::isfinite(b.mass) && b.mass >= 0.0, "a NaN or negative mass");
    require(b.com.allFinite() && b.inertia_com.allFinite(), "a non-finite inertia");
    const Eigen::Vector3d eig =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia_com, Eigen::EigenvaluesOnly)
            .eigenvalues();
    require(eig.minCoeff() >= -1e-9 * (1.0 + eig.cwiseAbs().maxCoeff()), "a negative inertia");
    require(std::isfinite(b.limits.lower) && std::isfinite(b.limits.upper) &&
                b.limits.lower <= b.limits.upper,
            "joint limits that are not finite or not ordered");
    require(std::isfinite(b.limits.effort) && std::isfinite(b.limits.velocity) &&
                b.limits.effort >= 0.0 && b.limits.velocity >= 0.0,
            "a NaN or negative effort or velocity limit");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return samfov::fuzz::guarded([&] {
    const samfov::RobotModel model =
        samfov::loadUrdfString(samfov::fuzz::asString(data, size), "fuzz.urdf");
    checkModel(model);
    samfov::RobotData rd;
    const samfov::VectorN q = samfov::VectorN::Zero();
    samfov::forwardKinematics(model, rd, q);
    require(samfov::computeMassMatrix(model, rd, q).allFinite(), "a model with a NaN mass matrix");
    require(samfov::computeGravity(model, rd, q).allFinite(), "a model with NaN gravity torques");
  });
}
