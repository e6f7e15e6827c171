// The blocked facet kernel of the filter's hot loop against the row-major facet_parts and a
// plain max over dot products: the same maximum, to the last bit, for every facet count
// (padding of the last block included) and dimension.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "common/rng.h"
#include "estimator/filter/facet_kernels.h"

using namespace cfid::filter;
using cfid::Rng;

TEST_CASE("facet_block_max equals the row-wise maximum for every facet count and dimension") {
  Rng rng(3);
  for (int n : {2, 3, 6}) {
    for (int k = 0; k <= 3 * kFacetBlock + 1; ++k) {
      std::vector<double> rows(static_cast<size_t>(k) * n);
      for (double& x : rows) x = 2 * rng.uniform() - 1;
      std::vector<float> rows_f(rows.begin(), rows.end());  // the filter's float tables
      std::vector<float> blocks;
      const int n_blocks = append_facet_blocks(rows.data(), k, n, blocks);
      REQUIRE(n_blocks == (k + kFacetBlock - 1) / kFacetBlock);
      REQUIRE(blocks.size() == static_cast<size_t>(n_blocks) * n * kFacetBlock);
      for (int trial = 0; trial < 20; ++trial) {
        double w[6];
        for (double& x : w) x = 400 * rng.uniform() - 200;  // scaled wrenches: hundreds
        // An independent maximum over the float rows, each sum in index order.
        double expected = -std::numeric_limits<double>::infinity();
        for (int i = 0; i < k; ++i) {
          double d = 0;
          for (int j = 0; j < n; ++j) d += static_cast<double>(rows_f[i * n + j]) * w[j];
          expected = std::max(expected, d);
        }
        double off2 = -1, worst = 0;
        facet_parts(rows_f.data(), k, nullptr, 0, n, w, off2, worst);
        const double got = facet_block_max(blocks.data(), n_blocks, n, w);
        INFO("n " << n << " k " << k);
        CHECK(got == expected);
        CHECK(got == worst);
        CHECK(off2 == 0);
      }
    }
  }
}

TEST_CASE("facet_block_max: a vector inside the cone gives a negative maximum, outside positive") {
  // The positive orthant of R^6: facets -e_i, so max_k F_k w = -min_i w_i.
  const int n = 6;
  std::vector<double> rows(n * n, 0.0);
  for (int i = 0; i < n; ++i) rows[i * n + i] = -1;
  std::vector<float> blocks;
  const int nb = append_facet_blocks(rows.data(), n, n, blocks);
  const double inside[6] = {1, 2, 3, 4, 5, 0.5};
  const double outside[6] = {1, 2, -3, 4, 5, 6};
  CHECK(facet_block_max(blocks.data(), nb, n, inside) == -0.5);
  CHECK(facet_block_max(blocks.data(), nb, n, outside) == 3);
  CHECK(std::isinf(facet_block_max(blocks.data(), 0, n, inside)));
}
