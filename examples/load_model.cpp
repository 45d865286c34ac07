// Example: load SAM's URDF and evaluate the rigid-body model at one configuration: the mass
// matrix M(q), the gravity torques g(q) and the pose of a frame looked up by name.
//
// Run (from a build tree or an install):
//   build/examples/load_model                      # models/sam.urdf of samfov's data folder
//   build/examples/load_model my_robot.urdf        # any URDF samfov can load
//   build/examples/load_model my_robot.urdf lwr_flange   # another frame (a URDF link name)
// Output: examples/README.md.
#include <Eigen/Cholesky>

#include <cmath>
#include <iomanip>
#include <iostream>

#include "samfov/core/error.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/urdf_loader.hpp"

int main(int argc, char** argv) {
  try {
    // The RobotModel is built once (it allocates, may throw); the algorithms then only read it
    // and write their results into a RobotData, which is the scratch space.
    const std::string urdf = argc > 1 ? argv[1] : samfov::defaultUrdfPath();
    const samfov::RobotModel model = samfov::loadUrdf(urdf);
    samfov::RobotData data;
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "robot '" << model.name << "' from " << urdf << ", " << samfov::kDof
              << " joints, total mass " << model.totalMass() << " kg\n";

    // q[0] is the base yaw, q[1..7] the arm (A1, A2, E1, A3, A4, A5, A6). A bent arm: the
    // straight-hanging one is singular for the controller.
    samfov::VectorN q;
    q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
    q *= M_PI / 180.0;

    // Each algorithm runs its own kinematics pass, so the calls are independent of each other.
    const samfov::MatrixN& M = samfov::computeMassMatrix(model, data, q);
    std::cout << std::setprecision(4);
    const Eigen::IOFormat rows(Eigen::StreamPrecision, 0, " ", "\n", "  [", "]");
    const Eigen::IOFormat vector(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", "", "", "",
                                 "[", "]");
    std::cout << "M(q) [kg m^2] =\n" << M.format(rows) << "\n";
    // M is symmetric positive definite for any q: Cholesky (LLT) succeeds.
    std::cout << "M symmetric positive definite: "
              << ((M - M.transpose()).norm() < 1e-9 && M.llt().info() == Eigen::Success ? "yes"
                                                                                        : "no")
              << "\n";
    const samfov::VectorN g = samfov::computeGravity(model, data, q);  // a copy: data.g is reused
    std::cout << "g(q) [Nm] = " << g.transpose().format(vector) << "\n";
    // g(q) is also the inverse dynamics at rest, tau = rnea(q, 0, 0).
    const samfov::VectorN& tau_rest =
        samfov::rnea(model, data, q, samfov::VectorN::Zero(), samfov::VectorN::Zero());
    std::cout << "|g(q) - rnea(q, 0, 0)| = " << std::scientific << (g - tau_rest).norm()
              << std::fixed << " Nm\n";

    // Frames are the URDF's links, found by name once (frameId throws if there is none).
    const std::string frame = argc > 2 ? argv[2] : "tool_tip";
    const int tool = model.frameId(frame);
    samfov::forwardKinematics(model, data, q);
    const Eigen::Isometry3d T_W_tool = samfov::framePose(model, data, tool);
    std::cout << frame
              << " in W: position [m] = " << T_W_tool.translation().transpose().format(vector)
              << "\n  rotation =\n"
              << T_W_tool.linear().format(rows) << "\n";
  } catch (const samfov::Error& e) {
    // samfov throws only at I/O boundaries (files, arguments), with a one-line message.
    std::cerr << "load_model: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
