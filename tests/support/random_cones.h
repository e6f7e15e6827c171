// A one-CF 6-D model with random pose cones, for the likelihood tests: each pose has a centre
// direction c (pushing up, torques of a 2 cm lever), generators from `make_generators(c, rng)`
// (a 6 x G matrix), and `k` facets, random unit rows turned to face away from c (so c lies
// inside every facet). The draws come in that order, pose by pose.
#pragma once

#include <Eigen/Core>

#include "common/rng.h"
#include "estimator/model/model.h"

namespace cfid::test {

template <class MakeGenerators>
model::Model random_cone_model_6d(int poses, int k, Rng& rng,
                                  MakeGenerators make_generators) {
  model::Model m;
  m.task.dim = 3;
  model::ContactFormation cf;
  cf.name = "c0";
  for (int p = 0; p < poses; ++p) {
    Eigen::VectorXd c(6);
    for (int i = 0; i < 6; ++i) c[i] = 2 * rng.uniform() - 1;
    c[2] = 1 + rng.uniform();  // pushing up
    c.tail(3) *= 0.02;         // torques of a 2 cm lever
    model::PoseSample pose;
    pose.cone.generators = make_generators(c, rng);
    pose.cone.facets.resize(k, 6);
    for (int r = 0; r < k; ++r) {
      Eigen::VectorXd f(6);
      for (int i = 0; i < 6; ++i) f[i] = 2 * rng.uniform() - 1;
      f.normalize();
      if (f.dot(c) > 0) f = -f;
      pose.cone.facets.row(r) = f.transpose();
    }
    pose.cone.complement.resize(0, 6);
    cf.poses.push_back(pose);
  }
  cf.resulting_cone = cf.poses[0].cone;
  m.cfs.push_back(cf);
  return m;
}

}  // namespace cfid::test
