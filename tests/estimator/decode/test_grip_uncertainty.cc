// Grip uncertainty end to end: demonstrations whose wrench is reported in a frame 6.4 mm and
// 0.015 rad off B's true one (the simulator's grip error: SimParams::grip_offset, grip_rpy,
// checked against the driver's wrench adjoint in test_simulate.cc) are identified far better
// by a filter told the grip's uncertainty (filter.grip_sigma_*) than by one that believes the
// grip. Both run the shipped config/estimator.yaml on rect_corner_2d with the Viterbi decoder,
// and are scored against the simulator's truth. On 30 such walks the figures are 0.47 and
// 0.76 frame accuracy (README, "Grip uncertainty"); here 8 walks, a margin of 0.1.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "estimator/decode/decoder.h"
#include "estimator/decode/identify.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/model_cache.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/simulate/simulate.h"
#include "tests/test_paths.h"

using namespace cfid;

TEST_CASE("a filter told the grip's uncertainty identifies demonstrations of an offset grip") {
  const model::Model m =
      filter::load_or_build_model(test::source_dir() + "/config/tasks/rect_corner_2d.yaml",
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
  double acc_believes = 0, acc_told = 0;
  const int walks = 8;
  for (int w = 1; w <= walks; ++w) {
    sp.seed = static_cast<uint64_t>(w);
    const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, sp.seed), sp);
    const decode::Truth truth = decode::truth_from_labels(demo.labels);
    double acc[2];
    for (int k = 0; k < 2; ++k) {
      filter::ParticleFilter pf(m, k == 0 ? believes : told);
      const auto trace = decode::run_filter(pf, demo.samples);
      acc[k] = decode::score_plan(decode::decode(trace, m, dp), m, demo.labels, truth).frame_accuracy;
    }
    std::printf("walk %d: frame accuracy %.3f believing the grip, %.3f told its uncertainty\n", w,
                acc[0], acc[1]);
    acc_believes += acc[0] / walks;
    acc_told += acc[1] / walks;
  }
  INFO("mean frame accuracy: " << acc_believes << " believing the grip, " << acc_told
                               << " told its uncertainty");
  CHECK(acc_told > acc_believes + 0.1);
}
