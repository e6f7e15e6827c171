#include "estimator/offline/grip_estimate.h"

#include "common/demand.h"
#include "common/errors.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/offline/identify.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cfid::offline {

namespace {

// The model's wrench coordinates of a sensor wrench, and d(corrected)/d(dp) there: the
// corrected torque tau - dp x f = tau + [f]x dp.
void model_wrench(const Wrench& z, int dim, Eigen::VectorXd& w, Eigen::MatrixXd& jac) {
  const Eigen::Vector3d f = z.head<3>();
  Eigen::Matrix3d fx;
  fx << 0, -f.z(), f.y(), f.z(), 0, -f.x(), -f.y(), f.x(), 0;
  if (dim == 3) {
    w = Eigen::Vector3d(z[0], z[1], z[5]);
    jac = Eigen::MatrixXd::Zero(3, 3);
    jac.row(2) = fx.row(2);
  } else {
    w = z;
    jac = Eigen::MatrixXd::Zero(6, 3);
    jac.bottomRows(3) = fx;
  }
}

}  // namespace

GripEstimate estimate_grip_offset(const model::Model& model, const filter::FilterParams& params,
                                  const std::vector<WrenchSample>& samples,
                                  const std::vector<decode::DecodedStep>& steps, double edge_s) {
  GripEstimate out;
  const int dim = model.wrench_dim();
  const int force_dim = dim == 3 ? 2 : 3;
  const double threshold =
      params.force_threshold >= 0 ? params.force_threshold : model.task.force_threshold;
  const double sigma_t = filter::sensor_torque_sigma(params);
  Eigen::VectorXd var(dim);  // sensor noise variance per model coordinate
  for (int i = 0; i < dim; ++i)
    var[i] = i < force_dim ? params.sigma_force * params.sigma_force : sigma_t * sigma_t;

  // Per pose of a CF whose every pose leaves a complement (only those constrain dp: a pose
  // spanning the whole space fits any wrench): the whitened constraint rows L^-1 C, with
  // L L^T = C Sigma C^T the noise the rows of C see together.
  std::vector<std::vector<Eigen::MatrixXd>> whitened(model.cfs.size());
  for (size_t c = 0; c < model.cfs.size(); ++c) {
    bool all = !model.cfs[c].poses.empty();
    for (const auto& pose : model.cfs[c].poses) all &= pose.cone.complement.rows() > 0;
    if (!all) continue;
    for (const auto& pose : model.cfs[c].poses) {
      const Eigen::MatrixXd& cm = pose.cone.complement;
      CFID_DEMAND(cm.cols() == dim);
      const Eigen::MatrixXd noise = cm * var.asDiagonal() * cm.transpose();
      whitened[c].push_back(noise.llt().matrixL().solve(cm));
    }
  }

  // The constraining samples: finite, in contact, inside a step of such a CF, away from its
  // ends. Steps are taken in any order (each finds its first sample by time).
  struct Use {
    size_t k;
    int cf;
  };
  std::vector<Use> uses;
  for (const auto& st : steps) {
    CFID_DEMAND(st.cf >= 0 && st.cf < model.n_cf());
    if (whitened[st.cf].empty()) continue;
    auto k = static_cast<size_t>(
        std::lower_bound(samples.begin(), samples.end(), st.t_start + edge_s,
                         [](const WrenchSample& s, double t) { return s.t < t; }) -
        samples.begin());
    for (; k < samples.size() && samples[k].t <= st.t_end - edge_s; ++k)
      if (samples[k].w.allFinite() && samples[k].w.head(force_dim).norm() >= threshold)
        uses.push_back({k, st.cf});
  }
  out.samples = static_cast<int>(uses.size());
  if (out.samples < kMinGripSamples) return out;

  // Each sample's equations at dp: r = L^-1 C (w + J dp), of its best pose (least |r|^2).
  Eigen::VectorXd w;
  Eigen::MatrixXd jac;
  auto residual = [&](const Use& u, const Eigen::Vector3d& dp, Eigen::VectorXd* r_out,
                      Eigen::MatrixXd* a_out) {
    model_wrench(samples[u.k].w, dim, w, jac);
    const Eigen::VectorXd corrected = w + jac * dp;
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::MatrixXd& wc : whitened[u.cf]) {
      const Eigen::VectorXd r = wc * corrected;
      if (r.squaredNorm() < best) {
        best = r.squaredNorm();
        if (r_out) *r_out = r;
        if (a_out) *a_out = wc * jac;
      }
    }
    return best;
  };
  auto rms = [&](const Eigen::Vector3d& dp) {
    double sum = 0;
    long rows = 0;
    Eigen::VectorXd r;
    for (const auto& u : uses) {
      sum += residual(u, dp, &r, nullptr);
      rows += r.size();
    }
    return rows > 0 ? std::sqrt(sum / rows) : 0.0;
  };
  out.rms_before = rms(Eigen::Vector3d::Zero());

  // Rounds of (pose choice, Huber-weighted solve). The ridge keeps directions no equation
  // sees (dp along z in 2D, along an edge's axis) at 0; 1e-6 of a typical row's weight.
  constexpr double kHuber = 3.0;  // whitened residual beyond which a sample counts less
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  Eigen::VectorXd r;
  Eigen::MatrixXd a;
  for (int round = 0; round < 10; ++round) {
    h.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const auto& u : uses) {
      const double r2 = residual(u, dp, &r, &a);
      const double n = std::sqrt(r2 / r.size());
      const double weight = n <= kHuber ? 1.0 : kHuber / n;
      // r(dp + delta) = r + a delta: solve for the step delta.
      h += weight * a.transpose() * a;
      g += weight * a.transpose() * r;
    }
    const double ridge = 1e-6 * (h.trace() / 3 + 1e-300);
    const Eigen::Vector3d delta = -(h + ridge * Eigen::Matrix3d::Identity()).ldlt().solve(g);
    dp += delta;
    if (delta.norm() < 1e-7) break;
  }
  out.offset = dp;
  out.rms_after = rms(dp);
  // Standard errors of the directions the equations see; a direction they do not see (z in
  // the plane, along an edge's axis in 3D) is held at 0 by the ridge and reported as 0.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(h);
  const double seen = 1e-6 * eig.eigenvalues().maxCoeff();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i)
    if (eig.eigenvalues()[i] > seen)
      cov += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose() /
             eig.eigenvalues()[i];
  out.sigma = cov.diagonal().cwiseSqrt();
  out.too_far = params.grip_sigma_position > 0 && dp.norm() > 3 * params.grip_sigma_position;
  out.ok = h.trace() > 0 && !out.too_far;
  return out;
}

std::vector<WrenchSample> correct_grip(const std::vector<WrenchSample>& samples,
                                       const Eigen::Vector3d& offset) {
  std::vector<WrenchSample> out = samples;
  for (auto& s : out) {
    const Eigen::Vector3d f = s.w.head<3>();
    s.w.tail<3>() -= offset.cross(f);
  }
  return out;
}

GripCorrection correct_grip_offset(const model::Model& model, const filter::FilterParams& params,
                                   const decode::DecoderParams& decoder,
                                   const std::vector<WrenchSample>& samples) {
  if (!(params.grip_sigma_position > 0))
    throw InputError("--estimate-grip: filter.grip_sigma_position must be > 0: how far off the "
                     "grip may be (the first identification's prior, and the bound on the "
                     "estimate: 3 times it)");
  GripCorrection out;
  const auto first = filter::make_filter(model, params);
  const auto steps = decode::decode(run_filter(*first, samples), model, decoder);
  out.grip = estimate_grip_offset(model, params, samples, steps);
  out.params = params;
  if (!out.grip.ok) {
    out.samples = samples;
    return out;
  }
  out.samples = correct_grip(samples, out.grip.offset);
  // Known now to a fraction of a millimetre on a few thousand samples (GripEstimate::sigma);
  // a residual prior here only blurs the single-contact CFs again (docs/grip.md).
  out.params.grip_sigma_position = 0;
  return out;
}

}  // namespace cfid::offline
