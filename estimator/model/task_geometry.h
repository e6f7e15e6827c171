// A task's two bodies as named elements (body_geometry.h) with FCL trees for collision and
// distance: pose limits, penetration, gaps, contact names resolved to elements, and the
// principal contacts of a pose (contact_classification.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "estimator/model/body_geometry.h"
#include "estimator/model/contact_classification.h"
#include "estimator/model/task.h"

namespace cfid::model {

class TaskGeometry {
 public:
  explicit TaskGeometry(const Task& task);
  ~TaskGeometry();
  TaskGeometry(const TaskGeometry&) = delete;
  TaskGeometry& operator=(const TaskGeometry&) = delete;

  const Task& task() const { return task_; }
  const BodyGeometry& a() const { return a_; }
  const BodyGeometry& b() const { return b_; }
  double tolerance() const { return task_.contact_tolerance; }

  // Principal contacts of B at `pose`, sorted by name.
  std::vector<ContactPair> classify_pairs(const Pose& pose) const;
  std::vector<std::string> classify(const Pose& pose) const;
  // Penetration deeper than the contact tolerance (FCL collision of B eroded by the
  // tolerance with A, plus containment).
  bool penetrates(const Pose& pose) const;
  // Gap between A and B (FCL); 0 when they touch or overlap.
  double distance(const Pose& pose) const;
  // Within pose_limits (dim 3: angles by R = Rz(yaw) Ry(pitch) Rx(roll))?
  bool in_limits(const Pose& pose) const;
  // A contact name's element ids; false when it names no element pair of a principal kind
  // with a named A element.
  bool resolve_contact(const std::string& contact, ContactPair& out) const;

 private:
  struct Fcl;
  Task task_;
  BodyGeometry a_, b_;
  std::vector<Eigen::Vector3d> b_eroded_;  // B's vertices moved inward by the tolerance
  std::unique_ptr<Fcl> fcl_;
};

// Conveniences that build a TaskGeometry per call (FCL trees included): for a few poses.
// Use TaskGeometry directly in loops.
std::vector<std::string> classify_contacts(const Task& task, const Pose& pose);
bool penetrates(const Task& task, const Pose& pose);

}  // namespace cfid::model
