// What an executor checks while it follows a plan: per step, the CF and its guard, the CF's
// resulting cone in facet form (model.h: { w : F w <= 0, E w = 0 }), and whether a measured
// wrench is inside it, with a margin.
//
// Units. Forces and torques are compared in units of their own (GuardUnits: the wrench is
// taken as (f / force, tau / torque)), so that a distance means the same along a force and a
// torque; the default (1 N, 1 N m) is the numbers as written, an executor would give its
// sensor's noise (the estimator's filter.sigma_force, sigma_torque: margins in sigmas).
//
// Margin. In the guard's coordinates (dim 3: (fx, fy, tz); dim 6: (f, tau)) in those units,
// with f = max_i F_i w (the worst facet, F's rows unit normals in the scaled coordinates),
// o = |E w| (the distance from the cone's span) and d = sqrt(o^2 + max(0, f)^2) (a lower
// bound of the Euclidean distance to the cone, exact when one facet is violated and the foot
// of the perpendicular lies on it; the estimator's likelihood uses the same distance,
// estimator/filter/facet_kernels.h):
//   margin = tolerance - d      when d > 0  (outside the exact cone)
//   margin = tolerance - f      when d == 0 (inside: -f is the exact distance to the nearest
//                                            facet plane, so to the cone's relative boundary;
//                                            +inf for a cone without facets)
// and the wrench is inside the guard when margin >= 0. The margin is continuous across the
// cone's boundary. A cone of lower dimension than the wrench space (a point contact's, say)
// contains no noisy wrench exactly: `tolerance` (>= 0, the sensor's noise in the same units)
// is how far off the cone a wrench may be and still count as inside.
//
// Guards come from the plan file when it carries them inline, else from the model named by
// the plan's hash (`facets_in_model: true`, or a plan written without guards). Checks do not
// allocate: the cones are copied into flat row-major arrays once, at construction.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "common/wrench.h"
#include "estimator/model/model.h"
#include "plan/plan_file.h"

namespace cfid::plan {

struct GuardCheck {
  bool inside = false;       // margin >= 0
  double margin = 0;         // see above; wrench units
  double worst_facet = 0;    // f = max_i F_i w; -inf without facets
  int worst_facet_index = -1;
  double off_span = 0;       // o = |E w|
};

// The units a guard measures forces and torques in (both > 0).
struct GuardUnits {
  double force = 1;   // N
  double torque = 1;  // N m
};

// One cone in facet form, stored flat.
class GuardCone {
 public:
  GuardCone() = default;
  // `facets` k x dim, `complement` e x dim (either may have no rows), in N and N m. In the
  // scaled coordinates facet rows are normalised to unit length, complement rows
  // orthonormalised (a plan's %.6g numbers are unit and orthonormal only to 1e-6 anyway).
  // @throw cfid::InputError naming `where`: dim not 3 or 6, a column count other than dim,
  //        NaN or infinite entries, a zero facet row, complement rows that are linearly
  //        dependent, units that are not finite and > 0.
  GuardCone(const Eigen::MatrixXd& facets, const Eigen::MatrixXd& complement, int dim,
            const std::string& where, const GuardUnits& units = GuardUnits{});

  int dim() const { return dim_; }
  int n_facets() const { return n_facets_; }
  int n_complement() const { return n_complement_; }
  int rank() const { return dim_ - n_complement_; }  // the dimension of the cone's span

  // `w`: dim() numbers in the guard's coordinates, N and N m (the units are applied here);
  // tolerance and margin in the guard's units. Allocation-free.
  // @throw cfid::InputError a NaN or infinite component, a tolerance that is negative or not
  //        finite, a cone that was default-constructed (dim 0).
  GuardCheck check(const double* w, double tolerance = 0) const;
  // @throw cfid::InputError also when w.size() != dim().
  GuardCheck check(const Eigen::Ref<const Eigen::VectorXd>& w, double tolerance = 0) const;

 private:
  int dim_ = 0, n_facets_ = 0, n_complement_ = 0;
  double inv_unit_[6] = {1, 1, 1, 1, 1, 1};  // per coordinate
  std::vector<double> facets_, complement_;  // row-major, scaled coordinates
};

// The measured 6-component wrench (fx fy fz tx ty tz) in a guard's coordinates: dim 6 as it
// is, dim 3 (a planar task) (fx, fy, tz). `out` holds dim numbers.
// @throw cfid::InputError dim not 3 or 6.
void to_guard_coordinates(const Wrench& w, int dim, double out[6]);

struct StepGuard {
  std::string cf;       // the step's CF (canonical name)
  int cf_index = -1;    // its index in the model, -1 when the guard came from the plan alone
  bool from_model = false;  // the cone was read from the model, not the plan file
  GuardCone cone;
};

// Every step's guard of a plan.
class PlanGuards {
 public:
  // Inline guards from the plan; a step whose guard is not inline needs `model`. With a
  // model, the plan must name it (its hash) and each step's CF must be one of its CFs.
  // @throw cfid::InputError naming the step: a model whose hash or task is not the plan's, a
  //        step without an inline guard and no model given, a CF the model does not know, a
  //        guard whose cf_index is not the step's CF or whose dim is not the model's wrench
  //        dimension, guards of different dims, a malformed cone or units (GuardCone).
  explicit PlanGuards(const Plan& plan, const model::Model* model = nullptr,
                      const GuardUnits& units = GuardUnits{});

  int n_steps() const { return static_cast<int>(steps_.size()); }
  int dim() const { return dim_; }  // 0 for a plan without steps
  // @throw cfid::InputError step out of range.
  const StepGuard& step(int i) const;
  // Allocation-free. @throw cfid::InputError step out of range, as GuardCone::check.
  GuardCheck check(int step, const double* w, double tolerance = 0) const;
  // The measured 6-component wrench, mapped by to_guard_coordinates. Allocation-free.
  GuardCheck check(int step, const Wrench& w, double tolerance = 0) const;

 private:
  int dim_ = 0;
  std::vector<StepGuard> steps_;
};

}  // namespace cfid::plan
