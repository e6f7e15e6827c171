// The wrenches a pose sample's contacts can exert while B moves (Coulomb's law, quasi-static).
//
// B held in a CF moves only in ways its contacts allow, and the contact wrench shows how it
// moves: a contact that separates carries no load, a contact that slips pushes with its
// friction force at the edge of its friction cone, against the slip; a contact that neither
// separates nor slips (a pivot) pushes anywhere in its friction cone. The motion cone of a
// small displacement is the cone of those forces' wrenches: a sub-cone of the pose's own cone.
// A wrench far outside it says that B did not make that displacement (the filter's system
// model gates its pose steps and CF changes by it, state_space.h).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "estimator/model/model.h"
#include "estimator/model/task.h"

namespace cfid::model {

// A small displacement of B in its own frame: translation of its origin and rotation vector.
struct Displacement {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
};

// The displacement that takes B from pose `from` to pose `to`, in from's B frame (dim 2: in
// the plane, rotation about z).
Displacement displacement_between(const Pose& from, const Pose& to, int dim);

// How a contact point moves under a displacement, relative to its largest point motion `scale`
// (the largest |motion| over the pose's contact points): separating when its motion along the
// normal exceeds `threshold` * scale, slipping when its tangential motion does.
enum class ContactMotion { kSeparating, kSlipping, kSticking };
ContactMotion classify_contact_motion(const ContactPoint& contact, const Displacement& d,
                                      double scale, double threshold, Eigen::Vector3d* slip);

// The motion cone's generators, written into the first columns of `out` (wrench_dim rows, at
// least contacts.size() * motion_edges(task, sides) columns; nothing is allocated); returns
// how many (0: every contact separates, the cone is {0}). A slipping contact gives one
// generator (friction mu against the slip), a sticking one the friction polygon of `sides`
// edges inscribed in its friction cone (dim 2: its two edges), so that the motion cone lies
// inside the pose's cone.
int motion_generators(const std::vector<ContactPoint>& contacts, const Task& task,
                      const Displacement& d, double threshold, int sides, Eigen::MatrixXd& out);
// Generators a sticking contact gives: 2 in dim 2, `sides` in dim 3.
inline int motion_edges(const Task& task, int sides) { return task.dim == 2 ? 2 : sides; }

}  // namespace cfid::model
