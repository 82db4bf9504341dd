// Pinocchio's counterpart of `cargo bench -p rns-control --bench model_update`: on the same URDF
// (free-flyer root), M (CRBA), the bias terms C and G, the four end-frame Jacobians, the CoM and the
// centroidal momentum, at 64 random configurations (joints uniform within their limits, base within
// ±0.1 m and any orientation) and velocities (uniform in ±1), cycled. Two ways:
//   all_terms: computeAllTerms (one pass: M, C + G, joint Jacobians, CoM, momentum) + g + 4 frame Jacobians
//   separate:  crba + nonLinearEffects + computeGeneralizedGravity + computeJointJacobians + frames + CoM + momentum
// Prints the median over 31 runs of the mean time per update. Built and run by run.sh.
//   model_update URDF [RIGHT_FOOT LEFT_FOOT RIGHT_HAND LEFT_HAND]
// The four frames default to HOAP-2's (RLEGEE LLEGEE RARMEE LARMEE); each must be a frame of the
// URDF (a link). A frame the robot profile adds on a link at an offset (G1's soles, 35 mm below
// the ankle-roll links) is given as that link: a frame Jacobian costs the same wherever the frame
// sits on its body.
// With PIN_COUNT=N in the environment it runs N all_terms updates inside count_all_terms (for
// valgrind --tool=callgrind --toggle-collect='*count_all_terms*') instead of timing.
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace pin = pinocchio;

// N updates, in a function of their own for callgrind's inclusive cost.
template <class F> __attribute__((noinline)) void count_all_terms(F &&update, long n) {
  for (long i = 0; i < n; ++i) update(i);
}

int main(int argc, char **argv) {
  if (argc != 2 && argc != 6) {
    std::fprintf(stderr, "usage: %s URDF [RIGHT_FOOT LEFT_FOOT RIGHT_HAND LEFT_HAND]\n", argv[0]);
    return 2;
  }
  pin::Model model;
  pin::urdf::buildModel(std::string(argv[1]), pin::JointModelFreeFlyer(), model);
  pin::Data data(model);
  const char *names[4] = {"RLEGEE", "LLEGEE", "RARMEE", "LARMEE"};
  if (argc == 6) {
    for (int f = 0; f < 4; ++f) names[f] = argv[2 + f];
  }
  std::printf("%s: nq = %d, nv = %d, %d bodies; frames %s %s %s %s\n", argv[1], model.nq, model.nv, model.nbodies,
              names[0], names[1], names[2], names[3]);

  model.lowerPositionLimit.head<3>().setConstant(-0.1);
  model.upperPositionLimit.head<3>().setConstant(0.1);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::VectorXd> qs, vs;
  for (int k = 0; k < 64; ++k) {
    qs.push_back(pin::randomConfiguration(model));
    Eigen::VectorXd v(model.nv);
    for (int i = 0; i < model.nv; ++i) v[i] = unit(rng);
    vs.push_back(v);
  }
  pin::FrameIndex frames[4];
  for (int f = 0; f < 4; ++f) {
    if (!model.existFrame(names[f])) {
      std::fprintf(stderr, "no frame %s\n", names[f]);
      return 1;
    }
    frames[f] = model.getFrameId(names[f], pin::BODY);
  }
  std::vector<pin::Data::Matrix6x> jacs(4, pin::Data::Matrix6x::Zero(6, model.nv));
  double sink = 0.0;

  auto all_terms = [&](const Eigen::VectorXd &q, const Eigen::VectorXd &v) {
    pin::computeAllTerms(model, data, q, v);
    pin::computeGeneralizedGravity(model, data, q);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    pin::updateFramePlacements(model, data);
    for (int f = 0; f < 4; ++f) {
      jacs[f].setZero();
      pin::getFrameJacobian(model, data, frames[f], pin::LOCAL_WORLD_ALIGNED, jacs[f]);
    }
  };
  auto separate = [&](const Eigen::VectorXd &q, const Eigen::VectorXd &v) {
    pin::crba(model, data, q);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    pin::nonLinearEffects(model, data, q, v);
    pin::computeGeneralizedGravity(model, data, q);
    pin::computeJointJacobians(model, data, q);
    pin::updateFramePlacements(model, data);
    for (int f = 0; f < 4; ++f) {
      jacs[f].setZero();
      pin::getFrameJacobian(model, data, frames[f], pin::LOCAL_WORLD_ALIGNED, jacs[f]);
    }
    pin::centerOfMass(model, data, q, v);
    pin::computeCentroidalMomentum(model, data, q, v);
  };

  if (const char *count = std::getenv("PIN_COUNT")) {
    const long n = std::atol(count);
    count_all_terms([&](long i) {
      all_terms(qs[i % 64], vs[i % 64]);
      sink += data.M(0, 0) + jacs[3](0, model.nv - 1) + data.hg.linear()[0];
    }, n);
    std::printf("ran %ld all_terms updates (checksum %g)\n", n, sink);
    return 0;
  }
  auto time = [&](const char *name, auto &&update) {
    const int iters = 5000;
    std::vector<double> runs;
    for (int r = 0; r < 31; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < iters; ++i) {
        update(qs[i % 64], vs[i % 64]);
        sink += data.M(0, 0) + jacs[3](0, model.nv - 1) + data.hg.linear()[0];
      }
      auto t1 = std::chrono::steady_clock::now();
      runs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / iters);
    }
    std::sort(runs.begin(), runs.end());
    std::printf("%-10s median %.2f us per update (min %.2f, max %.2f over 31 runs of %d)\n", name, runs[15],
                runs.front(), runs.back(), iters);
  };
  time("all_terms", all_terms);
  time("separate", separate);
  std::printf("(checksum %g)\n", sink);
  return 0;
}
