// The pose walk inside a simulated demonstration: in each CF stay (a Visit) B's pose random-walks
// through neighbouring pose samples (PoseSample::neighbours), holding each for a while; each
// key pose gets a unit-force direction drawn from its cone, every principal contact carrying a
// share of the load. With approach_share, the walk ends on the pose nearest the next CF.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "estimator/model/model.h"
#include "estimator/simulate/sim_params.h"
#include "estimator/simulate/sim_rng.h"

namespace cfid::simulate {

// s in [0, 1] eased (clamped outside): 3 s^2 - 2 s^3.
double smoothstep(double s);

// Force part of a model-layout wrench: (fx, fy) in dim 2, (fx, fy, fz) in dim 3.
double force_norm(const Eigen::VectorXd& w);

struct PoseKey {
  int pose = 0;
  double t = 0;  // becomes current at t; blending to the next key ends at the next key's t
  Eigen::VectorXd u;    // unit-force direction
};

// One stay in a CF: its pose walk covers [t_begin, t_end] (blends with neighbours included).
struct Visit {
  int cf = 0;
  double t_begin = 0, t_end = 0;
  double level = 0;          // N
  std::vector<PoseKey> keys;
};

// A maximal run of CFs between gaps: ramp up, visits with blends, ramp down.
struct Period {
  double t_begin = 0, t_end = 0;
  double phase = 0;           // of the slow force modulation
  std::vector<Visit> visits;
  std::vector<double> blend_begin;  // per visit boundary k -> k+1
};

class Walker {
 public:
  Walker(const model::Model& model, const SimParams& params, SimRng& rng)
      : model_(model), params_(params), rng_(rng), attribution_(model.n_cf()) {}

  // Fills visit.keys from t_begin to t_end, starting near `previous` (or anywhere when null).
  // With a next CF (>= 0) and approach_share > 0, the last approach_share of the time before
  // t_switch walks the shortest way to the pose nearest the next CF's poses.
  void walk(Visit& visit, const model::Pose* previous, int next_cf, double t_switch);

 private:
  const std::vector<int>& attribution(int cf, int pose);
  int meeting_pose(int cf, int next) const;
  std::vector<int> path_to(int cf, int from, int to) const;

  const model::Model& model_;
  const SimParams& params_;
  SimRng& rng_;
  std::vector<std::vector<std::vector<int>>> attribution_;
};

// Direction of a visit at time t, with the current pose and the pose being blended to.
Eigen::VectorXd direction_at(const Visit& v, double t, const SimParams& params, int& pose,
                             int& blend_to);

}  // namespace cfid::simulate
