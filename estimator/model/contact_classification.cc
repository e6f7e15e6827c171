#include "estimator/model/contact_classification.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "estimator/model/closest_points.h"
#include "estimator/model/contact_name.h"
#include "estimator/model/mesh.h"
#include "estimator/model/pose.h"

namespace cfid::model {

namespace {

using ElementPair = std::pair<int, int>;  // (element id in B, element id in A)

// A touch of body G's element by a point: the smallest element of G it is attributed to.
// Reduction goes to convex sub-elements only (a concave corner keeps the face / edge).
struct PointTouch {
  bool touches = false;
  int element = -1;
};

// The convex end of edge `edge_id` within `tol` of c (the nearer one), or the edge itself.
int reduce_to_end(const BodyGeometry& g, int edge_id, const Eigen::Vector3d& c, double tol) {
  const Element& e = g.elements[edge_id];
  int out = edge_id;
  double best = tol;
  for (int k = 0; k < 2; ++k) {
    const int vid = g.vertex_ids[e.vertices[k]];
    const double d = (g.vertices[e.vertices[k]] - c).norm();
    if (g.elements[vid].convex && d <= best) {
      best = d;
      out = vid;
    }
  }
  return out;
}

PointTouch point_on_edge(const BodyGeometry& g, int edge_id, const Eigen::Vector3d& p, double tol) {
  PointTouch out;
  const Element& e = g.elements[edge_id];
  const Eigen::Vector3d& a = g.vertices[e.vertices[0]];
  const Eigen::Vector3d& b = g.vertices[e.vertices[1]];
  const Eigen::Vector3d c = closest_on_segment(a, b, p);
  if ((c - p).norm() > tol) return out;
  out.touches = true;
  out.element = reduce_to_end(g, edge_id, p, tol);
  return out;
}

PointTouch point_on_face(const BodyGeometry& g, int face_id, const Eigen::Vector3d& p, double tol) {
  PointTouch out;
  const Element& f = g.elements[face_id];
  if ((p - f.center).norm() > f.radius + tol) return out;
  const double s = f.normal.dot(p) - f.offset;
  if (std::abs(s) > tol) return out;
  const Eigen::Vector2d q(p.dot(f.u), p.dot(f.v));
  const bool inside = point_in_polygon(f.loop2d, q);
  const size_t m = f.loop2d.size();
  double boundary = 1e300, convex_best = 1e300;
  int convex_edge = -1;
  for (size_t k = 0; k < m; ++k) {
    const double d = dist_point_segment2(f.loop2d[k], f.loop2d[(k + 1) % m], q);
    boundary = std::min(boundary, d);
    // On a seam between coplanar faces the touch belongs to the face with the lower id only.
    const Element& seam = g.elements[f.loop_edges[k]];
    if (seam.flat && d <= tol)
      for (int other : seam.super)
        if (other != face_id && other < face_id) return out;
    if (g.elements[f.loop_edges[k]].convex && d <= tol && d < convex_best) {
      convex_best = d;
      convex_edge = f.loop_edges[k];
    }
  }
  if (!inside && boundary > tol) return out;
  out.touches = true;
  out.element = face_id;
  if (convex_edge >= 0) out.element = reduce_to_end(g, convex_edge, p - s * f.normal, tol);
  return out;
}

// A touch between an element of B and one of A, at a point in A's frame.
struct Touch {
  int b, a;
  Eigen::Vector3d point;
};

// B at a pose: the transform, its inverse, B's vertices in A's frame and a sphere about B.
struct PlacedB {
  Eigen::Isometry3d tf, inv;
  std::vector<Eigen::Vector3d> vertices;
  Eigen::Vector3d center;
  double radius;
};

PlacedB place_b(const BodyGeometry& b, int task_dim, double tol, const Pose& pose) {
  PlacedB out;
  out.tf = pose_transform(pose, task_dim);
  out.inv = out.tf.inverse();
  out.vertices.resize(b.vertices.size());
  for (size_t i = 0; i < out.vertices.size(); ++i) out.vertices[i] = out.tf * b.vertices[i];
  out.center = out.tf * (0.5 * (b.box_lo + b.box_hi));
  out.radius = 0.5 * b.size + tol;
  return out;
}

bool near_b(const PlacedB& pb, const Element& ae) { return (ae.center - pb.center).norm() <= ae.radius + pb.radius; }

using PointOn = PointTouch (*)(const BodyGeometry& g, int id, const Eigen::Vector3d& p, double tol);

// B's vertices on A's top elements, then A's vertices on B's: edges by point_on_edge in dim 2,
// faces by point_on_face in dim 3.
void vertex_touches(const BodyGeometry& a, const BodyGeometry& b, const PlacedB& pb, double tol, int task_dim,
                    std::vector<Touch>& touches) {
  const PointOn point_on = task_dim == 2 ? point_on_edge : point_on_face;
  const std::vector<int>& a_ids = task_dim == 2 ? a.edge_ids : a.face_ids;
  const std::vector<int>& b_ids = task_dim == 2 ? b.edge_ids : b.face_ids;
  for (int ae : a_ids) {
    if (!near_b(pb, a.elements[ae])) continue;
    for (size_t i = 0; i < pb.vertices.size(); ++i) {
      const PointTouch pt = point_on(a, ae, pb.vertices[i], tol);
      if (pt.touches) touches.push_back({b.vertex_ids[i], pt.element, pb.vertices[i]});
    }
  }
  for (size_t j = 0; j < a.vertices.size(); ++j) {
    const Eigen::Vector3d& p = a.vertices[j];
    if ((p - pb.center).norm() > pb.radius) continue;
    const Eigen::Vector3d local = pb.inv * p;
    for (int be : b_ids) {
      const PointTouch pt = point_on(b, be, local, tol);
      if (pt.touches) touches.push_back({pt.element, a.vertex_ids[j], p});
    }
  }
}

// dim 3: B's edges on A's edges, each side reduced to a convex end it touches at.
void edge_edge_touches(const BodyGeometry& a, const BodyGeometry& b, const PlacedB& pb, double tol,
                       std::vector<Touch>& touches) {
  for (int ae : a.edge_ids) {
    const Element& e = a.elements[ae];
    if (!near_b(pb, e)) continue;
    const Eigen::Vector3d& a0 = a.vertices[e.vertices[0]];
    const Eigen::Vector3d& a1 = a.vertices[e.vertices[1]];
    for (int be : b.edge_ids) {
      const Element& f = b.elements[be];
      Eigen::Vector3d cb, ca;
      closest_segments(pb.vertices[f.vertices[0]], pb.vertices[f.vertices[1]], a0, a1, cb, ca);
      if ((cb - ca).norm() > tol) continue;
      const int bmin = reduce_to_end(b, be, pb.inv * cb, tol);
      const int amin = reduce_to_end(a, ae, ca, tol);
      touches.push_back({bmin, amin, 0.5 * (cb + ca)});
    }
  }
}

// Touching points of every pair (X, Y) with X on B holding the touch's B element, Y on A
// holding its A element; `direct` gets the touches that are principal contacts themselves.
std::map<ElementPair, std::vector<Eigen::Vector3d>> touching_points(const BodyGeometry& a, const BodyGeometry& b,
                                                                    int task_dim, const std::vector<Touch>& touches,
                                                                    std::set<ElementPair>& direct) {
  std::map<ElementPair, std::vector<Eigen::Vector3d>> points;
  for (const auto& t : touches) {
    if (principal_kind(task_dim, b.elements[t.b].dim, a.elements[t.a].dim) &&
        b.elements[t.b].dim + a.elements[t.a].dim == task_dim - 1)
      direct.insert({t.b, t.a});
    std::vector<int> xs{t.b}, ys{t.a};
    xs.insert(xs.end(), b.elements[t.b].super.begin(), b.elements[t.b].super.end());
    ys.insert(ys.end(), a.elements[t.a].super.begin(), a.elements[t.a].super.end());
    for (int x : xs)
      for (int y : ys) points[{x, y}].push_back(t.point);
  }
  return points;
}

// Two of the points farther apart than `distinct`?
bool two_distinct(const std::vector<Eigen::Vector3d>& p, double distinct) {
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      if ((p[i] - p[j]).norm() > distinct) return true;
  return false;
}

// Three of the points not within `distinct` of one line?
bool three_noncollinear(const std::vector<Eigen::Vector3d>& p, double distinct) {
  size_t bi = 0, bj = 0;
  double best = 0;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j)
      if ((p[i] - p[j]).norm() > best) {
        best = (p[i] - p[j]).norm();
        bi = i;
        bj = j;
      }
  if (best <= distinct) return false;
  const Eigen::Vector3d d = (p[bj] - p[bi]) / best;
  for (const auto& q : p) {
    const Eigen::Vector3d r = q - p[bi];
    if ((r - r.dot(d) * d).norm() > distinct) return true;
  }
  return false;
}

// The pairs that hold: a direct touch, or enough distinct points on two higher elements.
// Two touching points are distinct when farther apart than twice the tolerance: one touch
// seen from both sides (B's vertex near A's concave corner vertex) can be up to
// tol * sqrt(3) apart.
std::vector<ElementPair> holding_pairs(const BodyGeometry& a, const BodyGeometry& b,
                                       const std::map<ElementPair, std::vector<Eigen::Vector3d>>& points,
                                       const std::set<ElementPair>& direct, double tol) {
  const double distinct = 2 * tol;
  std::vector<ElementPair> holding;
  for (const auto& kv : points) {
    const int bd = b.elements[kv.first.first].dim, ad = a.elements[kv.first.second].dim;
    bool holds = direct.count(kv.first) > 0;
    if (!holds && bd >= 1 && ad >= 1)
      holds = (bd == 2 && ad == 2) ? three_noncollinear(kv.second, distinct) : two_distinct(kv.second, distinct);
    if (holds) holding.push_back(kv.first);
  }
  return holding;
}

}  // namespace

std::vector<ContactPair> classify_contact_pairs(const BodyGeometry& a, const BodyGeometry& b, int task_dim,
                                                double tolerance, const Pose& pose) {
  const PlacedB pb = place_b(b, task_dim, tolerance, pose);
  std::vector<Touch> touches;
  vertex_touches(a, b, pb, tolerance, task_dim, touches);
  if (task_dim != 2) edge_edge_touches(a, b, pb, tolerance, touches);
  std::set<ElementPair> direct;
  const auto points = touching_points(a, b, task_dim, touches, direct);
  const std::vector<ElementPair> holding = holding_pairs(a, b, points, direct, tolerance);
  // A holding pair explains every holding pair of its sub-elements; what is left and of a
  // principal kind with a named A element is a principal contact.
  std::vector<ContactPair> out;
  for (const auto& h : holding) {
    bool explained = false;
    for (const auto& H : holding)
      if (H != h && b.in_closure(h.first, H.first) && a.in_closure(h.second, H.second)) explained = true;
    if (explained) continue;
    const Element& be = b.elements[h.first];
    const Element& ae = a.elements[h.second];
    if (!principal_kind(task_dim, be.dim, ae.dim) || !a.named(h.second)) continue;
    out.push_back({h.first, h.second, contact_name(be.name, ae.name)});
  }
  std::sort(out.begin(), out.end(), [](const ContactPair& x, const ContactPair& y) { return x.name < y.name; });
  return out;
}

}  // namespace cfid::model
