// Rigid-body algorithms of the 8-DoF SAM model, with KDL (the peer of tests/unit/model) timed in
// the same binary. Targets (issue 2): computeAllTerms (M + C + g) under 5 us median, and faster
// than KDL's ChainDynParam computing M, C qd and g.
//
//   build/bin/bench_model --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <random>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/urdf_loader.hpp"
#include "unit/model/kdl_chain_from_urdf.hpp"

namespace samfov {
namespace {

const std::string& urdfPath() {
  static const std::string path = std::string(SAMFOV_SOURCE_DIR) + "/models/sam.urdf";
  return path;
}

const RobotModel& model() {
  static const RobotModel m = loadUrdf(urdfPath());
  return m;
}

// A fixed set of states within the limits; each iteration takes the next one, so branch
// predictors and caches see varying data as in a control loop.
struct States {
  static constexpr int kCount = 64;
  std::array<VectorN, kCount> q, qd, qdd;
  States() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 0; s < kCount; ++s) {
      for (int i = 0; i < kDof; ++i) {
        const JointLimits& l = model().bodies[i].limits;
        q[s][i] = 0.5 * (l.lower + l.upper) + 0.5 * (l.upper - l.lower) * u(rng);
        qd[s][i] = l.velocity * u(rng);
        qdd[s][i] = 3.0 * u(rng);
      }
    }
  }
};
const States& states() {
  static const States s;
  return s;
}

// ---- samfov ----------------------------------------------------------------------------------

void BM_samfov_ForwardKinematics(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state) {
    forwardKinematics(model(), data, states().q[k++ & 63]);
    benchmark::DoNotOptimize(data.T_W_body[kDof - 1]);
  }
}
BENCHMARK(BM_samfov_ForwardKinematics);

void BM_samfov_ForwardKinematicsVelocity(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    forwardKinematics(model(), data, states().q[s], states().qd[s]);
    benchmark::DoNotOptimize(data.Sdot[kDof - 1]);
  }
}
BENCHMARK(BM_samfov_ForwardKinematicsVelocity);

void BM_samfov_BodyJacobian(benchmark::State& state) {  // FK + J of the tool tip
  RobotData data;
  Matrix6N J;
  int k = 0;
  for (auto _ : state) {
    forwardKinematics(model(), data, states().q[k++ & 63]);
    frameBodyJacobian(model(), data, model().ee_frame, J);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_samfov_BodyJacobian);

void BM_samfov_BodyJacobianDot(benchmark::State& state) {  // FK(q, qd) + Jdot
  RobotData data;
  Matrix6N Jdot;
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    forwardKinematics(model(), data, states().q[s], states().qd[s]);
    frameBodyJacobianDot(model(), data, model().ee_frame, Jdot);
    benchmark::DoNotOptimize(Jdot);
  }
}
BENCHMARK(BM_samfov_BodyJacobianDot);

void BM_samfov_MassMatrix(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(computeMassMatrix(model(), data, states().q[k++ & 63]));
}
BENCHMARK(BM_samfov_MassMatrix);

void BM_samfov_CoriolisMatrix(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    benchmark::DoNotOptimize(computeCoriolisMatrix(model(), data, states().q[s], states().qd[s]));
  }
}
BENCHMARK(BM_samfov_CoriolisMatrix);

void BM_samfov_Gravity(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(computeGravity(model(), data, states().q[k++ & 63]));
}
BENCHMARK(BM_samfov_Gravity);

void BM_samfov_Rnea(benchmark::State& state) {
  RobotData data;
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    benchmark::DoNotOptimize(rnea(model(), data, states().q[s], states().qd[s], states().qdd[s]));
  }
}
BENCHMARK(BM_samfov_Rnea);

void BM_samfov_AllTerms_M_C_g(benchmark::State& state) {  // the 5 us target
  RobotData data;
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    computeAllTerms(model(), data, states().q[s], states().qd[s]);
    benchmark::DoNotOptimize(data.M);
    benchmark::DoNotOptimize(data.C);
    benchmark::DoNotOptimize(data.g);
  }
}
BENCHMARK(BM_samfov_AllTerms_M_C_g);

// ---- KDL peer --------------------------------------------------------------------------------

struct Kdl {
  test::KdlPeer peer = test::kdlChainFromUrdfFile(urdfPath(), "tool_tip");
  std::array<KDL::JntArray, States::kCount> q, qd, qdd;
  Kdl() {
    for (int s = 0; s < States::kCount; ++s) {
      q[s] = KDL::JntArray(kDof);
      qd[s] = KDL::JntArray(kDof);
      qdd[s] = KDL::JntArray(kDof);
      for (int i = 0; i < kDof; ++i) {
        q[s](i) = states().q[s][i];
        qd[s](i) = states().qd[s][i];
        qdd[s](i) = states().qdd[s][i];
      }
    }
  }
  KDL::Vector gravity() const {
    return KDL::Vector(model().gravity_W.x(), model().gravity_W.y(), model().gravity_W.z());
  }
};
const Kdl& kdl() {
  static const Kdl k;
  return k;
}

void BM_kdl_ForwardKinematics(benchmark::State& state) {
  KDL::ChainFkSolverPos_recursive solver(kdl().peer.chain);
  KDL::Frame T;
  int k = 0;
  for (auto _ : state) {
    solver.JntToCart(kdl().q[k++ & 63], T);
    benchmark::DoNotOptimize(T);
  }
}
BENCHMARK(BM_kdl_ForwardKinematics);

void BM_kdl_Jacobian(benchmark::State& state) {
  KDL::ChainJntToJacSolver solver(kdl().peer.chain);
  KDL::Jacobian J(kDof);
  int k = 0;
  for (auto _ : state) {
    solver.JntToJac(kdl().q[k++ & 63], J);
    benchmark::DoNotOptimize(J.data);
  }
}
BENCHMARK(BM_kdl_Jacobian);

void BM_kdl_MassMatrix(benchmark::State& state) {
  KDL::ChainDynParam dyn(kdl().peer.chain, kdl().gravity());
  KDL::JntSpaceInertiaMatrix M(kDof);
  int k = 0;
  for (auto _ : state) {
    dyn.JntToMass(kdl().q[k++ & 63], M);
    benchmark::DoNotOptimize(M.data);
  }
}
BENCHMARK(BM_kdl_MassMatrix);

void BM_kdl_CoriolisTimesRate(benchmark::State& state) {
  KDL::ChainDynParam dyn(kdl().peer.chain, kdl().gravity());
  KDL::JntArray c(kDof);
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    dyn.JntToCoriolis(kdl().q[s], kdl().qd[s], c);
    benchmark::DoNotOptimize(c.data);
  }
}
BENCHMARK(BM_kdl_CoriolisTimesRate);

void BM_kdl_Gravity(benchmark::State& state) {
  KDL::ChainDynParam dyn(kdl().peer.chain, kdl().gravity());
  KDL::JntArray g(kDof);
  int k = 0;
  for (auto _ : state) {
    dyn.JntToGravity(kdl().q[k++ & 63], g);
    benchmark::DoNotOptimize(g.data);
  }
}
BENCHMARK(BM_kdl_Gravity);

void BM_kdl_Rnea(benchmark::State& state) {
  KDL::ChainIdSolver_RNE solver(kdl().peer.chain, kdl().gravity());
  KDL::JntArray tau(kDof);
  const KDL::Wrenches f_ext(kdl().peer.chain.getNrOfSegments(), KDL::Wrench::Zero());
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    solver.CartToJnt(kdl().q[s], kdl().qd[s], kdl().qdd[s], f_ext, tau);
    benchmark::DoNotOptimize(tau.data);
  }
}
BENCHMARK(BM_kdl_Rnea);

void BM_kdl_AllTerms_M_Cqd_g(benchmark::State& state) {  // the peer of BM_samfov_AllTerms
  KDL::ChainDynParam dyn(kdl().peer.chain, kdl().gravity());
  KDL::JntSpaceInertiaMatrix M(kDof);
  KDL::JntArray c(kDof), g(kDof);
  int k = 0;
  for (auto _ : state) {
    const int s = k++ & 63;
    dyn.JntToMass(kdl().q[s], M);
    dyn.JntToCoriolis(kdl().q[s], kdl().qd[s], c);
    dyn.JntToGravity(kdl().q[s], g);
    benchmark::DoNotOptimize(M.data);
    benchmark::DoNotOptimize(c.data);
    benchmark::DoNotOptimize(g.data);
  }
}
BENCHMARK(BM_kdl_AllTerms_M_Cqd_g);

}  // namespace
}  // namespace samfov

BENCHMARK_MAIN();
