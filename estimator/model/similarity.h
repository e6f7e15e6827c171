// Similarity between neighbouring contact formations (paper section IV).
//
// gamma_f (forces only, section IV-A): each CF's force directions on the unit circle (dim 2) or
// sphere (dim 3); gamma_f(j, i) = |F_j ∩ F_i| / |F_j ∪ F_i| (symmetric).
//   - A CF's force region is the UNION over its principal contacts of each contact's resulting
//     friction cone (the measured force is a sum of contact forces, but the paper compares
//     friction cones contact by contact; the union keeps a two-contact CF from covering every
//     direction between its two walls).
//   - dim 2: a contact's arc is the smallest arc holding its pose cones' edges, which is exactly
//     the paper's resulting cone phi_res = phi + alpha/2 about the middle normal (eq. 7); arcs
//     are intersected exactly.
//   - dim 3: by default a contact's region is the conic hull of its pose cones (the region the
//     paper's ellipse / inscribed cone approximates, with Omega_res/Omega of about 0.8); with
//     `paper_resulting_cones` it is the resulting cone itself (wrench_space.h). Areas are counted
//     on `sphere_samples` quasi-uniform (Fibonacci) directions: an area error of about
//     1/sqrt(samples) of the caps' perimeter share, ~0.5 % at the default.
//
// gamma and gamma_iou (forces and torques, section IV-B): each contact point expanded by
// eta to the 8 vertices of its uncertainty cuboid (dim 2: the 4 x-y vertices), the wrenches of
// the unit friction-cone edges at each vertex (hull_cone_sides per contact in dim 3, the 2 exact
// edges in dim 2) over all the CF's poses, plus the origin (without it a single contact's unit
// wrenches are flat); H_j = convex hull (qhull). Torques are divided by one length for all CFs
// (the largest contact-point radius), which leaves every volume ratio unchanged and conditions
// the hulls; points closer than merge_tolerance in those units are merged. Per distinct contact
// point the force directions over all poses are first reduced to their boundary rays (at most
// max_rays_per_point, plus the mean direction): the wrench map at a fixed point is linear, so
// this keeps the hull up to the spherical bulge between rays, and keeps 6-D hulls to a few
// thousand facets.
//   gamma_iou(j, i) = vol(H_j ∩ H_i) / vol(H_j ∪ H_i)   (symmetric: the paper's formula;
//                     vol(∪) = vol(H_j) + vol(H_i) - vol(∩))
//   gamma(j, i)     = vol(H_j ∩ H_i) / vol(H_j)        (directed)
// Why two: the paper normalises "with the union of both volumes", which is symmetric, yet its
// Fig. 5(b) is asymmetric "due to the geometry" (CF_7's contact points are closer than CF_3's).
// The directed share is what makes that asymmetry: it says how much of CF_j's wrenches CF_i also
// explains, so a small CF inside a big one gets gamma(small, big) = 1 and gamma(big, small) small.
// The decoder uses gamma; gamma_iou is kept for the paper's number.
//
// Both are filled for graph neighbours (cf.neighbours, either direction) and the diagonal (1);
// 0 elsewhere. When a CF's hypervolume is degenerate (all of eta zero, or a single direction),
// its pairs fall back to gamma_f and the report counts them.
//
// Cost: 6-D hulls of thousands of points can explode in facets; hull_cone_sides (default 6) and
// merging keep a 3D model of 30 CFs to ~11 s on one core (cfid-bench-similarity).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "estimator/model/convex_hull.h"
#include "estimator/model/model.h"
#include "estimator/model/progress.h"
#include "estimator/model/task.h"
#include "estimator/model/wrench_space.h"

namespace cfid::model {

struct SimilarityParams {
  int hull_cone_sides = 6;          // dim 3: friction-cone sides for the hypervolumes (>= 3)
  // Per distinct contact point, its force directions over all poses are reduced to at most this
  // many boundary rays (plus their mean): a rotating contact's 24 poses x sides edges would make
  // 6-D hulls of ~10^5 facets (a tilting vertex: 769 points, 92k facets, 14 s).
  int max_rays_per_point = 10;      // >= 3
  double merge_tolerance = 1e-3;    // hypervolume points closer than this (force units) merge
  int sphere_samples = 40000;       // dim 3 gamma_f: directions used to measure areas (>= 1000)
  bool paper_resulting_cones = false;  // dim 3 gamma_f from the resulting cones (see above)
  // 6-D hypervolume intersections: exact halfspace intersections (qhull) have tens of thousands
  // of vertices even for hulls of ~50 points, so by default vol(H_j ∩ H_i) / vol(H_j) is
  // measured as the share of `intersection_samples` uniform samples of H_j (drawn from its
  // triangulation, fixed seeds) that lie in H_i: standard error <= 0.5 / sqrt(samples), 0.56 %
  // at the default; containment is detected exactly first. dim 2 tasks (3-D wrenches) are
  // always exact.
  int intersection_samples = 8000;   // >= 1000
  bool exact_6d_intersections = false;
  WrenchSpaceParams wrench_space;   // for the resulting cones when paper_resulting_cones is set
  // Throws cfid::InputError naming the field.
  void validate() const;
};

struct Similarity {
  Eigen::MatrixXd gamma_f, gamma, gamma_iou;
};

// What the computation saw (for progress lines and the notes).
struct SimilarityReport {
  int pairs = 0;                    // neighbour pairs evaluated
  int degenerate_hulls = 0;         // CFs whose hypervolume has no volume
  int fallback_pairs = 0;           // pairs that took gamma_f for gamma
  std::vector<int> hull_points;     // per CF: points after merging
  std::vector<int> hull_facets;     // per CF
  std::vector<double> hull_volume;  // per CF (torques in units of length_scale)
  double length_scale = 1;          // m
  double seconds_force = 0, seconds_hulls = 0, seconds_pairs = 0;
};

Similarity compute_similarity(const std::vector<ContactFormation>& cfs, const Task& task);
// `stage` (optional) gets (stage, done, total) progress of the hulls and the pairs
// (model_builder.h StageFn).
Similarity compute_similarity(
    const std::vector<ContactFormation>& cfs, const Task& task, const SimilarityParams& params,
    SimilarityReport* report = nullptr, const StageFn& stage = {});

// ----- the parts, for tests and tools -------------------------------------------------------

// Largest distance of a contact point from B's origin over all CFs (>= 1e-6 m).
double wrench_length_scale(const std::vector<ContactFormation>& cfs);

// The points of a CF's hypervolume (wrench_dim x n; torques divided by length_scale), merged.
Eigen::MatrixXd hypervolume_points(const ContactFormation& cf, const Task& task,
                                   const SimilarityParams& params, double length_scale);
ConvexHull hypervolume(const ContactFormation& cf, const Task& task,
                       const SimilarityParams& params, double length_scale);

// dim 2: a CF's force directions as disjoint arcs [start, end) of angles in [0, 2 pi).
std::vector<std::pair<double, double>> force_arcs(const ContactFormation& cf, const Task& task);
// Total length of the intersection of two disjoint arc lists.
double arcs_intersection(const std::vector<std::pair<double, double>>& a,
                         const std::vector<std::pair<double, double>>& b);
double arcs_length(const std::vector<std::pair<double, double>>& a);

// n quasi-uniform unit directions (Fibonacci lattice).
std::vector<Eigen::Vector3d> sphere_directions(int n);

}  // namespace cfid::model
