// Grip uncertainty end to end: demonstrations whose wrench is reported in a frame 6.4 mm and
// 0.015 rad off B's true one (the simulator's grip error: SimParams::grip_offset, grip_rpy,
// checked against the driver's wrench adjoint in test_simulate.cc) are identified far better
// by a filter told the grip's uncertainty (filter.grip_sigma_*) than by one that believes the
// grip. Both run the shipped config/estimator.yaml on rect_corner_2d with the Viterbi decoder,
// and are scored against the simulator's truth. A third estimates the offset from its first
// identification (offline::correct_grip_offset, `--estimate-grip`) and identifies the corrected
// demonstration. On 30 such walks the figures are 0.47, 0.76 and 0.87 frame accuracy
// (docs/grip.md); here 8 walks, margins of 0.1 and 0.05, the median estimate within
// 1.5 mm.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "estimator/decode/decoder.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/model_cache.h"
#include "estimator/offline/grip_estimate.h"
#include "estimator/offline/identify.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/test_paths.h"

using namespace cfid;

TEST_CASE("a filter told the grip's uncertainty identifies demonstrations of an offset grip") {
  const model::Model m =
      model::load_or_build_model(test::source_dir() + "/config/tasks/rect_corner_2d.yaml",
                                  test::build_dir() + "/cache", nullptr);
  const std::string config = test::source_dir() + "/config/estimator.yaml";
  const filter::FilterParams believes = filter::load_filter_params(config);
  REQUIRE(believes.grip_sigma_position == 0);  // the shipped config knows the grip
  filter::FilterParams told = believes;
  told.grip_sigma_position = 0.005;
  told.grip_sigma_rotation = 0.015;
  decode::DecoderParams dp = decode::load_decoder_params(config);
  dp.method = decode::Method::kViterbi;

  simulate::SimParams sp;
  sp.grip_offset = {0.005, -0.004, 0.0};
  sp.grip_rpy = {0.0, 0.0, 0.015};
  double acc_believes = 0, acc_told = 0, acc_estimated = 0;
  std::vector<double> misses;
  const int walks = 8;
  for (int w = 1; w <= walks; ++w) {
    sp.seed = static_cast<uint64_t>(w);
    const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, sp.seed), sp);
    const decode::Truth truth = decode::truth_from_labels(demo.labels);
    double acc[2];
    for (int k = 0; k < 2; ++k) {
      filter::ParticleFilter pf(m, k == 0 ? believes : told);
      const auto trace = offline::run_filter(pf, demo.samples);
      acc[k] = decode::score_plan(decode::decode(trace, m, dp), m, demo.labels, truth).frame_accuracy;
    }
    const offline::GripCorrection g = offline::correct_grip_offset(m, told, dp, demo.samples);
    filter::ParticleFilter pf(m, g.params);
    const auto trace = offline::run_filter(pf, g.samples);
    const double acc_est =
        decode::score_plan(decode::decode(trace, m, dp), m, demo.labels, truth).frame_accuracy;
    const double miss = (g.grip.offset.head<2>() - Eigen::Vector2d(0.005, -0.004)).norm();
    std::printf("walk %d: frame accuracy %.3f believing the grip, %.3f told its uncertainty, "
                "%.3f estimating it (%.1f mm off)\n", w, acc[0], acc[1], acc_est, 1e3 * miss);
    acc_believes += acc[0] / walks;
    acc_told += acc[1] / walks;
    acc_estimated += acc_est / walks;
    misses.push_back(g.grip.ok ? miss : 1.0);
  }
  INFO("mean frame accuracy: " << acc_believes << " believing the grip, " << acc_told
                               << " told its uncertainty, " << acc_estimated << " estimating it");
  CHECK(acc_told > acc_believes + 0.1);
  CHECK(acc_estimated > acc_told + 0.05);
  // The grip's 0.015 rad also moves the torques, which the offset absorbs in part: the median
  // estimate within 1.5 mm of the 6.4 mm offset.
  std::sort(misses.begin(), misses.end());
  CHECK(misses[walks / 2] < 0.0015);
}
