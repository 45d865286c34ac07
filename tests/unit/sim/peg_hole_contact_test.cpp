// Peg-in-hole contact: the 25 mm flat-ended peg in the default 30 mm hole and in the tight 27 mm
// chamfered one (models/scene_tight.yaml), driven by a Cartesian impedance on the truth; the
// clearance the colliders leave; the contact wrench on the peg against known pushes; friction.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "samfov/core/error.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kPegRadius = 0.0125;

const Scene& defaultScene() {
  static const Scene s = loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene.yaml");
  return s;
}
const Scene& tightScene() {
  static const Scene s = loadScene(std::string(SAMFOV_SOURCE_DIR) + "/models/scene_tight.yaml");
  return s;
}

VectorN startPose() {  // datasets/scenarios default: [0, 0, -16.2, 0, 68.3, 0, 84.5, 0] deg
  VectorN q;
  q << 0.0, 0.0, -16.2, 0.0, 68.3, 0.0, 84.5, 0.0;
  return q * kDeg;
}

const Frame& tipFrame() {
  const RobotModel& model = simtest::samModel();
  return model.frames[static_cast<std::size_t>(model.ee_frame)];
}
int pegBody() { return tipFrame().body; }
Eigen::Vector3d tipInBody() { return tipFrame().T_body_frame.translation(); }

Eigen::Isometry3d tipPose(const BulletSimulator& sim) {
  return sim.trueBodyPose(pegBody()) * tipFrame().T_body_frame;
}

// A vertical peg (tool z pointing down) with its tip at p_W.
Eigen::Isometry3d verticalToolAt(const Eigen::Vector3d& p_W) {
  const RobotModel& model = simtest::samModel();
  RobotData data;
  forwardKinematics(model, data, startPose());
  Eigen::Isometry3d T = framePose(model, data, model.ee_frame);
  const Eigen::Vector3d z = T.linear().col(2);
  T.linear() = Eigen::Quaterniond::FromTwoVectors(z, -Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               T.linear();
  T.translation() = p_W;
  return T;
}

VectorN solveIk(const Eigen::Isometry3d& T_W_target) {
  const RobotModel& model = simtest::samModel();
  RobotData data;
  IkOptions options;
  options.locked[0] = true;
  const IkResult r =
      solveFramePoseIk(model, data, model.ee_frame, T_W_target, startPose(), options);
  EXPECT_EQ(r.status, IkStatus::kConverged) << "IK left " << r.position_error_m << " m";
  return r.q;
}

// A point of the scene: the hole's mouth plus an offset along the box's axes.
Eigen::Vector3d atMouth(const Scene& scene, const Eigen::Vector3d& offset_O) {
  return scene.T_W_H() * offset_O;
}

// Cartesian impedance at the tool tip on the truth model (ideal SimParams: truth = model):
//   tau = g + C qd + J^T [K e - D V + R^T f_ff; K_r e_r - D_r w] - d qd,
// the error and twist in the tool axes (z along the peg, down), the vertical spring force
// clamped to +-f_z_max.
struct Gains {
  double k_xy = 3000.0;  // N/m, lateral (tool x, y)
  double k_z = 2000.0;   // N/m, along the peg
  double f_z_max = 10.0;
  double d_lin = 100.0;  // N s/m
  double k_rot = 30.0;   // N m/rad
  double d_tilt = 2.0;   // N m s/rad about the tool's x, y (the arm rocks about a held tip)
  double d_roll = 0.1;   // about the peg's axis (A6 carries 4.3e-4 kg m^2: d dt / I < 2 at 1 kHz)
  double joint_damping = 0.1;
};

class Impedance {
 public:
  explicit Impedance(const Gains& gains) : gains_(gains) {}
  RobotCommand command(const RobotState& state, const Eigen::Isometry3d& T_ref,
                       const Eigen::Vector3d& f_ff_W = Eigen::Vector3d::Zero()) {
    const RobotModel& model = simtest::samModel();
    computeAllTerms(model, data_, state.q, state.qd);
    forwardKinematics(model, data_, state.q, state.qd);
    const Eigen::Isometry3d T = framePose(model, data_, model.ee_frame);
    const Vector6 e = bodyPoseError(T, T_ref);
    const Vector6 V = frameBodyTwist(model, data_, model.ee_frame);
    Vector6 w;
    w[0] = gains_.k_xy * e[0];
    w[1] = gains_.k_xy * e[1];
    w[2] = std::clamp(gains_.k_z * e[2], -gains_.f_z_max, gains_.f_z_max);
    w.head<3>() += T.linear().transpose() * f_ff_W - gains_.d_lin * V.head<3>();
    w.tail<3>() =
        gains_.k_rot * e.tail<3>() -
        Eigen::Vector3d(gains_.d_tilt, gains_.d_tilt, gains_.d_roll).cwiseProduct(V.tail<3>());
    frameBodyJacobian(model, data_, model.ee_frame, J_);
    RobotCommand command;
    command.tau =
        data_.g + data_.C * state.qd + J_.transpose() * w - gains_.joint_damping * state.qd;
    return command;
  }

 private:
  Gains gains_;
  RobotData data_;
  Matrix6N J_;
};

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

struct Insertion {
  double min_tip_depth_m = -1.0;     // deepest tip position below the mouth
  double final_tip_depth_m = 0.0;    // at the end
  double final_axis_offset_m = 0.0;  // peg axis from the hole axis, at the end
  double final_tilt_rad = 0.0;       // peg axis from the vertical, at the end
  double max_force_in_bore_N = 0.0;  // |contact force| while the tip is > 1 mm above the bottom
  double max_lateral_force_N = 0.0;  // over the whole run
  double peak_force_N = 0.0;         // largest substep force
  ContactWrench final_wrench;
};

// The vertical peg, at offset (dx, 0) (box axes) from the hole's axis: a smooth approach from
// 30 mm to 3 mm above the mouth (0.6 s), 0.2 s to settle, then down at 50 mm/s towards 6 mm
// below the hole's bottom (the vertical spring's force then clamps at 10 N), held 0.4 s.
Insertion insert(const Scene& scene, double dx, const Gains& gains) {
  const RobotModel& model = simtest::samModel();
  const Eigen::Vector3d above = atMouth(scene, Eigen::Vector3d(dx, 0.0, 0.03));
  const Eigen::Vector3d near = atMouth(scene, Eigen::Vector3d(dx, 0.0, 0.003));
  const Eigen::Vector3d goal =
      atMouth(scene, Eigen::Vector3d(dx, 0.0, -scene.hole_depth_m - 0.006));
  const double speed = 0.05, t_descent = 0.8,
               t_end = t_descent + (near - goal).norm() / speed + 0.4;
  const Eigen::Isometry3d T_above = verticalToolAt(above);
  BulletSimulator sim(model, SimParams());
  sim.addStaticScene(scene);
  sim.reset(solveIk(T_above));
  Impedance controller(gains);
  const Eigen::Isometry3d T_W_H = scene.T_W_H();
  Insertion out;
  while (sim.time() < t_end) {
    Eigen::Isometry3d T_ref = T_above;
    const double t = sim.time();
    T_ref.translation() =
        t < t_descent
            ? above + smoothstep(t / 0.6) * (near - above)
            : near + std::min(1.0, speed * (t - t_descent) / (near - goal).norm()) * (goal - near);
    sim.write(controller.command(sim.read(), T_ref));
    sim.advance();
    EXPECT_TRUE(sim.healthy());
    const Eigen::Isometry3d T_tip = tipPose(sim);
    const Eigen::Vector3d tip_H = T_W_H.inverse() * T_tip.translation();
    const ContactWrench w = sim.contactWrenchOnBody(pegBody(), tipInBody());
    out.min_tip_depth_m = std::max(out.min_tip_depth_m, -tip_H.z());
    if (-tip_H.z() < scene.hole_depth_m - 0.001) {
      out.max_force_in_bore_N = std::max(out.max_force_in_bore_N, w.force_W.norm());
    }
    out.max_lateral_force_N = std::max(out.max_lateral_force_N, w.force_W.head<2>().norm());
    out.peak_force_N = std::max(out.peak_force_N, w.peak_force_N);
    out.final_wrench = w;
    out.final_tip_depth_m = -tip_H.z();
    out.final_axis_offset_m = tip_H.head<2>().norm();
    out.final_tilt_rad = std::acos(std::min(1.0, -T_tip.linear().col(2).z()));
  }
  return out;
}

void print(const char* what, const Insertion& r) {
  std::cout << "[sim] " << what << ": deepest " << r.min_tip_depth_m * 1e3 << " mm, final depth "
            << r.final_tip_depth_m * 1e3 << " mm, axis offset " << r.final_axis_offset_m * 1e3
            << " mm, |F| in the bore " << r.max_force_in_bore_N << " N, max lateral "
            << r.max_lateral_force_N << " N, peak " << r.peak_force_N << " N, tilt "
            << r.final_tilt_rad << " rad, final F_W " << r.final_wrench.force_W.transpose()
            << " N\n";
}

// loadScene's error for models/scene_tight.yaml with `from` replaced by `to` ("" if none).
std::string tightSceneError(const std::string& from, const std::string& to) {
  std::ifstream in(std::string(SAMFOV_SOURCE_DIR) + "/models/scene_tight.yaml");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const std::string path = ::testing::TempDir() + "samfov_scene_tight_" +
                           std::to_string(::getpid()) + "_" + std::to_string(text.size()) + ".yaml";
  std::ofstream(path) << text;
  std::string message;
  try {
    loadScene(path);
  } catch (const Error& e) {
    message = e.what();
  }
  std::remove(path.c_str());
  return message;
}

TEST(PegHole, TightSceneLoadsWithItsChamfer) {
  const Scene& tight = tightScene();
  EXPECT_DOUBLE_EQ(tight.hole_diameter_m, 0.027);
  EXPECT_DOUBLE_EQ(tight.hole_chamfer_m, 0.002);
  EXPECT_DOUBLE_EQ(defaultScene().hole_chamfer_m, 0.0);
  EXPECT_TRUE(tight.T_W_O.isApprox(defaultScene().T_W_O));
  EXPECT_EQ(tight.tags.size(), defaultScene().tags.size());
  // The parser refuses a negative, a too wide or a non-finite chamfer, and a misspelt key.
  for (const char* bad : {"chamfer_m: -0.001", "chamfer_m: 0.06", "chamfer_m: 0.2",
                          "chamfer_m: .nan", "chamfer: 0.002"}) {
    const std::string message = tightSceneError("chamfer_m: 0.002", bad);
    EXPECT_NE(message.find("chamfer"), std::string::npos) << bad << ": " << message;
  }
  EXPECT_EQ(tightSceneError("chamfer_m: 0.002", "chamfer_m: 0.0"), "");
  // The simulator refuses a chamfer the box cannot hold, and a body out of range.
  Scene bad = tight;
  bad.hole_chamfer_m = bad.hole_depth_m;
  BulletSimulator sim(simtest::samModel(), SimParams());
  EXPECT_THROW(sim.addStaticScene(bad), Error);
  EXPECT_THROW((void)sim.contactWrenchOnBody(kDof), Error);
  EXPECT_EQ(sim.contactWrenchOnBody(pegBody()).points, 0);
}

// (a) Centred and vertical, the peg goes down both holes without touching their walls and stops
// on the bottom, pressed by the vertical spring's clamped 10 N (still rocking slightly on its
// rim 0.4 s after touching down: 0.2 N, 0.4 N sideways).
TEST(PegHole, CentredPegReachesTheBottomOfBothHolesUntouched) {
  for (const Scene* scene : {&defaultScene(), &tightScene()}) {
    const Insertion r = insert(*scene, 0.0, Gains());
    print(scene == &defaultScene() ? "centred, 30 mm hole" : "centred, 27 mm hole", r);
    EXPECT_GT(r.min_tip_depth_m, 0.9 * scene->hole_depth_m);
    EXPECT_NEAR(r.final_tip_depth_m, scene->hole_depth_m, 1e-3);  // on the bottom
    EXPECT_EQ(r.max_force_in_bore_N, 0.0);                        // no wall contact on the way
    EXPECT_NEAR(r.final_wrench.force_W.z(), 10.0, 1.0);           // the clamped spring
    EXPECT_LT(r.final_wrench.force_W.head<2>().norm(), 1.5);
  }
}

// The clearance the colliders leave (no margin narrows it): the vertical peg placed 20 mm deep in
// the 27 mm bore at a lateral offset, towards a flat of the 16-gon (0 deg) and towards a corner
// (11.25 deg), touches iff the offset exceeds the 1 mm radial clearance (1.02 mm towards a
// corner: the peg then meets the two flats beside it). Measured: first touch at 1.005 mm
// (flat) and 1.03 mm (corner), none at 1.00 / 1.02 mm (GJK resolves about 10 um).
TEST(PegHole, TightBoreClearanceIsOneMillimetre) {
  const RobotModel& model = simtest::samModel();
  const Scene& scene = tightScene();
  for (const double angle : {0.0, 11.25 * kDeg}) {
    for (const double offset : {0.99e-3, 1.04e-3}) {
      const Eigen::Vector3d p = atMouth(
          scene, Eigen::Vector3d(offset * std::cos(angle), offset * std::sin(angle), -0.02));
      BulletSimulator sim(model, SimParams());
      sim.addStaticScene(scene);
      sim.reset(solveIk(verticalToolAt(p)));
      RobotData data;
      RobotCommand hold;
      hold.tau = computeGravity(model, data, sim.trueQ());
      sim.write(hold);
      sim.advance();
      const ContactWrench w = sim.contactWrenchOnBody(pegBody());
      std::cout << "[sim] 27 mm bore, offset " << offset * 1e3 << " mm at " << angle / kDeg
                << " deg: " << w.points << " points, |F| " << w.force_W.norm() << " N\n";
      if (offset < 1e-3) {
        EXPECT_EQ(w.points, 0);
        EXPECT_EQ(w.force_W.norm(), 0.0);
      } else {
        EXPECT_GT(w.points, 0);
        EXPECT_GT(w.force_W.head<2>().norm(), 0.0);
      }
    }
  }
}

// (b) Off-centre in the tight hole (1 mm radial clearance, 2 mm chamfer). 2.5 mm: the peg's rim
// lands on the chamfer, 1.5 mm into it. With a compliant lateral spring (300 N/m) the 45 deg
// slope slides it to the axis and in, to the bottom. With a stiff one (3000 N/m) it slides until
// the spring holds it (1.7 mm off the axis, more than the clearance) and stops on the chamfer's
// lower edge, 2.2 mm deep, pushed towards the axis by 1.8 N (the spring's 2.4 N less the tilt's
// share). 4 mm: the rim is beyond the chamfer and the peg rests on the top face, its tip 0.05 mm
// below it (the end face overhangs the chamfer).
TEST(PegHole, OffCentrePegOnTheChamferOrTheTopFace) {
  const Scene& scene = tightScene();
  Gains compliant;
  compliant.k_xy = 300.0;
  compliant.d_lin = 30.0;
  const Insertion in = insert(scene, 0.0025, compliant);
  print("2.5 mm off, compliant", in);
  EXPECT_GT(in.min_tip_depth_m, 0.9 * scene.hole_depth_m);
  EXPECT_LT(in.final_axis_offset_m, 1.0e-3);  // inside the bore

  const Insertion stuck = insert(scene, 0.0025, Gains());
  print("2.5 mm off, stiff", stuck);
  EXPECT_GT(stuck.min_tip_depth_m, 0.5e-3);                         // down the chamfer
  EXPECT_LT(stuck.min_tip_depth_m, scene.hole_chamfer_m + 0.5e-3);  // not into the bore
  EXPECT_GT(stuck.final_axis_offset_m, 1.0e-3);
  EXPECT_LT(stuck.final_wrench.force_W.x(), -0.5);  // the chamfer pushes it towards the axis
  EXPECT_GT(stuck.final_wrench.force_W.x(), -4.0);
  EXPECT_NEAR(stuck.final_wrench.force_W.z(), 10.0, 0.5);

  const Insertion top = insert(scene, 0.004, compliant);
  print("4 mm off, compliant", top);
  EXPECT_LT(std::abs(top.min_tip_depth_m), 0.2e-3);
  EXPECT_LT(std::abs(top.final_tip_depth_m), 0.2e-3);
  EXPECT_GT(top.final_axis_offset_m, 3.0e-3);
  EXPECT_NEAR(top.final_wrench.force_W.z(), 10.0, 0.2);
}

// Holds the vertical peg on the top face, 10 cm from the hole, with no vertical spring: the
// controller pushes with f_push_W (and setExternalForce adds f_ext_W at the tip); returns the
// tip's lateral travel over the last second and the contact wrench at the end.
struct Push {
  double lateral_travel_m = 0.0;
  ContactWrench wrench;
};
Push pushOnTopFace(const Eigen::Vector3d& f_push_W, const Eigen::Vector3d& f_ext_W,
                   double k_xy = 3000.0, const SimParams& params = SimParams()) {
  const RobotModel& model = simtest::samModel();
  const Scene& scene = defaultScene();
  const Eigen::Isometry3d T_on = verticalToolAt(atMouth(scene, Eigen::Vector3d(-0.1, 0.0, 0.0)));
  BulletSimulator sim(model, params);
  sim.addStaticScene(scene);
  sim.reset(solveIk(T_on));
  Gains gains;
  gains.k_z = 0.0;
  gains.k_xy = k_xy;
  Impedance controller(gains);
  Push out;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2000; ++k) {
    if (k == 500) {
      sim.setExternalForce(pegBody(), f_ext_W, tipInBody());
    }
    if (k == 1000) start = tipPose(sim).translation();
    sim.write(controller.command(sim.read(), T_on,
                                 k < 500 ? Eigen::Vector3d(0, 0, f_push_W.z()) : f_push_W));
    sim.advance();
    EXPECT_TRUE(sim.healthy());
  }
  out.lateral_travel_m = (tipPose(sim).translation() - start).head<2>().norm();
  out.wrench = sim.contactWrenchOnBody(pegBody(), tipInBody());
  return out;
}

// (c) At rest on the top face, the contact force on the peg balances the push: the controller's
// 20 N, then 20 N + 10 N of external force (setExternalForce at the tip). Measured: within 1e-4 N,
// 2e-4 N sideways, on the 6 rim points, the torque about the tip 1e-8 N m.
TEST(PegHole, ContactForceBalancesAKnownPush) {
  const Push p = pushOnTopFace(Eigen::Vector3d(0, 0, -20.0), Eigen::Vector3d::Zero());
  std::cout << std::setprecision(8) << "[sim] 20 N push: F_W " << p.wrench.force_W.transpose()
            << " N, torque at tip " << p.wrench.torque_W.transpose() << " N m, normal "
            << p.wrench.normal_force_N << " N, " << p.wrench.points << " points\n";
  EXPECT_NEAR(p.wrench.force_W.z(), 20.0, 0.01);
  EXPECT_NEAR(p.wrench.normal_force_N, 20.0, 0.01);
  EXPECT_LT(p.wrench.force_W.head<2>().norm(), 0.002);
  EXPECT_LT(p.wrench.torque_W.norm(), 1e-4);
  EXPECT_EQ(p.wrench.points, 6);
  EXPECT_LT(std::abs(p.wrench.point_W.z() - defaultScene().T_W_O.translation().z()), 1e-4);

  const Push q = pushOnTopFace(Eigen::Vector3d(0, 0, -20.0), Eigen::Vector3d(0, 0, -10.0));
  std::cout << "[sim] 20 N push + 10 N external: F_W " << q.wrench.force_W.transpose() << " N\n";
  EXPECT_NEAR(q.wrench.force_W.z(), 30.0, 0.01);
  EXPECT_LT(q.wrench.force_W.head<2>().norm(), 0.002);

  // The realistic truth (suspended platform: Bullet's link indices shift by 2; joint friction,
  // latency): the joints' Coulomb friction takes a share of the push. Measured: 19.3 N, 2.0 N
  // sideways.
  const Push r = pushOnTopFace(Eigen::Vector3d(0, 0, -20.0), Eigen::Vector3d::Zero(), 3000.0,
                               realisticSimParams());
  std::cout << "[sim] 20 N push, realistic truth: F_W " << r.wrench.force_W.transpose() << " N, "
            << r.wrench.points << " points\n";
  EXPECT_NEAR(r.wrench.force_W.z(), 20.0, 3.0);
  EXPECT_GT(r.wrench.points, 0);  // the platform tilts the peg (unmodelled): on 2 rim points
}

// (d) Friction, mu = 0.5, N = 20 N, the push at the tip with no lateral spring: 6 N sideways
// (0.6 mu N) sticks, the friction force on the peg -6 N; 14 N slides, against mu N = 10 N of
// friction. Along W x, W y and the diagonal (Bullet's friction is a cone, not a pyramid: 12 N at
// 45 deg slides).
TEST(PegHole, FrictionSticksBelowMuNAndSlidesAbove) {
  const Eigen::Vector3d down(0, 0, -20.0);
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d(1, 1, 0).normalized()};
  for (const Eigen::Vector3d& axis : axes) {
    const double slide_N = axis.y() != 0.0 && axis.x() != 0.0 ? 12.0 : 14.0;
    const Push stick = pushOnTopFace(down + 6.0 * axis, Eigen::Vector3d::Zero(), 0.0);
    const Push slide = pushOnTopFace(down + slide_N * axis, Eigen::Vector3d::Zero(), 0.0);
    std::cout << "[sim] friction along " << axis.transpose() << ": 6 N travels "
              << stick.lateral_travel_m * 1e3 << " mm, F_W " << stick.wrench.force_W.transpose()
              << "; " << slide_N << " N travels " << slide.lateral_travel_m * 1e3 << " mm, F_W "
              << slide.wrench.force_W.transpose() << "\n";
    EXPECT_LT(stick.lateral_travel_m, 1e-6);
    EXPECT_NEAR(stick.wrench.force_W.dot(axis), -6.0, 0.05);
    EXPECT_GT(slide.lateral_travel_m, 0.01);
    EXPECT_NEAR(slide.wrench.force_W.dot(axis), -10.0, 0.2);
  }
}

}  // namespace
}  // namespace samfov
