// The likelihood memo (state_space.h LikelihoodMemo) against the stateless likelihood: along
// drifting and jumping measurement sequences, on 6-D cones with many facet blocks and force
// cones with more than one block, every state's log-likelihood through the memo equals the
// full read to the last bit (each model variant whose maximum the memo treats differently:
// only max(., 0) with hard membership, the exact maximum with soft membership). And the
// particle filter's update through per-state weight sums against the update written out per
// particle; the per-block maxima the memo records against row-by-row maxima.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/rng.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/filter/state_space.h"
#include "tests/support/random_cones.h"

using namespace cfid::filter;
using cfid::Rng;

namespace {

// `gens` generators on a circle about c's force part: a round friction cone, one force facet
// per generator (with many generators, many force blocks).
cfid::model::Model model_6d(int poses, int k, int gens, Rng& rng) {
  return cfid::test::random_cone_model_6d(poses, k, rng, [gens](const Eigen::VectorXd& c, Rng&) {
    Eigen::MatrixXd g(6, gens);
    for (int j = 0; j < gens; ++j) {
      const double a = 2 * 3.14159265358979 * j / gens;
      g.col(j) = c;
      g(0, j) += 0.5 * std::cos(a);
      g(1, j) += 0.5 * std::sin(a);
    }
    return g;
  });
}

}  // namespace

TEST_CASE("the likelihood through the memo equals the full read, to the last bit") {
  Rng rng(17);
  const int poses = 24, k = 60;  // 8 blocks of facets; 20 generators: 3 blocks of force facets
  const auto m = model_6d(poses, k, 20, rng);
  for (const bool soft : {false, true}) {
    for (const bool occam : {false, true}) {
      FilterParams p;
      p.soft_membership = soft;
      p.occam = occam;
      p.occam_samples = 200;
      p.neighbour_pose = NeighbourPose::kUniform;
      p.through_none_pose = NeighbourPose::kUniform;
      p.force_threshold = 0.5;
      const StateSpace space(m, p);
      REQUIRE(space.facet_blocks_total() > poses * StateSpace::kBoundBlocks);
      REQUIRE(space.force_blocks_total() > poses);
      LikelihoodMemo memo;
      memo.allocate(space);
      // A wrench that drifts inside and outside the cones (noise-sized steps, slow drift of
      // the push), with a jump to a new pose's cone every 150 samples.
      cfid::Wrench z = cfid::Wrench::Zero();
      Eigen::VectorXd drift = Eigen::VectorXd::Zero(6);
      int equal = 0, compared = 0, valid_seen = 0;
      for (int t = 0; t < 1200; ++t) {
        if (t % 150 == 0) {
          const auto& g = m.cfs[0].poses[rng.below(poses)].cone.generators;
          z = g.col(rng.below(static_cast<uint32_t>(g.cols()))) * (3 + 10 * rng.uniform());
          if (t % 300 == 150) z *= -0.3;  // against the cones: far outside
        }
        for (int i = 0; i < 6; ++i) {
          drift[i] += (i < 3 ? 0.02 : 0.0005) * (2 * rng.uniform() - 1);
          z[i] += drift[i] * 0.05 + (i < 3 ? 0.05 : 0.002) * (2 * rng.uniform() - 1);
        }
        if (!space.in_contact(z)) continue;
        Measurement meas;
        space.prepare(z, meas);
        // Half of the states each step (the memo of the others goes stale, as in the filter).
        for (int s = 1; s < space.n_states(); ++s) {
          if ((s + t) % 2 == 0 && t % 7 != 0) continue;
          const double full = space.log_likelihood(s, meas);
          const double memo_ll = space.log_likelihood(s, meas, memo);
          INFO("soft " << soft << " occam " << occam << " t " << t << " state " << s);
          CHECK(memo_ll == full);
          equal += memo_ll == full ? 1 : 0;
          ++compared;
          valid_seen += memo.facet_valid[s] && memo.force_valid[s] ? 1 : 0;
          // main + floor is the likelihood
          CHECK(StateSpace::with_floor(space.log_likelihood_main(s, meas, memo), meas) == full);
        }
      }
      CHECK(compared > 10000);
      CHECK(equal == compared);
      CHECK(valid_seen > compared / 2);  // the memo was in use, not read afresh every time
    }
  }
}

TEST_CASE("a stale memo is read afresh: jumps far from the reference measurement") {
  Rng rng(23);
  const auto m = model_6d(6, 40, 16, rng);
  FilterParams p;
  p.occam = false;
  p.neighbour_pose = NeighbourPose::kUniform;
  p.through_none_pose = NeighbourPose::kUniform;
  p.force_threshold = 0.5;
  const StateSpace space(m, p);
  LikelihoodMemo memo;
  memo.allocate(space);
  // Alternate between unrelated wrenches: every evaluation is beyond the memo's radius.
  for (int t = 0; t < 400; ++t) {
    cfid::Wrench z;
    for (int i = 0; i < 6; ++i) z[i] = (i < 3 ? 10.0 : 0.2) * (2 * rng.uniform() - 1);
    if (!space.in_contact(z)) continue;
    Measurement meas;
    space.prepare(z, meas);
    for (int s = 1; s < space.n_states(); ++s)
      CHECK(space.log_likelihood(s, meas, memo) == space.log_likelihood(s, meas));
  }
  memo.invalidate();
  for (int s = 0; s < space.n_states(); ++s) CHECK(!memo.facet_valid[s]);
}

TEST_CASE("the filter's update equals the update written out per particle") {
  Rng rng(29);
  auto m = model_6d(12, 40, 12, rng);
  m.cfs.push_back(model_6d(8, 30, 12, rng).cfs[0]);  // a second CF: the marginals mean something
  m.cfs[1].name = "c1";
  FilterParams p;
  p.particles = 3000;
  p.p_stay = 1;  // the prediction leaves every particle in place after the first step
  p.p_neighbour = 0;
  p.p_through_none = 0;
  p.p_relocate = 0;
  p.pose_move = 0;
  p.resample_threshold = 0;  // never resample: the weights carry the history
  p.force_threshold = 0.5;
  p.neighbour_pose = NeighbourPose::kUniform;
  p.through_none_pose = NeighbourPose::kUniform;
  ParticleFilter pf(m, p);
  const StateSpace& space = pf.states();
  const auto& g = m.cfs[0].poses[3].cone.generators;
  cfid::Wrench z = g.col(0) * 6;
  pf.step(z);  // from "no contact": a uniform pose each
  for (int t = 0; t < 30; ++t) {
    for (int i = 0; i < 6; ++i) z[i] += (i < 3 ? 0.05 : 0.002) * (2 * rng.uniform() - 1);
    const std::vector<double> w0 = pf.workspace().w;
    const std::vector<int32_t> s0 = pf.workspace().state;
    const StepStatus status = pf.step(z);
    REQUIRE(pf.workspace().state == s0);  // p_stay 1: nobody moved
    Measurement meas;
    space.prepare(z, meas);
    std::vector<double> w(w0.size());
    double best = -1e300, sum = 0, sq = 0;
    for (size_t i = 0; i < w.size(); ++i) best = std::max(best, space.log_likelihood(s0[i], meas));
    for (size_t i = 0; i < w.size(); ++i) {
      w[i] = w0[i] * std::exp(space.log_likelihood(s0[i], meas) - best);
      sum += w[i];
    }
    Eigen::VectorXd belief = Eigen::VectorXd::Zero(space.n_cf());
    double max_rel = 0;
    for (size_t i = 0; i < w.size(); ++i) {
      w[i] /= sum;
      sq += w[i] * w[i];
      belief[space.cf_of(s0[i])] += w[i];
      max_rel = std::max(max_rel, std::abs(pf.workspace().w[i] - w[i]) / w[i]);
    }
    INFO("step " << t);
    CHECK(max_rel < 1e-12);
    CHECK((pf.cf_belief() - belief).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(status.ess == Approx(1 / sq).epsilon(1e-12));
  }
}

TEST_CASE("facet_block_maxima: each block's maximum, their maximum facet_block_max's") {
  Rng rng(31);
  for (int n : {3, 6}) {
    for (int k : {1, 8, 9, 40, 77}) {
      std::vector<double> rows(static_cast<size_t>(k) * n);
      for (double& x : rows) x = 2 * rng.uniform() - 1;
      std::vector<float> blocks;
      const int nb = append_facet_blocks(rows.data(), k, n, blocks);
      double w[6];
      for (double& x : w) x = 400 * rng.uniform() - 200;
      std::vector<double> out(nb);
      const double all = facet_block_maxima(blocks.data(), nb, n, w, out.data());
      CHECK(all == facet_block_max(blocks.data(), nb, n, w));
      for (int b = 0; b < nb; ++b) {
        // Block b alone, and its rows one by one (the float rows, each sum in index order).
        const float* block = blocks.data() + static_cast<size_t>(b) * n * kFacetBlock;
        CHECK(out[b] == facet_block_max(block, 1, n, w));
        double expected = -1e300;
        for (int i = b * kFacetBlock; i < std::min(k, (b + 1) * kFacetBlock); ++i) {
          double d = 0;
          for (int j = 0; j < n; ++j)
            d += static_cast<double>(static_cast<float>(rows[i * n + j])) * w[j];
          expected = std::max(expected, d);
        }
        CHECK(out[b] == expected);
      }
    }
  }
}
