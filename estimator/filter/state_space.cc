#include "estimator/filter/state_space.h"

#include "estimator/filter/filter.h"

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <string>

#include "common/demand.h"
#include "common/errors.h"
#include "common/rng.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/motion_cone.h"

namespace cfid::filter {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

std::string where_cf(const model::Model& m, int c, int pose) {
  std::string s = "model: CF " + std::to_string(c) + " '" + m.cfs[c].name + "'";
  if (pose >= 0) s += " pose " + std::to_string(pose);
  return s;
}

template <typename T>
void append_rows(std::vector<T>& out, const Eigen::MatrixXd& rows) {
  for (int i = 0; i < rows.rows(); ++i)
    for (int j = 0; j < rows.cols(); ++j) out.push_back(static_cast<T>(rows(i, j)));
}

// The cone {F w <= 0, E w = 0} mapped through v = S w (S diagonal): E S^-1 orthonormalised,
// F S^-1 projected into the new span and normalised.
void scale_cone(const Eigen::MatrixXd& f, const Eigen::MatrixXd& e, const Eigen::VectorXd& s,
                Eigen::MatrixXd& f_out, Eigen::MatrixXd& e_out) {
  const int n = static_cast<int>(s.size());
  const Eigen::MatrixXd s_inv = s.cwiseInverse().asDiagonal();
  if (e.rows() > 0) {
    const Eigen::MatrixXd es = e * s_inv;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(es, Eigen::ComputeFullV);
    int r = 0;
    const Eigen::VectorXd sv = svd.singularValues();
    for (int i = 0; i < sv.size(); ++i) r += sv[i] > 1e-12 * sv[0] ? 1 : 0;
    e_out = svd.matrixV().leftCols(r).transpose();
  } else {
    e_out.resize(0, n);
  }
  Eigen::MatrixXd fs = f * s_inv;
  if (e_out.rows() > 0) fs -= (fs * e_out.transpose()) * e_out;
  std::vector<int> keep;
  for (int i = 0; i < fs.rows(); ++i)
    if (fs.row(i).norm() > 1e-12) keep.push_back(i);
  f_out.resize(static_cast<int>(keep.size()), n);
  for (size_t i = 0; i < keep.size(); ++i)
    f_out.row(static_cast<int>(i)) = fs.row(keep[i]).normalized();
}

constexpr double kPi = 3.14159265358979323846;

// log_likelihood's shortcut: the blocks whose maximum bounds the state's from below.
constexpr int kBoundBlocks = StateSpace::kBoundBlocks;

// The rows reordered so that the first `count` are spread over the sphere (farthest-point
// order: each next row the one least aligned with those taken). Their maximum against any w
// is then a good lower bound of the maximum over all rows (log_likelihood's shortcut); the
// order of the rest does not matter, nor does the order change any maximum.
Eigen::MatrixXd spread_first(const Eigen::MatrixXd& rows, int count) {
  const int k = static_cast<int>(rows.rows());
  if (k <= 1) return rows;
  std::vector<int> order;
  std::vector<bool> taken(k, false);
  std::vector<double> closest(k, -std::numeric_limits<double>::infinity());
  int next = 0;
  for (int t = 0; t < std::min(count, k); ++t) {
    order.push_back(next);
    taken[next] = true;
    int pick = -1;
    for (int i = 0; i < k; ++i) {
      if (taken[i]) continue;
      closest[i] = std::max(closest[i], rows.row(i).dot(rows.row(next)));
      if (pick < 0 || closest[i] < closest[pick]) pick = i;
    }
    if (pick < 0) break;
    next = pick;
  }
  for (int i = 0; i < k; ++i)
    if (!taken[i]) order.push_back(i);
  Eigen::MatrixXd out(k, rows.cols());
  for (int i = 0; i < k; ++i) out.row(i) = rows.row(order[i]);
  return out;
}

// log Phi(x), Phi the standard normal CDF, without underflow for very negative x.
double log_normal_cdf(double x) {
  if (x > -5) return std::log(0.5 * std::erfc(-x / std::sqrt(2.0)));
  const double x2 = x * x;  // asymptotic series of the Mills ratio
  return -0.5 * x2 - std::log(-x) - 0.91893853320467274178 + std::log1p(-1 / x2 + 3 / (x2 * x2));
}

// Area of the unit sphere S^(r-1) in R^r.
double log_sphere_area(int r) {
  static const double area[7] = {1, 2, 2 * kPi, 4 * kPi, 2 * kPi * kPi, 8 * kPi * kPi / 3,
                                 kPi * kPi * kPi};
  return std::log(area[r < 0 ? 0 : (r > 6 ? 6 : r)]);
}

// The Occam factor's extents: for each angular blur delta_j, the measure of the directions u
// of the unit sphere of the cone's span weighted by exp(-(d(u) / delta_j)^2 / 2), d the facet
// distance of u from the cone, as a fraction of that sphere (Monte Carlo, fixed seed). At
// delta 0 it is the cone's solid-angle fraction; with blur, a cone narrower than the
// measurement's uncertainty cannot claim a density higher than the uncertainty allows.
void blurred_fractions(const Eigen::MatrixXd& f, const Eigen::MatrixXd& e, int samples,
                       const double* delta, int n_delta, bool soft, double* out) {
  const int n = static_cast<int>(f.cols() ? f.cols() : e.cols());
  for (int j = 0; j < n_delta; ++j) out[j] = 1.0;
  if (f.rows() == 0) return;
  Eigen::MatrixXd basis;
  if (e.rows() > 0) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(e, Eigen::ComputeFullV);
    basis = svd.matrixV().rightCols(n - static_cast<int>(e.rows()));
  } else {
    basis = Eigen::MatrixXd::Identity(n, n);
  }
  const int r = static_cast<int>(basis.cols());
  if (r == 0) return;
  Rng rng(12345);
  std::vector<double> sum(n_delta, 0.0);
  const Eigen::MatrixXd ft = f;  // row-major walk below wants plain rows
  Eigen::VectorXd x(r);
  for (int k = 0; k < samples; ++k) {
    for (int i = 0; i < r; ++i) {  // Box-Muller
      const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
      x[i] = std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
    }
    const Eigen::VectorXd u = (basis * x).normalized();
    const double signed_worst = (ft * u).maxCoeff();  // < 0 inside
    const double worst = std::max(0.0, signed_worst);
    for (int j = 0; j < n_delta; ++j) {
      if (soft) {
        if (delta[j] > 0) sum[j] += std::exp(log_normal_cdf(-signed_worst / delta[j]));
        else sum[j] += signed_worst <= 0 ? 1 : 0;
      } else if (worst == 0) {
        sum[j] += 1;
      } else if (delta[j] > 0) {
        sum[j] += std::exp(-0.5 * (worst / delta[j]) * (worst / delta[j]));
      }
    }
  }
  for (int j = 0; j < n_delta; ++j) out[j] = std::max(0.5, sum[j]) / samples;
}

}  // namespace

StateSpace::StateSpace(const model::Model& model, const FilterParams& params)
    : params_(per_sample_constants(params)), evidence_weight_(step_share(params.sample_rate_hz)) {
  validate(params);
  n_cf_ = model.n_cf();
  dim_ = model.wrench_dim();
  force_dim_ = dim_ == 3 ? 2 : 3;
  if (n_cf_ < 1) throw InputError("model: has no contact formations");
  force_threshold_ = params.force_threshold >= 0 ? params.force_threshold
                                                 : model.task.force_threshold;
  if (!(force_threshold_ >= 0) || !std::isfinite(force_threshold_))
    throw InputError("model: task force_threshold must be >= 0");
  const Eigen::VectorXd scale = set_measurement_scales();
  lay_out_states(model);
  set_onset(model);
  link_graph(model);
  link_landings(model);
  build_motion_gate(model, scale);
  build_cones(model, scale);
  shrink_tables();
}

// The measurement's coordinates (forces over sigma_force, torques over sigma_t), the gate, and
// the grid of angular blurs.
Eigen::VectorXd StateSpace::set_measurement_scales() {
  const FilterParams& params = params_;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(dim_);
  if (params.measurement == MeasurementModel::kNoiseAware) {
    // The grip's position error dp adds dp x f to every torque: at the typical force, a torque
    // noise of grip_sigma_position * grip_force on top of the sensor's (filter_params.h).
    const double sigma_t =
        std::hypot(sensor_torque_sigma(params), params.grip_sigma_position * params.grip_force);
    for (int i = 0; i < dim_; ++i) scale[i] = 1.0 / (i < force_dim_ ? params.sigma_force : sigma_t);
  }
  for (int i = 0; i < dim_; ++i) scale_[i] = scale[i];
  gate_sine_ = std::sin(params.friction_cone_margin);
  extent_weight_ = params.occam_extent_weight < 0 ? params.occam_weight : params.occam_extent_weight;
  wrench_error_ = std::hypot(params.relative_error, params.grip_sigma_rotation);

  log_sphere_full_ = log_sphere_area(dim_);
  // Angular blur of a measurement: sigma_eff / |z_s| = sqrt(1 + (e |z_s|)^2) / |z_s| with
  // e = sqrt(relative_error^2 + grip_sigma_rotation^2), from e (large wrenches) up to its
  // value at the force threshold.
  {
    const bool aware = params.measurement == MeasurementModel::kNoiseAware;
    const double e = aware ? wrench_error_ : 0;
    const double rho_min = force_threshold_ * scale[0];
    double hi = rho_min > 0 ? std::sqrt(1 + e * e * rho_min * rho_min) / rho_min : 1.0;
    hi = std::min(std::max(hi, e), 1.0);
    blur_lo_ = e;
    blur_step_ = (hi - e) / (kBlurGrid - 1);
  }
  return scale;
}

// The state layout: "no contact", then each CF's pose states (one per CF with
// use_resulting_cone).
void StateSpace::lay_out_states(const model::Model& model) {
  const FilterParams& params = params_;
  rank_.push_back(dim_);         // state 0 ("no contact") has no cone
  for (int j = 0; j < kBlurGrid; ++j) log_extent_.push_back(0.0);
  cf_of_.push_back(-1);
  pose_of_.push_back(-1);
  cf_first_.resize(n_cf_ + 1);
  for (int c = 0; c < n_cf_; ++c) {
    const auto& cf = model.cfs[c];
    const int n = params.use_resulting_cone || cf.poses.empty() ? 1 : static_cast<int>(cf.poses.size());
    cf_first_[c] = static_cast<int>(cf_of_.size());
    for (int p = 0; p < n; ++p) {
      cf_of_.push_back(c);
      pose_of_.push_back(params.use_resulting_cone || cf.poses.empty() ? -1 : p);
    }
  }
  cf_first_[n_cf_] = static_cast<int>(cf_of_.size());
}

// Contact onset: onset_multi_contact^(k - 1) per CF of k principal contacts; left empty
// (uniform: the particle filter's weights stay 1 / N) when every CF weighs the same.
void StateSpace::set_onset(const model::Model& model) {
  const FilterParams& params = params_;
  std::vector<double> weight(n_cf_);
  bool all_same = true;
  for (int c = 0; c < n_cf_; ++c) {
    const int k = std::max<int>(1, static_cast<int>(model.cfs[c].contacts.size()));
    weight[c] = std::pow(params.onset_multi_contact, k - 1);
    all_same = all_same && weight[c] == weight[0];
  }
  if (!all_same) {
    double total = 0;
    for (double w : weight) total += w;
    onset_p_.resize(n_cf_);
    for (int c = 0; c < n_cf_; ++c) onset_p_[c] = weight[c] / total;
  }
}

// The CF graph's neighbour lists and the pose walk's neighbour states.
void StateSpace::link_graph(const model::Model& model) {
  const int n_states = static_cast<int>(cf_of_.size());
  cn_offset_.push_back(0);
  for (int c = 0; c < n_cf_; ++c) {
    for (int j : model.cfs[c].neighbours) {
      if (j < 0 || j >= n_cf_ || j == c)
        throw InputError(where_cf(model, c, -1) + ": neighbour index " + std::to_string(j) +
                         " out of range");
      cf_nb_.push_back(j);
    }
    cn_offset_.push_back(static_cast<int>(cf_nb_.size()));
  }
  pn_offset_.push_back(0);
  for (int s = 0; s < n_states; ++s) {
    if (s > 0 && pose_of_[s] >= 0) {
      const int c = cf_of_[s];
      const auto& pose = model.cfs[c].poses[pose_of_[s]];
      for (int j : pose.neighbours) {
        if (j < 0 || j >= n_poses(c))
          throw InputError(where_cf(model, c, pose_of_[s]) + ": pose neighbour " +
                           std::to_string(j) + " out of range");
        if (j != pose_of_[s]) pose_nb_.push_back(first_state(c) + j);
      }
    }
    pn_offset_.push_back(static_cast<int>(pose_nb_.size()));
  }
}

// The nearest pose state of CF `to` from state s (its first state when either has no pose).
int StateSpace::nearest_state(const model::Model& model, double radius, int s, int to) const {
  int best = first_state(to);
  if (pose_of_[s] < 0 || pose_of_[best] < 0) return best;
  const model::Pose& from = model.cfs[cf_of_[s]].poses[pose_of_[s]].pose;
  double best_d = std::numeric_limits<double>::infinity();
  for (int p = 0; p < n_poses(to); ++p) {
    const double d = model::pose_distance(model.task, radius, from, model.cfs[to].poses[p].pose);
    if (d < best_d) {
      best_d = d;
      best = first_state(to) + p;
    }
  }
  return best;
}

// Landing poses: the nearest pose sample of the new CF, along graph edges (neighbour_pose)
// and through "no contact" (through_none_pose), and the landings' acceptance by their pose
// distance.
void StateSpace::link_landings(const model::Model& model) {
  const FilterParams& params = params_;
  const int n_states = static_cast<int>(cf_of_.size());
  const double radius = model::body_radius(model.task);
  auto nearest = [&](int s, int to) { return nearest_state(model, radius, s, to); };
  if (params.through_none_pose == NeighbourPose::kNearest) {
    through_none_.assign(static_cast<size_t>(n_states) * n_cf_, -1);
    for (int s = 1; s < n_states; ++s)
      for (int to = 0; to < n_cf_; ++to)
        through_none_[static_cast<size_t>(s) * n_cf_ + to] = nearest(s, to);
  }
  // The landings' acceptance by their pose distance.
  if (params.landing_distance > 0) {
    landing_accept_.assign(static_cast<size_t>(n_states) * n_cf_, 1.0f);
    for (int s = 1; s < n_states; ++s) {
      if (pose_of_[s] < 0) continue;
      const model::Pose& from = model.cfs[cf_of_[s]].poses[pose_of_[s]].pose;
      for (int to = 0; to < n_cf_; ++to) {
        const int t = through_none_.empty() ? nearest(s, to)
                                            : through_none_[static_cast<size_t>(s) * n_cf_ + to];
        if (pose_of_[t] < 0) continue;
        const double d = model::pose_distance(model.task, radius, from,
                                              model.cfs[to].poses[pose_of_[t]].pose) /
                         params.landing_distance;
        landing_accept_[static_cast<size_t>(s) * n_cf_ + to] = static_cast<float>(std::exp(-0.5 * d * d));
      }
    }
  }
  // Graph moves land as jumps do when both are nearest: entry_state reads through_none_.
  nearest_entry_ = params.neighbour_pose == NeighbourPose::kNearest;
  if (nearest_entry_ && through_none_.empty()) {
    entry_offset_.push_back(0);
    for (int s = 0; s < n_states; ++s) {
      if (s > 0) {
        const int c = cf_of_[s];
        for (int k = cn_offset_[c]; k < cn_offset_[c + 1]; ++k)
          entry_.push_back(nearest(s, cf_nb_[k]));
      }
      entry_offset_.push_back(static_cast<int>(entry_.size()));
    }
  }
}

// Motion gate: every move's motion cone (motion_cone.h), from the state's pose to the
// move's target, in the measurement's coordinates.
void StateSpace::build_motion_gate(const model::Model& model, const Eigen::VectorXd& scale) {
  const FilterParams& params = params_;
  const int n_states = static_cast<int>(cf_of_.size());
  const bool gate = params.motion_gate == MotionGate::kOn ||
                    (params.motion_gate == MotionGate::kAuto &&
                     resolve_engine(params.engine, model.task.dim) == Engine::kExact);
  if (gate && !params.use_resulting_cone) {
    move_offset_.push_back(0);
    mf_off_.push_back(0);
    me_off_.push_back(0);
    Eigen::MatrixXd generators;
    for (int s = 0; s < n_states; ++s) {
      if (s > 0 && pose_of_[s] >= 0) {
        const int c = cf_of_[s];
        const auto& from = model.cfs[c].poses[pose_of_[s]];
        generators.setZero(dim_, static_cast<Eigen::Index>(from.contacts.size()) *
                                     model::motion_edges(model.task, kMotionConeSides));
        auto add = [&](int target) {
          model::Displacement d;
          if (target >= 0 && pose_of_[target] >= 0)
            d = model::displacement_between(
                from.pose, model.cfs[cf_of_[target]].poses[pose_of_[target]].pose, model.task.dim);
          const int count = model::motion_generators(from.contacts, model.task, d,
                                                     kMotionThreshold, kMotionConeSides, generators);
          move_zero_.push_back(count == 0 ? 1 : 0);
          if (count > 0) {
            model::WrenchCone cone;
            cone.generators = generators.leftCols(count);
            model::compute_facets(cone);
            Eigen::MatrixXd fs, es;
            scale_cone(cone.facets.rows() ? cone.facets : Eigen::MatrixXd(0, dim_),
                       cone.complement.rows() ? cone.complement : Eigen::MatrixXd(0, dim_), scale,
                       fs, es);
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = fs;
            append_facet_blocks(rows.data(), static_cast<int>(rows.rows()), dim_, mf_);
            append_rows(me_, es);
          }
          mf_off_.push_back(static_cast<int>(mf_.size() / (static_cast<size_t>(dim_) * kFacetBlock)));
          me_off_.push_back(static_cast<int>(me_.size() / dim_));
        };
        for (int k = pn_offset_[s]; k < pn_offset_[s + 1]; ++k) add(pose_nb_[k]);
        for (int k = 0; k < cn_offset_[c + 1] - cn_offset_[c]; ++k) add(entry_state(s, k));
      }
      move_offset_.push_back(static_cast<int>(move_zero_.size()));
    }
  }
}

// Each state's cone in the measurement's coordinates (facet blocks, complement, rank and
// the Occam factor's extents), and its force cone.
void StateSpace::build_cones(const model::Model& model, const Eigen::VectorXd& scale) {
  const FilterParams& params = params_;
  const int n_states = static_cast<int>(cf_of_.size());
  f_off_.push_back(0);
  e_off_.push_back(0);
  ff_off_.push_back(0);
  fe_off_.push_back(0);
  for (int s = 0; s < n_states; ++s) {
    if (s > 0) {
      const int c = cf_of_[s];
      const model::WrenchCone& cone =
          pose_of_[s] < 0 ? model.cfs[c].resulting_cone : model.cfs[c].poses[pose_of_[s]].cone;
      const std::string w = where_cf(model, c, pose_of_[s]) +
                            (pose_of_[s] < 0 ? ": resulting cone" : ": cone");
      if (cone.generators.cols() == 0 || cone.generators.rows() != dim_)
        throw InputError(w + ": needs generators with " + std::to_string(dim_) + " rows, got " +
                         std::to_string(cone.generators.rows()) + " x " +
                         std::to_string(cone.generators.cols()));
      if ((cone.facets.rows() > 0 && cone.facets.cols() != dim_) ||
          (cone.complement.rows() > 0 && cone.complement.cols() != dim_))
        throw InputError(w + ": facet or complement matrix has the wrong number of columns");
      if (!cone.generators.allFinite() || !cone.facets.allFinite() || !cone.complement.allFinite())
        throw InputError(w + ": non-finite numbers");
      Eigen::MatrixXd facets = cone.facets.rows() ? cone.facets : Eigen::MatrixXd(0, dim_);
      Eigen::MatrixXd complement =
          cone.complement.rows() ? cone.complement : Eigen::MatrixXd(0, dim_);
      Eigen::MatrixXd fs, es;
      scale_cone(facets, complement, scale, fs, es);
      const int rank = dim_ - static_cast<int>(es.rows());
      rank_.push_back(rank);
      double delta[kBlurGrid], frac[kBlurGrid];
      for (int j = 0; j < kBlurGrid; ++j) delta[j] = blur_lo_ + j * blur_step_;
      if (params.occam)
        blurred_fractions(fs, es, params.occam_samples, delta, kBlurGrid, params.soft_membership, frac);
      for (int j = 0; j < kBlurGrid; ++j)
        log_extent_.push_back(params.occam ? std::log(frac[j]) + log_sphere_area(rank) : 0.0);
      {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows =
            spread_first(fs, kBoundBlocks * kFacetBlock);
        // The likelihood memo's bound needs unit facet rows (scale_cone normalises them).
        for (int i = 0; i < rows.rows(); ++i) CFID_DEMAND(std::abs(rows.row(i).norm() - 1) < 1e-9);
        append_facet_blocks(rows.data(), static_cast<int>(rows.rows()), dim_, f_);
      }
      append_rows(e_, es);
      const ConeHRep force = low_dim_cone_facets(cone.generators.topRows(force_dim_));
      {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows =
            force.facets;
        for (int i = 0; i < rows.rows(); ++i) CFID_DEMAND(std::abs(rows.row(i).norm() - 1) < 1e-9);
        append_facet_blocks(rows.data(), static_cast<int>(rows.rows()), force_dim_, ff_);
      }
      append_rows(fe_, force.complement);
    }
    f_off_.push_back(static_cast<int>(f_.size()) / (dim_ * kFacetBlock));
    e_off_.push_back(static_cast<int>(e_.size()) / dim_);
    ff_off_.push_back(static_cast<int>(ff_.size()) / (force_dim_ * kFacetBlock));
    fe_off_.push_back(static_cast<int>(fe_.size()) / force_dim_);
  }
}

// Tables are final: release any slack so that bytes() is what stays allocated.
void StateSpace::shrink_tables() {
  for (auto* v : {&cf_of_, &pose_of_, &cf_first_, &pn_offset_, &pose_nb_, &cn_offset_, &cf_nb_,
                  &f_off_, &e_off_, &ff_off_, &fe_off_, &entry_offset_, &entry_, &through_none_,
                  &move_offset_, &mf_off_, &me_off_})
    v->shrink_to_fit();
  for (auto* v : {&mf_, &me_, &landing_accept_}) v->shrink_to_fit();
  move_zero_.shrink_to_fit();
  f_.shrink_to_fit();
  e_.shrink_to_fit();
  for (auto* v : {&ff_, &fe_, &log_extent_}) v->shrink_to_fit();
  rank_.shrink_to_fit();
}

double StateSpace::gate(int s, int k, const Measurement& m) const {
  if (move_offset_.empty() || s <= 0) return 1.0;
  const int mv = move_offset_[s] + k;
  CFID_DEMAND(k >= 0 && mv < move_offset_[s + 1]);
  double d2 = 0;
  if (move_zero_[mv]) {
    d2 = m.v_norm * m.v_norm;  // B cannot move away from A while it pushes
  } else {
    const float* f = mf_.data() + static_cast<size_t>(mf_off_[mv]) * dim_ * kFacetBlock;
    const float* e = me_.data() + static_cast<size_t>(me_off_[mv]) * dim_;
    double off = 0, unused = 0;
    facet_parts(static_cast<const float*>(nullptr), 0, e, me_off_[mv + 1] - me_off_[mv], dim_, m.v,
                off, unused);
    const int blocks = mf_off_[mv + 1] - mf_off_[mv];
    const double worst = blocks > 0 ? facet_block_max(f, blocks, dim_, m.v) : 0.0;
    d2 = off + (worst > 0 ? worst * worst : 0.0);
  }
  const double floor = params_.motion_gate_floor;
  return floor + (1 - floor) * std::exp(-0.5 * d2 / m.sigma2);
}

bool StateSpace::valid(const Wrench& z) const { return input_problem(z, params_) == InputProblem::kNone; }

bool StateSpace::in_contact(const Wrench& z) const {
  double f2 = 0;
  for (int i = 0; i < force_dim_; ++i) f2 += z[i] * z[i];
  return std::sqrt(f2) >= force_threshold_ && f2 > 0;
}

void StateSpace::prepare(const Wrench& z, Measurement& m) const {
  double raw[6];
  if (dim_ == 3) {
    raw[0] = z[0];
    raw[1] = z[1];
    raw[2] = z[5];
  } else {
    for (int i = 0; i < 6; ++i) raw[i] = z[i];
  }
  double f2 = 0, v2 = 0;
  for (int i = 0; i < force_dim_; ++i) f2 += raw[i] * raw[i];
  m.force_norm = std::sqrt(f2);
  for (int i = 0; i < force_dim_; ++i) m.f_unit[i] = m.force_norm > 0 ? raw[i] / m.force_norm : 0;
  for (int i = 0; i < dim_; ++i) {
    m.v[i] = raw[i] * scale_[i];
    v2 += m.v[i] * m.v[i];
  }
  m.v_norm = std::sqrt(v2);
  // The per-measurement terms of log_likelihood (the same expressions it used per state).
  // k: the error that grows with the wrench, from the model and from the grip's rotation
  // (filter_params.h), per axis in the scaled coordinates.
  const double k = wrench_error_ * m.v_norm;
  const double k2 = k * k;
  m.sigma2 = 1 + k2;
  m.sqrt_sigma2 = std::sqrt(m.sigma2);
  m.log_floor = params_.measurement == MeasurementModel::kPaper
                    ? kNegInf
                    : std::log(params_.outlier_probability);
  m.occam_per_missing = 0;
  m.log_rho = 0;
  m.extent_x = 0;
  m.extent_j = -1;
  if (params_.occam) {
    constexpr double kLogSqrt2Pi = 0.91893853320467274178;
    m.log_rho = std::log(m.v_norm > 1 ? m.v_norm : 1.0);
    m.occam_per_missing = kLogSqrt2Pi + 0.5 * std::log1p(k2);
    if (blur_step_ > 0) {
      const double blur = m.v_norm > 0 ? std::sqrt(1 + k2) / m.v_norm : 1.0;
      double x = (blur - blur_lo_) / blur_step_;
      x = x < 0 ? 0 : (x > kBlurGrid - 1 ? kBlurGrid - 1 : x);
      m.extent_x = x;
      m.extent_j = x >= kBlurGrid - 1 ? kBlurGrid - 2 : static_cast<int>(x);
    }
    m.log_floor -= params_.occam_weight * (log_sphere_full_ + (dim_ - 1) * m.log_rho);
  }
}

namespace {

// The largest facet value of a state's blocks (a facet table or a force-cone table) through
// the memo (LikelihoodMemo): exact, or with `clip` exact after max(., 0). T: float (facets)
// or double (force cones). With a memo that
// knows the state, reads the block with the largest bound first, then the blocks whose bound
// reaches the running maximum; otherwise the first `first` blocks, then (unless give_up(their
// maximum), a lower bound of the maximum: returns false) all blocks, recording them.
// With clip, a `worst` <= 0 may be a bound of the maximum rather than it (max(., 0) is 0
// either way).
template <typename T, typename GiveUp>
bool memo_block_max(const T* blocks, int n_blocks, int n, const double* w, double w_norm,
                    int first, bool clip, float* block_max, double* ref, double& ref_norm,
                    uint8_t& valid, int32_t& top, GiveUp give_up, double& worst) {
  const size_t block_floats = static_cast<size_t>(n) * kFacetBlock;
  if (valid) {
    double d2 = 0;
    for (int j = 0; j < n; ++j) d2 += (w[j] - ref[j]) * (w[j] - ref[j]);
    const double dist = std::sqrt(d2);
    if (dist <= LikelihoodMemo::kRadius * std::max(ref_norm, 1.0)) {
      // Every facet value moved by at most |w - ref| |F_k| from its value at ref; the slack
      // covers |F_k| > 1 by float rounding, the float block maxima and the sums' rounding.
      const double reach = dist * (1 + 1e-6) + 1e-6 * (w_norm + ref_norm);
      if (clip && block_max[top] + reach <= 0) {
        // Every facet value is <= 0 (top holds the largest block maximum): inside the cone,
        // where only max(worst, 0) = 0 matters. No block read.
        worst = block_max[top] + reach;
        return true;
      }
      worst = facet_block_max(blocks + top * block_floats, 1, n, w);
      if (give_up(worst)) return false;
      // The candidates against the top block's value, 64 blocks at a time without branches
      // (the blocks that qualify follow no pattern a branch predictor could learn); each
      // candidate checked again against the running maximum.
      for (int b0 = 0; b0 < n_blocks; b0 += 64) {
        const int nb = std::min(64, n_blocks - b0);
        const double cut = (clip && worst < 0 ? 0.0 : worst) - reach;
        uint64_t candidates = 0;
        for (int b = 0; b < nb; ++b)
          candidates |= static_cast<uint64_t>(static_cast<double>(block_max[b0 + b]) > cut) << b;
        if (top >= b0 && top < b0 + nb) candidates &= ~(uint64_t(1) << (top - b0));
        for (; candidates != 0; candidates &= candidates - 1) {
          const int b = b0 + __builtin_ctzll(candidates);
          const double enough = clip && worst < 0 ? 0.0 : worst;
          if (!(block_max[b] + reach > enough)) continue;
          const double x = facet_block_max(blocks + b * block_floats, 1, n, w);
          worst = x > worst ? x : worst;
        }
      }
      return true;
    }
  }
  if (first > 0) {
    worst = facet_block_max(blocks, first, n, w);
    if (give_up(worst)) return false;
  }
  // The maxima per block into the memo (the doubles first, on the stack in chunks).
  constexpr int kChunk = 32;
  double chunk[kChunk];
  worst = -std::numeric_limits<double>::infinity();
  top = 0;
  for (int b0 = 0; b0 < n_blocks; b0 += kChunk) {
    const int nb = std::min(kChunk, n_blocks - b0);
    facet_block_maxima(blocks + b0 * block_floats, nb, n, w, chunk);
    for (int b = 0; b < nb; ++b) {
      block_max[b0 + b] = static_cast<float>(chunk[b]);
      if (chunk[b] > worst) {
        worst = chunk[b];
        top = b0 + b;
      }
    }
  }
  for (int j = 0; j < n; ++j) ref[j] = w[j];
  ref_norm = w_norm;
  valid = 1;
  return true;
}

}  // namespace

double StateSpace::log_likelihood(int s, const Measurement& m) const {
  return weighted(with_floor(evaluate(s, m, nullptr), m));
}

double StateSpace::log_likelihood(int s, const Measurement& m, LikelihoodMemo& memo) const {
  return weighted(with_floor(evaluate(s, m, &memo), m));
}

double StateSpace::evaluate(int s, const Measurement& m, LikelihoodMemo* memo) const {
  if (s == 0) return kNegInf;
  const auto never = [](double) { return false; };
  // Friction-cone violation: the largest facet value of the force direction (the sine of the
  // angle outside one facet) and its distance from the force cone's span.
  const double* ff = ff_.data() + static_cast<size_t>(ff_off_[s]) * force_dim_ * kFacetBlock;
  const double* fe = fe_.data() + static_cast<size_t>(fe_off_[s]) * force_dim_;
  const int force_blocks = ff_off_[s + 1] - ff_off_[s];
  double gate_off2 = 0, unused_worst = 0;
  facet_parts(static_cast<const double*>(nullptr), 0, fe, fe_off_[s + 1] - fe_off_[s], force_dim_,
              m.f_unit, gate_off2, unused_worst);
  double gate_worst;  // only max(gate_worst, 0) is used: clipped
  if (memo && force_blocks > 1) {
    double unit = 1;  // |f_unit|
    memo_block_max(ff, force_blocks, force_dim_, m.f_unit, 1.0, 0, true,
                   memo->force_max.data() + ff_off_[s],
                   memo->f_ref.data() + static_cast<size_t>(s) * force_dim_, unit,
                   memo->force_valid[s], memo->force_top[s], never, gate_worst);
  } else {
    gate_worst = facet_block_max(ff, force_blocks, force_dim_, m.f_unit);
  }
  const double gate_out = gate_worst > 0 ? gate_worst : 0;
  const double gate = std::sqrt(gate_off2 + gate_out * gate_out);  // facet_distance
  const float* f = f_.data() + static_cast<size_t>(f_off_[s]) * dim_ * kFacetBlock;
  const float* e = e_.data() + static_cast<size_t>(e_off_[s]) * dim_;
  const int facet_blocks = f_off_[s + 1] - f_off_[s];
  double off = 0, unused = 0;  // squared distance from the span
  facet_parts(static_cast<const float*>(nullptr), 0, e, e_off_[s + 1] - e_off_[s], dim_, m.v, off,
              unused);
  if (params_.measurement == MeasurementModel::kPaper) {
    const double worst = facet_block_max(f, facet_blocks, dim_, m.v);  // largest facet value
    const double outside = worst > 0 ? worst : 0;
    const double d2 = off + outside * outside;  // facet_distance squared
    if (gate > gate_sine_ + 1e-9) return kNegInf;
    return -std::sqrt(d2);  // no floor (m.log_floor -inf)
  }
  const double g = gate / params_.gate_width;
  // The log-likelihood before the outlier floor, given the largest facet value (non-increasing
  // in it).
  auto main_of = [&](double worst) {
    double main;
    if (params_.soft_membership) {
      // The cone's indicator blurred by the measurement's noise: Gaussian across the cone's
      // span (off), and Phi of the signed distance to the nearest facet inside it, so a wrench
      // on a facet is half as likely as one deep inside (half its noise lies outside).
      main = -0.5 * (off / m.sigma2 + g * g) +
             (facet_blocks > 0 ? log_normal_cdf(-worst / m.sqrt_sigma2) : 0.0);
    } else {
      const double outside = worst > 0 ? worst : 0;
      const double d2 = off + outside * outside;  // facet_distance squared
      main = -0.5 * (d2 / m.sigma2 + g * g);
    }
    if (params_.occam) {
      // Densities in scaled wrench units at radius rho = |z_s|.
      const int missing = dim_ - rank_[s];
      // The state's extent at this measurement's angular blur, interpolated on the grid.
      const double* ext = log_extent_.data() + static_cast<size_t>(s) * kBlurGrid;
      double extent = ext[0];
      if (m.extent_j >= 0) {
        const int j = m.extent_j;
        extent = ext[j] + (m.extent_x - j) * (ext[j + 1] - ext[j]);
      }
      main -= params_.occam_weight * (missing * m.occam_per_missing + (rank_[s] - 1) * m.log_rho) +
              extent_weight_ * extent;
    }
    return main;
  };
  const double floor = m.log_floor;
  // The first blocks' facets are spread over the sphere (spread_first): their maximum is a
  // lower bound of the maximum, so main_of(it) bounds main from above. A state that far below
  // the floor has log-likelihood exactly `floor` (floor + log1p(e^-60) rounds to floor for
  // |floor| > 1e-9), so the other blocks, most of the memory read, are not needed: the
  // result is the same to the last bit. Most of the states a step weighs at 10k particles are
  // such stragglers (landed by jumps through "no contact" in far CFs). Through the memo, the
  // block read first is the one with the largest bound: the same test on another lower bound.
  constexpr double kHopeless = 60;  // nats below the floor; margin over rounding included
  const auto hopeless = [&](double worst_lower) {
    return std::abs(floor) > 1e-9 && main_of(worst_lower) < floor - kHopeless;
  };
  const int first = facet_blocks < kBoundBlocks ? facet_blocks : kBoundBlocks;
  double worst;
  if (memo && facet_blocks > kBoundBlocks) {
    // Only max(worst, 0) matters unless soft_membership.
    if (!memo_block_max(f, facet_blocks, dim_, m.v, m.v_norm, first, !params_.soft_membership,
                        memo->facet_max.data() + f_off_[s],
                        memo->v_ref.data() + static_cast<size_t>(s) * dim_, memo->v_ref_norm[s],
                        memo->facet_valid[s], memo->facet_top[s], hopeless, worst))
      return kNegInf;  // the floor alone
  } else {
    worst = facet_block_max(f, first, dim_, m.v);
    if (facet_blocks > first) {
      if (hopeless(worst)) return kNegInf;  // the floor alone
      const double rest = facet_block_max(f + static_cast<size_t>(first) * dim_ * kFacetBlock,
                                          facet_blocks - first, dim_, m.v);
      worst = rest > worst ? rest : worst;
    }
  }
  return main_of(worst);
}

void LikelihoodMemo::allocate(const StateSpace& space) {
  const size_t n = static_cast<size_t>(space.n_states());
  facet_max.assign(static_cast<size_t>(space.facet_blocks_total()), 0.0f);
  force_max.assign(static_cast<size_t>(space.force_blocks_total()), 0.0f);
  v_ref.assign(n * space.wrench_dim(), 0.0);
  f_ref.assign(n * (space.wrench_dim() == 3 ? 2 : 3), 0.0);
  v_ref_norm.assign(n, 0.0);
  facet_valid.assign(n, 0);
  force_valid.assign(n, 0);
  facet_top.assign(n, 0);
  force_top.assign(n, 0);
}

void LikelihoodMemo::invalidate() {
  std::fill(facet_valid.begin(), facet_valid.end(), 0);
  std::fill(force_valid.begin(), force_valid.end(), 0);
}

size_t LikelihoodMemo::bytes() const {
  return (facet_max.capacity() + force_max.capacity()) * sizeof(float) +
         (v_ref.capacity() + f_ref.capacity() + v_ref_norm.capacity()) * sizeof(double) +
         (facet_valid.capacity() + force_valid.capacity()) * sizeof(uint8_t) +
         (facet_top.capacity() + force_top.capacity()) * sizeof(int32_t);
}

size_t LikelihoodMemo::bytes_for(const StateSpace& space) {
  const size_t n = static_cast<size_t>(space.n_states());
  const size_t blocks = static_cast<size_t>(space.facet_blocks_total()) + space.force_blocks_total();
  return blocks * sizeof(float) +
         n * (space.wrench_dim() + (space.wrench_dim() == 3 ? 2 : 3) + 1) * sizeof(double) +
         2 * n * (sizeof(uint8_t) + sizeof(int32_t));
}

size_t StateSpace::bytes() const {
  size_t b = sizeof(*this);
  for (const auto* v : {&cf_of_, &pose_of_, &cf_first_, &pn_offset_, &pose_nb_, &cn_offset_,
                        &cf_nb_, &f_off_, &e_off_, &ff_off_, &fe_off_, &rank_, &entry_offset_,
                        &entry_, &through_none_, &move_offset_, &mf_off_, &me_off_})
    b += v->capacity() * sizeof(int);
  b += (mf_.capacity() + me_.capacity() + landing_accept_.capacity()) * sizeof(float) +
       move_zero_.capacity();
  b += (f_.capacity() + e_.capacity()) * sizeof(float);
  for (const auto* v : {&ff_, &fe_, &log_extent_, &onset_p_}) b += v->capacity() * sizeof(double);
  return b;
}

}  // namespace cfid::filter
