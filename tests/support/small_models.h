// Small contact models written down by hand for the filter and decoder tests (no model
// builder needed): a rectangle B (half-sizes a x b) in a corner of A with a floor (normal +y)
// and a wall on the right (normal -x). Cones by eq. 6: a contact at (x, y) in B's frame with
// normal n gives the friction-cone edges R(+-phi) n as wrenches (fx, fy, x fy - y fx);
// facets by low_dim_cone_facets (itself tested against non-negative least squares).
//
//   CF0 "B.v0/A.e3"              B's vertex v0 = (-a, -b) on the floor, B tilted (5 poses)
//   CF1 "B.e3/A.e3"              B's bottom edge flush on the floor (3 poses)
//   CF2 "B.v1/A.e2"              B's vertex v1 = (a, -b) on the wall, B tilted (5 poses)
//   CF3 "B.e0/A.e2 + B.e3/A.e3"  bottom edge on the floor, right edge on the wall (2 poses)
//   graph: 0-1, 1-3, 2-3, 0-2
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/rng.h"
#include "common/wrench.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/model/model.h"

namespace cfid::test {

struct TestContact {
  Eigen::Vector2d p, n;
};

inline model::WrenchCone cone_2d(const std::vector<TestContact>& contacts, double mu) {
  const double phi = std::atan(mu);
  model::WrenchCone cone;
  cone.generators.resize(3, 2 * static_cast<int>(contacts.size()));
  int col = 0;
  for (const auto& c : contacts) {
    for (double s : {-1.0, 1.0}) {
      const double a = s * phi;
      Eigen::Vector2d f(std::cos(a) * c.n.x() - std::sin(a) * c.n.y(),
                        std::sin(a) * c.n.x() + std::cos(a) * c.n.y());
      cone.generators.col(col++) << f.x(), f.y(), c.p.x() * f.y() - c.p.y() * f.x();
    }
  }
  const filter::ConeHRep h = filter::low_dim_cone_facets(cone.generators);
  cone.facets = h.facets;
  cone.complement = h.complement;
  return cone;
}

inline model::Model corner_model_2d(double mu = 0.3, double a = 0.04, double b = 0.025) {
  model::Model m;
  m.task.name = "hand_corner_2d";
  m.task.dim = 2;
  m.task.friction = mu;
  m.task.force_threshold = 1.0;
  const Eigen::Vector2d v0(-a, -b), v1(a, -b), v2(a, b);
  auto rot = [](double t, Eigen::Vector2d v) {  // R(-t) v: a world direction in B's frame
    return Eigen::Vector2d(std::cos(t) * v.x() + std::sin(t) * v.y(),
                           -std::sin(t) * v.x() + std::cos(t) * v.y());
  };
  auto chain = [](model::ContactFormation& cf) {
    const int n = static_cast<int>(cf.poses.size());
    for (int k = 0; k < n; ++k) {
      if (k > 0) cf.poses[k].neighbours.push_back(k - 1);
      if (k + 1 < n) cf.poses[k].neighbours.push_back(k + 1);
    }
  };
  const Eigen::Vector2d up(0, 1), left(-1, 0);
  std::vector<TestContact> all;
  {
    model::ContactFormation cf;
    cf.name = "B.v0/A.e3";
    cf.contacts = {"B.v0/A.e3"};
    for (double t : {0.08, 0.16, 0.24, 0.32, 0.40}) {
      model::PoseSample p;
      p.pose << 0, 0, t, 0, 0, 0, 0;
      p.cone = cone_2d({{v0, rot(t, up)}}, mu);
      cf.poses.push_back(p);
    }
    chain(cf);
    cf.resulting_cone = cone_2d({{v0, rot(0.08, up)}, {v0, rot(0.40, up)}}, mu);
    m.cfs.push_back(cf);
  }
  {
    model::ContactFormation cf;
    cf.name = "B.e3/A.e3";
    cf.contacts = {"B.e3/A.e3"};
    for (int k = 0; k < 3; ++k) {
      model::PoseSample p;
      p.pose << 0.01 * k, 0, 0, 0, 0, 0, 0;
      p.cone = cone_2d({{v0, up}, {v1, up}}, mu);
      cf.poses.push_back(p);
    }
    chain(cf);
    cf.resulting_cone = cone_2d({{v0, up}, {v1, up}}, mu);
    m.cfs.push_back(cf);
  }
  {
    model::ContactFormation cf;
    cf.name = "B.v1/A.e2";
    cf.contacts = {"B.v1/A.e2"};
    for (double t : {-0.08, -0.16, -0.24, -0.32, -0.40}) {
      model::PoseSample p;
      p.pose << 0, 0, t, 0, 0, 0, 0;
      p.cone = cone_2d({{v1, rot(t, left)}}, mu);
      cf.poses.push_back(p);
    }
    chain(cf);
    cf.resulting_cone = cone_2d({{v1, rot(-0.08, left)}, {v1, rot(-0.40, left)}}, mu);
    m.cfs.push_back(cf);
  }
  {
    model::ContactFormation cf;
    cf.name = "B.e0/A.e2 + B.e3/A.e3";
    cf.contacts = {"B.e0/A.e2", "B.e3/A.e3"};
    for (int k = 0; k < 2; ++k) {
      model::PoseSample p;
      p.pose << 0.2, 0, 0, 0, 0, 0, 0;
      p.cone = cone_2d({{v0, up}, {v1, up}, {v1, left}, {v2, left}}, mu);
      cf.poses.push_back(p);
    }
    chain(cf);
    cf.resulting_cone = cf.poses[0].cone;
    m.cfs.push_back(cf);
  }
  m.cfs[0].neighbours = {1, 2};
  m.cfs[1].neighbours = {0, 3};
  m.cfs[2].neighbours = {0, 3};
  m.cfs[3].neighbours = {1, 2};
  const int n = m.n_cf();
  m.gamma = Eigen::MatrixXd::Identity(n, n);
  m.gamma(0, 1) = m.gamma(1, 0) = 0.6;
  m.gamma(1, 3) = m.gamma(3, 1) = 0.5;
  m.gamma(2, 3) = m.gamma(3, 2) = 0.4;
  m.gamma(0, 2) = m.gamma(2, 0) = 0.1;
  m.gamma_f = m.gamma;
  m.gamma_iou = m.gamma;
  m.hash = "hand_corner_2d";
  return m;
}

// A demonstration through `cfs` (CF index, or -1 for no contact), `steps` samples each at
// 1 kHz: wrenches are positive combinations of the current pose cone's generators with a
// force of 3..10 N, plus Gaussian-like noise (sigma_f, sigma_t). `labels` gets the truth.
inline std::vector<WrenchSample> simulate_demo(const model::Model& m, const std::vector<int>& cfs,
                                               int steps, uint64_t seed,
                                               std::vector<int>* labels = nullptr,
                                               double sigma_f = 0.05, double sigma_t = 0.002) {
  Rng rng(seed);
  auto gauss = [&]() {  // sum of 12 uniforms: close enough to normal for tests
    double s = 0;
    for (int i = 0; i < 12; ++i) s += rng.uniform();
    return s - 6;
  };
  std::vector<WrenchSample> out;
  double t = 0;
  for (int c : cfs) {
    int pose = 0;
    Eigen::VectorXd a;
    for (int k = 0; k < steps; ++k) {
      Wrench w = Wrench::Zero();
      if (c >= 0) {
        const auto& cf = m.cfs[c];
        if (k % 200 == 0) {
          pose = static_cast<int>(rng.below(static_cast<uint32_t>(cf.poses.size())));
          const auto& g = cf.poses[pose].cone.generators;
          a = Eigen::VectorXd(g.cols());
          for (int j = 0; j < a.size(); ++j) a[j] = 0.2 + rng.uniform();
          const Eigen::VectorXd w0 = g * a;
          const int force_dim = g.rows() == 3 ? 2 : 3;
          a *= (3 + 7 * rng.uniform()) / std::max(1e-9, w0.head(force_dim).norm());
        }
        const Eigen::VectorXd wc = cf.poses[pose].cone.generators * a;
        if (wc.size() == 3) {
          w[0] = wc[0];
          w[1] = wc[1];
          w[5] = wc[2];
        } else {
          for (int i = 0; i < 6; ++i) w[i] = wc[i];
        }
      }
      for (int i = 0; i < 6; ++i) w[i] += (i < 3 ? sigma_f : sigma_t) * gauss();
      out.push_back({t, w});
      if (labels) labels->push_back(c);
      t += 0.001;
    }
  }
  return out;
}

}  // namespace cfid::test
