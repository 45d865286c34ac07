// Benchmark of one full controller step (hierarchical, with tau_mu and the analytic Jbardot) and,
// in the same binary, of KDL's ChainDynParam computing only M, C qd and g (the peer).
// The KDL chain is built here straight from the urdfdom parse of models/sam.urdf (Debian's
// kdl_parser needs ROS 2's ament): one segment per link on world -> tool_tip, fixed branches off
// the path (the cameras) lumped onto their carrying segment with KDL's inertia algebra.
//
// Run: build/bin/bench_control --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <urdf_parser/urdf_parser.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/segment.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace {

using samfov::kDof;
using samfov::VectorN;

KDL::Frame kdlFrame(const urdf::Pose& pose) {
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

// Inertia of `link` and of every fixed child except `path_child`, in the link frame.
KDL::RigidBodyInertia lumpedInertia(const urdf::ModelInterface& model, const urdf::Link& link,
                                    const std::string& path_child) {
  KDL::RigidBodyInertia total = KDL::RigidBodyInertia::Zero();
  if (link.inertial) {
    const urdf::Inertial& in = *link.inertial;
    total = kdlFrame(in.origin) *
            KDL::RigidBodyInertia(
                in.mass, KDL::Vector::Zero(),
                KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
  }
  for (const urdf::JointSharedPtr& joint : link.child_joints) {
    if (joint->child_link_name == path_child) continue;
    if (joint->type != urdf::Joint::FIXED) throw std::runtime_error("moving side branch");
    total = total + kdlFrame(joint->parent_to_joint_origin_transform) *
                        lumpedInertia(model, *model.getLink(joint->child_link_name), "");
  }
  return total;
}

KDL::Chain kdlChainFromUrdf(const std::string& path, const std::string& tip) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
  if (!model) throw std::runtime_error("cannot parse " + path);
  std::vector<urdf::LinkConstSharedPtr> links;  // tip .. first child of the root
  for (urdf::LinkConstSharedPtr link = model->getLink(tip); link && link->getParent();
       link = link->getParent()) {
    links.push_back(link);
  }
  KDL::Chain chain;
  for (auto it = links.rbegin(); it != links.rend(); ++it) {
    const urdf::Link& link = **it;
    const urdf::Joint& joint = *link.parent_joint;
    const KDL::Frame F_parent_joint = kdlFrame(joint.parent_to_joint_origin_transform);
    KDL::Joint kdl_joint(joint.name, KDL::Joint::None);
    if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS) {
      const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
      kdl_joint =
          KDL::Joint(joint.name, F_parent_joint.p, F_parent_joint.M * axis, KDL::Joint::RotAxis);
    }
    const std::string path_child = it + 1 != links.rend() ? (*(it + 1))->name : "";
    chain.addSegment(KDL::Segment(link.name, kdl_joint, F_parent_joint,
                                  lumpedInertia(*model, link, path_child)));
  }
  return chain;
}

const samfov::RobotModel& model() {
  static const samfov::RobotModel m = samfov::loadUrdf(samfov::defaultUrdfPath());
  return m;
}

// A few bent states around q_deg = [0, 0, -20, 0, 40, 0, 60, 0], cycled by the benchmarks.
std::array<samfov::RobotState, 4> states() {
  std::array<samfov::RobotState, 4> out;
  for (int k = 0; k < 4; ++k) {
    VectorN q;
    q << 0.1 * k, 0.05 * k, -20, 0.1 * k, 40, -0.1 * k, 60, 0.2 * k;
    out[k].q = q * (3.14159265358979 / 180.0);
    out[k].q[0] = 0.1 * k;
    out[k].qd << 0.3, -0.2, 0.1, 0.25, -0.15, 0.2, -0.1, 0.3;
    out[k].qd *= 1.0 + 0.1 * k;
  }
  return out;
}

template <samfov::BaseMode kMode>
void BM_HierarchicalStep(benchmark::State& bench) {
  samfov::HierarchicalController controller(model(), samfov::ControllerGains{}, kMode);
  const auto s = states();
  samfov::RobotData data;
  samfov::TaskReferences refs = samfov::holdCurrentReferences(model(), data, s[0].q);
  refs.yaw_d = 0.3;
  refs.yaw_rate_d = 0.1;
  refs.V_d << 0.01, 0.0, 0.0, 0.0, 0.0, 0.02;
  samfov::RobotCommand command;
  int k = 0, not_ok = 0;
  for (auto _ : bench) {
    const samfov::ControlStatus status = controller.step(s[k & 3], refs, command);
    not_ok += status != samfov::ControlStatus::kOk;
    benchmark::DoNotOptimize(command);
    ++k;
  }
  bench.counters["not_ok"] = not_ok;
}
BENCHMARK_TEMPLATE(BM_HierarchicalStep, samfov::BaseMode::kTorque);
BENCHMARK_TEMPLATE(BM_HierarchicalStep, samfov::BaseMode::kVelocity);

// The cost of the additions of issue 10: the disturbance observer and the IMU tilt compensation
// (torque mode; with_observer false is the paper's law alone).
void BM_HierarchicalStepAdditions(benchmark::State& bench, bool with_observer, bool with_imu) {
  samfov::ControllerGains gains;
  gains.observer.enabled = with_observer;
  samfov::HierarchicalController controller(model(), gains, samfov::BaseMode::kTorque);
  auto s = states();
  for (auto& st : s) {
    st.imu.valid = with_imu;
    st.imu.roll = 0.01;
    st.imu.pitch = -0.005;
    st.imu.roll_rate = 0.02;
  }
  samfov::RobotData data;
  const samfov::TaskReferences refs = samfov::holdCurrentReferences(model(), data, s[0].q);
  samfov::RobotCommand command;
  int k = 0;
  for (auto _ : bench) {
    controller.step(s[k & 3], refs, command);
    benchmark::DoNotOptimize(command);
    ++k;
  }
}
BENCHMARK_CAPTURE(BM_HierarchicalStepAdditions, paper_law, false, false);
BENCHMARK_CAPTURE(BM_HierarchicalStepAdditions, observer, true, false);
BENCHMARK_CAPTURE(BM_HierarchicalStepAdditions, observer_imu, true, true);

void BM_NaiveStep(benchmark::State& bench) {
  samfov::NaiveController controller(model(), samfov::ControllerGains{}, samfov::BaseMode::kTorque);
  const auto s = states();
  samfov::RobotData data;
  const samfov::TaskReferences refs = samfov::holdCurrentReferences(model(), data, s[0].q);
  samfov::RobotCommand command;
  int k = 0;
  for (auto _ : bench) {
    controller.step(s[k & 3], refs, command);
    benchmark::DoNotOptimize(command);
    ++k;
  }
}
BENCHMARK(BM_NaiveStep);

// The model part of the step alone: M, C (the matrix) and g.
void BM_ModelComputeAllTerms(benchmark::State& bench) {
  samfov::RobotData data;
  const auto s = states();
  int k = 0;
  for (auto _ : bench) {
    samfov::computeAllTerms(model(), data, s[k & 3].q, s[k & 3].qd);
    benchmark::DoNotOptimize(data.M);
    ++k;
  }
}
BENCHMARK(BM_ModelComputeAllTerms);

// Peer: KDL ChainDynParam computing M, C qd and g.
void BM_KdlChainDynParam_M_Cqd_g(benchmark::State& bench) {
  const KDL::Chain chain = kdlChainFromUrdf(samfov::defaultUrdfPath(), "tool_tip");
  if (chain.getNrOfJoints() != static_cast<unsigned>(kDof)) {
    bench.SkipWithError("KDL chain does not have 8 joints");
    return;
  }
  KDL::ChainDynParam dyn(chain, KDL::Vector(0.0, 0.0, -9.81));
  KDL::JntArray q(kDof), qd(kDof), cqd(kDof), g(kDof);
  KDL::JntSpaceInertiaMatrix M(kDof);
  const auto s = states();
  std::array<KDL::JntArray, 4> qs, qds;
  for (int k = 0; k < 4; ++k) {
    qs[k] = KDL::JntArray(kDof);
    qds[k] = KDL::JntArray(kDof);
    for (int i = 0; i < kDof; ++i) {
      qs[k](i) = s[k].q[i];
      qds[k](i) = s[k].qd[i];
    }
  }
  // Peer sanity check: KDL's M and g agree with samfov's model at the first state.
  {
    samfov::RobotData data;
    samfov::computeAllTerms(model(), data, s[0].q, s[0].qd);
    dyn.JntToMass(qs[0], M);
    dyn.JntToGravity(qs[0], g);
    dyn.JntToCoriolis(qs[0], qds[0], cqd);
    double err_M = 0, err_g = 0, err_c = 0;
    const VectorN Cqd = data.C * s[0].qd;
    for (int i = 0; i < kDof; ++i) {
      err_g = std::max(err_g, std::abs(g(i) - data.g[i]));
      err_c = std::max(err_c, std::abs(cqd(i) - Cqd[i]));
      for (int j = 0; j < kDof; ++j) err_M = std::max(err_M, std::abs(M(i, j) - data.M(i, j)));
    }
    bench.counters["peer_err_M"] = err_M;
    bench.counters["peer_err_g"] = err_g;
    bench.counters["peer_err_Cqd"] = err_c;
  }
  int k = 0;
  for (auto _ : bench) {
    dyn.JntToMass(qs[k & 3], M);
    dyn.JntToCoriolis(qs[k & 3], qds[k & 3], cqd);
    dyn.JntToGravity(qs[k & 3], g);
    benchmark::DoNotOptimize(M.data);
    benchmark::DoNotOptimize(cqd.data);
    benchmark::DoNotOptimize(g.data);
    ++k;
  }
}
BENCHMARK(BM_KdlChainDynParam_M_Cqd_g);

}  // namespace

BENCHMARK_MAIN();
