// The grip offset estimate against the simulator's truth: demonstrations whose torques carry a
// known grip offset (SimParams::grip_offset), with the true steps (the simulator's segments),
// give back that offset; a known grip gives back zero; the whitened residual left is the
// sensor noise's (1 per equation), which checks the whitening; too few constraining samples
// are reported, not guessed from.
#include <catch2/catch.hpp>

#include <Eigen/SVD>

#include <cmath>
#include <limits>

#include "common/errors.h"
#include "estimator/model/model_cache.h"
#include "estimator/offline/grip_estimate.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/sim_test_models.h"
#include "tests/support/test_paths.h"

using namespace cfid;

namespace {

model::Model rect_model() {
  return model::load_or_build_model(test::source_dir() + "/config/tasks/rect_corner_2d.yaml",
                                     test::build_dir() + "/cache", nullptr);
}

std::vector<decode::DecodedStep> true_steps(const model::Model& m, const simulate::SimulatedDemo& d) {
  std::vector<decode::DecodedStep> steps;
  for (const auto& seg : d.segments) {
    decode::DecodedStep st;
    st.cf = m.find_cf(seg.cf);
    REQUIRE(st.cf >= 0);
    st.t_start = seg.t_start;
    st.t_end = seg.t_end;
    steps.push_back(st);
  }
  return steps;
}

}  // namespace

TEST_CASE("the grip offset comes back from the true steps") {
  const auto m = rect_model();
  const filter::FilterParams params;
  // Through single-contact CFs (a vertex on an edge: cones flat in (fx, fy, tz)).
  const std::vector<std::string> seq = {"B.v0/A.e2", "B.e0/A.e2", "B.v1/A.e2",
                                        "B.v0/A.e3 + B.v1/A.e2", "B.v0/A.e3"};
  for (const Eigen::Vector3d& truth : {Eigen::Vector3d(0.004, -0.003, 0), Eigen::Vector3d(0, 0, 0),
                                      Eigen::Vector3d(-0.008, 0.002, 0)}) {
    for (const bool biased : {false, true}) {
      simulate::SimParams sp;
      sp.seed = 4;
      sp.grip_offset = {truth.x(), truth.y(), truth.z()};
      // The sensor's residual bias (up to 0.1 N, 0.002 N m) is a constant torque error too,
      // which the offset partly absorbs: a few tenths of a millimetre.
      if (!biased) sp.force_bias_max = sp.torque_bias_max = 0;
      const auto demo = simulate::simulate(m, seq, sp);
      const auto g = offline::estimate_grip_offset(m, params, demo.samples, true_steps(m, demo));
      INFO("truth " << truth.transpose() << " m, estimate " << g.offset.transpose() << " m from "
                    << g.samples << " samples, rms " << g.rms_before << " -> " << g.rms_after
                    << (biased ? ", biased sensor" : ""));
      REQUIRE(g.ok);
      CHECK(g.samples > 1000);
      CHECK((g.offset - truth).head<2>().norm() < (biased ? 6e-4 : 5e-5));
      CHECK(std::abs(g.offset.z()) < 1e-6);  // planar: z moves no torque, the ridge keeps it 0
      // Left over: sensor noise (and the residual bias), about 1 per whitened equation.
      CHECK(g.rms_after > 0.7);
      CHECK(g.rms_after < 1.5);
      if (truth.norm() > 0) CHECK(g.rms_before > 3 * g.rms_after);
      // Corrected, the torques are the known grip's: the same estimate on them gives ~0.
      const auto corrected = offline::correct_grip(demo.samples, g.offset);
      const auto again = offline::estimate_grip_offset(m, params, corrected, true_steps(m, demo));
      CHECK(again.offset.head<2>().norm() < 1e-5);
    }
  }
}

TEST_CASE("the grip offset is not guessed from too few samples") {
  const auto m = rect_model();
  simulate::SimParams sp;
  sp.grip_offset = {0.004, 0, 0};
  const auto demo = simulate::simulate(m, {"B.v0/A.e2"}, sp);
  auto steps = true_steps(m, demo);
  REQUIRE(steps.size() == 1);
  steps[0].t_end = steps[0].t_start + 0.25;  // 150 usable samples after the 50 ms edges
  const auto g = offline::estimate_grip_offset(m, filter::FilterParams(), demo.samples, steps);
  CHECK_FALSE(g.ok);
  CHECK(g.offset.norm() == 0);
  CHECK(g.samples < offline::kMinGripSamples);
  CHECK(g.samples > 100);
}

TEST_CASE("an offset beyond 3 times the prior is refused") {
  const auto m = rect_model();
  simulate::SimParams sp;
  sp.grip_offset = {0.008, 0, 0};
  const auto demo = simulate::simulate(m, {"B.v0/A.e2", "B.e0/A.e2", "B.v1/A.e2"}, sp);
  filter::FilterParams prior;
  prior.grip_sigma_position = 0.004;  // 8 mm is within 3 sigma
  CHECK(offline::estimate_grip_offset(m, prior, demo.samples, true_steps(m, demo)).ok);
  prior.grip_sigma_position = 0.002;  // ... and beyond
  const auto g = offline::estimate_grip_offset(m, prior, demo.samples, true_steps(m, demo));
  CHECK_FALSE(g.ok);
  CHECK(g.too_far);
  CHECK(g.offset.x() == Approx(0.008).margin(6e-4));  // computed, reported, not used
}

TEST_CASE("in 6-D: a vertex on a face gives the offset's three axes") {
  // The test box (a vertex on the floor, tilting; its face flush), with each pose's span
  // complement from its generators (the model builder's is not used here).
  auto m = test::box_model_3d();
  for (auto& cf : m.cfs)
    for (auto& pose : cf.poses) {
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(pose.cone.generators, Eigen::ComputeFullU);
      const auto& sv = svd.singularValues();
      int rank = 0;
      while (rank < sv.size() && sv[rank] > 1e-9 * sv[0]) ++rank;
      pose.cone.complement = svd.matrixU().rightCols(6 - rank).transpose();
    }
  REQUIRE(m.cfs[0].poses[0].cone.complement.rows() == 3);  // a point contact: rank 3 of 6
  simulate::SimParams sp;
  sp.seed = 2;
  sp.force_bias_max = sp.torque_bias_max = 0;
  const Eigen::Vector3d truth(0.004, -0.003, 0.005);
  sp.grip_offset = {truth.x(), truth.y(), truth.z()};
  const auto demo = simulate::simulate(m, {"B.v0/A.f0", "B.f0/A.f0", "B.v0/A.f0"}, sp);
  const auto g = offline::estimate_grip_offset(m, filter::FilterParams(), demo.samples,
                                              true_steps(m, demo));
  INFO("estimate " << g.offset.transpose() << " m, standard error " << g.sigma.transpose()
                   << " from " << g.samples << " samples, rms " << g.rms_before << " -> "
                   << g.rms_after);
  REQUIRE(g.ok);
  CHECK((g.offset - truth).norm() < 2e-4);
  CHECK(g.rms_after > 0.7);
  CHECK(g.rms_after < 1.5);
  CHECK(g.sigma.maxCoeff() < 1e-4);
  CHECK(g.sigma.minCoeff() > 0);
}

TEST_CASE("NaN samples are not used, and the correction needs a prior") {
  const auto m = rect_model();
  simulate::SimParams sp;
  sp.grip_offset = {0.004, -0.003, 0};
  auto demo = simulate::simulate(m, {"B.v0/A.e2", "B.e0/A.e2", "B.v1/A.e2"}, sp);
  const auto clean = offline::estimate_grip_offset(m, filter::FilterParams(), demo.samples,
                                                  true_steps(m, demo));
  int poisoned = 0;
  for (size_t k = 0; k < demo.samples.size(); k += 3, ++poisoned)
    demo.samples[k].w[5] = std::numeric_limits<double>::quiet_NaN();
  const auto g = offline::estimate_grip_offset(m, filter::FilterParams(), demo.samples,
                                              true_steps(m, demo));
  REQUIRE(g.ok);
  CHECK(std::isfinite(g.rms_before));
  CHECK(std::isfinite(g.rms_after));
  CHECK(g.samples < clean.samples * 0.7);  // a third of them left out
  CHECK((g.offset - clean.offset).norm() < 2e-4);
  decode::DecoderParams dp;
  CHECK_THROWS_AS(offline::correct_grip_offset(m, filter::FilterParams(), dp, demo.samples), InputError);
}
