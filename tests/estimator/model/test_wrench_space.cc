// Wrench spaces against hand-derived expectations: eq. 2 edges, eq. 5/6 wrenches, eq. 7 and
// eq. 8, resulting cones that hold every pose's wrenches, facet forms that hold the generators.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "common/errors.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/wrench_space.h"

using namespace cfid::model;

namespace {

Task task_2d(double mu) {
  Task t;
  t.dim = 2;
  t.friction = mu;
  t.cone_sides = 60;
  t.contact_uncertainty = Eigen::Vector3d(0.002, 0.002, 0);
  return t;
}

Task task_3d(double mu, int sides = 60) {
  Task t;
  t.dim = 3;
  t.friction = mu;
  t.cone_sides = sides;
  t.contact_uncertainty = Eigen::Vector3d(0.002, 0.002, 0.002);
  return t;
}

ContactPoint cp(Eigen::Vector3d p, Eigen::Vector3d n, int principal = 0) {
  ContactPoint c;
  c.point = p;
  c.normal = n.normalized();
  c.principal = principal;
  return c;
}

// A CF with one principal contact whose normal (B's frame) takes the given directions.
ContactFormation cf_with_normals(const std::vector<Eigen::Vector3d>& normals,
                                 const Eigen::Vector3d& point) {
  ContactFormation cf;
  cf.name = "B.v0/A.f0";
  cf.contacts = {"B.v0/A.f0"};
  for (const auto& n : normals) {
    PoseSample s;
    s.contacts = {cp(point, n)};
    cf.poses.push_back(s);
  }
  return cf;
}

Eigen::Vector3d tilt(double angle_about_x, double angle_about_y) {
  return (Eigen::AngleAxisd(angle_about_y, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(angle_about_x, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ());
}

}  // namespace

TEST_CASE("friction cone edges: unit, at atan(mu) from the normal, n_fc of them", "[wrench]") {
  const double mu = 0.3;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const auto edges = friction_cone_edges(n, mu, 60, 3);
  REQUIRE(edges.size() == 60);
  for (const auto& e : edges) {
    CHECK(e.norm() == Approx(1.0));
    CHECK(std::acos(std::clamp(e.dot(n), -1.0, 1.0)) == Approx(std::atan(mu)).epsilon(1e-9));
  }
  const auto e2 = friction_cone_edges(Eigen::Vector3d(0, 1, 0), mu, 60, 2);
  REQUIRE(e2.size() == 2);
  for (const auto& e : e2) {
    CHECK(e.z() == 0);
    CHECK(std::acos(e.y()) == Approx(std::atan(mu)));
  }
  CHECK(friction_cone_edges(n, 0.0, 60, 3).size() == 1);
  // The circumscribed polygon holds the circular cone: every direction at angle atan(mu) is
  // inside the cone of the circumscribed edges.
  WrenchCone outer;
  const auto ce = circumscribed_friction_edges(n, mu, 6, 3);
  outer.generators.resize(3, static_cast<Eigen::Index>(ce.size()));
  for (size_t j = 0; j < ce.size(); ++j) outer.generators.col(j) = ce[j];
  compute_facets(outer);
  CHECK(outer.facets.rows() == 6);
  for (const auto& e : friction_cone_edges(n, mu, 360, 3)) CHECK(facets_contain(outer, e, 1e-12));
  CHECK_THROWS_AS(friction_cone_edges(n, -0.1, 60, 3), cfid::InputError);
  CHECK_THROWS_AS(friction_cone_edges(Eigen::Vector3d::Zero(), 0.3, 60, 3), cfid::InputError);
}

TEST_CASE("a single 2D contact's generators are eq. 6", "[wrench]") {
  // B's vertex at (0.04, -0.025) on a floor: A's normal force on B is +y in B's frame (theta 0).
  const double mu = 0.3;
  const Task task = task_2d(mu);
  const WrenchCone cone = pose_wrench_cone({cp({0.04, -0.025, 0}, {0, 1, 0})}, task);
  REQUIRE(cone.generators.rows() == 3);
  REQUIRE(cone.generators.cols() == 2);
  // Hand-derived: edges (+-mu, 1)/sqrt(1+mu^2); w = (fx, fy, x fy - y fx).
  const double s = std::sqrt(1 + mu * mu);
  Eigen::Matrix<double, 3, 2> expected;
  expected.col(0) << mu / s, 1 / s, (0.04 * 1 - (-0.025) * mu) / s;
  expected.col(1) << -mu / s, 1 / s, (0.04 * 1 - (-0.025) * -mu) / s;
  const bool same_order = (cone.generators.col(0) - expected.col(0)).norm() < 1e-12;
  const Eigen::MatrixXd g = same_order ? cone.generators : cone.generators.rowwise().reverse();
  CHECK((g - expected).norm() < 1e-12);
  // The 2-D cone lies in the plane spanned by eq. 6's two columns: one complement row, two facets.
  CHECK(cone.complement.rows() == 1);
  CHECK(cone.facets.rows() == 2);
  Eigen::Vector3d b1(1, 0, 0.025), b2(0, 1, 0.04);  // eq. 6 columns: (1, 0, -y), (0, 1, x)
  CHECK(std::fabs(cone.complement.row(0).dot(b1)) < 1e-12);
  CHECK(std::fabs(cone.complement.row(0).dot(b2)) < 1e-12);
  // A pure push along the normal through the contact point is in the cone; a pull is not.
  const Eigen::Vector3d push = 2 * b2;
  CHECK(facets_contain(cone, push));
  CHECK(cone_distance(cone, push) == Approx(0).margin(1e-12));
  CHECK_FALSE(facets_contain(cone, -push));
}

TEST_CASE("3D wrenches follow eq. 5", "[wrench]") {
  const Eigen::Vector3d p(0.1, -0.2, 0.05), f(0.3, 0.4, -1.2);
  const Eigen::VectorXd w = contact_wrench(p, f, 3);
  const double x = p.x(), y = p.y(), z = p.z();
  Eigen::Matrix<double, 6, 3> basis;
  basis << 1, 0, 0, 0, 1, 0, 0, 0, 1,  //
      0, -z, y, z, 0, -x, -y, x, 0;
  CHECK((w - basis * f).norm() < 1e-15);
}

TEST_CASE("solid angles: spherical triangles and eq. 8", "[wrench]") {
  CHECK(spherical_triangle_solid_angle(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ()) == Approx(M_PI / 2));
  for (double phi : {0.1, 0.3, 0.8, 1.2}) {
    const auto edges = friction_cone_edges(Eigen::Vector3d::UnitZ(), std::tan(phi), 4000, 3);
    CHECK(conic_hull_solid_angle(edges, Eigen::Vector3d::UnitZ()) ==
          Approx(2 * M_PI * (1 - std::cos(phi))).epsilon(1e-5));
  }
}

TEST_CASE("pose cone facets: exact ones agree, circumscribed ones contain", "[wrench]") {
  const Task task = task_3d(0.4, 24);
  // B's face on a floor: four corners, normal +z.
  std::vector<ContactPoint> face;
  for (Eigen::Vector3d p : {Eigen::Vector3d(0.05, 0.03, -0.02), Eigen::Vector3d(-0.05, 0.03, -0.02),
                            Eigen::Vector3d(-0.05, -0.03, -0.02), Eigen::Vector3d(0.05, -0.03, -0.02)})
    face.push_back(cp(p, {0, 0, 1}));
  WrenchSpaceParams exact;
  exact.facet_cone_sides = 0;
  const WrenchCone e = pose_wrench_cone(face, task, exact);
  const WrenchCone o = pose_wrench_cone(face, task);  // default: circumscribed 8 sides
  CHECK(e.complement.rows() == 0);  // a face contact spans all six wrench dimensions
  CHECK(o.complement.rows() == 0);
  CHECK(o.facets.rows() < e.facets.rows());
  CHECK((o.facets * e.generators).maxCoeff() <= 1e-9);  // the outer facets hold every generator
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> nd(0, 1);
  int agree_out = 0;
  for (int s = 0; s < 300; ++s) {
    Eigen::VectorXd a(e.generators.cols());
    for (int j = 0; j < a.size(); ++j) a(j) = u(rng) * u(rng) * u(rng);
    const Eigen::VectorXd inside = e.generators * a;
    CHECK(facets_contain(e, inside, 1e-9));
    CHECK(facets_contain(o, inside, 1e-9));
    Eigen::VectorXd w(6);
    for (int i = 0; i < 6; ++i) w(i) = nd(rng);
    w(3) *= 0.05;
    w(4) *= 0.05;
    w(5) *= 0.05;
    const double d = cone_distance(e, w);
    if (d > 1e-6 * w.norm()) {
      CHECK_FALSE(facets_contain(e, w));
      ++agree_out;
    } else {
      CHECK(facets_contain(e, w, 1e-6));
    }
    CHECK(facet_distance_bound(o, w) <= d + 1e-12);
  }
  CHECK(agree_out > 50);
}

TEST_CASE("2D resulting cone: eq. 7 and it holds every pose's wrenches", "[wrench]") {
  const double mu = 0.25;
  const Task task = task_2d(mu);
  ContactFormation cf;
  cf.name = "B.v0/A.e1";
  cf.contacts = {"B.v0/A.e1"};
  const double alpha = 0.5;  // the vertex turns: its normal in B's frame spans 0.5 rad
  for (int k = 0; k < 7; ++k) {
    const double a = M_PI / 2 - alpha / 2 + alpha * k / 6;
    PoseSample s;
    s.contacts = {cp({-0.04, -0.025, 0}, {std::cos(a), std::sin(a), 0})};
    s.cone = pose_wrench_cone(s.contacts, task);
    cf.poses.push_back(s);
  }
  const ResultingCone rc = resulting_cone(cf, task);
  CHECK(rc.phi_res == Approx(std::atan(mu) + alpha / 2));
  REQUIRE(rc.contacts.size() == 1);
  CHECK(rc.contacts[0].alpha == Approx(alpha));
  CHECK(rc.omega_ratio == 1);
  // The union of the pose cones at a fixed point is exactly the cone of half-angle phi_res.
  CHECK(rc.cone.generators.cols() == 2);
  for (const auto& pose : cf.poses)
    for (int j = 0; j < pose.cone.generators.cols(); ++j) {
      CHECK(cone_distance(rc.cone, pose.cone.generators.col(j)) < 1e-12);
      CHECK(facets_contain(rc.cone, pose.cone.generators.col(j)));
    }
  const Eigen::Vector3d edge(std::cos(M_PI / 2 + rc.phi_res), std::sin(M_PI / 2 + rc.phi_res), 0);
  CHECK(cone_distance(rc.cone, contact_wrench({-0.04, -0.025, 0}, edge, 2)) < 1e-12);
}

TEST_CASE("3D resulting cones: one, two and three extrema", "[wrench]") {
  const double mu = 0.3, phi = std::atan(mu);
  const Task task = task_3d(mu, 60);
  const Eigen::Vector3d point(0.03, 0.02, -0.04);
  SECTION("constant normal: the friction cone, ratio 1") {
    const ResultingCone rc = resulting_cone(cf_with_normals({tilt(0.1, 0), tilt(0.1, 0)}, point), task);
    REQUIRE(rc.contacts.size() == 1);
    CHECK(rc.contacts[0].extrema == 1);
    CHECK(rc.phi_res == Approx(phi));
    CHECK(rc.omega_ratio == Approx(1.0).epsilon(1e-9));
  }
  SECTION("two extrema: the elliptic cone covers every pose cone") {
    std::vector<Eigen::Vector3d> normals;
    const double beta = 0.3;  // rotation about x: normals along one arc
    for (int k = 0; k < 9; ++k) normals.push_back(tilt(-beta + 2 * beta * k / 8, 0));
    const ContactFormation cf = cf_with_normals(normals, point);
    const ResultingCone rc = resulting_cone(cf, task);
    REQUIRE(rc.contacts.size() == 1);
    const PrincipalConeFigures& f = rc.contacts[0];
    CHECK(f.extrema == 2);
    CHECK(f.alpha == Approx(2 * beta).epsilon(1e-6));
    CHECK(rc.phi_res == Approx(phi + beta).epsilon(1e-6));  // the spread direction's half-angle
    for (const auto& n : normals)
      for (const auto& e : friction_cone_edges(n, mu, 60, 3)) {
        const double z = e.dot(f.axis);
        const double x = e.dot(f.e1) / z / f.semi_axis_1, y = e.dot(f.e2) / z / f.semi_axis_2;
        CHECK(x * x + y * y <= 1 + 1e-9);
      }
    CHECK(rc.omega_ratio >= 1.0);  // a covering cone
    CHECK(rc.omega_ratio < 1.3);
    // The wrench cone holds every pose's wrenches.
    for (const auto& pose : cf.poses) {
      const WrenchCone pc = pose_wrench_cone(pose.contacts, task);
      for (int j = 0; j < pc.generators.cols(); j += 7)
        CHECK(cone_distance(rc.cone, pc.generators.col(j)) < 1e-9);
    }
  }
  SECTION("three or more extrema: largest inscribed cone, analytic for a ring of normals") {
    // Normals on a ring at tilt beta about z: the hull of the pose cones is (nearly) the circular
    // cone of half-angle beta + phi, so the inscribed cone is that one.
    std::vector<Eigen::Vector3d> normals;
    const double beta = 0.25;
    for (int k = 0; k < 24; ++k) {
      const double t = 2 * M_PI * k / 24;
      normals.push_back((Eigen::AngleAxisd(t, Eigen::Vector3d::UnitZ()) * tilt(beta, 0)));
    }
    const ResultingCone rc = resulting_cone(cf_with_normals(normals, point), task);
    REQUIRE(rc.contacts.size() == 1);
    CHECK(rc.contacts[0].extrema == 3);
    CHECK(rc.phi_res == Approx(beta + phi).epsilon(0.01));
    CHECK(rc.contacts[0].axis.dot(Eigen::Vector3d::UnitZ()) == Approx(1.0).epsilon(1e-4));
    CHECK(rc.omega_ratio <= 1.0);
    CHECK(rc.omega_ratio > 0.97);
  }
  SECTION("three extrema, the paper's figure 3 kind: ratio below one") {
    const std::vector<Eigen::Vector3d> normals = {tilt(0, 0), tilt(0.35, 0), tilt(0, 0.35)};
    const ResultingCone rc = resulting_cone(cf_with_normals(normals, point), task);
    REQUIRE(rc.contacts.size() == 1);
    CHECK(rc.contacts[0].extrema == 3);
    CHECK(rc.phi_res > phi);
    CHECK(rc.omega_ratio < 1.0);
    CHECK(rc.omega_ratio > 0.5);
    // The inscribed cone lies inside the hull of the pose cones: its boundary directions are in
    // the cone of all pose edges.
    WrenchCone forces;
    std::vector<Eigen::Vector3d> all;
    for (const auto& n : normals)
      for (const auto& e : friction_cone_edges(n, mu, 60, 3)) all.push_back(e);
    forces.generators.resize(3, static_cast<Eigen::Index>(all.size()));
    for (size_t j = 0; j < all.size(); ++j) forces.generators.col(j) = all[j];
    for (const auto& d :
         friction_cone_edges(rc.contacts[0].axis, std::tan(rc.phi_res) * 0.999, 90, 3))
      CHECK(cone_distance(forces, d) < 1e-9);
  }
}

TEST_CASE("empty CFs and bad params", "[wrench]") {
  const Task task = task_3d(0.3);
  ContactFormation cf;
  cf.poses.resize(2);
  const ResultingCone rc = resulting_cone(cf, task);
  CHECK(rc.cone.generators.cols() == 0);
  CHECK(rc.cone.complement.rows() == 6);
  WrenchSpaceParams bad;
  bad.facet_cone_sides = 2;
  CHECK_THROWS_AS(pose_wrench_cone({cp({0, 0, 0}, {0, 0, 1})}, task, bad), cfid::InputError);
}
