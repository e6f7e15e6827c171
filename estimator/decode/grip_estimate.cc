#include "estimator/decode/grip_estimate.h"

#include "estimator/filter/particle_filter.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <limits>

namespace cfid::decode {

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
                                  const std::vector<PlanStep>& steps, double edge_s) {
  GripEstimate out;
  const int dim = model.wrench_dim();
  const int force_dim = dim == 3 ? 2 : 3;
  const double threshold =
      params.force_threshold >= 0 ? params.force_threshold : model.task.force_threshold;
  const double sigma_t = params.torque_scale == filter::TorqueScale::kNoise
                             ? params.sigma_torque
                             : params.sigma_force * params.characteristic_length;
  Eigen::VectorXd var(dim);  // sensor noise variance per model coordinate
  for (int i = 0; i < dim; ++i)
    var[i] = i < force_dim ? params.sigma_force * params.sigma_force : sigma_t * sigma_t;

  // The constraining samples: (sample index, CF) inside steps of CFs with a span complement.
  struct Use {
    size_t k;
    int cf;
  };
  std::vector<Use> uses;
  size_t k = 0;
  for (const auto& st : steps) {
    bool constrains = false;
    for (const auto& pose : model.cfs[st.cf].poses) constrains |= pose.cone.complement.rows() > 0;
    if (!constrains) continue;
    while (k < samples.size() && samples[k].t < st.t_start + edge_s) ++k;
    for (; k < samples.size() && samples[k].t <= st.t_end - edge_s; ++k)
      if (samples[k].w.head<3>().norm() >= threshold) uses.push_back({k, st.cf});
  }
  out.samples = static_cast<int>(uses.size());
  if (out.samples < kMinGripSamples) return out;

  // Each sample's equations at dp: r = W C (w + J dp), W whitening each row by the noise
  // c^T Sigma c it sees. Its best pose is the one of least |r|^2; poses that span the whole
  // space fit exactly and so constrain nothing.
  Eigen::VectorXd w;
  Eigen::MatrixXd jac;
  auto residual = [&](const Use& u, const Eigen::Vector3d& dp, Eigen::VectorXd* r_out,
                      Eigen::MatrixXd* a_out) {
    model_wrench(samples[u.k].w, dim, w, jac);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& pose : model.cfs[u.cf].poses) {
      const Eigen::MatrixXd& c = pose.cone.complement;
      if (c.rows() == 0) {
        best = 0;
        if (r_out) r_out->resize(0);
        break;
      }
      const Eigen::VectorXd wt = (c.array().square().matrix() * var).cwiseSqrt().cwiseInverse();
      const Eigen::VectorXd r = wt.asDiagonal() * (c * (w + jac * dp));
      if (r.squaredNorm() < best) {
        best = r.squaredNorm();
        if (r_out) *r_out = r;
        if (a_out) *a_out = wt.asDiagonal() * (c * jac);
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
      if (r.size() == 0) continue;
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
  const Eigen::Matrix3d cov = (h + 1e-6 * (h.trace() / 3 + 1e-300) * Eigen::Matrix3d::Identity()).inverse();
  out.sigma = cov.diagonal().cwiseSqrt();
  out.too_far = params.grip_sigma_position > 0 && dp.norm() > 3 * params.grip_sigma_position;
  out.ok = !out.too_far;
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

GripPass grip_pass(const model::Model& model, const filter::FilterParams& params,
                   const DecoderParams& decoder, const std::vector<WrenchSample>& samples) {
  GripPass out;
  filter::ParticleFilter first(model, params);
  const auto steps = decode(run_filter(first, samples), model, decoder);
  out.grip = estimate_grip_offset(model, params, samples, steps);
  out.params = params;
  if (!out.grip.ok) {
    out.samples = samples;
    return out;
  }
  out.samples = correct_grip(samples, out.grip.offset);
  // Known now to a fraction of a millimetre on a few thousand samples (GripEstimate::sigma);
  // a residual prior here only blurs the single-contact CFs again (README, "Grip uncertainty").
  out.params.grip_sigma_position = 0;
  return out;
}

}  // namespace cfid::decode
