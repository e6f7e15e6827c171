// Contact wrench spaces (paper sections III and IV-A).
//
// - Friction cones linearised with n_fc sides (eq. 2): unit edge vectors around the contact
//   normal at angle phi = atan(mu), inscribed in the circular cone. dim 2: the two edges
//   normalise(n +- mu t) with t the in-plane tangent.
// - Wrenches in B's frame about its origin (eq. 3, 5): w = (f, p x f); dim 2 (eq. 6):
//   w = (fx, fy, x fy - y fx).
// - A pose's cone: generators = the wrenches of every contact point's unit edges. Its facet form
//   (cone_facets.h) is, by default, computed from a coarser CIRCUMSCRIBED linearisation of the
//   same friction cones (WrenchSpaceParams::facet_cone_sides): the facet cone then contains the
//   true cone, membership never rejects a true wrench, and the facet count stays bounded
//   (a face/face pose with 4 corner points has thousands of facets with n_fc = 60, see the
//   report in similarity.h). facet_cone_sides = 0 gives the exact facets of the generators.
//   dim 2 cones are always exact (two edges per contact).
// - A CF's resulting cone (section IV-A) over its pose samples: generators = the extreme rays of
//   the conic hull of every pose's generators (so it contains every pose's wrenches, which is what
//   the estimator's "resulting cone" switch needs), facets as above. The paper's figures are
//   reported per principal contact and combined per CF:
//     dim 2: phi_res = phi + alpha/2 (eq. 7), alpha the spread of the contact's normals over the
//            poses (in B's frame); the CF's phi_res is the largest over its principal contacts.
//     dim 3: the normals (B's frame) over the poses are classified by their spread into one
//            extremum (constant normal: the friction cone itself), two extrema (normals along
//            one arc: 1 rotational DoF) or three or more.
//            Two extrema: the paper's ellipse "a = mu, b = cos(atan(mu) + alpha/2)" mixes a
//            tangent with a cosine (at alpha = 0 it does not give back the friction cone), so we
//            implement what it means: the elliptic cone about the middle normal that covers the
//            union of the pose cones, semi-axis tan(phi + alpha/2) along the spread (exact
//            extent) and the smallest perpendicular semi-axis that holds every pose-cone edge.
//            Three or more: the largest circular cone inscribed in the conic hull of the pose
//            cones ("the cone with the largest angle which is completely inscribed in the convex
//            combination of the initial friction cones").
//            omega = solid angle of the conic hull of the pose cones' edges (sum of spherical
//            triangles), omega_res = solid angle of the resulting cone (eq. 8 for a circular
//            one; the elliptic one by its polygonal boundary), both from linearisations with the
//            task's n_fc. The CF's omega_ratio = sum(omega_res) / sum(omega) over its principal
//            contacts, phi_res = the largest resulting half-angle.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "estimator/model/model.h"
#include "estimator/model/task.h"

namespace cfid::model {

struct WrenchSpaceParams {
  // dim 3: sides of the circumscribed friction linearisation the facet form is computed from
  // (>= 3); 0: exact facets of the generators (n_fc sides). Default 8: the facet cone exceeds
  // the true cone by at most 1/cos(pi/8) - 1 = 8 % in tangential force, with facet counts
  // in the tens to hundreds for typical 3D CFs.
  int facet_cone_sides = 8;
  // Throws cfid::InputError naming the bad field.
  void validate() const;
};

// Unit edges of the linearised friction cone about `normal` (unit), inscribed in the circular
// cone of half-angle atan(mu). dim 2: 2 edges in the x-y plane (sides ignored); dim 3: `sides`
// edges (>= 3). mu == 0: the normal alone.
std::vector<Eigen::Vector3d> friction_cone_edges(const Eigen::Vector3d& normal, double mu,
                                                 int sides, int dim);
// Same with the polygon circumscribing the circle (edges at tan-angle mu / cos(pi / sides)).
std::vector<Eigen::Vector3d> circumscribed_friction_edges(const Eigen::Vector3d& normal,
                                                          double mu, int sides, int dim);

// The wrench of force f applied at p (both in B's frame): dim 3 (f, p x f); dim 2
// (fx, fy, x fy - y fx).
Eigen::VectorXd contact_wrench(const Eigen::Vector3d& p, const Eigen::Vector3d& f, int dim);

// Generators of the contacts (wrench_dim x (contacts x edges)) with the given edge maker.
Eigen::MatrixXd contact_generators(const std::vector<ContactPoint>& contacts, const Task& task,
                                   bool circumscribed, int sides);

// The cone of one pose sample's contacts, with facets, facet support and complement.
WrenchCone pose_wrench_cone(const std::vector<ContactPoint>& contacts, const Task& task);
WrenchCone pose_wrench_cone(const std::vector<ContactPoint>& contacts, const Task& task,
                            const WrenchSpaceParams& params);

// The generators a pose cone's facets are computed from (and its facet_support indexes): the
// circumscribed linearisation with facet_cone_sides in dim 3 with friction, else the
// generators themselves.
Eigen::MatrixXd facet_source_generators(const std::vector<ContactPoint>& contacts,
                                        const Task& task, const WrenchSpaceParams& params);

// pose_wrench_cone()'s result from its contacts, complement and facet support without qhull
// (what a model file stores): the same numbers as the cone that was built. A cone whose
// facets have no support (a merged qhull facet off its vertices, rare) passes them as
// explicit_facets instead. Throws cfid::InputError for a support that does not fit.
WrenchCone restore_pose_cone(const std::vector<ContactPoint>& contacts, const Task& task,
                             const WrenchSpaceParams& params, Eigen::MatrixXd complement,
                             Eigen::MatrixXi facet_support, Eigen::MatrixXd explicit_facets = {});

// Section IV-A figures of one principal contact over a CF's poses.
struct PrincipalConeFigures {
  int principal = -1;        // index into ContactFormation::contacts (-1: untagged points)
  int extrema = 1;           // 1: constant normal, 2: along one arc, 3: three or more
  double alpha = 0;          // spread of the normals (rad): dim 2 the largest angle between two
                             // normals; dim 3 the largest angle along the main spread direction
  double phi_res = 0;        // resulting half-angle: dim 2 phi + alpha/2; dim 3 the largest
  double omega = 0;          // dim 3: solid angle of the conic hull of the pose cones
  double omega_res = 0;      // dim 3: solid angle of the resulting cone
  // dim 3 resulting cone shape about `axis`: direction d is inside iff, with X = d.e1 / d.axis and
  // Y = d.e2 / d.axis, d.axis > 0 and (X/semi_axis_1)^2 + (Y/semi_axis_2)^2 <= 1 (circular cones:
  // both semi-axes tan(phi_res)). dim 2: axis the middle normal, semi_axis_1 = tan(phi_res).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
  double semi_axis_1 = 0;
  double semi_axis_2 = 0;
};

struct ResultingCone {
  WrenchCone cone;
  double phi_res = 0;
  double omega_ratio = 1;
  std::vector<PrincipalConeFigures> contacts;  // one per principal contact that has points
};

// Over cf.poses (contacts filled). A CF without any contact point gives an empty cone.
ResultingCone resulting_cone(const ContactFormation& cf, const Task& task);
ResultingCone resulting_cone(const ContactFormation& cf, const Task& task,
                             const WrenchSpaceParams& params);

// Solid angle (sr) of the conic hull of unit-ish directions that all lie within 90 degrees of
// `axis` (projected gnomonically about it; a direction at or beyond 90 degrees throws
// cfid::Error).
double conic_hull_solid_angle(const std::vector<Eigen::Vector3d>& directions,
                              const Eigen::Vector3d& axis);
// Solid angle of the spherical triangle (a, b, c) (unit vectors), Van Oosterom & Strackee.
double spherical_triangle_solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c);

}  // namespace cfid::model
