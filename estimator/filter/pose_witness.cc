#include "estimator/filter/pose_witness.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "estimator/model/pose.h"

namespace cfid::filter {

namespace {

using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using RowMap3 = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
using ConstRowMap3 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
using RowMap6 = Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>;
using ConstRowMap6 = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>;

// The true pose lies within about half a sample spacing of its sample; a sample's 4 nearest
// neighbours sit at one and two spacings h (mean square 2.5 h^2 along a line), and an eighth
// of that, 0.31 h^2, is the variance of a pose spread over one cell and a little beyond.
constexpr double kSpreadOfNeighbours = 1.0 / 8;

Mat3 skew(const Vec3& v) {
  Mat3 s;
  s << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
  return s;
}

Vec3 log_rotation(const Mat3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Mat3 exp_rotation(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Mat3::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// B's pose as (position, rotation) from a model pose (model::pose_transform); false for a
// pose that is not one (a quaternion of norm 0, a value that is not finite).
bool pose_of(const model::Pose& pose, int dim, Vec3& p, Mat3& r) {
  if (!pose.allFinite()) return false;
  if (dim == 3 && !(pose.segment<4>(3).norm() > 1e-9)) return false;
  const Eigen::Isometry3d t = model::pose_transform(pose, dim);
  p = t.translation();
  r = t.linear();
  return true;
}

}  // namespace

PoseWitness::PoseWitness(const model::Model& model, const FilterParams& params)
    : enabled_(params.motion_witness != MotionWitness::kOff), planar_(model.task.dim == 2),
      radius_(model::body_radius(model.task)) {
  if (!enabled_) return;
  const double sp = params.motion_position_sigma, sr = params.motion_rotation_sigma;
  sensor_.diagonal() << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  const bool position = params.motion_witness == MotionWitness::kPose;
  for (int k = 0; k < 6; ++k) scored_[k] = k < 3 ? position : true;
  if (planar_) scored_[2] = scored_[3] = scored_[4] = false;
  // The arm noise's density at 0 in the dimensions a measurement scores.
  double log_det_arm = 0;
  for (int k = 0; k < 6; ++k)
    if (scored_[k]) log_det_arm += std::log(sensor_(k, k));
  floor_ = std::log(params.motion_outlier) - 0.5 * log_det_arm;
  // State numbering as StateSpace's: 0 "no contact", then the CFs' pose samples in order.
  size_t n = 1;
  for (const auto& cf : model.cfs) n += cf.poses.size();
  pose_p_.assign(3 * n, 0);
  pose_r_.assign(9 * n, 0);
  spread_.assign(36 * n, 0);
  spacing_.assign(n, 0);
  posed_.assign(n, 0);
  size_t s = 1;
  for (const auto& cf : model.cfs) {
    for (const auto& sample : cf.poses) {
      Vec3 p;
      Mat3 r;
      if (!pose_of(sample.pose, model.task.dim, p, r)) {
        ++s;  // never scored: the motion says nothing of a state without a pose
        continue;
      }
      posed_[s] = 1;
      Eigen::Map<Vec3> p_out(&pose_p_[3 * s]);
      RowMap3 r_out(&pose_r_[9 * s]);
      p_out = p;
      r_out = r;
      Mat6 spread = Mat6::Zero();
      double sum_sq = 0;
      for (const int k : sample.neighbours) {
        const double dist = model::pose_distance(model.task, radius_, sample.pose, cf.poses[k].pose);
        sum_sq += dist * dist;
        Vec3 pk;
        Mat3 rk;
        if (!pose_of(cf.poses[k].pose, model.task.dim, pk, rk)) continue;
        Vec6 d;
        d << pk - p, log_rotation(rk * r.transpose());
        spread += d * d.transpose();
      }
      if (!sample.neighbours.empty()) {
        spread *= kSpreadOfNeighbours / static_cast<double>(sample.neighbours.size());
        spacing_[s] = std::sqrt(sum_sq / static_cast<double>(sample.neighbours.size()));
      }
      RowMap6 spread_out(&spread_[36 * s]);
      spread_out = spread;
      ++s;
    }
  }
}

void PoseWitness::prepare(const MotionSample& sample, const PoseMeasurement* previous,
                          PoseMeasurement& m) const {
  m.p = sample.p;
  if (planar_) {
    // The yaw of the rotation (the base's z is the task plane's normal).
    const Mat3 r = sample.q.toRotationMatrix();
    m.r = Eigen::AngleAxisd(std::atan2(r(1, 0), r(0, 0)), Vec3::UnitZ()).toRotationMatrix();
  } else {
    m.r = sample.q.toRotationMatrix();
  }
  m.moved = std::numeric_limits<double>::infinity();
  if (previous != nullptr) {
    const double angle = Eigen::AngleAxisd(m.r * previous->r.transpose()).angle();
    m.moved = std::hypot((m.p - previous->p).norm(), radius_ * angle);
  }
}

void PoseWitness::widen(int state, AnchorBelief& belief) const {
  if (!posed_[state]) return;
  const Eigen::Map<const Vec3> p(&pose_p_[3 * state]);
  const ConstRowMap3 ra(belief.r);
  Mat6 j = Mat6::Zero();
  j.topLeftCorner<3, 3>() = ra;
  j.topRightCorner<3, 3>() = skew(ra * p) * ra;
  j.bottomRightCorner<3, 3>() = ra;
  RowMap6 cov(belief.cov);
  cov += j * ConstRowMap6(&spread_[36 * state]) * j.transpose();
}

void PoseWitness::enter(int from, int to, AnchorBelief& belief) const {
  if (!belief.known || from == to) return;
  if (from != 0) widen(from, belief);
  widen(to, belief);
}

void PoseWitness::leave(const int* states, int count, const double* weights,
                        const AnchorBelief* beliefs, AnchorBelief& out) const {
  int best = -1;
  double total = 0;
  for (int k = 0; k < count; ++k) {
    const int s = states[k];
    if (!beliefs[s].known || !(weights[s] > 0)) continue;
    total += weights[s];
    if (best < 0 || weights[s] > weights[best]) best = s;
  }
  out.known = false;
  if (best < 0) return;
  const Vec3 a0(beliefs[best].a[0], beliefs[best].a[1], beliefs[best].a[2]);
  const Mat3 r0 = ConstRowMap3(beliefs[best].r);
  Vec6 mean = Vec6::Zero();
  Mat6 second = Mat6::Zero();
  for (int k = 0; k < count; ++k) {
    const int s = states[k];
    if (!beliefs[s].known || !(weights[s] > 0)) continue;
    AnchorBelief b = beliefs[s];
    widen(s, b);
    Vec6 d;
    d << Vec3(b.a[0], b.a[1], b.a[2]) - a0, log_rotation(ConstRowMap3(b.r) * r0.transpose());
    const double w = weights[s] / total;
    mean += w * d;
    second += w * (ConstRowMap6(b.cov) + d * d.transpose());
  }
  Eigen::Map<Vec3> a_out(out.a);
  RowMap3 r_out(out.r);
  RowMap6 cov_out(out.cov);
  a_out = a0 + mean.head<3>();
  r_out = exp_rotation(mean.tail<3>()) * r0;
  cov_out = second - mean * mean.transpose();
  out.known = true;
}

double PoseWitness::update(int state, const PoseMeasurement& m, const AnchorBelief& prior,
                           AnchorBelief& post) const {
  if (!posed_[state]) {
    if (&post != &prior) post = prior;
    return 0;
  }
  const Eigen::Map<const Vec3> p(&pose_p_[3 * state]);
  const ConstRowMap3 rp(&pose_r_[9 * state]);
  const ConstRowMap6 spread(&spread_[36 * state]);
  // Residual r = (X - a - R_A p, log(R_B (R_A R_p)^T)) ~ r0 - H (da, dw),
  // H = [I, -[R_A p]x; 0, I]; the pose spread is in A's frame, so rotated by R_A.
  // The share of the spread this measurement sees: B moved `moved` since the last one, against
  // the samples' spacing.
  auto noise = [&](const Mat3& ra, double share) {
    Mat6 g = Mat6::Zero();
    g.topLeftCorner<3, 3>() = ra;
    g.bottomRightCorner<3, 3>() = ra;
    return share > 0 ? Mat6(share * (g * spread * g.transpose()) + sensor_) : sensor_;
  };
  const double spacing = spacing_[state];
  const double share =
      spacing > 0 ? std::min(1.0, (m.moved / spacing) * (m.moved / spacing)) : 0.0;
  if (!prior.known) {
    const Mat3 ra = m.r * rp.transpose();
    const Vec3 a = m.p - ra * p;
    // T_A = T_B P_s^-1, with the arm's noise: H^-1 N H^-T, H^-1 = [I, [R_A p]x; 0, I]. The
    // state's own offset is in it and stays while the state is kept (enter() adds the spread).
    Mat6 h_inv = Mat6::Identity();
    h_inv.topRightCorner<3, 3>() = skew(ra * p);
    Eigen::Map<Vec3> a_out(post.a);
    RowMap3 r_out(post.r);
    RowMap6 cov_out(post.cov);
    a_out = a;
    r_out = ra;
    cov_out = h_inv * noise(ra, 0.0) * h_inv.transpose();
    post.known = true;
    return 0;
  }
  const Vec3 a(prior.a[0], prior.a[1], prior.a[2]);
  const Mat3 ra = ConstRowMap3(prior.r);
  const Mat6 cov = ConstRowMap6(prior.cov);
  const Vec3 arm = ra * p;
  Vec6 r0;
  r0 << m.p - a - arm, log_rotation(m.r * (ra * rp).transpose());
  Mat6 h = Mat6::Identity();
  h.topRightCorner<3, 3>() = -skew(arm);
  const Mat6 ph = cov * h.transpose();
  Mat6 s = h * ph + noise(ra, share);
  // Dimensions out of the score and the update: in the plane z, roll and pitch (the plane's
  // motion says nothing of them beyond what the anchor fixed); with rotation only, position.
  for (int k = 0; k < 6; ++k) {
    if (!scored_[k]) {
      r0[k] = 0;
      s.row(k).setZero();
      s.col(k).setZero();
      s(k, k) = 1;
    }
  }
  const Eigen::LDLT<Mat6> ldlt(s);
  const Vec6 sr = ldlt.solve(r0);
  const double chi2 = r0.dot(sr);
  double log_det = 0;
  const auto d = ldlt.vectorD();
  for (int k = 0; k < 6; ++k) log_det += std::log(d[k]);
  // log(N(r0; S) + motion_outlier * N(0; arm noise)): the floor is one density for every
  // state, so that a state whose fit fails is not kept for the precision of its samples.
  const double main = -0.5 * (log_det + chi2);
  const double floor = floor_;
  const double ll = main > floor ? main + std::log1p(std::exp(floor - main))
                                 : floor + std::log1p(std::exp(main - floor));
  if (&post != &prior) post = prior;
  if (main < floor) return ll;  // an outlier: T_A's belief stays as it was
  Mat6 k = ph * ldlt.solve(Mat6::Identity());
  for (int j = 0; j < 6; ++j)
    if (!scored_[j]) k.col(j).setZero();
  const Vec6 delta = k * r0;
  Eigen::Map<Vec3> a_out(post.a);
  RowMap3 r_out(post.r);
  RowMap6 cov_out(post.cov);
  a_out = a + delta.head<3>();
  r_out = exp_rotation(delta.tail<3>()) * ra;
  const Mat6 updated = (Mat6::Identity() - k * h) * cov;
  cov_out = 0.5 * (updated + updated.transpose());
  return ll;
}

size_t PoseWitness::bytes() const { return bytes_for(n_states()); }

}  // namespace cfid::filter
