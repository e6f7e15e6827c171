// Facet form of small cones, checked against non-negative least squares (an independent
// method) and against analytic cones.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/rng.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/model/nnls.h"
#include "tests/support/small_models.h"

using cfid::filter::ConeHRep;
using cfid::filter::facet_distance;
using cfid::filter::low_dim_cone_facets;

namespace {

double hdist(const ConeHRep& h, const Eigen::VectorXd& w) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> f = h.facets, e = h.complement;
  return facet_distance(f.data(), static_cast<int>(f.rows()), e.data(), static_cast<int>(e.rows()),
                        static_cast<int>(w.size()), w.data());
}

void check_against_nnls(const Eigen::MatrixXd& g, uint64_t seed) {
  const ConeHRep h = low_dim_cone_facets(g);
  cfid::Rng rng(seed);
  const int n = static_cast<int>(g.rows());
  // Positive combinations are inside.
  for (int t = 0; t < 200; ++t) {
    Eigen::VectorXd a(g.cols());
    for (int j = 0; j < a.size(); ++j) a[j] = rng.uniform();
    CHECK(hdist(h, g * a) < 1e-9 * (1 + (g * a).norm()));
  }
  // Random points: inside by facets <=> NNLS residual 0; the facet distance never exceeds
  // the exact one.
  cfid::model::NnlsWorkspace ws;
  for (int t = 0; t < 500; ++t) {
    Eigen::VectorXd w(n);
    for (int i = 0; i < n; ++i) w[i] = 2 * rng.uniform() - 1;
    const double exact = cfid::model::nnls(g, w, ws).residual;
    const double approx = hdist(h, w);
    CHECK(approx <= exact + 1e-9);
    CHECK((exact < 1e-9) == (approx < 1e-9));
  }
}

}  // namespace

TEST_CASE("a planar friction cone: two facets, their normals analytic") {
  const double mu = 0.5, phi = std::atan(mu);
  Eigen::MatrixXd g(2, 2);
  g << -std::sin(phi), std::sin(phi), std::cos(phi), std::cos(phi);
  const ConeHRep h = low_dim_cone_facets(g);
  REQUIRE(h.facets.rows() == 2);
  REQUIRE(h.complement.rows() == 0);
  // Outward normals are (+-cos phi, -sin phi).
  for (int i = 0; i < 2; ++i) {
    CHECK(std::abs(std::abs(h.facets(i, 0)) - std::cos(phi)) < 1e-12);
    CHECK(std::abs(h.facets(i, 1) + std::sin(phi)) < 1e-12);
  }
  check_against_nnls(g, 1);
}

TEST_CASE("one 2D contact: a wedge in the plane tau = x fy - y fx") {
  const double x = 0.03, y = -0.02;
  const auto cone = cfid::test::cone_2d({{Eigen::Vector2d(x, y), Eigen::Vector2d(0, 1)}}, 0.3);
  const ConeHRep h = low_dim_cone_facets(cone.generators);
  REQUIRE(h.complement.rows() == 1);
  REQUIRE(h.facets.rows() == 2);
  const Eigen::Vector3d normal = Eigen::Vector3d(y, -x, 1).normalized();
  CHECK(std::abs(std::abs(h.complement.row(0).dot(normal)) - 1) < 1e-12);
  // Off the plane along its normal by 0.01: distance 0.01.
  Eigen::Vector3d w(0.1, 2.0, x * 2.0 - y * 0.1);
  CHECK(hdist(h, w + 0.01 * normal) == Approx(0.01).epsilon(1e-9));
  check_against_nnls(cone.generators, 2);
}

TEST_CASE("multi-contact, non-pointed, half-space and ray cones agree with NNLS") {
  using cfid::test::cone_2d;
  const Eigen::Vector2d up(0, 1), left(-1, 0), right(1, 0);
  check_against_nnls(cone_2d({{{-0.04, -0.025}, up}, {{0.04, -0.025}, up}}, 0.3).generators, 3);
  check_against_nnls(
      cone_2d({{{-0.04, -0.025}, up}, {{0.04, -0.025}, up}, {{0.04, 0.025}, left}}, 0.3).generators, 4);
  // Opposing walls (a peg between two walls): the cone contains a line.
  check_against_nnls(cone_2d({{{0.04, 0.0}, left}, {{-0.04, 0.0}, right}}, 0.2).generators, 5);
  // A frictionless single contact: a ray.
  Eigen::MatrixXd ray(3, 1);
  ray << 0, 1, 0.04;
  const ConeHRep h = low_dim_cone_facets(ray);
  CHECK(h.complement.rows() == 2);
  CHECK(h.facets.rows() == 1);
  check_against_nnls(ray, 6);
  // A 3D force cone: four friction-cone edges of a vertex on a face, and a wide set of
  // normals spanning more than a half-space.
  Eigen::MatrixXd f3(3, 4);
  f3 << 0.3, -0.3, 0, 0, 0, 0, 0.3, -0.3, 1, 1, 1, 1;
  check_against_nnls(f3, 7);
  Eigen::MatrixXd wide(3, 5);
  wide << 1, -1, 0, 0, 0.2, 0, 0, 1, -1, 0.1, 0.1, 0.1, 0.1, 0.1, -1;
  check_against_nnls(wide, 8);
  // The whole plane.
  Eigen::MatrixXd all(2, 3);
  all << 1, -0.5, -0.5, 0, 0.8, -0.8;
  CHECK(low_dim_cone_facets(all).facets.rows() == 0);
}
