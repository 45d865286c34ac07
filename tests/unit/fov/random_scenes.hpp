#pragma once
// Random scenes and states for the FoV solver's brute-force comparison: the box anywhere under
// the arm's reach at any orientation, a start configuration reached from the default one by a
// random base turn (the arm reconfigured, tool held) and random arm joint offsets, and a
// random joystick frame. Reproducible from the seed.
#include <random>

#include "fov_test_util.hpp"
#include "samfov/fov/arm_predictor.hpp"
#include "samfov/fov/view_targets.hpp"

namespace samfov::test {

struct RandomFovCase {
  VectorN q;
  Scene scene;
  fov::JoystickFrame joystick = fov::JoystickFrame::kWorld;
};

inline RandomFovCase randomFovCase(std::mt19937& rng) {
  RandomFovCase c;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  c.scene = defaultScene();
  const Eigen::Vector3d p0 = c.scene.T_W_O.translation();
  c.scene.T_W_O = Eigen::Translation3d(p0 + Eigen::Vector3d(0.1 * u(rng), 0.15 * u(rng), 0.0)) *
                  Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ());
  VectorN q = startQ();
  for (int i = 1; i < kDof; ++i) q[i] += deg(8.0) * u(rng);
  fov::ArmPredictor predictor(samModel());
  predictor.reset(q);
  const fov::ArmPrediction turned = predictor.predict(deg(60.0) * u(rng));
  c.q = turned.ok() ? turned.q : q;
  c.joystick = u(rng) > 0.0 ? fov::JoystickFrame::kWorld : fov::JoystickFrame::kBase;
  return c;
}

}  // namespace samfov::test
