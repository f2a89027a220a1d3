// Benchmark of CartesianImpedanceController::update() from C++ (median and p99 over N calls),
// and of KDL's own solvers (FK + ChainJntToJacSolver + ChainDynParam Coriolis) on the same
// states: update() computes the same quantities in one pass over the segments instead.
// Prints JSON lines (INTERFACES.md "Benchmark output"). Usage: bench_update [N] [states.txt]
// states.txt: one "q1..q7 dq1..dq7" line per state (written by bench/bench_controller.py so
// that pinocchio is timed on exactly the same states).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "adaptive_guide/cartesian_impedance_controller.hpp"

using adaptive_guide::CartesianImpedanceController;
using Vec7 = CartesianImpedanceController::Vector7d;
using Clock = std::chrono::steady_clock;

namespace {

struct Stats {
  double median_us, p99_us;
};

Stats summarize(std::vector<double>& ns) {
  std::sort(ns.begin(), ns.end());
  return {ns[ns.size() / 2] * 1e-3, ns[static_cast<size_t>(0.99 * (ns.size() - 1))] * 1e-3};
}

void emit(const char* metric, double value, const char* unit) {
  std::printf(
      "{\"bench\": \"controller_update_cpp\", \"metric\": \"%s\", \"value\": %.4f, "
      "\"unit\": \"%s\"}\n",
      metric, value, unit);
}

}  // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::stol(argv[1]) : 200000;
  std::ifstream f(ADAPTIVE_GUIDE_URDF);
  std::stringstream urdf;
  urdf << f.rdbuf();

  std::vector<Vec7> qs, dqs;
  if (argc > 2) {
    std::ifstream states(argv[2]);
    Vec7 q, dq;
    while (true) {
      for (int i = 0; i < 7; ++i) states >> q[i];
      for (int i = 0; i < 7; ++i) states >> dq[i];
      if (!states) break;
      qs.push_back(q);
      dqs.push_back(dq);
    }
  }
  if (qs.empty()) {
    std::mt19937 rng(7);
    std::normal_distribution<double> d(0.0, 0.3);
    Vec7 q0;
    q0 << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785;
    for (int k = 0; k < 1000; ++k) {
      Vec7 q, dq;
      for (int i = 0; i < 7; ++i) {
        q[i] = q0[i] + d(rng);
        dq[i] = d(rng);
      }
      qs.push_back(q);
      dqs.push_back(dq);
    }
  }

  CartesianImpedanceController c(urdf.str(), "arm_link0", "ee_link");
  // max_force_n = 120 N as in config/cartesian_impedance_controller.yaml
  c.configure(0.005, 10.0, 1.0, 1000.0, 120.0);
  c.setStiffness(Eigen::Vector3d(1000, 200, 500), Eigen::Vector3d(30, 30, 30));
  Eigen::Vector3d p;
  Eigen::Quaterniond o;
  c.forwardKinematics(qs[0], p, o);

  // warm-up, then time each call
  for (int i = 0; i < 10000; ++i) c.update(qs[i % qs.size()], dqs[i % qs.size()], 1e-3);
  std::vector<double> ns(n);
  double sink = 0.0;
  for (long i = 0; i < n; ++i) {
    const size_t k = i % qs.size();
    if (i % 20 == 0) c.setEquilibrium(p + Eigen::Vector3d(1e-5 * (i % 1000), 0, 0), o);
    const auto t0 = Clock::now();
    const Vec7& tau = c.update(qs[k], dqs[k], 1e-3);
    const auto t1 = Clock::now();
    sink += tau[0];
    ns[i] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  const Stats s = summarize(ns);

  // KDL's share: FK + Jacobian + Coriolis, as update() calls them.
  KDL::Tree tree;
  kdl_parser::treeFromString(urdf.str(), tree);
  KDL::Chain chain;
  tree.getChain("arm_link0", "ee_link", chain);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  KDL::JntArray q(7), dq(7), cor(7);
  KDL::Jacobian J(7);
  KDL::Frame frame;
  std::vector<double> kdl_ns(n);
  for (long i = 0; i < n; ++i) {
    const size_t k = i % qs.size();
    q.data = qs[k];
    dq.data = dqs[k];
    const auto t0 = Clock::now();
    fk.JntToCart(q, frame);
    jac.JntToJac(q, J);
    dyn.JntToCoriolis(q, dq, cor);
    const auto t1 = Clock::now();
    sink += cor(0) + J(0, 0) + frame.p.x();
    kdl_ns[i] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  const Stats k = summarize(kdl_ns);

  emit("update_median", s.median_us, "us");
  emit("update_p99", s.p99_us, "us");
  emit("kdl_fk_jac_coriolis_median", k.median_us, "us");
  std::fprintf(stderr, "calls %ld, checksum %g\n", n, sink);
  return 0;
}
