// Motion cones (motion_cone.h) against Coulomb's law written out by hand, and the property that
// holds them to the pose's own cone: every motion generator lies inside it.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>

#include "common/rng.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/pose.h"
#include "estimator/model/motion_cone.h"
#include "estimator/model/wrench_space.h"

using namespace cfid::model;

namespace {

Task planar_task(double mu) {
  Task t;
  t.dim = 2;
  t.friction = mu;
  return t;
}

Task spatial_task(double mu) {
  Task t;
  t.dim = 3;
  t.friction = mu;
  t.cone_sides = 60;
  return t;
}

ContactPoint contact(Eigen::Vector3d p, Eigen::Vector3d n) {
  ContactPoint c;
  c.point = p;
  c.normal = n.normalized();
  return c;
}

}  // namespace

TEST_CASE("a vertex sliding on the floor pushes with its friction against the slip") {
  const double mu = 0.4, a = 0.04, b = 0.02;
  const Task task = planar_task(mu);
  const std::vector<ContactPoint> contacts = {contact({-a, -b, 0}, {0, 1, 0})};
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3, 2);
  Displacement d;
  d.translation = {0.001, 0, 0};  // B slides to +x: the floor's friction on B points to -x
  REQUIRE(motion_generators(contacts, task, d, 0.2, 8, g) == 1);
  // f = (-mu, 1) at (-a, -b): torque x fy - y fx = -a - b mu.
  CHECK(g(0, 0) == Approx(-mu));
  CHECK(g(1, 0) == Approx(1.0));
  CHECK(g(2, 0) == Approx(-a - b * mu));
}

TEST_CASE("a contact that separates carries no load; a pivot pushes anywhere in its cone") {
  const double mu = 0.3;
  const Task task = planar_task(mu);
  const Eigen::Vector3d p(-0.04, -0.02, 0);
  const std::vector<ContactPoint> contacts = {contact(p, {0, 1, 0})};
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3, 2);
  Displacement up;
  up.translation = {0, 0.001, 0};
  CHECK(motion_generators(contacts, task, up, 0.2, 8, g) == 0);
  // A rotation about the contact point itself: the point does not move.
  Displacement pivot;
  pivot.rotation = {0, 0, 0.05};
  pivot.translation = -pivot.rotation.cross(p);
  REQUIRE(motion_generators(contacts, task, pivot, 0.2, 8, g) == 2);
  const auto edges = friction_cone_edges({0, 1, 0}, mu, 8, 2);
  for (int j = 0; j < 2; ++j) {
    // The two edges' directions, in either order.
    const Eigen::VectorXd w = contact_wrench(p, edges[static_cast<size_t>(1 - j)], 2).normalized();
    const Eigen::VectorXd w2 = contact_wrench(p, edges[static_cast<size_t>(j)], 2).normalized();
    const Eigen::VectorXd gj = g.col(j).normalized();
    CHECK(((gj - w).norm() < 1e-12 || (gj - w2).norm() < 1e-12));
  }
}

TEST_CASE("a face sliding in 3D: every corner pushes with friction mu against the slip") {
  const double mu = 0.5;
  const Task task = spatial_task(mu);
  std::vector<ContactPoint> contacts;
  for (double x : {-0.03, 0.03})
    for (double y : {-0.02, 0.02}) contacts.push_back(contact({x, y, -0.01}, {0, 0, 1}));
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, 4 * 8);
  Displacement d;
  d.translation = {0, 0.002, 0};
  REQUIRE(motion_generators(contacts, task, d, 0.2, 8, g) == 4);
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d f(0, -mu, 1);
    CHECK((g.col(j).head<3>() - f).norm() < 1e-12);
    CHECK((g.col(j).tail<3>() - contacts[static_cast<size_t>(j)].point.cross(f)).norm() < 1e-12);
  }
}

TEST_CASE("displacement_between is the motion that takes one pose to the other") {
  Pose a = make_pose_2d(0.1, 0.05, 0.3), b = make_pose_2d(0.102, 0.049, 0.31);
  const Displacement d = displacement_between(a, b, 2);
  // Applying the displacement in a's frame gives b.
  const Eigen::Isometry3d ta = pose_transform(a, 2);
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = Eigen::AngleAxisd(d.rotation.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  step.translation() = d.translation;
  const Pose back = make_pose((ta * step), 2);
  CHECK((back.head<3>() - b.head<3>()).norm() < 1e-12);
}

TEST_CASE("every motion generator lies inside the pose's own cone (random moves, 2D and 3D)") {
  cfid::Rng rng(5);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  for (int dim : {2, 3}) {
    const Task task = dim == 2 ? planar_task(0.35) : spatial_task(0.35);
    for (int trial = 0; trial < 60; ++trial) {
      std::vector<ContactPoint> contacts;
      const int n = 1 + trial % 4;
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d p(u(-0.05, 0.05), u(-0.05, 0.05), dim == 2 ? 0 : u(-0.05, 0.05));
        Eigen::Vector3d normal(u(-1, 1), u(-1, 1), dim == 2 ? 0 : u(-1, 1));
        if (normal.norm() < 0.1) normal = Eigen::Vector3d::UnitY();
        contacts.push_back(contact(p, normal));
      }
      const WrenchCone pose = pose_wrench_cone(contacts, task);
      Displacement d;
      d.translation = {u(-1e-3, 1e-3), u(-1e-3, 1e-3), dim == 2 ? 0 : u(-1e-3, 1e-3)};
      d.rotation = {dim == 2 ? 0 : u(-0.02, 0.02), dim == 2 ? 0 : u(-0.02, 0.02), u(-0.02, 0.02)};
      Eigen::MatrixXd g = Eigen::MatrixXd::Zero(wrench_dim(task), n * motion_edges(task, 8));
      const int count = motion_generators(contacts, task, d, 0.2, 8, g);
      for (int j = 0; j < count; ++j) {
        const Eigen::VectorXd w = g.col(j);
        INFO("dim " << dim << " trial " << trial << " generator " << j);
        // Inside the exact generator cone (the pose's friction edges, n_fc sides) up to the
        // polygon's chord, and inside its facet form.
        CHECK(cone_distance(pose, w) < 0.01 * w.norm());
        CHECK(facets_contain(pose, w, 1e-7));
      }
    }
  }
}
