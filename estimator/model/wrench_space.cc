#include "estimator/model/wrench_space.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/errors.h"
#include "estimator/model/chebyshev_centre.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/convex_hull.h"

namespace cfid::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A right-handed orthonormal (t1, t2) with t1 x t2 = n, chosen deterministically from n.
void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const Eigen::Vector3d a =
      std::fabs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  t1 = (a - a.dot(n) * n).normalized();
  t2 = n.cross(t1);
}

Eigen::Vector3d unit_normal(const Eigen::Vector3d& normal, int dim) {
  Eigen::Vector3d n = normal;
  if (dim == 2) n.z() = 0;
  const double len = n.norm();
  if (!(len > 1e-12) || !n.allFinite())
    throw InputError("contact normal (" + std::to_string(normal.x()) + ", " +
                     std::to_string(normal.y()) + ", " + std::to_string(normal.z()) +
                     "): not a direction");
  return n / len;
}

std::vector<Eigen::Vector3d> edges_with_tan(const Eigen::Vector3d& normal, double tan_angle,
                                            int sides, int dim) {
  const Eigen::Vector3d n = unit_normal(normal, dim);
  if (!(tan_angle >= 0) || !std::isfinite(tan_angle))
    throw InputError("friction: must be a finite number >= 0");
  if (tan_angle == 0) return {n};
  if (dim == 2) {
    const Eigen::Vector3d t(-n.y(), n.x(), 0);
    return {(n + tan_angle * t).normalized(), (n - tan_angle * t).normalized()};
  }
  if (sides < 3) throw InputError("cone_sides: must be >= 3, got " + std::to_string(sides));
  Eigen::Vector3d t1, t2;
  tangent_basis(n, t1, t2);
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(sides));
  for (int j = 0; j < sides; ++j) {
    const double theta = 2 * kPi * j / sides;
    out.push_back((n + tan_angle * (std::cos(theta) * t1 + std::sin(theta) * t2)).normalized());
  }
  return out;
}

struct Gnomonic {
  Eigen::Vector3d axis, t1, t2;
  explicit Gnomonic(const Eigen::Vector3d& a) : axis(a.normalized()) { tangent_basis(axis, t1, t2); }
  Gnomonic(const Eigen::Vector3d& a, const Eigen::Vector3d& e1)
      : axis(a.normalized()), t1((e1 - e1.dot(axis) * axis).normalized()) {
    t2 = axis.cross(t1);
  }
  // False when d is not in the open hemisphere about the axis.
  bool project(const Eigen::Vector3d& d, Eigen::Vector2d& xy) const {
    const double z = d.dot(axis);
    if (!(z > 1e-9 * d.norm())) return false;
    xy = Eigen::Vector2d(d.dot(t1) / z, d.dot(t2) / z);
    return true;
  }
  Eigen::Vector3d lift(const Eigen::Vector2d& xy) const {
    return (axis + xy.x() * t1 + xy.y() * t2).normalized();
  }
};

// Smallest arc of the circle holding all angles: (start, length), start in [-pi, pi).
void covering_arc(std::vector<double> angles, double& start, double& length) {
  for (double& a : angles) a = std::atan2(std::sin(a), std::cos(a));
  std::sort(angles.begin(), angles.end());
  double best_gap = angles.front() + 2 * kPi - angles.back();
  size_t after = 0;  // the arc starts at angles[after]
  for (size_t i = 1; i < angles.size(); ++i) {
    const double gap = angles[i] - angles[i - 1];
    if (gap > best_gap) {
      best_gap = gap;
      after = i;
    }
  }
  start = angles[after];
  length = 2 * kPi - best_gap;
}

// Largest circular cone inside the polyhedral cone { d : f_i . d <= 0 }: sin of its half-angle
// and its axis. Iterated LPs on the tangent plane (chebyshev_centre), each step accepted only if
// it improves the spherical objective, so the result is a valid inscribed cone.
double largest_inscribed_cone(const std::vector<Eigen::Vector3d>& facet_normals,
                              Eigen::Vector3d& axis) {
  auto value = [&](const Eigen::Vector3d& u) {
    double v = std::numeric_limits<double>::infinity();
    for (const auto& f : facet_normals) v = std::min(v, -f.dot(u));
    return v;
  };
  double best = value(axis);
  for (int iter = 0; iter < 30; ++iter) {
    Gnomonic g(axis);
    Eigen::MatrixXd A(static_cast<Eigen::Index>(facet_normals.size()), 2);
    Eigen::VectorXd b(A.rows());
    for (size_t i = 0; i < facet_normals.size(); ++i) {
      A(i, 0) = facet_normals[i].dot(g.t1);
      A(i, 1) = facet_normals[i].dot(g.t2);
      b(i) = -facet_normals[i].dot(g.axis);
    }
    const ChebyshevBall ball = chebyshev_centre(A, b);
    if (!ball.bounded) break;
    Eigen::Vector2d step = ball.centre;
    bool improved = false;
    for (int halve = 0; halve < 40 && step.norm() > 1e-13; ++halve, step *= 0.5) {
      const Eigen::Vector3d u = g.lift(step);
      const double v = value(u);
      if (v > best + 1e-15) {
        best = v;
        axis = u;
        improved = true;
        break;
      }
    }
    if (!improved || step.norm() < 1e-12) break;
  }
  return best;
}

// At most `sides` rays whose conic hull CONTAINS the conic hull of `dirs` (all within 90 degrees
// of their mean): the gnomonic hull of dirs circumscribed by the polygon of the supporting lines
// in `sides` evenly spaced directions. Falls back to dirs when the polygon is not bounded.
std::vector<Eigen::Vector3d> outer_rays(const std::vector<Eigen::Vector3d>& dirs, int sides) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& d : dirs) mean += d;
  if (mean.norm() < 1e-9 || sides < 3) return dirs;
  const Gnomonic g(mean);
  std::vector<Eigen::Vector2d> p;
  for (const auto& d : dirs) {
    Eigen::Vector2d xy;
    if (!g.project(d, xy)) return dirs;
    p.push_back(xy);
  }
  std::vector<Eigen::Vector2d> u(static_cast<size_t>(sides));
  std::vector<double> h(static_cast<size_t>(sides), -std::numeric_limits<double>::infinity());
  for (int k = 0; k < sides; ++k) {
    const double t = 2 * kPi * k / sides;
    u[k] = Eigen::Vector2d(std::cos(t), std::sin(t));
    for (const auto& q : p) h[k] = std::max(h[k], q.dot(u[k]));
  }
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < sides; ++k) {
    const int l = (k + 1) % sides;
    Eigen::Matrix2d A;
    A.row(0) = u[k].transpose();
    A.row(1) = u[l].transpose();
    const Eigen::Vector2d v = A.inverse() * Eigen::Vector2d(h[k], h[l]);
    if (!v.allFinite() || v.norm() > 1e6) return dirs;
    out.push_back(g.lift(v));
  }
  return out;
}

int group_count(const ContactFormation& cf) {
  int groups = static_cast<int>(cf.contacts.size());
  for (const auto& pose : cf.poses)
    for (const auto& c : pose.contacts) groups = std::max(groups, c.principal + 1);
  return groups;
}

PrincipalConeFigures figures_2d(const std::vector<Eigen::Vector3d>& normals, double mu) {
  PrincipalConeFigures fig;
  std::vector<double> angles;
  for (const auto& n : normals) angles.push_back(std::atan2(n.y(), n.x()));
  double start = 0, length = 0;
  covering_arc(angles, start, length);
  const double mid = start + length / 2;
  fig.alpha = length;
  fig.extrema = length > 1e-6 ? 2 : 1;
  fig.phi_res = std::atan(mu) + length / 2;  // eq. 7
  fig.axis = Eigen::Vector3d(std::cos(mid), std::sin(mid), 0);
  fig.e1 = Eigen::Vector3d(-fig.axis.y(), fig.axis.x(), 0);
  fig.e2 = Eigen::Vector3d::UnitZ();
  fig.semi_axis_1 = std::tan(fig.phi_res);
  fig.semi_axis_2 = 0;
  return fig;
}

PrincipalConeFigures figures_3d(const std::vector<Eigen::Vector3d>& normals,
                                const std::vector<Eigen::Vector3d>& edges, double mu, int sides) {
  PrincipalConeFigures fig;
  const double phi = std::atan(mu);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& n : normals) mean += n;
  if (mean.norm() < 1e-9) mean = normals.front();
  mean.normalize();

  // Main spread direction of the normals on the tangent plane (PCA of the gnomonic points).
  Gnomonic g0(mean);
  std::vector<Eigen::Vector2d> xy;
  for (const auto& n : normals) {
    Eigen::Vector2d p;
    if (!g0.project(n, p))
      throw Error("resulting cone: the normals of one principal contact spread over more than "
                  "a hemisphere");
    xy.push_back(p);
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : xy) centre += p;
  centre /= static_cast<double>(xy.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : xy) cov += (p - centre) * (p - centre).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d major = eig.eigenvectors().col(1);
  Eigen::Vector3d e1 = major.x() * g0.t1 + major.y() * g0.t2;

  // Re-centre the axis on the middle of the normals' extents, then measure the extents.
  auto extents = [&](const Gnomonic& g, double& lo1, double& hi1, double& lo2, double& hi2) {
    lo1 = lo2 = std::numeric_limits<double>::infinity();
    hi1 = hi2 = -std::numeric_limits<double>::infinity();
    for (const auto& n : normals) {
      Eigen::Vector2d p;
      if (!g.project(n, p)) throw Error("resulting cone: normals spread over a hemisphere");
      lo1 = std::min(lo1, p.x());
      hi1 = std::max(hi1, p.x());
      lo2 = std::min(lo2, p.y());
      hi2 = std::max(hi2, p.y());
    }
  };
  double lo1, hi1, lo2, hi2;
  extents(Gnomonic(mean, e1), lo1, hi1, lo2, hi2);
  Gnomonic g(Gnomonic(mean, e1).lift(Eigen::Vector2d((lo1 + hi1) / 2, (lo2 + hi2) / 2)), e1);
  extents(g, lo1, hi1, lo2, hi2);
  fig.alpha = std::atan(hi1) - std::atan(lo1);
  const double width = std::atan(hi2) - std::atan(lo2);
  fig.axis = g.axis;
  fig.e1 = g.t1;
  fig.e2 = g.t2;

  const double angle_tol = 1e-3;  // rad: below this a spread is rounding, not a DoF
  if (fig.alpha < angle_tol && width < angle_tol) {
    fig.extrema = 1;
  } else if (width < std::max(angle_tol, 0.05 * fig.alpha)) {
    fig.extrema = 2;
  } else {
    fig.extrema = 3;
  }
  fig.omega = conic_hull_solid_angle(edges, fig.axis);

  if (fig.extrema == 1) {
    fig.phi_res = phi;
    fig.semi_axis_1 = fig.semi_axis_2 = mu;
    fig.omega_res = conic_hull_solid_angle(friction_cone_edges(fig.axis, mu, sides, 3), fig.axis);
  } else if (fig.extrema == 2) {
    // Elliptic cone covering the union: exact extent along the spread, smallest perpendicular
    // semi-axis that holds every edge.
    const double a = std::tan(std::max(std::atan(hi1), -std::atan(lo1)) + phi);
    double b = 0;
    for (const auto& d : edges) {
      Eigen::Vector2d p;
      if (!g.project(d, p)) continue;
      const double q = 1 - (p.x() / a) * (p.x() / a);
      b = std::max(b, std::fabs(p.y()));
      if (q > 1e-9) b = std::max(b, std::fabs(p.y()) / std::sqrt(q));
    }
    fig.semi_axis_1 = a;
    fig.semi_axis_2 = b;
    fig.phi_res = std::atan(a);
    std::vector<Eigen::Vector3d> boundary;
    const int steps = std::max(4 * sides, 64);
    for (int j = 0; j < steps; ++j) {
      const double t = 2 * kPi * j / steps;
      boundary.push_back(g.lift(Eigen::Vector2d(a * std::cos(t), b * std::sin(t))));
    }
    fig.omega_res = conic_hull_solid_angle(boundary, fig.axis);
  } else {
    // Largest circular cone inscribed in the conic hull of the pose cones.
    std::vector<Eigen::Vector2d> pts;
    for (const auto& d : edges) {
      Eigen::Vector2d p;
      if (g.project(d, p)) pts.push_back(p);
    }
    const std::vector<Eigen::Vector2d> poly = convex_hull_2d(pts, 1e-14);
    std::vector<Eigen::Vector3d> facet_normals;
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector3d a = g.lift(poly[i]);
      const Eigen::Vector3d b = g.lift(poly[(i + 1) % poly.size()]);
      Eigen::Vector3d f = a.cross(b);
      if (f.norm() < 1e-15) continue;
      f.normalize();
      if (f.dot(g.axis) > 0) f = -f;  // outward: away from the inside (the axis is inside)
      facet_normals.push_back(f);
    }
    Eigen::Vector3d axis = g.axis;
    const double s = facet_normals.empty() ? 0.0 : largest_inscribed_cone(facet_normals, axis);
    const double psi = std::asin(std::clamp(s, 0.0, 1.0));
    fig.axis = axis;
    Gnomonic ga(axis, e1);
    fig.e1 = ga.t1;
    fig.e2 = ga.t2;
    fig.phi_res = psi;
    fig.semi_axis_1 = fig.semi_axis_2 = std::tan(psi);
    fig.omega_res = 2 * kPi * (1 - std::cos(psi));  // eq. 8
  }
  return fig;
}

// Columns deduplicated after normalisation (rounded to 1e-10).
Eigen::MatrixXd unique_directions(const Eigen::MatrixXd& g) {
  std::map<std::vector<long long>, int> seen;
  std::vector<int> keep;
  for (int j = 0; j < g.cols(); ++j) {
    const double n = g.col(j).norm();
    if (!(n > 0)) continue;
    std::vector<long long> key(static_cast<size_t>(g.rows()));
    for (int i = 0; i < g.rows(); ++i) key[i] = std::llround(g(i, j) / n * 1e10);
    if (seen.emplace(key, j).second) keep.push_back(j);
  }
  Eigen::MatrixXd out(g.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t j = 0; j < keep.size(); ++j) out.col(j) = g.col(keep[j]);
  return out;
}

}  // namespace

void WrenchSpaceParams::validate() const {
  if (facet_cone_sides != 0 && facet_cone_sides < 3)
    throw InputError("wrench space params: facet_cone_sides: must be 0 (exact) or >= 3, got " +
                     std::to_string(facet_cone_sides));
}

std::vector<Eigen::Vector3d> friction_cone_edges(const Eigen::Vector3d& normal, double mu,
                                                 int sides, int dim) {
  return edges_with_tan(normal, mu, sides, dim);
}

std::vector<Eigen::Vector3d> circumscribed_friction_edges(const Eigen::Vector3d& normal,
                                                          double mu, int sides, int dim) {
  if (dim == 2) return edges_with_tan(normal, mu, sides, dim);  // two edges are exact
  if (sides < 3) throw InputError("facet_cone_sides: must be >= 3, got " + std::to_string(sides));
  return edges_with_tan(normal, mu / std::cos(kPi / sides), sides, dim);
}

Eigen::VectorXd contact_wrench(const Eigen::Vector3d& p, const Eigen::Vector3d& f, int dim) {
  if (dim == 2) {
    Eigen::VectorXd w(3);
    w << f.x(), f.y(), p.x() * f.y() - p.y() * f.x();
    return w;
  }
  Eigen::VectorXd w(6);
  w.head<3>() = f;
  w.tail<3>() = p.cross(f);
  return w;
}

Eigen::MatrixXd contact_generators(const std::vector<ContactPoint>& contacts, const Task& task,
                                   bool circumscribed, int sides) {
  const int wd = wrench_dim(task);
  std::vector<Eigen::VectorXd> cols;
  for (const auto& c : contacts) {
    if (!c.point.allFinite())
      throw InputError("contact point: not finite");
    const auto edges = circumscribed
                           ? circumscribed_friction_edges(c.normal, task.friction, sides, task.dim)
                           : friction_cone_edges(c.normal, task.friction, sides, task.dim);
    Eigen::Vector3d p = c.point;
    if (task.dim == 2) p.z() = 0;
    for (const auto& e : edges) cols.push_back(contact_wrench(p, e, task.dim));
  }
  Eigen::MatrixXd g(wd, static_cast<Eigen::Index>(cols.size()));
  for (size_t j = 0; j < cols.size(); ++j) g.col(j) = cols[j];
  return g;
}

WrenchCone pose_wrench_cone(const std::vector<ContactPoint>& contacts, const Task& task) {
  return pose_wrench_cone(contacts, task, WrenchSpaceParams{});
}

namespace {
bool circumscribed_facets(const Task& task, const WrenchSpaceParams& params) {
  return task.dim == 3 && params.facet_cone_sides > 0 && task.friction > 0;
}
}  // namespace

Eigen::MatrixXd facet_source_generators(const std::vector<ContactPoint>& contacts,
                                        const Task& task, const WrenchSpaceParams& params) {
  return circumscribed_facets(task, params)
             ? contact_generators(contacts, task, true, params.facet_cone_sides)
             : contact_generators(contacts, task, false, task.cone_sides);
}

WrenchCone pose_wrench_cone(const std::vector<ContactPoint>& contacts, const Task& task,
                            const WrenchSpaceParams& params) {
  params.validate();
  WrenchCone cone;
  cone.generators = contact_generators(contacts, task, false, task.cone_sides);
  if (circumscribed_facets(task, params)) {
    compute_facets_from(cone, facet_source_generators(contacts, task, params));
  } else {
    compute_facets(cone);
  }
  return cone;
}

WrenchCone restore_pose_cone(const std::vector<ContactPoint>& contacts, const Task& task,
                             const WrenchSpaceParams& params, Eigen::MatrixXd complement,
                             Eigen::MatrixXi facet_support, Eigen::MatrixXd explicit_facets) {
  params.validate();
  WrenchCone cone;
  cone.generators = contact_generators(contacts, task, false, task.cone_sides);
  const Eigen::MatrixXd source = circumscribed_facets(task, params)
                                     ? facet_source_generators(contacts, task, params)
                                     : cone.generators;
  const int d = wrench_dim(task);
  if (complement.size() == 0) complement.resize(0, d);
  if (complement.cols() != d || complement.rows() > d)
    throw InputError("pose cone: complement of " + std::to_string(complement.rows()) + " x " +
                     std::to_string(complement.cols()) + " for wrenches of dimension " +
                     std::to_string(d));
  if (facet_support.cols() > 0) {
    if (facet_support.rows() + complement.rows() != d - 1)
      throw InputError("pose cone: facets spanned by " + std::to_string(facet_support.rows()) +
                       " generators in a cone of rank " + std::to_string(d - complement.rows()));
    if (facet_support.minCoeff() < 0 || facet_support.maxCoeff() >= source.cols())
      throw InputError("pose cone: facet support index out of range (" +
                       std::to_string(source.cols()) + " generators)");
  }
  if (facet_support.cols() > 0 && explicit_facets.rows() > 0)
    throw InputError("pose cone: both a facet support and explicit facets");
  if (explicit_facets.rows() > 0 && explicit_facets.cols() != d)
    throw InputError("pose cone: explicit facets of the wrong dimension");
  cone.facets = facet_support.cols() > 0 ? facets_from_support(source, complement, facet_support)
                                         : std::move(explicit_facets);
  if (cone.facets.size() == 0) cone.facets.resize(0, d);
  cone.complement = std::move(complement);
  cone.facet_support = std::move(facet_support);
  return cone;
}

ResultingCone resulting_cone(const ContactFormation& cf, const Task& task) {
  return resulting_cone(cf, task, WrenchSpaceParams{});
}

ResultingCone resulting_cone(const ContactFormation& cf, const Task& task,
                             const WrenchSpaceParams& params) {
  params.validate();
  ResultingCone out;
  const int wd = wrench_dim(task);
  const bool outer = task.dim == 3 && params.facet_cone_sides > 0 && task.friction > 0;

  // The cone: conic hull of every pose's generators. At a fixed contact point the wrench map
  // f -> (f, p x f) is linear, so per distinct point the extreme rays of its force directions
  // (a cheap 3-D hull) give exactly the extreme wrenches; a 6-D hull of all generators would
  // cost seconds to minutes and is never needed.
  std::map<std::vector<long long>, std::pair<Eigen::Vector3d, std::vector<Eigen::Vector3d>>> by_point;
  for (const auto& pose : cf.poses)
    for (const auto& c : pose.contacts) {
      Eigen::Vector3d p = c.point;
      if (task.dim == 2) p.z() = 0;
      if (!p.allFinite()) throw InputError("CF '" + cf.name + "': contact point not finite");
      const std::vector<long long> key = {std::llround(p.x() * 1e9), std::llround(p.y() * 1e9),
                                          std::llround(p.z() * 1e9)};
      auto& g = by_point[key];
      g.first = p;
      g.second.push_back(unit_normal(c.normal, task.dim));
    }
  std::vector<Eigen::VectorXd> fine_cols, outer_cols;
  for (const auto& [key, group] : by_point) {
    const Eigen::Vector3d& p = group.first;
    std::vector<Eigen::Vector3d> edges;
    for (const auto& n : group.second)
      for (const auto& e : friction_cone_edges(n, task.friction, task.cone_sides, task.dim))
        edges.push_back(e);
    Eigen::MatrixXd dirs(3, static_cast<Eigen::Index>(edges.size()));
    for (size_t j = 0; j < edges.size(); ++j) dirs.col(j) = edges[j];
    const Eigen::MatrixXd rays = task.dim == 2 ? extreme_generators(dirs.topRows(2))
                                               : extreme_generators(dirs);
    for (int j = 0; j < rays.cols(); ++j) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e.head(rays.rows()) = rays.col(j);
      fine_cols.push_back(contact_wrench(p, e.normalized(), task.dim));
    }
    if (outer) {
      std::vector<Eigen::Vector3d> coarse;
      for (const auto& n : group.second)
        for (const auto& e : circumscribed_friction_edges(n, task.friction,
                                                          params.facet_cone_sides, 3))
          coarse.push_back(e);
      for (const auto& e : outer_rays(coarse, params.facet_cone_sides))
        outer_cols.push_back(contact_wrench(p, e, 3));
    }
  }
  auto to_matrix = [&](const std::vector<Eigen::VectorXd>& cols) {
    Eigen::MatrixXd m(wd, static_cast<Eigen::Index>(cols.size()));
    for (size_t j = 0; j < cols.size(); ++j) m.col(j) = cols[j];
    return m;
  };
  out.cone.generators = unique_directions(to_matrix(fine_cols));
  if (outer) {
    compute_facets_from(out.cone, unique_directions(to_matrix(outer_cols)));
  } else {
    compute_facets(out.cone);
  }

  // The paper's figures, per principal contact.
  const int groups = group_count(cf);
  double omega_sum = 0, omega_res_sum = 0;
  for (int group = -1; group < groups; ++group) {
    std::vector<Eigen::Vector3d> normals, edges;
    for (const auto& pose : cf.poses) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (const auto& c : pose.contacts) {
        if (std::max(c.principal, -1) != group) continue;
        const Eigen::Vector3d n = unit_normal(c.normal, task.dim);
        sum += n;
        ++count;
        if (task.dim == 3)
          for (const auto& e : friction_cone_edges(n, task.friction, task.cone_sides, 3))
            edges.push_back(e);
      }
      if (count > 0 && sum.norm() > 1e-12) normals.push_back(sum.normalized());
    }
    if (normals.empty()) continue;
    PrincipalConeFigures fig = task.dim == 2
                                   ? figures_2d(normals, task.friction)
                                   : figures_3d(normals, edges, task.friction, task.cone_sides);
    fig.principal = group;
    out.phi_res = std::max(out.phi_res, fig.phi_res);
    omega_sum += fig.omega;
    omega_res_sum += fig.omega_res;
    out.contacts.push_back(fig);
  }
  out.omega_ratio = (task.dim == 3 && omega_sum > 0) ? omega_res_sum / omega_sum : 1.0;
  return out;
}

double spherical_triangle_solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c) {
  const double triple = std::fabs(a.dot(b.cross(c)));
  const double denom = 1 + a.dot(b) + b.dot(c) + c.dot(a);
  return 2 * std::atan2(triple, denom);
}

double conic_hull_solid_angle(const std::vector<Eigen::Vector3d>& directions,
                              const Eigen::Vector3d& axis) {
  Gnomonic g(axis);
  std::vector<Eigen::Vector2d> pts;
  for (const auto& d : directions) {
    Eigen::Vector2d p;
    if (!g.project(d, p))
      throw Error("solid angle: a direction is not within 90 degrees of the axis");
    pts.push_back(p);
  }
  const std::vector<Eigen::Vector2d> poly = convex_hull_2d(pts, 1e-14);
  if (poly.size() < 3) return 0;
  double omega = 0;
  const Eigen::Vector3d a = g.lift(poly[0]);
  for (size_t i = 1; i + 1 < poly.size(); ++i)
    omega += spherical_triangle_solid_angle(a, g.lift(poly[i]), g.lift(poly[i + 1]));
  return omega;
}

}  // namespace cfid::model
