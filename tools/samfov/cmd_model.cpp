// samfov model: print the kinematic tree and the dynamics at one state.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "cli_util.hpp"
#include "command.hpp"
#include "option_checks.hpp"
#include "samfov/core/error.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::cli {
namespace {

struct ModelOptions {
  std::string urdf;
  std::string q_text;
  std::string qd_text;
  bool degrees = false;
  bool json = false;
  bool allow_outside_limits = false;
  /// Given only with --hold-ee-yaw (its count, not a NaN sentinel: NaN is refused like any bad
  /// value).
  std::optional<double> hold_ee_yaw_deg;
  bool q_only = false;
};

template <typename M>
nlohmann::json toJson(const M& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json toJsonVector(const VectorN& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < kDof; ++i) out.push_back(v[i]);
  return out;
}

template <typename M>
void printMatrix(const std::string& name, const M& m) {
  std::cout << name << " =\n";
  const Eigen::IOFormat format(6, 0, " ", "\n", "  [", "]");
  std::cout << std::setprecision(6) << m.format(format) << "\n";
}

int runModel(const ModelOptions& opt) {
  const std::string path = opt.urdf.empty() ? defaultUrdfPath() : opt.urdf;
  const RobotModel model = loadUrdf(path);
  VectorN q = opt.q_text.empty() ? VectorN::Zero().eval()
                                 : parseJointVector(opt.q_text, "--q", opt.degrees);
  if (!opt.q_text.empty()) checkJointLimits(model, q, "--q", opt.degrees, opt.allow_outside_limits);
  const VectorN qd = opt.qd_text.empty() ? VectorN::Zero().eval()
                                         : parseJointVector(opt.qd_text, "--qd", opt.degrees);
  RobotData data;
  nlohmann::json ik_json;
  if (opt.hold_ee_yaw_deg) {
    // The arm configuration that keeps the tool tip of --q with the base turned to the given yaw
    // (the self-motion of the secondary task), from --q's branch.
    const JointLimits& yaw_limits = model.bodies[0].limits;
    const double yaw = *opt.hold_ee_yaw_deg * M_PI / 180.0;
    if (!(yaw >= yaw_limits.lower && yaw <= yaw_limits.upper)) {
      throw Error("--hold-ee-yaw", "expected a base yaw within the joint limits [" +
                                       std::to_string(yaw_limits.lower * 180.0 / M_PI) + ", " +
                                       std::to_string(yaw_limits.upper * 180.0 / M_PI) + "] deg");
    }
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d T_W_E_held = framePose(model, data, model.ee_frame);
    IkOptions ik;
    ik.locked[0] = true;
    VectorN q_init = q;
    q_init[0] = yaw;
    const IkResult r = solveFramePoseIk(model, data, model.ee_frame, T_W_E_held, q_init, ik);
    if (r.status != IkStatus::kConverged) {
      throw Error("--hold-ee-yaw", "the arm cannot keep the tool tip at base yaw " +
                                       std::to_string(*opt.hold_ee_yaw_deg) + " deg (left " +
                                       std::to_string(r.position_error_m) + " m)");
    }
    q = r.q;
    ik_json = {{"yaw_deg", *opt.hold_ee_yaw_deg},
               {"position_error_m", r.position_error_m},
               {"rotation_error_rad", r.rotation_error_rad},
               {"iterations", r.iterations}};
  }
  if (opt.q_only) {
    const double scale = opt.degrees ? 180.0 / M_PI : 1.0;
    for (int i = 0; i < kDof; ++i) std::cout << (i ? " " : "") << q[i] * scale;
    std::cout << "\n";
    return 0;
  }
  computeAllTerms(model, data, q, qd);
  const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
  Matrix6N J_E;
  frameBodyJacobian(model, data, model.ee_frame, J_E);
  const Eigen::Matrix4d T_W_C0 = model.cam0_frame >= 0
                                     ? framePose(model, data, model.cam0_frame).matrix()
                                     : Eigen::Matrix4d::Identity().eval();

  if (opt.json) {
    nlohmann::json out;
    out["urdf"] = path;
    out["dof"] = kDof;
    out["root_link"] = model.root_link;
    out["ee_link"] = model.frames[model.ee_frame].name;
    out["robot_description"] = model.description_file;
    nlohmann::json joints = nlohmann::json::array();
    for (const Body& b : model.bodies) {
      joints.push_back({{"name", b.joint_name},
                        {"child_link", b.link_name},
                        {"lower", b.limits.lower},
                        {"upper", b.limits.upper},
                        {"effort", b.limits.effort},
                        {"velocity", b.limits.velocity},
                        {"mass", b.mass}});
    }
    out["joints"] = joints;
    out["total_mass"] = model.totalMass();
    out["q"] = toJsonVector(q);
    out["qd"] = toJsonVector(qd);
    out["M"] = toJson(data.M);
    out["C"] = toJson(data.C);
    out["g"] = toJsonVector(data.g);
    out["T_W_E"] = toJson(T_W_E.matrix());
    out["J_E"] = toJson(J_E);
    out["T_W_C0"] = toJson(T_W_C0);
    if (!ik_json.is_null()) out["hold_ee"] = ik_json;
    std::cout << out.dump() << "\n";
    return 0;
  }

  std::cout << "robot '" << model.name << "' from " << path << "\n";
  std::cout << "root link: " << model.root_link << "\n";
  std::cout << std::fixed << std::setprecision(3);
  for (int i = 0; i < kDof; ++i) {
    const Body& b = model.bodies[i];
    std::cout << "  q" << i << "  " << std::left << std::setw(10) << b.joint_name << " -> "
              << std::setw(12) << b.link_name << std::right << " limits [" << std::setw(7)
              << b.limits.lower * 180.0 / M_PI << ", " << std::setw(7)
              << b.limits.upper * 180.0 / M_PI << "] deg, " << std::setw(6) << b.limits.effort
              << " Nm, " << std::setw(6) << b.limits.velocity * 180.0 / M_PI
              << " deg/s, mass (lumped) " << b.mass << " kg\n";
  }
  std::cout << "frames:";
  for (const Frame& f : model.frames) std::cout << " " << f.name;
  std::cout << "\ncollision capsules: " << model.capsules.size() << "\n";
  std::cout << "total mass (moving bodies): " << model.totalMass() << " kg\n";
  std::cout << "ee link: " << model.frames[model.ee_frame].name << "\n";
  // The roles samfov resolved (robot_description.hpp), so a user sees which link plays which.
  std::cout << "robot description: "
            << (model.description_file.empty() ? "SAM's default names" : model.description_file)
            << "\n  tool_tip " << model.frames[model.ee_frame].name << ", flange "
            << model.frames[model.flange_frame].name << ", platform "
            << model.frames[model.platform_frame].name << ", arm_base "
            << model.frames[model.arm_base_frame].name << ", cam0 "
            << (model.cam0_frame >= 0 ? model.frames[model.cam0_frame].name : "-") << ", cam1 "
            << (model.cam1_frame >= 0 ? model.frames[model.cam1_frame].name : "-") << "\n\n";
  std::cout.unsetf(std::ios::floatfield);
  printMatrix("q", q.transpose());
  printMatrix("qd", qd.transpose());
  printMatrix("M", data.M);
  printMatrix("C", data.C);
  printMatrix("g", data.g.transpose());
  printMatrix("T_W_E", T_W_E.matrix());
  printMatrix("J_E (body, linear rows first)", J_E);
  printMatrix("T_W_C0", T_W_C0);
  return 0;
}

const Registrar registrar("model", [](CLI::App& app) -> std::function<int()> {
  auto opt = std::make_shared<ModelOptions>();
  CLI::App* sub = app.add_subcommand("model", "Print the kinematic tree and M, C, g, T_W_E, J_E");
  sub->add_option("--urdf", opt->urdf, "URDF file (default: models/sam.urdf)");
  sub->add_option("--q", opt->q_text, "joint angles, 8 values (rad, or deg with --deg)");
  sub->add_option("--qd", opt->qd_text, "joint rates, 8 values (rad/s, or deg/s with --deg)");
  sub->add_flag("--deg", opt->degrees, "read --q and --qd in degrees");
  sub->add_flag("--allow-outside-limits", opt->allow_outside_limits, kAllowOutsideLimitsHelp);
  sub->add_flag("--json", opt->json, "print one JSON object");
  auto hold_ee_yaw_deg = std::make_shared<double>(0.0);
  CLI::Option* hold_ee_yaw =
      sub->add_option("--hold-ee-yaw", *hold_ee_yaw_deg,
                      "turn the base to this yaw (deg) and reconfigure the arm so the tool tip "
                      "keeps its --q pose (inverse kinematics); then print for that configuration")
          ->check(numberIn(-360.0, 360.0));
  sub->add_flag("--q-only", opt->q_only, "print only q (deg with --deg), e.g. for render --q");
  return [opt, hold_ee_yaw, hold_ee_yaw_deg] {
    if (hold_ee_yaw->count() > 0) opt->hold_ee_yaw_deg = *hold_ee_yaw_deg;
    return runModel(*opt);
  };
});

}  // namespace
}  // namespace samfov::cli
