// A wrench (force and torque: fx fy fz in N, tx ty tz in N m) and a timed wrench sample, the
// values every stage from the driver to the decoders passes on.
#pragma once

#include <Eigen/Core>

namespace cfid {

using Wrench = Eigen::Matrix<double, 6, 1>;  // fx fy fz tx ty tz

struct WrenchSample {
  double t = 0;  // s
  Wrench w = Wrench::Zero();
};

}  // namespace cfid
