// Enumeration of the contact formation graph of a task (paper section II): the CFs that B can
// reach within pose_limits without penetrating A, the graph's edges, and per CF a set of pose
// samples spanning its degrees of freedom.
//
// Search. Given B's rotation R, every principal contact is one linear equation on B's
// translation t (a vertex on a face plane, an A vertex on B's face plane, two edge lines
// meeting), and the flush contacts (edge/edge in dim 2, edge/face, face/edge, face/face) add
// equations on R alone ((R u) . w = 0, R n_B = -n_A). A set of contacts is thus realised by
// projecting a sampled rotation onto its rotation constraints (Gauss-Newton on SO(3)) and
// then solving for the translation nearest to sampled target points on the touched elements.
// Each sampled pose is classified (contact_classification.h) and kept when it lies within the
// limits, does not penetrate, and classifies into exactly the contacts it was built for (so a
// CF that exists only inside the tolerance band is not kept). The search first realises every single
// principal contact near the pose limits, then (a breadth-first search over CFs) tries to add
// each contact seen so far to each CF found and to drop each of its contacts, starting from
// that CF's poses; CFs touched by chance on the way ("leads") are built on purpose from where
// they were touched. Sampling-based: a CF whose region is tiny against the limits can be
// missed. Deterministic for a given task and params.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "estimator/model/progress.h"
#include "estimator/model/task.h"
#include "estimator/model/task_geometry.h"

namespace cfid::model {

struct EnumerationParams {
  int poses_per_cf = 24;   // pose samples kept per CF (n_x)
  int search_samples = 0;  // attempts per contact combination tried; 0: 24 (dim 2), 12 (dim 3)
  uint64_t seed = 1;
  // Optional progress (progress.h): "enumerate search" over the CFs found so far (the total
  // grows as the search finds more), then "enumerate poses" over the CFs.
  StageFn progress;
};

struct EnumeratedCf {
  std::string name;                   // canonical
  std::vector<std::string> contacts;  // principal contacts, sorted
  std::vector<Pose> poses;            // spread over the CF's degrees of freedom
};

struct CfGraph {
  std::vector<EnumeratedCf> cfs;              // by number of contacts, then name
  std::vector<std::pair<int, int>> edges;     // i < j, sorted
};

struct EnumerationStatus {
  int candidate_contacts = 0;  // single principal contacts tried
  long attempts = 0;           // poses sampled
  long valid_poses = 0;        // of which within limits, not penetrating, in contact
  int cfs_short_of_poses = 0;  // CFs with fewer than poses_per_cf distinct poses found
};

CfGraph enumerate_contact_formations(const Task& task, const EnumerationParams& params,
                                     EnumerationStatus* status = nullptr);
CfGraph enumerate_contact_formations(const TaskGeometry& geometry, const EnumerationParams& params,
                                     EnumerationStatus* status = nullptr);

// The edge rule. A contact B.x/A.y contains B.x'/A.y' for x' = x or any sub-element of x
// (a face's edges and vertices, an edge's ends) and y' = y or any named (convex) sub-element
// of y, vertex/vertex pairs excluded (the pairs are returned as element ids (B, A)).
// Contacts that name no element pair of the task throw InputError.
std::set<std::pair<int, int>> expand_contacts(const TaskGeometry& geometry,
                                              const std::vector<std::string>& contacts);
// Neighbours iff one expanded set is a strict subset of the other.
bool cf_neighbours(const TaskGeometry& geometry, const std::vector<std::string>& cf_a,
                   const std::vector<std::string>& cf_b);
std::vector<std::pair<int, int>> cf_graph_edges(const TaskGeometry& geometry,
                                                const std::vector<std::vector<std::string>>& cfs);

// Distance between poses: translation plus rotation angle weighted by `length` (m/rad).
double pose_distance(const Pose& p, const Pose& q, int dim, double length);

}  // namespace cfid::model
