// Small hand-made Models for the simulator's (and process') tests: cones derived here from
// contact points and friction, independent of the model builder.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <string>
#include <vector>

#include "estimator/model/model.h"
#include "estimator/model/nnls.h"

namespace cfid::test {

// 2D: the wrench of a point contact is (fx, fy, x fy - y fx); friction cone edges +-phi.
inline Eigen::MatrixXd generators_2d(const std::vector<model::ContactPoint>& contacts, double mu) {
  const double phi = std::atan(mu);
  Eigen::MatrixXd g(3, 2 * contacts.size());
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector2d n = contacts[i].normal.head<2>();
    for (int s = 0; s < 2; ++s) {
      const double a = s ? phi : -phi;
      const Eigen::Vector2d f(std::cos(a) * n.x() - std::sin(a) * n.y(),
                              std::sin(a) * n.x() + std::cos(a) * n.y());
      const Eigen::Vector3d p = contacts[i].point;
      g.col(2 * i + s) << f.x(), f.y(), p.x() * f.y() - p.y() * f.x();
    }
  }
  return g;
}

// 3D: n_fc edges of the linearised friction cone, wrench (f, p x f) (eq. 2, 3).
inline Eigen::MatrixXd generators_3d(const std::vector<model::ContactPoint>& contacts, double mu,
                                     int sides) {
  Eigen::MatrixXd g(6, sides * contacts.size());
  for (size_t i = 0; i < contacts.size(); ++i) {
    const Eigen::Vector3d n = contacts[i].normal.normalized();
    Eigen::Vector3d t1 = n.unitOrthogonal();
    Eigen::Vector3d t2 = n.cross(t1);
    for (int k = 0; k < sides; ++k) {
      const double a = 2 * M_PI * k / sides;
      Eigen::Vector3d f = (n + mu * (std::cos(a) * t1 + std::sin(a) * t2)).normalized();
      g.col(sides * i + k) << f, contacts[i].point.cross(f);
    }
  }
  return g;
}

inline model::ContactPoint contact(double x, double y, double z, double nx, double ny, double nz,
                                   int principal) {
  model::ContactPoint c;
  c.point = Eigen::Vector3d(x, y, z);
  c.normal = Eigen::Vector3d(nx, ny, nz).normalized();
  c.principal = principal;
  return c;
}

// The principal contacts of a canonical name: "X + Y" -> {X, Y}.
inline std::vector<std::string> split_name(const std::string& name) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t plus = name.find(" + ", start);
    out.push_back(name.substr(start, plus - start));
    if (plus == std::string::npos) return out;
    start = plus + 3;
  }
}

inline void link_chain(model::ContactFormation& cf) {
  const int n = static_cast<int>(cf.poses.size());
  for (int i = 0; i < n; ++i) {
    cf.poses[i].neighbours.clear();
    if (i > 0) cf.poses[i].neighbours.push_back(i - 1);
    if (i + 1 < n) cf.poses[i].neighbours.push_back(i + 1);
  }
}

// A square B (half size h) in a corner of A: floor (A.e0) and wall (A.e1).
//   0 "B.v0/A.e0"               a vertex on the floor, B turning through +-0.3 rad
//   1 "B.e0/A.e0"               B's bottom edge flush on the floor, sliding
//   2 "B.e0/A.e0 + B.v1/A.e1"   flush on the floor and a vertex against the wall
//   3 "B.v2/A.e1"               a vertex on the wall only (no graph neighbours in this model)
// Edges: 0-1, 1-2. Not neighbours: 0-2, anything with 3.
inline model::Model corner_model_2d(double mu = 0.4, double h = 0.05) {
  model::Model m;
  m.task.name = "test_corner_2d";
  m.task.dim = 2;
  m.task.friction = mu;
  m.task.force_threshold = 1.0;
  m.cfs.resize(4);
  m.cfs[0].name = "B.v0/A.e0";
  for (int k = 0; k < 7; ++k) {
    const double th = -0.3 + 0.1 * k;
    model::PoseSample p;
    p.pose << 0, h, th, 0, 0, 0, 0;
    // A's floor normal (0, 1) seen in B's frame: rotate by -theta.
    p.contacts = {contact(-h, -h, 0, std::sin(th), std::cos(th), 0, 0)};
    p.cone.generators = generators_2d(p.contacts, mu);
    m.cfs[0].poses.push_back(p);
  }
  m.cfs[1].name = "B.e0/A.e0";
  for (int k = 0; k < 5; ++k) {
    model::PoseSample p;
    p.pose << 0.05 + 0.02 * k, h, 0, 0, 0, 0, 0;
    p.contacts = {contact(-h, -h, 0, 0, 1, 0, 0), contact(h, -h, 0, 0, 1, 0, 0)};
    p.cone.generators = generators_2d(p.contacts, mu);
    m.cfs[1].poses.push_back(p);
  }
  m.cfs[2].name = "B.e0/A.e0 + B.v1/A.e1";
  for (int k = 0; k < 3; ++k) {
    model::PoseSample p;
    p.pose << 0.2, h, 0, 0, 0, 0, 0;
    const double y = -0.02 + 0.02 * k;  // where the wall touches B's right side
    p.contacts = {contact(-h, -h, 0, 0, 1, 0, 0), contact(h, -h, 0, 0, 1, 0, 0),
                  contact(h, y, 0, -1, 0, 0, 1)};
    p.cone.generators = generators_2d(p.contacts, mu);
    m.cfs[2].poses.push_back(p);
  }
  m.cfs[3].name = "B.v2/A.e1";
  for (int k = 0; k < 4; ++k) {
    const double th = -0.2 + 0.1 * k;
    model::PoseSample p;
    p.pose << 0.25, 0.1, th, 0, 0, 0, 0;
    p.contacts = {contact(h, h, 0, -std::cos(th), std::sin(th), 0, 0)};
    p.cone.generators = generators_2d(p.contacts, mu);
    m.cfs[3].poses.push_back(p);
  }
  for (auto& cf : m.cfs) {
    link_chain(cf);
    cf.contacts = split_name(cf.name);
    cf.resulting_cone.generators = cf.poses.front().cone.generators;
  }
  m.cfs[0].neighbours = {1};
  m.cfs[1].neighbours = {0, 2};
  m.cfs[2].neighbours = {1};
  const int n = m.n_cf();
  m.gamma_f = m.gamma = m.gamma_iou = Eigen::MatrixXd::Identity(n, n);
  m.hash = std::string(64, 'a');
  return m;
}

// A box B (half size h) on a floor (A.f0), 3D:
//   0 "B.v0/A.f0"   a vertex on the floor, B tilting
//   1 "B.f0/A.f0"   B's bottom face flush on the floor (4 contact points, one principal)
inline model::Model box_model_3d(double mu = 0.5, double h = 0.04, int sides = 8) {
  model::Model m;
  m.task.name = "test_box_3d";
  m.task.dim = 3;
  m.task.friction = mu;
  m.task.cone_sides = sides;
  m.task.force_threshold = 1.0;
  m.cfs.resize(2);
  m.cfs[0].name = "B.v0/A.f0";
  for (int k = 0; k < 5; ++k) {
    const double a = -0.2 + 0.1 * k;
    model::PoseSample p;
    p.pose << 0, 0, h, std::cos(a / 2), std::sin(a / 2), 0, 0;
    p.contacts = {contact(-h, -h, -h, 0, std::sin(a), std::cos(a), 0)};
    p.cone.generators = generators_3d(p.contacts, mu, sides);
    m.cfs[0].poses.push_back(p);
  }
  m.cfs[1].name = "B.f0/A.f0";
  for (int k = 0; k < 4; ++k) {
    model::PoseSample p;
    p.pose << 0.01 * k, 0, h, 1, 0, 0, 0;
    for (int i = 0; i < 4; ++i)
      p.contacts.push_back(contact((i & 1) ? h : -h, (i & 2) ? h : -h, -h, 0, 0, 1, 0));
    p.cone.generators = generators_3d(p.contacts, mu, sides);
    m.cfs[1].poses.push_back(p);
  }
  for (auto& cf : m.cfs) {
    link_chain(cf);
    cf.contacts = split_name(cf.name);
    cf.resulting_cone.generators = cf.poses.front().cone.generators;
  }
  m.cfs[0].neighbours = {1};
  m.cfs[1].neighbours = {0};
  m.gamma_f = m.gamma = m.gamma_iou = Eigen::MatrixXd::Identity(2, 2);
  m.hash = std::string(64, 'b');
  return m;
}

// The distance from w to the cone of G's columns by non-negative least squares (model::nnls):
// min ||G a - w|| over a >= 0 (0 when w lies in the cone).
inline double cone_distance(const Eigen::MatrixXd& g, const Eigen::VectorXd& w) {
  model::NnlsWorkspace ws;
  return model::nnls(g, w, ws).residual;
}

}  // namespace cfid::test
