// The filter's likelihood on 6-D cones with many facets (the 3D tasks' case: blocked facet
// tables, the shortcut that stops reading a state's facets once it cannot rise above the
// outlier floor) against the measurement model written out directly from the cones' rows:
// scaled facet rows, the largest facet value, the row-major facet_distance for the gate.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "common/rng.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/filter/state_space.h"
#include "tests/support/random_cones.h"

using namespace cfid::filter;
using cfid::Rng;

namespace {

// Five generators scattered about c.
cfid::model::Model model_6d(int poses, int k, Rng& rng) {
  return cfid::test::random_cone_model_6d(poses, k, rng, [](const Eigen::VectorXd& c, Rng& r) {
    Eigen::MatrixXd g(6, 5);
    for (int j = 0; j < 5; ++j) {
      g.col(j) = c;
      for (int i = 0; i < 3; ++i) g(i, j) += 0.3 * (2 * r.uniform() - 1);
    }
    return g;
  });
}

}  // namespace

TEST_CASE("6-D likelihoods equal the measurement model written out, hopeless states included") {
  Rng rng(5);
  const int poses = 30, k = 40;  // 5 blocks of 8 facets: the shortcut reads 2 of them
  const auto m = model_6d(poses, k, rng);
  FilterParams p;
  p.occam = false;  // the Occam extents are Monte Carlo: not written out here
  p.neighbour_pose = NeighbourPose::kUniform;
  p.through_none_pose = NeighbourPose::kUniform;
  p.force_threshold = 0.5;
  const StateSpace space(m, p);
  REQUIRE(space.n_states() == poses + 1);

  const double scale[6] = {1 / p.sigma_force, 1 / p.sigma_force, 1 / p.sigma_force,
                           1 / p.sigma_torque, 1 / p.sigma_torque, 1 / p.sigma_torque};
  const double floor = std::log(p.outlier_probability);
  int hopeless = 0, above_floor = 0, near_floor = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Half the wrenches near one pose's cone centre, half in random directions.
    cfid::Wrench z;
    const auto& g0 = m.cfs[0].poses[trial % poses].cone.generators;
    for (int i = 0; i < 6; ++i) {
      z[i] = trial % 2 == 0 ? g0.col(0)[i] * (3 + 10 * rng.uniform())
                            : (i < 3 ? 10.0 : 0.2) * (2 * rng.uniform() - 1);
      z[i] += (i < 3 ? 0.05 : 0.002) * (2 * rng.uniform() - 1);
    }
    if (!space.in_contact(z)) continue;
    Measurement meas;
    space.prepare(z, meas);
    double v[6], v_norm2 = 0;
    for (int i = 0; i < 6; ++i) {
      v[i] = z[i] * scale[i];
      v_norm2 += v[i] * v[i];
    }
    const double kk = p.relative_error * std::sqrt(v_norm2);
    const double sigma2 = 1 + kk * kk;
    Eigen::Vector3d f = z.head(3);
    const Eigen::Vector3d f_unit = f.normalized();
    for (int pose = 0; pose < poses; ++pose) {
      const auto& cone = m.cfs[0].poses[pose].cone;
      // The largest scaled facet value: rows F_k S^-1, normalised.
      double worst = -1e300;
      for (int r = 0; r < k; ++r) {
        Eigen::VectorXd row(6);
        for (int i = 0; i < 6; ++i) row[i] = cone.facets(r, i) / scale[i];
        row.normalize();
        double d = 0;
        for (int i = 0; i < 6; ++i) d += row[i] * v[i];
        worst = std::max(worst, d);
      }
      const ConeHRep force = low_dim_cone_facets(cone.generators.topRows(3));
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> ff = force.facets;
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> fe = force.complement;
      const double gate = facet_distance(ff.data(), static_cast<int>(ff.rows()), fe.data(),
                                         static_cast<int>(fe.rows()), 3, f_unit.data());
      const double g = gate / p.gate_width;
      const double outside = std::max(worst, 0.0);
      const double main = -0.5 * (outside * outside / sigma2 + g * g);
      const double hi = std::max(main, floor), lo = std::min(main, floor);
      const double expected = hi + std::log1p(std::exp(lo - hi));
      const double got = space.log_likelihood(space.state_of(0, pose), meas);
      INFO("trial " << trial << " pose " << pose << " main " << main << " floor " << floor);
      if (main < floor - 70) {
        ++hopeless;
        CHECK(got == floor);  // exactly: floor + log1p(e^-70) rounds to floor
      } else {
        ++above_floor;
        // The tables hold floats: the facet values carry float rounding (|v| in the hundreds).
        CHECK(got == Approx(expected).epsilon(1e-4).margin(1e-4));
        // Above the floor by how much, relatively: a shortcut that fired too early (say at
        // floor - 7, where the true excess is 9e-4) returns an excess of 0 and fails here.
        CHECK(got - floor == Approx(expected - floor).epsilon(1e-2).margin(1e-300));
        if (main > floor - 20 && main < floor - 1) ++near_floor;
      }
    }
  }
  // Both regimes exercised.
  CHECK(hopeless > 100);
  CHECK(above_floor > 100);
  CHECK(near_floor > 10);  // the band where an early shortcut would show
}
