// pinocchio reference for bench/bench_controller.py: computeFrameJacobian + nonLinearEffects
// (Jacobian, Coriolis and gravity) on the arm of urdf/adaptive_guide.urdf, per call, on the
// states of the states file. Prints JSON lines. Usage: pinocchio_ref URDF STATES N
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 4) return 2;
  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model);
  pinocchio::Data data(model);
  const auto ee = model.getFrameId("ee_link");
  std::vector<Eigen::VectorXd> qs, dqs;
  std::ifstream f(argv[2]);
  while (true) {
    Eigen::VectorXd q(7), dq(7);
    for (int i = 0; i < 7; ++i) f >> q[i];
    for (int i = 0; i < 7; ++i) f >> dq[i];
    if (!f) break;
    qs.push_back(q);
    dqs.push_back(dq);
  }
  const long n = std::stol(argv[3]);
  pinocchio::Data::Matrix6x J(6, model.nv);
  std::vector<double> ns(n);
  double sink = 0.0;
  for (long i = 0; i < n + 10000; ++i) {
    const size_t k = i % qs.size();
    const auto t0 = std::chrono::steady_clock::now();
    J.setZero();
    pinocchio::computeFrameJacobian(model, data, qs[k], ee, pinocchio::LOCAL_WORLD_ALIGNED, J);
    const auto& nle = pinocchio::nonLinearEffects(model, data, qs[k], dqs[k]);
    const auto t1 = std::chrono::steady_clock::now();
    sink += nle[0] + J(0, 0);
    if (i >= 10000) ns[i - 10000] = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::sort(ns.begin(), ns.end());
  std::printf("{\"metric\": \"median\", \"value\": %.4f}\n", ns[n / 2] * 1e-3);
  std::printf("{\"metric\": \"p99\", \"value\": %.4f}\n", ns[(size_t)(0.99 * (n - 1))] * 1e-3);
  std::fprintf(stderr, "checksum %g\n", sink);
  return 0;
}
