// Loads a URDF through the installed samfov::model and prints its total mass and M(q = 0)(0, 0).
#include <cstdio>

#include "samfov/core/error.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/urdf_loader.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: samfov_consumer URDF\n");
    return 2;
  }
  try {
    const samfov::RobotModel model = samfov::loadUrdf(argv[1]);
    samfov::RobotData data;
    const samfov::MatrixN& M = samfov::computeMassMatrix(model, data, samfov::VectorN::Zero());
    std::printf("total_mass %.6f M00 %.6f\n", model.totalMass(), M(0, 0));
  } catch (const samfov::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
