// The robot's motion as a second witness beside the wrench (filter_params.h `motion`).
//
// The arm measures B's pose in its base frame, T_B. A state s of the filter says where B is in
// A's frame: its pose sample P_s. The two meet through A's pose in the base frame, T_A, which
// is a constant of the demonstration that nobody gives: T_B = T_A P_s. So each state carries
// a Gaussian belief over T_A (an extended Kalman filter on its tangent space: translation and
// a rotation vector applied on the left), which moves with the state's mass through the
// system model; a measurement T_B scores the state by how well T_A P_s predicts it and
// sharpens that state's belief over T_A. What this settles that the wrench cannot: a flush
// CF cannot tilt, so once one was held, the tilt of every later state is measured; a slide
// along a face is seen as the pose moving, so the pose sample (and with it the landing of
// the next contact change) follows B.
//
// A state entered from "no contact" before any T_A is known anchors T_A at its first
// measurement (every such state scores the same constant, so the first contact is decided
// by the wrench alone). Dim 2 is the planar case of the same model: poses are rotations
// about z, and the base frame's plane is A's up to T_A.
//
// Noise. The true pose lies near its state's sample, not on it: an offset of about the
// samples' spacing (the spread, from the sample's neighbours), which holds while B holds
// still and while the state is kept. So a measurement in the state that made the belief over
// T_A sees the arm's noise alone (motion_position_sigma / motion_rotation_sigma: the arm,
// the grip, the contacts' compliance) plus the spread in proportion to how far B moved since
// the last measurement; and a move to another state widens the belief by both states' spreads
// (the old offset leaves T_A, the new one enters). A still B then favours no state for the
// precision of its samples; a moving one is followed from sample to sample. A measurement that
// fits no better than motion_outlier counts as that floor and leaves the belief unchanged.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "common/motion.h"
#include "estimator/filter/filter_params.h"
#include "estimator/model/model.h"

namespace cfid::filter {

// A Gaussian over A's pose in the base frame: mean (a, R) and covariance over
// (da, dw) with a -> a + da, R -> exp(dw) R. known == false: nothing measured yet.
struct AnchorBelief {
  double a[3] = {0, 0, 0};
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  double cov[36] = {};                        // row-major 6 x 6
  bool known = false;
};

// One motion sample prepared for many states.
struct PoseMeasurement {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  double moved = 0;  // m: pose distance (task.h) from the previous measurement; inf: none
};

class PoseWitness {
 public:
  // Tables per state of the StateSpace numbering (state 0, "no contact", has none). A pose
  // sample that is not a pose (a quaternion of norm 0) is a state the motion never scores.
  PoseWitness(const model::Model& model, const FilterParams& params);

  bool enabled() const { return enabled_; }
  int n_states() const { return static_cast<int>(pose_p_.size() / 3); }
  // dim 2: B's pose is a rotation about the base z; the sample's other rotation is dropped.
  // `previous`: the last measurement of this contact (nullptr: none).
  void prepare(const MotionSample& sample, const PoseMeasurement* previous,
               PoseMeasurement& m) const;
  // `belief` came from state `from` (0: from the last contact, already widened by its
  // state's spread, see leave()) and now belongs to state `to`.
  void enter(int from, int to, AnchorBelief& belief) const;
  // The belief a contact leaves to the next one: the states' beliefs over A's pose (each
  // widened by its state's spread: the next contact's offset is a new one) as one Gaussian,
  // the mixture's by their weights (moment-matched on the tangent space at the heaviest).
  // `states` (count of them): the contact's last states; weights and beliefs per state index.
  void leave(const int* states, int count, const double* weights, const AnchorBelief* beliefs,
             AnchorBelief& out) const;
  // log p(m | state, prior) (up to a constant shared by all states), and the belief over
  // T_A after it in `post` (which may alias `prior`). An unknown prior scores 0 and anchors.
  double update(int state, const PoseMeasurement& m, const AnchorBelief& prior,
                AnchorBelief& post) const;
  size_t bytes() const;
  static size_t bytes_for(int n_states) {
    return static_cast<size_t>(n_states) * (49 * sizeof(double) + sizeof(uint8_t));
  }

 private:
  bool enabled_ = false;
  bool planar_ = false;
  bool scored_[6] = {true, true, true, true, true, true};  // (x, y, z, rotation) scored
  double radius_ = 1;  // task.h body_radius: weighs rotation in pose distances
  double floor_ = 0;  // log of the outlier density (motion_outlier at the arm's noise)
  Eigen::Matrix<double, 6, 6> sensor_ = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<double> pose_p_;  // per state: the sample's position in A's frame (3)
  std::vector<double> pose_r_;  // per state: its rotation, row-major (9)
  std::vector<double> spread_;  // per state: the true pose's spread around it, A's frame (36)
  std::vector<double> spacing_; // per state: RMS pose distance to its neighbours (m)
  std::vector<uint8_t> posed_;  // per state: its sample is a pose
  // Widens `belief` by state s's spread carried into T_A: J N J^T, J = H_s^-1 G.
  void widen(int state, AnchorBelief& belief) const;
};

}  // namespace cfid::filter
