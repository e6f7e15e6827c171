// The contact model: everything the estimator needs about a task, built offline by
// `cfid model build` (model_builder.h) and stored in a model file (model_file.h).
// A Model is immutable once built; the filter reads it through `const Model&`.
//
// Conventions
// - Wrenches are in B's frame about B's origin, the wrench A exerts on B.
//   dim 3: w = (fx, fy, fz, tx, ty, tz); dim 2: w = (fx, fy, tz) (wrench_dim() == 3).
// - A cone is { G a : a >= 0 } for its generator matrix G (columns). The same cone in
//   facet form: { w : F w <= 0, E w = 0 } with F's rows the outward facet normals (unit
//   length, lying in the cone's span) and E's rows an orthonormal basis of the orthogonal
//   complement of the span (no rows when the cone is full-dimensional).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "estimator/model/task.h"

namespace cfid::model {

struct ContactPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // in B's frame (z = 0 in dim 2)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit: direction of A's normal force on B, B's frame
  int principal = -1;                                // index into ContactFormation::contacts
};

struct WrenchCone {
  Eigen::MatrixXd generators;  // wrench_dim x m: unit-force edges of the linearised friction cones
  Eigen::MatrixXd facets;      // k x wrench_dim: outward unit normals; inside: facets * w <= 0
  Eigen::MatrixXd complement;  // e x wrench_dim: orthonormal; inside: complement * w == 0
  // (rank - 1) x k: per facet, the columns of the generators the facets were computed from
  // (cone_facets.h, wrench_space.h facet_source_generators) that span it. When it has a
  // column per facet, `facets` is what facets_from_support() makes of them, and a model file
  // stores these indices instead of the normals. Empty otherwise (facets stored as they are).
  Eigen::MatrixXi facet_support;
  int dim() const { return static_cast<int>(generators.rows()); }
};

struct PoseSample {
  Pose pose = Pose::Zero();            // B in A's frame (task.h)
  std::vector<ContactPoint> contacts;  // by voxmap-pointshell, grouped by principal contact
  WrenchCone cone;                     // the wrenches this pose admits
  std::vector<int> neighbours;         // nearby pose samples of the same CF (for the filter's walk)
};

struct ContactFormation {
  std::string name;                    // canonical: principal contacts sorted, joined by " + "
  std::vector<std::string> contacts;   // principal contacts, "B.v0/A.e3", sorted (byte order)
  std::vector<int> neighbours;         // CF indices: strict subset or superset (graph edges)
  std::vector<PoseSample> poses;       // n_x samples spanning the CF's degrees of freedom
  WrenchCone resulting_cone;           // over all poses (paper section IV-A)
  double phi_res = 0;                  // dim 2: largest resulting friction-cone half-angle (eq. 7)
  double omega_ratio = 1;              // dim 3: Omega_res / Omega (paper section IV-A); 1 in dim 2
};

struct Model {
  Task task;
  // dim 3: sides of the circumscribed friction linearisation the pose cones' facets come from
  // (WrenchSpaceParams::facet_cone_sides, wrench_space.h); a model file recomputes pose
  // generators and facets from the contacts with it.
  int facet_cone_sides = 8;
  std::vector<ContactFormation> cfs;   // index order used everywhere (LCM, beliefs); no "none"
  // Similarity between CFs, n_cf x n_cf, entry (j, i) = gamma_{j,i}: defined for neighbours
  // (and the diagonal, 1); 0 elsewhere.
  Eigen::MatrixXd gamma_f;             // force-only (section IV-A)
  Eigen::MatrixXd gamma;               // force-torque (section IV-B), may be asymmetric
  Eigen::MatrixXd gamma_iou;           // force-torque, intersection over union (symmetric)
  std::string hash;                    // content hash (hex SHA-256 of the serialised content)

  int n_cf() const { return static_cast<int>(cfs.size()); }
  int wrench_dim() const { return model::wrench_dim(task); }
  // Index of the CF with this canonical name, -1 when none.
  int find_cf(const std::string& name) const;
  bool are_neighbours(int i, int j) const;
};

}  // namespace cfid::model
