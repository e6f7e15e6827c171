// Similarity indices against independent expectations: identical CFs, disjoint cones, mirror
// symmetry, arc overlap by hand, spherical-cap overlap by quadrature, a hypervolume by its
// pyramid formula, and the directed share of a contained hull.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>

#include "common/errors.h"
#include "estimator/model/similarity.h"

using namespace cfid::model;

namespace {

ContactPoint cp(Eigen::Vector3d p, Eigen::Vector3d n, int principal) {
  ContactPoint c;
  c.point = p;
  c.normal = n.normalized();
  c.principal = principal;
  return c;
}

Task task_of(int dim, double mu) {
  Task t;
  t.dim = dim;
  t.friction = mu;
  t.cone_sides = 60;
  t.contact_uncertainty = dim == 2 ? Eigen::Vector3d(0.002, 0.002, 0) : Eigen::Vector3d(0.002, 0.002, 0.002);
  return t;
}

// A CF from its principal contacts, each a list of (point, normal) per pose; all contacts
// share the pose count.
struct Contact {
  std::vector<Eigen::Vector3d> points;   // per pose (one point each)
  std::vector<Eigen::Vector3d> normals;  // per pose
};
ContactFormation make_cf(const std::string& name, const std::vector<Contact>& contacts) {
  ContactFormation cf;
  cf.name = name;
  for (size_t c = 0; c < contacts.size(); ++c) cf.contacts.push_back(name + std::to_string(c));
  const size_t poses = contacts.front().points.size();
  for (size_t k = 0; k < poses; ++k) {
    PoseSample s;
    for (size_t c = 0; c < contacts.size(); ++c)
      s.contacts.push_back(cp(contacts[c].points[k], contacts[c].normals[k], static_cast<int>(c)));
    cf.poses.push_back(s);
  }
  return cf;
}

void link(std::vector<ContactFormation>& cfs, int a, int b) {
  cfs[a].neighbours.push_back(b);
  cfs[b].neighbours.push_back(a);
}

// Area of the intersection of two spherical caps of angular radius r, axes d apart, by
// quadrature over the polar angle of the first cap (independent of the code's sampling).
double cap_intersection_area(double r, double d) {
  const int steps = 20000;
  double area = 0;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) * r / steps;
    double c = (std::cos(r) - std::cos(t) * std::cos(d)) / (std::sin(t) * std::sin(d));
    c = std::clamp(c, -1.0, 1.0);
    area += std::sin(t) * 2 * std::acos(c) * (r / steps);
  }
  return area;
}

}  // namespace

TEST_CASE("identical CFs have similarity 1; the diagonal is 1; non-neighbours 0", "[similarity]") {
  for (int dim : {2, 3}) {
    const Task task = task_of(dim, 0.3);
    Contact c;
    for (int k = 0; k < 5; ++k) {
      c.points.push_back(Eigen::Vector3d(0.01 * k, -0.025, dim == 2 ? 0.0 : 0.01));
      const double a = 0.05 * k;
      c.normals.push_back(Eigen::Vector3d(std::sin(a), std::cos(a), 0));
    }
    std::vector<ContactFormation> cfs = {make_cf("a", {c}), make_cf("b", {c}), make_cf("c", {c})};
    link(cfs, 0, 1);
    const Similarity s = compute_similarity(cfs, task);
    CHECK(s.gamma_f(0, 1) == Approx(1.0));
    CHECK(s.gamma(0, 1) == Approx(1.0));
    CHECK(s.gamma(1, 0) == Approx(1.0));
    CHECK(s.gamma_iou(0, 1) == Approx(1.0));
    CHECK(s.gamma(2, 2) == 1);
    CHECK(s.gamma(0, 2) == 0);  // not neighbours
    CHECK(s.gamma_f(2, 1) == 0);
  }
}

TEST_CASE("CFs with disjoint cones have similarity 0", "[similarity]") {
  for (int dim : {2, 3}) {
    const Task task = task_of(dim, 0.3);
    Contact floor, ceiling;
    for (int k = 0; k < 3; ++k) {
      floor.points.push_back(Eigen::Vector3d(0.02 * k, -0.025, 0));
      floor.normals.push_back(Eigen::Vector3d(0, 1, 0));
      ceiling.points.push_back(Eigen::Vector3d(0.02 * k, 0.025, 0));
      ceiling.normals.push_back(Eigen::Vector3d(0, -1, 0));
    }
    std::vector<ContactFormation> cfs = {make_cf("floor", {floor}), make_cf("ceiling", {ceiling})};
    link(cfs, 0, 1);
    SimilarityReport report;
    const Similarity s = compute_similarity(cfs, task, SimilarityParams{}, &report);
    CHECK(s.gamma_f(0, 1) == 0);
    CHECK(s.gamma(0, 1) == Approx(0).margin(1e-9));
    CHECK(s.gamma(1, 0) == Approx(0).margin(1e-9));
    CHECK(s.gamma_iou(0, 1) == Approx(0).margin(1e-9));
    CHECK(report.pairs == 1);
    CHECK(report.fallback_pairs == 0);
  }
}

TEST_CASE("2D gamma_f: arc overlap over union by hand", "[similarity]") {
  const double mu = 0.3, phi = std::atan(mu);
  const Task task = task_of(2, mu);
  for (double delta : {0.0, 0.1, 0.3, 2 * phi + 0.01}) {
    Contact a, b;
    a.points = b.points = {Eigen::Vector3d(0.04, -0.025, 0)};
    a.normals = {Eigen::Vector3d(0, 1, 0)};
    b.normals = {Eigen::Vector3d(-std::sin(delta), std::cos(delta), 0)};
    std::vector<ContactFormation> cfs = {make_cf("a", {a}), make_cf("b", {b})};
    link(cfs, 0, 1);
    const Similarity s = compute_similarity(cfs, task);
    const double expected = std::max(0.0, 2 * phi - delta) / (2 * phi + std::min(delta, 2 * phi));
    CHECK(s.gamma_f(0, 1) == Approx(expected).margin(1e-9));
  }
  // Rotating contact: the arc is phi_res = phi + alpha/2 about the middle normal (eq. 7).
  Contact r, f;
  for (int k = 0; k < 5; ++k) {
    const double a = -0.2 + 0.1 * k;
    r.points.push_back(Eigen::Vector3d(0.04, -0.025, 0));
    r.normals.push_back(Eigen::Vector3d(std::sin(a), std::cos(a), 0));
    f.points.push_back(Eigen::Vector3d(0.04, -0.025, 0));
    f.normals.push_back(Eigen::Vector3d(0, 1, 0));
  }
  std::vector<ContactFormation> cfs = {make_cf("r", {r}), make_cf("f", {f})};
  link(cfs, 0, 1);
  const Similarity s = compute_similarity(cfs, task);
  CHECK(s.gamma_f(0, 1) == Approx(2 * phi / (2 * (phi + 0.2))).epsilon(1e-9));
}

TEST_CASE("3D gamma_f: spherical-cap overlap against quadrature", "[similarity]") {
  const double mu = 0.4, phi = std::atan(mu);
  const Task task = task_of(3, mu);
  for (double delta : {0.0, 0.2, 0.5}) {
    Contact a, b;
    a.points = b.points = {Eigen::Vector3d(0.02, 0.01, -0.03)};
    a.normals = {Eigen::Vector3d(0, 0, 1)};
    b.normals = {Eigen::Vector3d(std::sin(delta), 0, std::cos(delta))};
    std::vector<ContactFormation> cfs = {make_cf("a", {a}), make_cf("b", {b})};
    link(cfs, 0, 1);
    const Similarity s = compute_similarity(cfs, task);
    const double cap = 2 * M_PI * (1 - std::cos(phi));
    const double inter = delta == 0 ? cap : cap_intersection_area(phi, delta);
    CHECK(s.gamma_f(0, 1) == Approx(inter / (2 * cap - inter)).margin(0.01));
  }
}

TEST_CASE("a mirror-symmetric task gives mirror-symmetric similarities", "[similarity]") {
  // 2D: a block between two walls over a floor. L: left vertex on the left wall, R its mirror,
  // F: the bottom edge on the floor, LF and RF the two-contact CFs. Mirror x -> -x.
  const Task task = task_of(2, 0.3);
  auto mirror = [](const Contact& c) {
    Contact m = c;
    for (auto& p : m.points) p.x() = -p.x();
    for (auto& n : m.normals) n.x() = -n.x();
    return m;
  };
  Contact left, floor_l, floor_r;
  for (int k = 0; k < 6; ++k) {
    const double th = -0.15 + 0.06 * k;  // B turns: the wall normal in B's frame turns by -th
    left.points.push_back(Eigen::Vector3d(-0.04, 0.025, 0));
    left.normals.push_back(Eigen::Vector3d(std::cos(-th), std::sin(-th), 0));
    floor_l.points.push_back(Eigen::Vector3d(-0.04, -0.025, 0));
    floor_l.normals.push_back(Eigen::Vector3d(0, 1, 0));
    floor_r.points.push_back(Eigen::Vector3d(0.04, -0.025, 0));
    floor_r.normals.push_back(Eigen::Vector3d(0, 1, 0));
  }
  const Contact right = mirror(left);
  // F: the bottom edge (two points, one principal contact): model it as two contacts of one CF.
  ContactFormation F = make_cf("F", {floor_l, floor_r});
  for (auto& pose : F.poses)
    for (auto& c : pose.contacts) c.principal = 0;
  F.contacts = {"F"};
  ContactFormation LF = make_cf("LF", {left, floor_l, floor_r});
  ContactFormation RF = make_cf("RF", {right, floor_r, floor_l});
  for (auto* cf : {&LF, &RF})
    for (auto& pose : cf->poses) pose.contacts[2].principal = 1;
  std::vector<ContactFormation> cfs = {make_cf("L", {left}), make_cf("R", {right}), F, LF, RF};
  link(cfs, 0, 3);
  link(cfs, 1, 4);
  link(cfs, 2, 3);
  link(cfs, 2, 4);
  const Similarity s = compute_similarity(cfs, task);
  CHECK(s.gamma_f(0, 3) == Approx(s.gamma_f(1, 4)).margin(1e-12));
  CHECK(s.gamma_f(2, 3) == Approx(s.gamma_f(2, 4)).margin(1e-12));
  CHECK(s.gamma_f(0, 3) > 0);
  CHECK(s.gamma(0, 3) == Approx(s.gamma(1, 4)).epsilon(1e-6));
  CHECK(s.gamma(3, 0) == Approx(s.gamma(4, 1)).epsilon(1e-6));
  CHECK(s.gamma(2, 3) == Approx(s.gamma(2, 4)).epsilon(1e-6));
  CHECK(s.gamma(3, 2) == Approx(s.gamma(4, 2)).epsilon(1e-6));
  CHECK(s.gamma_iou(2, 3) == Approx(s.gamma_iou(2, 4)).epsilon(1e-6));

  // 3D: a box corner against a floor and two walls mirrored in y.
  const Task t3 = task_of(3, 0.3);
  Contact wall_a, wall_b, fl;
  for (int k = 0; k < 4; ++k) {
    const double a = 0.05 * k;
    wall_a.points.push_back(Eigen::Vector3d(0.04, 0.03, -0.02));
    wall_a.normals.push_back(Eigen::Vector3d(-std::cos(a), -std::sin(a) * 0.5, std::sin(a)));
    fl.points.push_back(Eigen::Vector3d(0.04, 0.0, -0.02));
    fl.normals.push_back(Eigen::Vector3d(0, 0.1 * k, 1));
  }
  wall_b = wall_a;
  for (auto& p : wall_b.points) p.y() = -p.y();
  for (auto& n : wall_b.normals) n.y() = -n.y();
  Contact fl_m = fl;
  for (auto& n : fl_m.normals) n.y() = -n.y();
  std::vector<ContactFormation> c3 = {make_cf("A", {wall_a, fl}), make_cf("B", {wall_b, fl_m}),
                                      make_cf("FA", {fl}), make_cf("FB", {fl_m})};
  link(c3, 0, 2);
  link(c3, 1, 3);
  const Similarity s3 = compute_similarity(c3, t3);
  CHECK(s3.gamma_f(0, 2) == Approx(s3.gamma_f(1, 3)).margin(0.01));
  CHECK(s3.gamma_f(0, 2) > 0.1);
  CHECK(s3.gamma(0, 2) == Approx(s3.gamma(1, 3)).epsilon(0.02));
  CHECK(s3.gamma(2, 0) == Approx(s3.gamma(3, 1)).epsilon(0.02));
}

TEST_CASE("hypervolume of one 2D contact: the pyramid formula", "[similarity]") {
  // Points: the origin and, for each edge e, the segment of torques (p + delta) x e over the
  // eta rectangle. The hull is the pyramid from the origin over the planar trapezoid.
  const double mu = 0.3;
  Task task = task_of(2, mu);
  task.contact_uncertainty = Eigen::Vector3d(0.003, 0.002, 0);
  const Eigen::Vector3d p(0.04, -0.025, 0);
  Contact c;
  c.points = {p};
  c.normals = {Eigen::Vector3d(0, 1, 0)};
  const ContactFormation cf = make_cf("v", {c});
  SimilarityParams params;
  params.merge_tolerance = 0;
  const double L = 0.1;
  const ConvexHull h = hypervolume(cf, task, params, L);
  REQUIRE(h.full_dimensional);
  const auto edges = friction_cone_edges(c.normals[0], mu, 2, 2);
  const Eigen::Vector3d e1 = edges[0], e2 = edges[1];
  auto height = [&](const Eigen::Vector3d& e) {  // torque range of the eta rectangle, scaled
    return 2 * (0.003 * std::fabs(e.y()) + 0.002 * std::fabs(e.x())) / L;
  };
  const double expected = (height(e1) + height(e2)) / 2 * std::fabs(e1.cross(e2).z()) / 3;
  CHECK(h.volume == Approx(expected).epsilon(1e-9));
}

TEST_CASE("directed gamma: a contained hull is fully explained", "[similarity]") {
  // CF "small": a contact sliding a short way; CF "big": the same contact sliding further. Its
  // hull holds the small one: gamma(small, big) = 1, gamma(big, small) = vol_small / vol_big.
  const Task task = task_of(2, 0.3);
  Contact small, big;
  for (int k = 0; k < 3; ++k) {
    small.points.push_back(Eigen::Vector3d(0.01 * k, -0.025, 0));
    small.normals.push_back(Eigen::Vector3d(0, 1, 0));
  }
  for (int k = -2; k < 6; ++k) {
    big.points.push_back(Eigen::Vector3d(0.01 * k, -0.025, 0));
    big.normals.push_back(Eigen::Vector3d(0, 1, 0));
  }
  std::vector<ContactFormation> cfs = {make_cf("small", {small}), make_cf("big", {big})};
  link(cfs, 0, 1);
  SimilarityReport report;
  const Similarity s = compute_similarity(cfs, task, SimilarityParams{}, &report);
  CHECK(s.gamma(0, 1) == Approx(1.0));
  const double ratio = report.hull_volume[0] / report.hull_volume[1];
  CHECK(ratio < 0.7);
  CHECK(s.gamma(1, 0) == Approx(ratio).epsilon(1e-9));
  CHECK(s.gamma_iou(0, 1) == Approx(ratio).epsilon(1e-9));
  CHECK(s.gamma_f(0, 1) == Approx(1.0));  // same forces: only torques tell them apart
}

TEST_CASE("degenerate hypervolumes fall back to gamma_f; bad input is refused", "[similarity]") {
  Task task = task_of(3, 0.3);
  task.contact_uncertainty = Eigen::Vector3d::Zero();  // a single contact is then 3-D in 6-D
  Contact a;
  a.points = {Eigen::Vector3d(0.01, 0.02, -0.03)};
  a.normals = {Eigen::Vector3d(0, 0, 1)};
  std::vector<ContactFormation> cfs = {make_cf("a", {a}), make_cf("b", {a})};
  link(cfs, 0, 1);
  SimilarityReport report;
  const Similarity s = compute_similarity(cfs, task, SimilarityParams{}, &report);
  CHECK(report.degenerate_hulls == 2);
  CHECK(report.fallback_pairs == 1);
  CHECK(s.gamma(0, 1) == Approx(s.gamma_f(0, 1)));
  cfs[0].neighbours.push_back(7);
  CHECK_THROWS_AS(compute_similarity(cfs, task), cfid::InputError);
  SimilarityParams bad;
  bad.hull_cone_sides = 2;
  CHECK_THROWS_AS(compute_similarity(cfs, task, bad), cfid::InputError);
}
