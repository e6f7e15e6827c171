// The filter's discrete state space and its system and measurement models, as plain tables
// derived once from a `const Model&` (Pinocchio style: the Model stays untouched; this is the
// filter's constant data, the particles live in the workspace).
//
// States: 0 is "no contact"; then, CF by CF, one state per pose sample (the hybrid state
// (CF, pose)), or one state per CF with `use_resulting_cone`.
//
// System model (paper eq. 10), per in-contact step, from a CF state s of CF c:
//   p_stay:          stay in c; with pose_move, step to a uniform PoseSample::neighbours entry
//   p_neighbour:     a uniform graph neighbour c' of c (stay if none), at the pose of c'
//                    nearest s's pose (neighbour_pose: nearest; B's pose is continuous through
//                    a contact change), or at a uniform pose of c' (neighbour_pose: uniform)
//   p_through_none:  contact lost and regained between samples: a uniform CF, at its pose
//                    nearest s's pose (through_none_pose: nearest: B cannot move far within
//                    one sample) or at a uniform pose (through_none_pose: uniform); of it,
//                    p_relocate goes to a uniform CF and pose whatever through_none_pose says
//                    (the filter's own loss of track)
// and from "no contact" (contact onset) to a CF weighted onset_multi_contact^(k - 1), k its
// principal contacts (shipped 1: uniform), at a uniform pose in it. Below
// force_threshold the state is "no contact" with certainty, so those steps reset the belief to
// "no contact".
//
// Measurement model, log p(z | s) for an in-contact z (section V-C):
//   paper:        -d(z, cone_s) when z's force lies in the friction (force) cone of s, else -inf
//                 (eq. 12), d the Euclidean wrench distance.
//   noise_aware:  d_s is the distance with forces divided by sigma_force and torques by
//                 sigma_t = sigma_torque (or sigma_force * characteristic_length), widened by
//                 the grip's position uncertainty at grip_force (filter_params.h); normalised
//                 by the wrench magnitude, r^2 = d_s^2 / sigma_eff^2 with sigma_eff^2 = 1 +
//                 (relative_error^2 + grip_sigma_rotation^2) |z_s|^2; the friction
//                 cone as a soft gate g = (sine of the angle outside it) / gate_width;
//                 log p = log(exp(-(r^2 + g^2) / 2) / Z_s + outlier_probability / Z_0).
//                 With `occam`, Z_s normalises the likelihood into a density over the state's
//                 cone (scaled coordinates): Gaussian across the cone's span, sqrt(2 pi)
//                 sigma_eff per missing dimension, uniform over the cone's slice at radius
//                 |z_s| inside its span (solid-angle
//                 fraction Omega_s by Monte Carlo at start); Z_0 is the uniform density over
//                 the whole sphere of radius |z_s|. Without `occam`, Z = 1.
// Distances use the cones' facet form (facet_kernels.h facet_distance), stored in SIMD blocks
// (facet_kernels.h kFacetBlock; facets in float, force cones in double). noise_aware reads a
// state's first blocks (facets spread over the sphere) and stops when their bound puts the
// state 60 nats under the outlier floor, where its value is the floor to the last bit: the
// same values as reading every facet, less memory.
// Through a LikelihoodMemo (the particle filter's), a state evaluated before reads its memo
// and only the blocks that can hold the maximum: again the same values to the last bit.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/wrench.h"
#include "estimator/filter/facet_kernels.h"
#include "estimator/filter/filter_params.h"
#include "estimator/model/model.h"

namespace cfid::filter {

// One measurement prepared for the likelihoods of many states (no allocation).
struct Measurement {
  double v[6] = {0, 0, 0, 0, 0, 0};  // the wrench in the measurement's coordinates
  double f_unit[3] = {0, 0, 0};      // force direction
  double force_norm = 0;             // |f| in N
  double v_norm = 0;
  // The noise-aware likelihood's terms that depend on the measurement only (prepare() computes
  // them once, not once per state).
  double sigma2 = 1, sqrt_sigma2 = 1;  // sigma_eff^2 (model and grip error), and its root
  double log_floor = 0;                // the outlier floor, with its Occam term (-inf: paper)
  double occam_per_missing = 0;        // Occam: per dimension missing from a cone's span
  double log_rho = 0;                  // Occam: log max(|z_s|, 1), per dimension of the span
  double extent_x = 0;                 // Occam: the blur's position on the extent grid
  int extent_j = -1;                   //        its cell (-1: no grid, the first extent)
};

class StateSpace;

// What a sequence of likelihood evaluations remembers of each state's facet tables, so that
// the next evaluation reads a few cache lines instead of the whole table (the particle
// filter's workspace holds one; log_likelihood writes it, nothing else does).
//
// At a full read of a state's table (facets, or force-cone facets) the memo keeps each block's
// largest facet value at that measurement v_ref. Facet rows are unit vectors, so at v a
// block's largest value is at most its value at v_ref plus |v - v_ref|: a later evaluation
// reads the block with the largest bound first and then only the blocks whose bound can still
// reach the maximum (or 0, where only max(maximum, 0) matters). The maximum, and so the
// likelihood, is the one a full read gives, to the last bit; the bound's slack (1e-6
// relative) covers the float tables and the memo's float maxima. A memo farther than
// kRadius |v_ref| from v is read afresh.
struct LikelihoodMemo {
  static constexpr double kRadius = 0.1;
  std::vector<float> facet_max, force_max;  // per block, at the StateSpace's block offsets
  std::vector<double> v_ref, f_ref;         // per state: the reference v (dim) and force direction
  std::vector<double> v_ref_norm;           // per state: |v_ref|
  std::vector<uint8_t> facet_valid, force_valid;  // per state
  std::vector<int32_t> facet_top, force_top;      // per state: the block with the largest maximum

  void allocate(const StateSpace& space);
  void invalidate();  // forget every state (the next evaluations read in full)
  size_t bytes() const;
  static size_t bytes_for(const StateSpace& space);
};


class StateSpace {
 public:
  // log_likelihood's shortcut reads this many blocks of a state's facets first (their facets
  // spread over the sphere); states with more blocks use the memo.
  static constexpr int kBoundBlocks = 2;
  // Motion gate: sides of a sticking contact's friction polygon (dim 3), and the share of a
  // move's largest point motion above which a contact counts as separating or slipping.
  static constexpr int kMotionConeSides = 8;
  static constexpr double kMotionThreshold = 0.2;

  // Throws cfid::InputError when the params do not fit the model (a CF without poses or
  // cones, cone matrices of the wrong size, a neighbour index out of range).
  StateSpace(const model::Model& model, const FilterParams& params);

  int n_states() const { return static_cast<int>(cf_of_.size()); }
  int n_cf() const { return n_cf_; }
  int wrench_dim() const { return dim_; }
  int cf_of(int state) const { return cf_of_[state]; }  // -1 for "no contact"
  int pose_of(int state) const { return pose_of_[state]; }
  int first_state(int cf) const { return cf_first_[cf]; }
  int n_poses(int cf) const { return cf_first_[cf + 1] - cf_first_[cf]; }
  int state_of(int cf, int pose) const { return cf_first_[cf] + pose; }
  const int* pose_neighbours(int state, int& count) const {
    count = pn_offset_[state + 1] - pn_offset_[state];
    return pose_nb_.data() + pn_offset_[state];
  }
  const int* cf_neighbours(int cf, int& count) const {
    count = cn_offset_[cf + 1] - cn_offset_[cf];
    return cf_nb_.data() + cn_offset_[cf];
  }
  // The state a particle in `state` lands on when it moves to the k-th graph neighbour of its
  // CF (cf_neighbours order): that CF's pose nearest its own pose with neighbour_pose:
  // nearest; -1 with uniform (draw a uniform pose of the new CF).
  int entry_state(int state, int k) const {
    if (!nearest_entry_) return -1;
    if (!through_none_.empty())
      return through_none_[static_cast<size_t>(state) * n_cf_ + cf_nb_[cn_offset_[cf_of_[state]] + k]];
    return entry_[static_cast<size_t>(entry_offset_[state]) + k];
  }
  // The state a particle in `state` (a CF state) lands on when it loses and regains contact
  // into CF `cf`: that CF's pose nearest its own with through_none_pose: nearest; -1 with
  // uniform (draw a uniform pose of `cf`).
  // The probability that a move into CF `cf` from `state`, landing on through_none_state(state,
  // cf), is taken: exp(-(d / landing_distance)^2 / 2) of the landing's pose distance d (1
  // without landing_distance).
  double landing_accept(int state, int cf) const {
    return landing_accept_.empty() ? 1.0 : landing_accept_[static_cast<size_t>(state) * n_cf_ + cf];
  }
  // Motion gate (filter_params.h motion_gate): the probability that `state`'s k-th move is
  // taken when the last in-contact wrench was `m`. Moves are numbered as the walk's: the pose
  // neighbours first (pose_neighbours order), then the graph moves (cf_neighbours order,
  // landing on entry_state). 1 without the gate.
  double gate(int state, int k, const Measurement& m) const;
  bool gated() const { return !move_offset_.empty(); }
  int through_none_state(int state, int cf) const {
    return through_none_.empty() ? -1 : through_none_[static_cast<size_t>(state) * n_cf_ + cf];
  }
  // Contact onset: the probability that a particle leaving "no contact" lands in CF `cf`
  // (onset_multi_contact^(k - 1) normalised, k the CF's principal contacts).
  double onset_probability(int cf) const {
    return onset_p_.empty() ? 1.0 / n_cf_ : onset_p_[cf];
  }
  bool uniform_onset() const { return onset_p_.empty(); }
  double force_threshold() const { return force_threshold_; }
  const FilterParams& params() const { return params_; }

  // The weight of one sample's log-likelihood: its share of a reference step
  // (filter_params.h step_share; 1 at 1 kHz). log_likelihood returns the weighted value;
  // log_likelihood_main and with_floor the unweighted terms, to be weighted by the caller
  // (the likelihood itself: its power evidence_weight()).
  double evidence_weight() const { return evidence_weight_; }
  double weighted(double log_likelihood) const {
    return evidence_weight_ == 1.0 ? log_likelihood : evidence_weight_ * log_likelihood;
  }

  // False for a sample with a NaN or infinite component.
  // input_problem(z, params()) == kNone (filter.h).
  bool valid(const Wrench& z) const;
  bool in_contact(const Wrench& z) const;
  void prepare(const Wrench& z, Measurement& m) const;
  // log p(z | state) for an in-contact measurement, weighted (evidence_weight); -inf for "no
  // contact".
  double log_likelihood(int state, const Measurement& m) const;
  // The same value, to the last bit, reading and updating `memo` (allocated for this space).
  double log_likelihood(int state, const Measurement& m, LikelihoodMemo& memo) const;
  // The likelihood's term above the outlier floor: log_likelihood = with_floor(main, m), main
  // -inf where only the floor remains (no contact, outside the paper model's gate, or the
  // state 60 nats under the floor). The filter adds the floor to the likelihoods themselves:
  // exp(main - c) + exp(floor - c), one exp per state.
  double log_likelihood_main(int state, const Measurement& m, LikelihoodMemo& memo) const {
    return evaluate(state, m, &memo);
  }
  static double with_floor(double main, const Measurement& m) {
    const double floor = m.log_floor;
    const double hi = main > floor ? main : floor;
    const double lo = main > floor ? floor : main;
    return hi == -std::numeric_limits<double>::infinity() ? hi : hi + std::log1p(std::exp(lo - hi));
  }
  int facet_blocks_total() const { return f_off_.back(); }
  int force_blocks_total() const { return ff_off_.back(); }

  // Hints the cache to fetch the tables log_likelihood(state, .) reads (the facet blocks, the
  // force cone): on the 3D models the tables live in L3 and the likelihoods wait on them.
  void prefetch(int state) const {
    const size_t block_floats = static_cast<size_t>(dim_) * kFacetBlock;
    // Offsets, not pointers, so that nothing points past the end of a table.
    const char* f = reinterpret_cast<const char*>(f_.data() + f_off_[state] * block_floats);
    const size_t f_bytes = (f_off_[state + 1] - f_off_[state]) * block_floats * sizeof(float);
    for (size_t off = 0; off < f_bytes; off += 64) __builtin_prefetch(f + off);
    const size_t force_block = static_cast<size_t>(force_dim_) * kFacetBlock;
    const char* ff = reinterpret_cast<const char*>(ff_.data() + ff_off_[state] * force_block);
    const size_t ff_bytes = (ff_off_[state + 1] - ff_off_[state]) * force_block * sizeof(double);
    for (size_t off = 0; off < ff_bytes; off += 64) __builtin_prefetch(ff + off);
  }

  // With a memo: a state the memo knows reads its memo and (most likely) its largest blocks;
  // others read their tables in full.
  void prefetch(int state, const LikelihoodMemo& memo) const {
    const bool facets_known =
        memo.facet_valid[state] && f_off_[state + 1] - f_off_[state] > kBoundBlocks;
    const bool force_known = memo.force_valid[state] && ff_off_[state + 1] - ff_off_[state] > 1;
    if (!facets_known || !force_known) {
      prefetch(state);
    }
    if (facets_known) {
      const char* b = reinterpret_cast<const char*>(memo.facet_max.data() + f_off_[state]);
      const size_t bytes = (f_off_[state + 1] - f_off_[state]) * sizeof(float);
      for (size_t off = 0; off < bytes; off += 64) __builtin_prefetch(b + off);
      __builtin_prefetch(memo.v_ref.data() + static_cast<size_t>(state) * dim_);
      const size_t block_floats = static_cast<size_t>(dim_) * kFacetBlock;
      const char* top = reinterpret_cast<const char*>(
          f_.data() + (f_off_[state] + memo.facet_top[state]) * block_floats);
      for (size_t off = 0; off < block_floats * sizeof(float); off += 64)
        __builtin_prefetch(top + off);
    }
    if (force_known) {
      const char* b = reinterpret_cast<const char*>(memo.force_max.data() + ff_off_[state]);
      const size_t bytes = (ff_off_[state + 1] - ff_off_[state]) * sizeof(float);
      for (size_t off = 0; off < bytes; off += 64) __builtin_prefetch(b + off);
      const size_t block_floats = static_cast<size_t>(force_dim_) * kFacetBlock;
      const char* top = reinterpret_cast<const char*>(
          ff_.data() + (ff_off_[state] + memo.force_top[state]) * block_floats);
      for (size_t off = 0; off < block_floats * sizeof(double); off += 64)
        __builtin_prefetch(top + off);
    }
  }

  // Bytes held by the tables.
  size_t bytes() const;

 private:
  double evaluate(int state, const Measurement& m, LikelihoodMemo* memo) const;  // main

  // The constructor's steps, in this order; set_measurement_scales returns the measurement's
  // coordinate scales.
  Eigen::VectorXd set_measurement_scales();
  void lay_out_states(const model::Model& model);
  void set_onset(const model::Model& model);
  void link_graph(const model::Model& model);
  void link_landings(const model::Model& model);
  void build_motion_gate(const model::Model& model, const Eigen::VectorXd& scale);
  void build_cones(const model::Model& model, const Eigen::VectorXd& scale);
  void shrink_tables();
  int nearest_state(const model::Model& model, double radius, int s, int to) const;

  FilterParams params_;  // per-step constants per sample (per_sample_constants)
  double evidence_weight_ = 1;
  int n_cf_ = 0;
  int dim_ = 3;        // wrench dimension: 3 (fx, fy, tz) or 6
  int force_dim_ = 2;  // 2 or 3
  double force_threshold_ = 1;
  double scale_[6] = {1, 1, 1, 1, 1, 1};
  double gate_sine_ = 0;  // paper: sine of friction_cone_margin
  double extent_weight_ = 0;  // occam_extent_weight, resolved
  double wrench_error_ = 0;  // hypot(relative_error, grip_sigma_rotation): error per |z_s|
  std::vector<int> cf_of_, pose_of_, cf_first_;
  std::vector<int> pn_offset_, pose_nb_;  // pose neighbours as state indices
  std::vector<int> cn_offset_, cf_nb_;
  bool nearest_entry_ = false;             // neighbour_pose: nearest
  std::vector<int> entry_offset_, entry_;  // per state, per graph neighbour: nearest pose state
                                           // (only when through_none_ is not built)
  std::vector<int> through_none_;          // per state, per CF: nearest pose state (or empty)
  std::vector<double> onset_p_;            // per CF: the onset probability (empty: uniform)
  std::vector<float> landing_accept_;      // per state, per CF (with landing_distance)
  // Motion gate: per state, its moves from move_offset_[state]; per move its motion cone in the
  // measurement's coordinates, facets in blocks (mf_off_ counts blocks) and complement rows
  // (me_off_ counts rows), and whether the cone is {0} (every contact separates).
  std::vector<int> move_offset_, mf_off_, me_off_;
  std::vector<float> mf_, me_;
  std::vector<uint8_t> move_zero_;
  // Per state: facets and force-cone facets in blocks of kFacetBlock (facet_kernels.h; f_off_ and
  // ff_off_ count blocks), complement rows of both (dim_ / force_dim_ numbers each; e_off_ and
  // fe_off_ count rows).
  std::vector<int> f_off_, e_off_, ff_off_, fe_off_;
  std::vector<float> f_, e_;    // float: the hot loop's memory traffic
  std::vector<double> ff_, fe_;
  // Occam factor per state: log(Omega_s(blur) * area of the unit sphere in its span) on a
  // grid of kBlurGrid angular blurs blur_lo_ + j blur_step_, and the rank.
  static constexpr int kBlurGrid = 6;
  double blur_lo_ = 0, blur_step_ = 0;
  std::vector<double> log_extent_;
  std::vector<int> rank_;
  double log_sphere_full_ = 0;  // log area of the unit sphere in dim_ dimensions
};

}  // namespace cfid::filter
