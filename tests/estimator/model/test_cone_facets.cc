// Facet form, NNLS distance, hulls and intersections against independent expectations:
// analytic cones and polytopes, brute force over generator subsets, and cross-checks between
// the generator and facet forms.
#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "common/errors.h"
#include "estimator/model/chebyshev_centre.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/convex_hull.h"
#include "estimator/model/nnls.h"

using namespace cfid::model;

namespace {

WrenchCone cone_of(const Eigen::MatrixXd& g) {
  WrenchCone c;
  c.generators = g;
  compute_facets(c);
  return c;
}

// Brute-force distance to a cone: least squares on every subset of at most d generators, kept
// when the coefficients are non-negative (the optimum has such a support, Caratheodory).
double brute_force_distance(const Eigen::MatrixXd& g, const Eigen::VectorXd& w) {
  const int m = static_cast<int>(g.cols());
  const int d = static_cast<int>(g.rows());
  double best = w.norm();
  for (int mask = 1; mask < (1 << m); ++mask) {
    if (__builtin_popcount(mask) > d) continue;
    std::vector<int> idx;
    for (int j = 0; j < m; ++j)
      if (mask & (1 << j)) idx.push_back(j);
    Eigen::MatrixXd a(d, static_cast<Eigen::Index>(idx.size()));
    for (size_t k = 0; k < idx.size(); ++k) a.col(k) = g.col(idx[k]);
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(w);
    if (x.minCoeff() < -1e-12) continue;
    best = std::min(best, (a * x - w).norm());
  }
  return best;
}

Eigen::MatrixXd random_pointed_generators(std::mt19937& rng, int d, int m) {
  std::normal_distribution<double> normal(0, 1);
  Eigen::VectorXd axis(d);
  for (int i = 0; i < d; ++i) axis(i) = normal(rng);
  axis.normalize();
  Eigen::MatrixXd g(d, m);
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd v(d);
    for (int i = 0; i < d; ++i) v(i) = normal(rng);
    g.col(j) = (axis * 1.5 + 0.8 * v.normalized()).normalized();
  }
  return g;
}

Eigen::MatrixXd box_points(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const int d = static_cast<int>(lo.size());
  Eigen::MatrixXd p(d, 1 << d);
  for (int k = 0; k < (1 << d); ++k)
    for (int i = 0; i < d; ++i) p(i, k) = (k >> i) & 1 ? hi(i) : lo(i);
  return p;
}


// Wrench generators (f, p x f) of point contacts with `sides`-sided friction cones of
// tan-angle mu about the normals (unit, 6 x (points x sides)), like a 3D pose cone.
Eigen::MatrixXd contact_wrenches(const std::vector<Eigen::Vector3d>& points,
                                 const std::vector<Eigen::Vector3d>& normals, double mu, int sides) {
  Eigen::MatrixXd g(6, static_cast<Eigen::Index>(points.size()) * sides);
  for (size_t c = 0; c < points.size(); ++c) {
    const Eigen::Vector3d n = normals[c].normalized();
    const Eigen::Vector3d a = std::fabs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = (a - a.dot(n) * n).normalized(), t2 = n.cross(t1);
    for (int j = 0; j < sides; ++j) {
      const double th = 2 * M_PI * j / sides;
      const Eigen::Vector3d e = (n + mu * (std::cos(th) * t1 + std::sin(th) * t2)).normalized();
      const Eigen::Index col = static_cast<Eigen::Index>(c) * sides + j;
      g.col(col).head<3>() = e;
      g.col(col).tail<3>() = points[c].cross(e);
    }
  }
  return g;
}

// Every facet of the cone of g by brute force, independent of qhull: each hyperplane through
// the origin, orthogonal to the span's complement and through r - 1 linearly independent
// generators (r the rank), with every generator on its non-positive side; unit normals, each
// hyperplane once.
std::vector<Eigen::VectorXd> brute_force_facets(const Eigen::MatrixXd& g) {
  const int d = static_cast<int>(g.rows());
  const int m = static_cast<int>(g.cols());
  Eigen::MatrixXd unit = g;
  for (int j = 0; j < m; ++j) unit.col(j).normalize();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(unit, Eigen::ComputeFullU);
  int r = 0;
  for (int i = 0; i < svd.singularValues().size(); ++i)
    if (svd.singularValues()(i) > 1e-9 * svd.singularValues()(0)) ++r;
  const Eigen::MatrixXd complement = svd.matrixU().rightCols(d - r);
  std::vector<Eigen::VectorXd> out;
  std::vector<int> pick(static_cast<size_t>(r - 1));
  for (int i = 0; i < r - 1; ++i) pick[i] = i;
  while (true) {
    Eigen::MatrixXd a(d, d - 1);
    for (int i = 0; i < r - 1; ++i) a.col(i) = unit.col(pick[i]);
    a.rightCols(d - r) = complement;
    Eigen::JacobiSVD<Eigen::MatrixXd> s(a, Eigen::ComputeFullU);
    if (s.singularValues()(d - 2) > 1e-9 * s.singularValues()(0)) {
      Eigen::VectorXd n = s.matrixU().col(d - 1);
      const Eigen::VectorXd side = n.transpose() * unit;
      if (side.maxCoeff() <= 1e-9 || side.minCoeff() >= -1e-9) {
        if (side.maxCoeff() > 1e-9) n = -n;
        bool seen = false;
        for (const auto& f : out) seen = seen || (f - n).cwiseAbs().maxCoeff() < 1e-6;
        if (!seen) out.push_back(n);
      }
    }
    int i = r - 2;
    while (i >= 0 && pick[i] == m - (r - 1) + i) --i;
    if (i < 0) break;
    ++pick[i];
    for (int k = i + 1; k < r - 1; ++k) pick[k] = pick[k - 1] + 1;
  }
  return out;
}

// compute_facets() gives exactly the brute-force facets: each one within 1e-6, none missing,
// none extra (a hyperplane repeated through other generators counts once).
void check_against_brute_force(const Eigen::MatrixXd& g) {
  const WrenchCone cone = cone_of(g);
  const std::vector<Eigen::VectorXd> expected = brute_force_facets(g);
  std::vector<Eigen::VectorXd> got;
  for (int i = 0; i < cone.facets.rows(); ++i) {
    const Eigen::VectorXd f = cone.facets.row(i).transpose();
    bool seen = false;
    for (const auto& h : got) seen = seen || (h - f).cwiseAbs().maxCoeff() < 1e-6;
    if (!seen) got.push_back(f);
  }
  CHECK(got.size() == expected.size());
  int unmatched = 0;
  for (const auto& f : got) {
    double best = 1e9;
    for (const auto& e : expected) best = std::min(best, (e - f).cwiseAbs().maxCoeff());
    if (best > 1e-6) ++unmatched;
  }
  CHECK(unmatched == 0);
  CHECK(cone.facet_support.cols() == cone.facets.rows());  // every facet has a support
}
}  // namespace

TEST_CASE("facet form agrees with generator form on random wrenches", "[cone_facets]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  for (int d : {3, 4, 6}) {
    for (int trial = 0; trial < 5; ++trial) {
      const int m = d + 3 + trial * 4;
      const WrenchCone cone = cone_of(random_pointed_generators(rng, d, m));
      REQUIRE(cone.complement.rows() == 0);
      REQUIRE(cone.facets.rows() >= d);
      // Facet normals are unit and hold every generator.
      for (int i = 0; i < cone.facets.rows(); ++i)
        CHECK(cone.facets.row(i).norm() == Approx(1.0).epsilon(1e-12));
      CHECK((cone.facets * cone.generators).maxCoeff() <= 1e-9);
      NnlsWorkspace ws;
      int inside = 0, outside = 0;
      for (int s = 0; s < 400; ++s) {
        Eigen::VectorXd w(d);
        for (int i = 0; i < d; ++i) w(i) = normal(rng);
        if (s % 2 == 0) {  // a positive combination: inside
          Eigen::VectorXd a(m);
          for (int j = 0; j < m; ++j) a(j) = uniform(rng);
          w = cone.generators * a;
        }
        const double dist = cone_distance(cone, w, ws);
        const double margin = (cone.facets * w).maxCoeff();
        if (dist > 1e-7 * w.norm()) {
          CHECK_FALSE(facets_contain(cone, w));
          ++outside;
        }
        if (margin < -1e-7 * w.norm()) {
          CHECK(dist <= 1e-9 * w.norm());
          ++inside;
        }
      }
      CHECK(inside > 100);
      CHECK(outside > 20);
    }
  }
}

TEST_CASE("special cones: whole span, ray, line, half-space, wedge, zero, lower rank",
          "[cone_facets]") {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  SECTION("whole space") {
    Eigen::MatrixXd g(3, 6);
    g << I, -I;
    const WrenchCone c = cone_of(g);
    CHECK(c.facets.rows() == 0);
    CHECK(c.complement.rows() == 0);
    CHECK(facets_contain(c, Eigen::Vector3d(-3, 2, -1)));
  }
  SECTION("a ray") {
    Eigen::MatrixXd g(3, 2);
    g.col(0) = Eigen::Vector3d(0, 2, 0);
    g.col(1) = Eigen::Vector3d(0, 1, 0);
    const WrenchCone c = cone_of(g);
    REQUIRE(c.facets.rows() == 1);
    CHECK(c.complement.rows() == 2);
    CHECK(facets_contain(c, Eigen::Vector3d(0, 5, 0)));
    CHECK_FALSE(facets_contain(c, Eigen::Vector3d(0, -5, 0)));
    CHECK_FALSE(facets_contain(c, Eigen::Vector3d(0.1, 5, 0)));
    CHECK(facet_distance_bound(c, Eigen::Vector3d(3, -4, 0)) == Approx(5.0));
  }
  SECTION("a line") {
    Eigen::MatrixXd g(3, 2);
    g.col(0) = Eigen::Vector3d(1, 1, 0);
    g.col(1) = Eigen::Vector3d(-1, -1, 0);
    const WrenchCone c = cone_of(g);
    CHECK(c.facets.rows() == 0);
    CHECK(c.complement.rows() == 2);
    CHECK(facets_contain(c, Eigen::Vector3d(-2, -2, 0)));
    CHECK_FALSE(facets_contain(c, Eigen::Vector3d(-2, 2, 0)));
  }
  SECTION("a half-space") {
    Eigen::MatrixXd g(3, 5);
    g << 1, -1, 0, 0, 0,  //
        0, 0, 1, -1, 0,   //
        0, 0, 0, 0, 1;
    const WrenchCone c = cone_of(g);
    REQUIRE(c.facets.rows() == 1);
    CHECK(c.facets.row(0).transpose().isApprox(Eigen::Vector3d(0, 0, -1), 1e-9));
  }
  SECTION("a wedge with a lineality line") {
    Eigen::MatrixXd g(3, 4);
    g << 1, -1, 0, 0,  //
        0, 0, 1, 0,    //
        0, 0, 0, 1;
    const WrenchCone c = cone_of(g);
    CHECK(c.facets.rows() == 2);
    CHECK(facets_contain(c, Eigen::Vector3d(-7, 1, 1)));
    CHECK_FALSE(facets_contain(c, Eigen::Vector3d(0, -0.1, 1)));
  }
  SECTION("no generators, zero generators") {
    WrenchCone c = cone_of(Eigen::MatrixXd(3, 0));
    CHECK(c.facets.rows() == 0);
    CHECK(c.complement.rows() == 3);
    c = cone_of(Eigen::MatrixXd::Zero(3, 4));
    CHECK(c.complement.rows() == 3);
    CHECK(facets_contain(c, Eigen::Vector3d::Zero()));
    CHECK_FALSE(facets_contain(c, Eigen::Vector3d(0, 0, 1)));
    CHECK(cone_distance(c, Eigen::Vector3d(0, 3, 4)) == Approx(5.0));
  }
  SECTION("a 3-D cone in 6-D: complement orthonormal, inside needs E w = 0") {
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, 4);
    g.block<3, 1>(0, 0) = Eigen::Vector3d(1, 0, 1);
    g.block<3, 1>(0, 1) = Eigen::Vector3d(-1, 0, 1);
    g.block<3, 1>(0, 2) = Eigen::Vector3d(0, 1, 1);
    g.block<3, 1>(0, 3) = Eigen::Vector3d(0, -1, 1);
    const WrenchCone c = cone_of(g);
    CHECK(c.facets.rows() == 4);
    REQUIRE(c.complement.rows() == 3);
    CHECK((c.complement * c.complement.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    CHECK((c.complement * g).norm() < 1e-12);
    Eigen::VectorXd w = Eigen::VectorXd::Zero(6);
    w(2) = 1;
    CHECK(facets_contain(c, w));
    w(4) = 0.5;
    CHECK_FALSE(facets_contain(c, w));
    CHECK(cone_distance(c, w) == Approx(0.5));
    CHECK(facet_distance_bound(c, w) == Approx(0.5));
  }
  SECTION("non-finite generators are an error, not a crash") {
    Eigen::MatrixXd g = Eigen::MatrixXd::Identity(3, 3);
    g(1, 1) = std::numeric_limits<double>::quiet_NaN();
    WrenchCone c;
    c.generators = g;
    CHECK_THROWS_AS(compute_facets(c), cfid::Error);
  }
  SECTION("extreme generators drop duplicates and interior rays") {
    Eigen::MatrixXd g(3, 6);
    g << 1, 0, 0, 1, 2, 1,  //
        0, 1, 0, 1, 0, 0,   //
        0, 0, 1, 1, 0, 0;
    const Eigen::MatrixXd e = extreme_generators(g);
    CHECK(e.cols() == 3);
  }
}

TEST_CASE("NNLS distance: analytic projections and brute force", "[cone_facets]") {
  SECTION("quadrant in 3-D") {
    Eigen::MatrixXd g(3, 2);
    g << 1, 0, 0, 1, 0, 0;
    const WrenchCone c = cone_of(g);
    CHECK(cone_distance(c, Eigen::Vector3d(-1, 2, 3)) == Approx(std::sqrt(10.0)));
    CHECK(cone_distance(c, Eigen::Vector3d(2, 2, 0)) == Approx(0.0).margin(1e-12));
    CHECK(cone_distance(c, Eigen::Vector3d(-1, -2, 0)) == Approx(std::sqrt(5.0)));
  }
  SECTION("circular-ish cone: distance to a cone of half-angle phi") {
    // Many edges at angle phi about z: for w at angle beta > phi from z (and beta < phi + 90
    // deg), distance = |w| sin(beta - phi) (up to the polygon's inscribed error).
    const double phi = 0.4;
    const int n = 720;
    Eigen::MatrixXd g(3, n);
    for (int j = 0; j < n; ++j) {
      const double t = 2 * M_PI * j / n;
      g.col(j) = Eigen::Vector3d(std::sin(phi) * std::cos(t), std::sin(phi) * std::sin(t),
                                 std::cos(phi));
    }
    WrenchCone c;
    c.generators = g;
    for (double beta : {0.6, 1.0, 1.5}) {
      const Eigen::Vector3d w(2 * std::sin(beta), 0, 2 * std::cos(beta));
      CHECK(cone_distance(c, w) == Approx(2 * std::sin(beta - phi)).epsilon(1e-4));
    }
  }
  SECTION("random cones against brute force") {
    std::mt19937 rng(11);
    std::normal_distribution<double> normal(0, 1);
    for (int trial = 0; trial < 40; ++trial) {
      const int d = 3 + trial % 4;
      const int m = d + 1 + trial % 5;
      Eigen::MatrixXd g(d, m);
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < d; ++i) g(i, j) = normal(rng);
      WrenchCone c;
      c.generators = g;
      Eigen::VectorXd w(d);
      for (int i = 0; i < d; ++i) w(i) = normal(rng);
      NnlsWorkspace ws;
      const NnlsResult r = nnls(g, w, ws);
      CHECK(r.converged);
      CHECK(r.residual == Approx(brute_force_distance(g, w)).margin(1e-9));
      for (int k = 0; k < r.active_count; ++k) CHECK(r.active_value[k] > 0);
    }
  }
}

TEST_CASE("facet distance bound is a lower bound, exact for one violated facet",
          "[cone_facets]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0, 1);
  for (int d : {3, 6}) {
    const WrenchCone cone = cone_of(random_pointed_generators(rng, d, 3 * d));
    for (int s = 0; s < 300; ++s) {
      Eigen::VectorXd w(d);
      for (int i = 0; i < d; ++i) w(i) = normal(rng);
      CHECK(facet_distance_bound(cone, w) <= cone_distance(cone, w) + 1e-9);
    }
    // w = c + t F_i with c inside facet i (the mean of the generators on it): exact.
    for (int i = 0; i < cone.facets.rows(); ++i) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(d);
      for (int j = 0; j < cone.generators.cols(); ++j)
        if (std::fabs(cone.facets.row(i).dot(cone.generators.col(j))) < 1e-9)
          c += cone.generators.col(j);
      const Eigen::VectorXd w = c + 0.3 * cone.facets.row(i).transpose();
      CHECK(facet_distance_bound(cone, w) == Approx(0.3).epsilon(1e-9));
      CHECK(cone_distance(cone, w) == Approx(0.3).epsilon(1e-7));
    }
  }
}

TEST_CASE("convex hull volumes of known polytopes", "[cone_facets]") {
  SECTION("unit cube, 6-cube, scaled box") {
    CHECK(convex_hull(box_points(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())).volume ==
          Approx(1.0));
    const ConvexHull h6 = convex_hull(box_points(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6)));
    CHECK(h6.volume == Approx(1.0));
    CHECK(h6.facet_count() == 12);
    Eigen::VectorXd hi(4);
    hi << 2, 3, 0.5, 1;
    CHECK(convex_hull(box_points(Eigen::VectorXd::Zero(4), hi)).volume == Approx(3.0));
  }
  SECTION("simplices: 1/d!") {
    for (int d : {2, 3, 6}) {
      Eigen::MatrixXd p = Eigen::MatrixXd::Zero(d, d + 1);
      p.rightCols(d) = Eigen::MatrixXd::Identity(d, d);
      double fact = 1;
      for (int k = 2; k <= d; ++k) fact *= k;
      const ConvexHull h = convex_hull(p);
      CHECK(h.volume == Approx(1.0 / fact));
      CHECK(h.facet_count() == d + 1);
      CHECK(h.vertices.cols() == d + 1);
    }
  }
  SECTION("interior points do not change the hull; flat sets have no volume") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    Eigen::MatrixXd p(3, 8 + 200);
    p.leftCols(8) = box_points(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
    for (int j = 8; j < p.cols(); ++j) p.col(j) = Eigen::Vector3d(u(rng), u(rng), u(rng));
    CHECK(convex_hull(p).vertices.cols() == 8);
    Eigen::MatrixXd flat = p;
    flat.row(2).setZero();
    const ConvexHull h = convex_hull(flat);
    CHECK_FALSE(h.full_dimensional);
    CHECK(h.volume == 0);
  }
}

TEST_CASE("Chebyshev centre and intersection volumes of boxes", "[cone_facets]") {
  SECTION("Chebyshev ball of a rectangle") {
    Eigen::MatrixXd A(4, 2);
    A << 1, 0, -1, 0, 0, 1, 0, -1;
    Eigen::VectorXd b(4);
    b << 2, 0, 4, 0;
    const ChebyshevBall ball = chebyshev_centre(A, b);
    CHECK(ball.bounded);
    CHECK(ball.radius == Approx(1.0));
    CHECK(ball.centre(0) == Approx(1.0));
    Eigen::VectorXd empty(4);
    empty << 1, -2, 1, 0;  // x <= 1 and x >= 2
    CHECK(chebyshev_centre(A, empty).radius < 0);
  }
  SECTION("overlapping boxes in 3-D and 6-D") {
    const ConvexHull a = convex_hull(box_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)));
    const ConvexHull b =
        convex_hull(box_points(Eigen::Vector3d(1, 0.5, -1), Eigen::Vector3d(3, 1.5, 1)));
    CHECK(intersection_volume(a, b) == Approx(1.0));
    CHECK(intersection_volume(b, a) == Approx(1.0));
    Eigen::VectorXd lo = Eigen::VectorXd::Zero(6), hi = Eigen::VectorXd::Ones(6);
    Eigen::VectorXd lo2 = Eigen::VectorXd::Constant(6, 0.5), hi2 = Eigen::VectorXd::Constant(6, 2);
    CHECK(intersection_volume(convex_hull(box_points(lo, hi)), convex_hull(box_points(lo2, hi2))) ==
          Approx(std::pow(0.5, 6)));
  }
  SECTION("crossing boxes: no vertex of one inside the other") {
    const ConvexHull a = convex_hull(box_points(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(3, 2, 1)));
    const ConvexHull b = convex_hull(box_points(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(2, 3, 1)));
    CHECK(intersection_volume(a, b) == Approx(1.0));
  }
  SECTION("contained, touching and disjoint") {
    const ConvexHull a = convex_hull(box_points(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 4)));
    const ConvexHull b = convex_hull(box_points(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 3, 2)));
    CHECK(intersection_volume(a, b) == Approx(2.0));
    const ConvexHull c = convex_hull(box_points(Eigen::Vector3d(4, 0, 0), Eigen::Vector3d(5, 1, 1)));
    CHECK(intersection_volume(a, c) == 0);
    const ConvexHull e = convex_hull(box_points(Eigen::Vector3d(6, 0, 0), Eigen::Vector3d(7, 1, 1)));
    CHECK(intersection_volume(a, e) == 0);
  }
  SECTION("simplex against box: an analytic corner") {
    // Standard simplex scaled by 2 meets the unit cube in {x in [0,1]^3, sum x <= 2}:
    // volume 1 - 1/6 (the cut corner at (1,1,1) is a simplex of volume 1/6).
    Eigen::MatrixXd p = Eigen::MatrixXd::Zero(3, 4);
    p.rightCols(3) = 2 * Eigen::Matrix3d::Identity();
    const ConvexHull s = convex_hull(p);
    const ConvexHull cube = convex_hull(box_points(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
    CHECK(intersection_volume(s, cube) == Approx(1.0 - 1.0 / 6.0));
  }
}

TEST_CASE("facets of degenerate wrench cones equal the brute-force facets", "[cone_facets]") {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  SECTION("a face on a floor: four coplanar corners, one normal (pointed, 6-D)") {
    check_against_brute_force(contact_wrenches(
        {{0.01, 0.01, -0.02}, {-0.01, 0.01, -0.02}, {-0.01, -0.01, -0.02}, {0.01, -0.01, -0.02}},
        {z, z, z, z}, 0.2 / std::cos(M_PI / 8), 8));
  }
  SECTION("a peg in a corner of its hole: two walls, two corners each, and the floor") {
    check_against_brute_force(contact_wrenches(
        {{-0.01, 0.01, -0.02}, {-0.01, 0.01, 0.0}, {0.01, -0.01, -0.02}, {0.01, -0.01, 0.0},
         {0.01, 0.01, -0.02}},
        {x, x, y, y, z}, 0.2, 6));
  }
  // Pose samples of the bundled tasks (contacts as voxmap-pointshell gives them) whose cones
  // once came out with flat slivers (hyperplanes through a lower-dimensional face) or without
  // a facet; 8-sided circumscribed friction cones, as the pose cones' facets are computed.
  SECTION("peg_hole_3d: an edge and a face through one corner, normals 1e-12 apart") {
    const Eigen::Vector3d tilted(3.3061623470028178e-14, -4.3946998846177665e-12, 1);
    check_against_brute_force(contact_wrenches(
        {{-0.01, -0.01, -0.02}, {0.01, -0.01, -0.02}, {-0.01, -0.01, -0.02},
         {0.01, -0.0088235294117647075, -0.02}},
        {tilted, tilted, z, z}, 0.2 / std::cos(M_PI / 8), 8));
  }
  SECTION("block_corner_3d: an edge on one face, vertices on two others") {
    const Eigen::Vector3d n0(1.1074474670635936e-14, 0.34244994167298198, 0.93953607565019626);
    check_against_brute_force(contact_wrenches(
        {{-0.03, -0.035, -0.025}, {0.03, -0.035, -0.025}, {-0.03, 0.035, -0.025},
         {-0.03, -0.035, 0.025}},
        {n0, n0, {0.83402867411818549, -0.5183618759242502, 0.1889368580689163},
         {0.5517210986981208, 0.78360002746073432, -0.28561307080537285}},
        0.3 / std::cos(M_PI / 8), 8));
  }
  SECTION("an edge on a face: two points, rank 5") {
    const Eigen::MatrixXd g =
        contact_wrenches({{0.01, 0.01, -0.02}, {-0.01, 0.01, -0.02}}, {z, z}, 0.3, 8);
    CHECK(cone_of(g).complement.rows() == 1);
    check_against_brute_force(g);
  }
  SECTION("a squeeze between opposite walls: a lineality space") {
    // Opposite normals at points on one line along them: the squeezing force is a line in
    // the cone, so no hyperplane meets the cone in the origin alone.
    const Eigen::MatrixXd g = contact_wrenches(
        {{-0.01, 0, 0}, {0.01, 0, 0}, {0, 0, -0.02}}, {x, -x, z}, 0.2, 6);
    check_against_brute_force(g);
  }
}

TEST_CASE("a simplicial cone's facets are the rows of minus its inverse", "[cone_facets]") {
  std::mt19937 rng(11);
  for (int d : {3, 4, 6}) {
    const Eigen::MatrixXd g = random_pointed_generators(rng, d, d);
    const WrenchCone cone = cone_of(g);
    Eigen::MatrixXd expected = -g.inverse();
    for (int i = 0; i < d; ++i) expected.row(i).normalize();
    REQUIRE(cone.facets.rows() == d);
    for (int i = 0; i < d; ++i) {
      double best = 1e9;
      for (int j = 0; j < d; ++j)
        best = std::min(best, (cone.facets.row(i) - expected.row(j)).cwiseAbs().maxCoeff());
      CHECK(best < 1e-10);
    }
  }
}
