#include "drivers/compensation/payload_identification.h"

#include <ceres/ceres.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

#include "common/errors.h"

namespace cfid::drivers {

namespace {

struct ForceResidual {
  ForceResidual(const Eigen::Vector3d& g, const Eigen::Vector3d& f, double scale)
      : g_(g), f_(f), scale_(scale) {}
  template <typename T>
  bool operator()(const T* mass, const T* bias_f, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = (T(f_[i]) - (mass[0] * T(g_[i]) + bias_f[i])) / T(scale_);
    return true;
  }
  Eigen::Vector3d g_, f_;
  double scale_;
};

struct TorqueResidual {
  TorqueResidual(const Eigen::Vector3d& g, const Eigen::Vector3d& t, double scale)
      : g_(g), t_(t), scale_(scale) {}
  template <typename T>
  bool operator()(const T* mass, const T* com, const T* bias_t, T* r) const {
    // (m c) x g
    const T mc[3] = {mass[0] * com[0], mass[0] * com[1], mass[0] * com[2]};
    const T g[3] = {T(g_[0]), T(g_[1]), T(g_[2])};
    const T cross[3] = {mc[1] * g[2] - mc[2] * g[1], mc[2] * g[0] - mc[0] * g[2],
                        mc[0] * g[1] - mc[1] * g[0]};
    for (int i = 0; i < 3; ++i) r[i] = (T(t_[i]) - (cross[i] + bias_t[i])) / T(scale_);
    return true;
  }
  Eigen::Vector3d g_, t_;
  double scale_;
};

double robust_scale(std::vector<double> v, double floor) {
  if (v.empty()) return floor;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  // Median of residual norms of 3-vectors ~ 1.54 sigma for Gaussian noise.
  return std::max(floor, v[v.size() / 2] / 1.54);
}

}  // namespace

PayloadEstimate identify_payload(const std::vector<StaticPose>& poses, const PayloadIdParams& params) {
  const int n = static_cast<int>(poses.size());
  if (n < 3) {
    throw InputError("payload identification: " + std::to_string(n) +
                     " static poses; at least 3 with different orientations are needed");
  }
  for (const auto& p : poses) {
    if (!p.gravity.allFinite() || !p.reading.allFinite() || p.gravity.norm() < 1) {
      throw InputError("payload identification: a pose has no valid gravity or reading");
    }
  }
  // Gravity directions must vary in at least two independent directions for c and bias.
  Eigen::MatrixXd spread(3, n);
  Eigen::Vector3d mean_g = Eigen::Vector3d::Zero();
  for (const auto& p : poses) mean_g += p.gravity / n;
  for (int i = 0; i < n; ++i) spread.col(i) = (poses[i].gravity - mean_g) / poses[i].gravity.norm();
  Eigen::JacobiSVD<Eigen::MatrixXd> sv(spread);
  if (sv.singularValues()(1) < 0.05 * std::sqrt(static_cast<double>(n))) {
    throw InputError(
        "payload identification: the poses' gravity directions hardly vary (tilt the tool "
        "about at least two axes by 30 degrees or more)");
  }

  // Linear least squares: x = [m, mc(3), f_bias(3), t_bias(3)].
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6 * n, 10);
  Eigen::VectorXd b(6 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& g = poses[i].gravity;
    Eigen::Matrix3d gx;
    gx << 0, -g.z(), g.y(), g.z(), 0, -g.x(), -g.y(), g.x(), 0;
    A.block<3, 1>(6 * i, 0) = g;
    A.block<3, 3>(6 * i, 4) = Eigen::Matrix3d::Identity();
    A.block<3, 3>(6 * i + 3, 1) = -gx;  // (mc) x g = -g x (mc)
    A.block<3, 3>(6 * i + 3, 7) = Eigen::Matrix3d::Identity();
    b.segment<6>(6 * i) = poses[i].reading;
  }
  const Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
  double mass = x[0];
  Eigen::Vector3d com = std::abs(mass) > 1e-9 ? Eigen::Vector3d(x.segment<3>(1) / mass)
                                              : Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_f = x.segment<3>(4), bias_t = x.segment<3>(7);

  const Eigen::VectorXd r0 = b - A * x;
  std::vector<double> fr, tr;
  for (int i = 0; i < n; ++i) {
    fr.push_back(r0.segment<3>(6 * i).norm());
    tr.push_back(r0.segment<3>(6 * i + 3).norm());
  }
  PayloadEstimate est;
  est.force_scale = robust_scale(fr, 1e-4);
  est.torque_scale = robust_scale(tr, 1e-6);

  // Two robust passes: the second with scales from the first's residuals, so that the
  // outliers that inflated the linear solve's scale lose their pull.
  ceres::Solver::Summary summary;
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d f = poses[i].reading.head<3>(), t = poses[i].reading.tail<3>();
      ceres::LossFunction* lf = params.robust_k > 0 ? new ceres::CauchyLoss(params.robust_k) : nullptr;
      ceres::LossFunction* lt = params.robust_k > 0 ? new ceres::CauchyLoss(params.robust_k) : nullptr;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ForceResidual, 3, 1, 3>(
                                   new ForceResidual(poses[i].gravity, f, est.force_scale)),
                               lf, &mass, bias_f.data());
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TorqueResidual, 3, 1, 3, 3>(
                                   new TorqueResidual(poses[i].gravity, t, est.torque_scale)),
                               lt, &mass, com.data(), bias_t.data());
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = params.max_iterations;
    options.logging_type = ceres::SILENT;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      throw IoError("payload identification: Ceres failed: " + summary.message);
    }
    if (pass == 0) {
      fr.clear();
      tr.clear();
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d& g = poses[i].gravity;
        fr.push_back((poses[i].reading.head<3>() - (mass * g + bias_f)).norm());
        tr.push_back((poses[i].reading.tail<3>() - ((mass * com).cross(g) + bias_t)).norm());
      }
      est.force_scale = robust_scale(fr, 1e-4);
      est.torque_scale = robust_scale(tr, 1e-6);
    }
  }
  est.mass = mass;
  est.com = com;
  est.bias.head<3>() = bias_f;
  est.bias.tail<3>() = bias_t;
  est.solver_summary = summary.BriefReport();
  double sf = 0, st = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& g = poses[i].gravity;
    Wrench model;
    model.head<3>() = mass * g + bias_f;
    model.tail<3>() = (mass * com).cross(g) + bias_t;
    Wrench r = poses[i].reading - model;
    est.residuals.push_back(r);
    sf += r.head<3>().squaredNorm();
    st += r.tail<3>().squaredNorm();
    if (r.head<3>().norm() > 3 * params.robust_k * est.force_scale ||
        r.tail<3>().norm() > 3 * params.robust_k * est.torque_scale) {
      est.outliers++;
    }
  }
  est.rms_force = std::sqrt(sf / n);
  est.rms_torque = std::sqrt(st / n);
  return est;
}

}  // namespace cfid::drivers
