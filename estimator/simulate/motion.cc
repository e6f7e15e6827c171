#include "estimator/simulate/motion.h"

#include <cmath>
#include <string>

#include "common/errors.h"
#include "estimator/model/pose.h"
#include "estimator/simulate/sim_rng.h"

namespace cfid::simulate {


std::vector<MotionSample> simulate_motion(const model::Model& model, const SimulatedDemo& demo,
                                          const MotionParams& params) {
  if (!(std::isfinite(params.sigma_position) && params.sigma_position >= 0) ||
      !(std::isfinite(params.sigma_rotation) && params.sigma_rotation >= 0))
    throw InputError("motion: noise must be finite and >= 0");
  SimRng rng(params.seed);
  // A's pose in the base frame: anywhere within a metre, any heading (dim 3: any orientation).
  Eigen::Isometry3d t_a = Eigen::Isometry3d::Identity();
  t_a.translation() = Eigen::Vector3d(rng.uniform_in(-0.5, 0.5), rng.uniform_in(-0.5, 0.5),
                                      rng.uniform_in(-0.5, 0.5));
  if (model.task.dim == 2) {
    t_a.linear() = Eigen::AngleAxisd(rng.uniform_in(-M_PI, M_PI), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    t_a.linear() = q.normalized().toRotationMatrix();
  }
  const size_t n = demo.samples.size();
  // The pose each sample holds: its contact's, else the last contact's (the first's before it).
  std::vector<int> cf(n, -1), pose(n, -1);
  int last_cf = -1, last_pose = -1;
  for (size_t i = 0; i < n; ++i) {
    if (demo.cf_index[i] >= 0 && demo.pose_index[i] >= 0) {
      last_cf = demo.cf_index[i];
      last_pose = demo.pose_index[i];
    }
    cf[i] = last_cf;
    pose[i] = last_pose;
  }
  for (size_t i = n; i-- > 0;) {
    if (cf[i] < 0 && i + 1 < n) {
      cf[i] = cf[i + 1];
      pose[i] = pose[i + 1];
    }
  }
  std::vector<MotionSample> out(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Isometry3d t_b = t_a;
    if (cf[i] >= 0) t_b = t_a * model::pose_transform(model.cfs[cf[i]].poses[pose[i]].pose, model.task.dim);
    Eigen::Vector3d dp(rng.normal(), rng.normal(), rng.normal());
    Eigen::Vector3d dw(rng.normal(), rng.normal(), rng.normal());
    dp *= params.sigma_position;
    dw *= params.sigma_rotation;
    if (model.task.dim == 2) {
      dp.z() = 0;
      dw.x() = dw.y() = 0;
    }
    out[i].t = demo.samples[i].t;
    out[i].p = t_b.translation() + dp;
    const double angle = dw.norm();
    Eigen::Matrix3d r = t_b.linear();
    if (angle > 0) r = Eigen::AngleAxisd(angle, dw / angle).toRotationMatrix() * r;
    out[i].q = Eigen::Quaterniond(r).normalized();
  }
  return out;
}

}  // namespace cfid::simulate
