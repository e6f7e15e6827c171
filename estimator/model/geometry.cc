#include "estimator/model/geometry.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "common/demand.h"
#include "estimator/model/mesh.h"

namespace cfid::model {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  if (l2 <= 0) return a;
  const double s = std::clamp((p - a).dot(d) / l2, 0.0, 1.0);
  return a + s * d;
}

double dist_point_segment2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - p).norm();
}

// Closest points of segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9).
void closest_segments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                      const Eigen::Vector3d& q2, Eigen::Vector3d& c1, Eigen::Vector3d& c2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  const double eps = 1e-30;
  if (a <= eps && e <= eps) {
    c1 = p1;
    c2 = p2;
    return;
  }
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
}

void bounding_sphere(const std::vector<Eigen::Vector3d>& pts, Element& el) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : el.vertices) c += pts[i];
  c /= static_cast<double>(el.vertices.size());
  double r = 0;
  for (int i : el.vertices) r = std::max(r, (pts[i] - c).norm());
  el.center = c;
  el.radius = r;
}

// A touch of body G's element by a point: the smallest element of G it is attributed to.
// Reduction goes to convex sub-elements only (a concave corner keeps the face / edge).
struct PointTouch {
  bool touches = false;
  int element = -1;
};

PointTouch point_on_edge(const BodyGeometry& g, int edge_id, const Eigen::Vector3d& p, double tol) {
  PointTouch out;
  const Element& e = g.elements[edge_id];
  const Eigen::Vector3d& a = g.vertices[e.vertices[0]];
  const Eigen::Vector3d& b = g.vertices[e.vertices[1]];
  const Eigen::Vector3d c = closest_on_segment(a, b, p);
  if ((c - p).norm() > tol) return out;
  out.touches = true;
  out.element = edge_id;
  double best = tol;
  for (int k = 0; k < 2; ++k) {
    const int vid = g.vertex_ids[e.vertices[k]];
    const double d = (g.vertices[e.vertices[k]] - p).norm();
    if (g.elements[vid].convex && d <= best) {
      best = d;
      out.element = vid;
    }
  }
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
  if (convex_edge >= 0) {
    out.element = convex_edge;
    const Eigen::Vector3d on_plane = p - s * f.normal;
    const Element& e = g.elements[convex_edge];
    double best = tol;
    for (int k = 0; k < 2; ++k) {
      const int vid = g.vertex_ids[e.vertices[k]];
      const double d = (g.vertices[e.vertices[k]] - on_plane).norm();
      if (g.elements[vid].convex && d <= best) {
        best = d;
        out.element = vid;
      }
    }
  }
  return out;
}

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

}  // namespace

// ---------------------------------------------------------------- poses and names

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Eigen::Isometry3d pose_transform(const Pose& pose, int dim) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (dim == 2) {
    t.linear() = Eigen::AngleAxisd(pose[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(pose[0], pose[1], 0);
  } else {
    Eigen::Quaterniond q(pose[3], pose[4], pose[5], pose[6]);
    const double n = q.norm();
    if (n > 0) q.coeffs() /= n;
    t.linear() = q.toRotationMatrix();
    t.translation() = pose.head<3>();
  }
  return t;
}

Pose make_pose(const Eigen::Isometry3d& transform, int dim) {
  Pose p = Pose::Zero();
  if (dim == 2) {
    p[0] = transform.translation().x();
    p[1] = transform.translation().y();
    p[2] = std::atan2(transform.linear()(1, 0), transform.linear()(0, 0));
  } else {
    p.head<3>() = transform.translation();
    Eigen::Quaterniond q(transform.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one representative of +-q
    p[3] = q.w();
    p[4] = q.x();
    p[5] = q.y();
    p[6] = q.z();
  }
  return p;
}

Pose make_pose_2d(double x, double y, double theta) {
  Pose p = Pose::Zero();
  p[0] = x;
  p[1] = y;
  p[2] = theta;
  return p;
}

std::string contact_name(const std::string& b_element, const std::string& a_element) {
  return "B." + b_element + "/A." + a_element;
}

bool split_contact(const std::string& contact, std::string& b_element, std::string& a_element) {
  if (contact.size() < 8 || contact.compare(0, 2, "B.") != 0) return false;
  const size_t slash = contact.find("/A.");
  if (slash == std::string::npos || slash < 3) return false;
  b_element = contact.substr(2, slash - 2);
  a_element = contact.substr(slash + 3);
  return !a_element.empty() && a_element.find('/') == std::string::npos;
}

std::string cf_name(std::vector<std::string> contacts) {
  if (contacts.empty()) return "none";
  std::sort(contacts.begin(), contacts.end());
  std::string out;
  for (const auto& c : contacts) out += (out.empty() ? "" : " + ") + c;
  return out;
}

std::vector<std::string> split_cf_name(const std::string& name) {
  std::vector<std::string> out;
  if (name == "none" || name.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t k = name.find(" + ", start);
    out.push_back(name.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 3;
  }
  return out;
}

bool principal_kind(int task_dim, int b_dim, int a_dim) {
  if (task_dim == 2) return (b_dim == 0 && a_dim == 1) || (b_dim == 1 && a_dim == 0) || (b_dim == 1 && a_dim == 1);
  if (b_dim == 0) return a_dim == 2;
  if (a_dim == 0) return b_dim == 2;
  return b_dim >= 1 && a_dim >= 1;
}

// ---------------------------------------------------------------- bodies

BodyGeometry::BodyGeometry(const Body& body, int dim_in) : dim(dim_in) {
  if (dim == 2) {
    for (const auto& p : body.polygon) vertices.emplace_back(p.x(), p.y(), 0.0);
  } else {
    vertices = body.polyhedron.vertices;
  }
  const int nv = static_cast<int>(vertices.size());
  CFID_DEMAND(nv >= 3);
  box_lo = box_hi = vertices[0];
  for (const auto& p : vertices) {
    box_lo = box_lo.cwiseMin(p);
    box_hi = box_hi.cwiseMax(p);
  }
  size = (box_hi - box_lo).norm();
  for (int i = 0; i < nv; ++i) {
    Element e;
    e.dim = 0;
    e.name = "v" + std::to_string(i);
    e.vertices = {i};
    e.center = vertices[i];
    vertex_ids.push_back(static_cast<int>(elements.size()));
    elements.push_back(e);
  }
  if (dim == 2) {
    for (int i = 0; i < nv; ++i) {
      const int j = (i + 1) % nv;
      Element e;
      e.dim = 1;
      e.name = "e" + std::to_string(i);
      e.vertices = {i, j};
      const Eigen::Vector3d d = vertices[j] - vertices[i];
      e.length = d.norm();
      e.direction = d / e.length;
      e.normal = Eigen::Vector3d(e.direction.y(), -e.direction.x(), 0);
      e.offset = e.normal.dot(vertices[i]);
      bounding_sphere(vertices, e);
      const int id = static_cast<int>(elements.size());
      e.sub = {vertex_ids[i], vertex_ids[j]};
      elements[vertex_ids[i]].super.push_back(id);
      elements[vertex_ids[j]].super.push_back(id);
      edge_ids.push_back(id);
      elements.push_back(e);
    }
    for (int i = 0; i < nv; ++i) {
      const Eigen::Vector3d& prev = vertices[(i + nv - 1) % nv];
      const Eigen::Vector3d& next = vertices[(i + 1) % nv];
      const Eigen::Vector3d a = vertices[i] - prev, b = next - vertices[i];
      elements[vertex_ids[i]].convex = cross2(a.head<2>(), b.head<2>()) > 1e-12 * a.norm() * b.norm();
    }
    return;
  }
  // dim 3: edges from the face loops, ordered by (i, j).
  const auto& faces = body.polyhedron.faces;
  std::map<std::pair<int, int>, int> face_of_directed;
  std::set<std::pair<int, int>> undirected;
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      face_of_directed[{a, b}] = static_cast<int>(f);
      undirected.insert({std::min(a, b), std::max(a, b)});
    }
  std::map<std::pair<int, int>, int> edge_id_of;
  for (const auto& ij : undirected) {
    Element e;
    e.dim = 1;
    e.name = "e" + std::to_string(ij.first) + "_" + std::to_string(ij.second);
    e.vertices = {ij.first, ij.second};
    const Eigen::Vector3d d = vertices[ij.second] - vertices[ij.first];
    e.length = d.norm();
    e.direction = d / e.length;
    bounding_sphere(vertices, e);
    const int id = static_cast<int>(elements.size());
    e.sub = {vertex_ids[ij.first], vertex_ids[ij.second]};
    elements[vertex_ids[ij.first]].super.push_back(id);
    elements[vertex_ids[ij.second]].super.push_back(id);
    edge_id_of[ij] = id;
    edge_ids.push_back(id);
    elements.push_back(e);
  }
  std::vector<Eigen::Vector3d> face_normal(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    Element e;
    e.dim = 2;
    e.name = "f" + std::to_string(f);
    e.vertices = faces[f];
    e.normal = loop_normal(vertices, faces[f]);
    face_normal[f] = e.normal;
    e.offset = e.normal.dot(vertices[faces[f][0]]);
    plane_basis(e.normal, e.u, e.v);
    for (int i : faces[f]) e.loop2d.emplace_back(vertices[i].dot(e.u), vertices[i].dot(e.v));
    bounding_sphere(vertices, e);
    const int id = static_cast<int>(elements.size());
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      const int eid = edge_id_of.at({std::min(a, b), std::max(a, b)});
      e.loop_edges.push_back(eid);
      e.sub.push_back(vertex_ids[a]);
      e.sub.push_back(eid);
      elements[vertex_ids[a]].super.push_back(id);
      elements[eid].super.push_back(id);
    }
    for (const auto& t : triangulate_polygon(e.loop2d))
      triangles.push_back({faces[f][t[0]], faces[f][t[1]], faces[f][t[2]]});
    face_ids.push_back(id);
    elements.push_back(e);
  }
  // Edge convexity from the dihedral: with face F1 holding i -> j and F2 holding j -> i,
  // the edge is convex when (n1 x n2) points along i -> j.
  for (const auto& kv : edge_id_of) {
    const int i = kv.first.first, j = kv.first.second;
    Element& e = elements[kv.second];
    auto f1 = face_of_directed.find({i, j});
    auto f2 = face_of_directed.find({j, i});
    if (f1 == face_of_directed.end() || f2 == face_of_directed.end()) {
      e.convex = false;
      continue;
    }
    const Eigen::Vector3d n1 = face_normal[f1->second], n2 = face_normal[f2->second];
    e.convex = n1.cross(n2).dot(e.direction) > 1e-9;
    e.flat = n1.dot(n2) > 1 - 1e-9;
    // A convex edge's outward direction: between its two faces (used for edge/edge normals).
    e.normal = (n1 + n2).normalized();
  }
  for (int i = 0; i < nv; ++i) {
    bool convex = true;
    for (int s : elements[vertex_ids[i]].super)
      if (elements[s].dim == 1) convex = convex && elements[s].convex;
    elements[vertex_ids[i]].convex = convex;
  }
}

int BodyGeometry::find(const std::string& name) const {
  for (size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == name) return static_cast<int>(i);
  return -1;
}

bool BodyGeometry::in_closure(int sub_id, int id) const {
  if (sub_id == id) return true;
  const auto& s = elements[id].sub;
  return std::find(s.begin(), s.end(), sub_id) != s.end();
}

Eigen::Vector3d BodyGeometry::closest_point(int id, const Eigen::Vector3d& p) const {
  const Element& e = elements[id];
  if (e.dim == 0) return vertices[e.vertices[0]];
  if (e.dim == 1) return closest_on_segment(vertices[e.vertices[0]], vertices[e.vertices[1]], p);
  const double s = e.normal.dot(p) - e.offset;
  const Eigen::Vector3d on_plane = p - s * e.normal;
  const Eigen::Vector2d q(p.dot(e.u), p.dot(e.v));
  if (point_in_polygon(e.loop2d, q)) return on_plane;
  Eigen::Vector3d best = vertices[e.vertices[0]];
  double best_d = 1e300;
  for (size_t k = 0; k < e.vertices.size(); ++k) {
    const Eigen::Vector3d c =
        closest_on_segment(vertices[e.vertices[k]], vertices[e.vertices[(k + 1) % e.vertices.size()]], p);
    const double d = (c - p).norm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

bool BodyGeometry::contains(const Eigen::Vector3d& p) const {
  if (dim == 2) {
    std::vector<Eigen::Vector2d> poly;
    for (const auto& v : vertices) poly.push_back(v.head<2>());
    return point_in_polygon(poly, p.head<2>());
  }
  if ((p.array() < box_lo.array()).any() || (p.array() > box_hi.array()).any()) return false;
  // Generalised winding number: the solid angle of the closed surface seen from p / 4 pi.
  double omega = 0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]] - p, b = vertices[t[1]] - p, c = vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    omega += 2 * std::atan2(num, den);
  }
  return omega > 2 * M_PI;
}

// ---------------------------------------------------------------- task geometry

struct TaskGeometry::Fcl {
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> a, b, b_eroded;
};

namespace {

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> make_bvh(const std::vector<Eigen::Vector3d>& pts,
                                                      const std::vector<std::array<int, 3>>& tris) {
  auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> ps(pts.begin(), pts.end());
  std::vector<fcl::Triangle> ts;
  for (const auto& t : tris) ts.emplace_back(t[0], t[1], t[2]);
  m->beginModel(static_cast<int>(ts.size()), static_cast<int>(ps.size()));
  m->addSubModel(ps, ts);
  m->endModel();
  return m;
}

// dim 2: the polygon extruded over z in [-h, h].
void extrude(const std::vector<Eigen::Vector3d>& polygon, double h, std::vector<Eigen::Vector3d>& pts,
             std::vector<std::array<int, 3>>& tris) {
  const int n = static_cast<int>(polygon.size());
  pts.clear();
  tris.clear();
  for (const auto& p : polygon) pts.emplace_back(p.x(), p.y(), -h);
  for (const auto& p : polygon) pts.emplace_back(p.x(), p.y(), h);
  std::vector<Eigen::Vector2d> p2;
  for (const auto& p : polygon) p2.push_back(p.head<2>());
  for (const auto& t : triangulate_polygon(p2)) {
    tris.push_back({t[0], t[2], t[1]});            // bottom, facing -z
    tris.push_back({n + t[0], n + t[1], n + t[2]});  // top
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    tris.push_back({i, j, n + j});
    tris.push_back({i, n + j, n + i});
  }
}

}  // namespace

TaskGeometry::TaskGeometry(const Task& task)
    : task_(task), a_(task.a, task.dim), b_(task.b, task.dim), fcl_(std::make_unique<Fcl>()) {
  const double tol = task_.contact_tolerance;
  // B eroded by the tolerance: each vertex moved so that every incident face (edge) plane
  // moves inward by tol (exact for vertices of degree 2 in dim 2 and 3 in dim 3).
  const int nv = static_cast<int>(b_.vertices.size());
  b_eroded_.resize(nv);
  for (int i = 0; i < nv; ++i) {
    std::vector<Eigen::Vector3d> normals;
    for (int s : b_.elements[b_.vertex_ids[i]].super)
      if (b_.elements[s].dim == b_.top_dim()) normals.push_back(b_.elements[s].normal);
    const int dims = task.dim == 2 ? 2 : 3;
    Eigen::MatrixXd n(normals.size(), dims);
    Eigen::VectorXd rhs(normals.size());
    for (size_t k = 0; k < normals.size(); ++k) {
      n.row(k) = normals[k].head(dims).transpose();
      rhs[k] = -tol;
    }
    const Eigen::VectorXd delta = n.completeOrthogonalDecomposition().solve(rhs);
    b_eroded_[i] = b_.vertices[i];
    b_eroded_[i].head(dims) += delta;
  }
  if (task.dim == 2) {
    const double h = 10 * (a_.size + b_.size);
    std::vector<Eigen::Vector3d> pts;
    std::vector<std::array<int, 3>> tris;
    extrude(a_.vertices, h, pts, tris);
    fcl_->a = make_bvh(pts, tris);
    extrude(b_.vertices, h / 2, pts, tris);
    fcl_->b = make_bvh(pts, tris);
    extrude(b_eroded_, h / 2, pts, tris);
    fcl_->b_eroded = make_bvh(pts, tris);
  } else {
    fcl_->a = make_bvh(a_.vertices, a_.triangles);
    fcl_->b = make_bvh(b_.vertices, b_.triangles);
    fcl_->b_eroded = make_bvh(b_eroded_, b_.triangles);
  }
}

TaskGeometry::~TaskGeometry() = default;

bool TaskGeometry::in_limits(const Pose& pose) const {
  const auto in = [](const Range& r, double v) { return v >= r.lo - 1e-12 && v <= r.hi + 1e-12; };
  if (task_.dim == 2) return in(task_.x, pose[0]) && in(task_.y, pose[1]) && in(task_.theta, pose[2]);
  if (!(in(task_.x, pose[0]) && in(task_.y, pose[1]) && in(task_.z, pose[2]))) return false;
  const Eigen::Vector3d rpy = rpy_from_rotation(pose_transform(pose, 3).linear());
  return in(task_.roll, rpy[0]) && in(task_.pitch, rpy[1]) && in(task_.yaw, rpy[2]);
}

bool TaskGeometry::penetrates(const Pose& pose) const {
  const Eigen::Isometry3d t = pose_transform(pose, task_.dim);
  fcl::CollisionObjectd oa(fcl_->a, fcl::Transform3d::Identity());
  fcl::Transform3d tb = fcl::Transform3d::Identity();
  tb.linear() = t.linear();
  tb.translation() = t.translation();
  fcl::CollisionObjectd ob(fcl_->b_eroded, tb);
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&oa, &ob, request, result);
  if (result.isCollision()) return true;
  // No surface crossing: B is entirely inside A, or apart (A inside B is not checked: B is
  // the smaller, held part).
  return a_.contains(t * b_eroded_[0]);
}

double TaskGeometry::distance(const Pose& pose) const {
  const Eigen::Isometry3d t = pose_transform(pose, task_.dim);
  fcl::CollisionObjectd oa(fcl_->a, fcl::Transform3d::Identity());
  fcl::Transform3d tb = fcl::Transform3d::Identity();
  tb.linear() = t.linear();
  tb.translation() = t.translation();
  fcl::CollisionObjectd ob(fcl_->b, tb);
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&oa, &ob, request, result);
  return std::max(0.0, result.min_distance);
}

bool TaskGeometry::resolve_contact(const std::string& contact, ContactPair& out) const {
  std::string bn, an;
  if (!split_contact(contact, bn, an)) return false;
  out.b = b_.find(bn);
  out.a = a_.find(an);
  if (out.b < 0 || out.a < 0) return false;
  if (!principal_kind(task_.dim, b_.elements[out.b].dim, a_.elements[out.a].dim)) return false;
  if (!a_.named(out.a)) return false;
  out.name = contact;
  return true;
}

std::vector<ContactPair> TaskGeometry::classify_pairs(const Pose& pose) const {
  const double tol = task_.contact_tolerance;
  const Eigen::Isometry3d tf = pose_transform(pose, task_.dim);
  const Eigen::Isometry3d inv = tf.inverse();
  std::vector<Eigen::Vector3d> wb(b_.vertices.size());
  for (size_t i = 0; i < wb.size(); ++i) wb[i] = tf * b_.vertices[i];
  const Eigen::Vector3d b_center = tf * (0.5 * (b_.box_lo + b_.box_hi));
  const double b_radius = 0.5 * b_.size + tol;

  struct Touch {
    int b, a;
    Eigen::Vector3d point;
  };
  std::vector<Touch> touches;
  const auto near_b = [&](const Element& ae) { return (ae.center - b_center).norm() <= ae.radius + b_radius; };

  if (task_.dim == 2) {
    for (int ae : a_.edge_ids) {
      if (!near_b(a_.elements[ae])) continue;
      for (size_t i = 0; i < wb.size(); ++i) {
        const PointTouch pt = point_on_edge(a_, ae, wb[i], tol);
        if (pt.touches) touches.push_back({b_.vertex_ids[i], pt.element, wb[i]});
      }
    }
    for (size_t j = 0; j < a_.vertices.size(); ++j) {
      const Eigen::Vector3d& p = a_.vertices[j];
      if ((p - b_center).norm() > b_radius) continue;
      const Eigen::Vector3d local = inv * p;
      for (int be : b_.edge_ids) {
        const PointTouch pt = point_on_edge(b_, be, local, tol);
        if (pt.touches) touches.push_back({pt.element, a_.vertex_ids[j], p});
      }
    }
  } else {
    for (int af : a_.face_ids) {
      if (!near_b(a_.elements[af])) continue;
      for (size_t i = 0; i < wb.size(); ++i) {
        const PointTouch pt = point_on_face(a_, af, wb[i], tol);
        if (pt.touches) touches.push_back({b_.vertex_ids[i], pt.element, wb[i]});
      }
    }
    for (size_t j = 0; j < a_.vertices.size(); ++j) {
      const Eigen::Vector3d& p = a_.vertices[j];
      if ((p - b_center).norm() > b_radius) continue;
      const Eigen::Vector3d local = inv * p;
      for (int bf : b_.face_ids) {
        const PointTouch pt = point_on_face(b_, bf, local, tol);
        if (pt.touches) touches.push_back({pt.element, a_.vertex_ids[j], p});
      }
    }
    for (int ae : a_.edge_ids) {
      const Element& e = a_.elements[ae];
      if (!near_b(e)) continue;
      const Eigen::Vector3d& a0 = a_.vertices[e.vertices[0]];
      const Eigen::Vector3d& a1 = a_.vertices[e.vertices[1]];
      for (int be : b_.edge_ids) {
        const Element& f = b_.elements[be];
        Eigen::Vector3d cb, ca;
        closest_segments(wb[f.vertices[0]], wb[f.vertices[1]], a0, a1, cb, ca);
        if ((cb - ca).norm() > tol) continue;
        const int bmin = reduce_to_end(b_, be, inv * cb, tol);
        const int amin = reduce_to_end(a_, ae, ca, tol);
        touches.push_back({bmin, amin, 0.5 * (cb + ca)});
      }
    }
  }

  // Touching points of every pair (X, Y) with X on B holding the touch's B element, Y on A
  // holding its A element.
  std::map<std::pair<int, int>, std::vector<Eigen::Vector3d>> points;
  std::set<std::pair<int, int>> direct;
  for (const auto& t : touches) {
    if (principal_kind(task_.dim, b_.elements[t.b].dim, a_.elements[t.a].dim) &&
        b_.elements[t.b].dim + a_.elements[t.a].dim == task_.dim - 1)
      direct.insert({t.b, t.a});
    std::vector<int> xs{t.b}, ys{t.a};
    xs.insert(xs.end(), b_.elements[t.b].super.begin(), b_.elements[t.b].super.end());
    ys.insert(ys.end(), a_.elements[t.a].super.begin(), a_.elements[t.a].super.end());
    for (int x : xs)
      for (int y : ys) points[{x, y}].push_back(t.point);
  }
  // Two touching points are distinct when farther apart than twice the tolerance: one touch
  // seen from both sides (B's vertex near A's concave corner vertex) can be up to
  // tol * sqrt(3) apart.
  const double distinct = 2 * tol;
  const auto distinct2 = [&](const std::vector<Eigen::Vector3d>& p) {
    for (size_t i = 0; i < p.size(); ++i)
      for (size_t j = i + 1; j < p.size(); ++j)
        if ((p[i] - p[j]).norm() > distinct) return true;
    return false;
  };
  const auto noncollinear3 = [&](const std::vector<Eigen::Vector3d>& p) {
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
  };
  std::vector<std::pair<int, int>> holding;
  for (const auto& kv : points) {
    const int bd = b_.elements[kv.first.first].dim, ad = a_.elements[kv.first.second].dim;
    bool holds = direct.count(kv.first) > 0;
    if (!holds && bd >= 1 && ad >= 1) holds = (bd == 2 && ad == 2) ? noncollinear3(kv.second) : distinct2(kv.second);
    if (holds) holding.push_back(kv.first);
  }
  std::vector<ContactPair> out;
  for (const auto& h : holding) {
    bool explained = false;
    for (const auto& H : holding)
      if (H != h && b_.in_closure(h.first, H.first) && a_.in_closure(h.second, H.second)) explained = true;
    if (explained) continue;
    const Element& be = b_.elements[h.first];
    const Element& ae = a_.elements[h.second];
    if (!principal_kind(task_.dim, be.dim, ae.dim) || !a_.named(h.second)) continue;
    out.push_back({h.first, h.second, contact_name(be.name, ae.name)});
  }
  std::sort(out.begin(), out.end(), [](const ContactPair& x, const ContactPair& y) { return x.name < y.name; });
  return out;
}

std::vector<std::string> TaskGeometry::classify(const Pose& pose) const {
  std::vector<std::string> out;
  for (const auto& c : classify_pairs(pose)) out.push_back(c.name);
  return out;
}

std::vector<std::string> classify_contacts(const Task& task, const Pose& pose) {
  return TaskGeometry(task).classify(pose);
}

bool penetrates(const Task& task, const Pose& pose) { return TaskGeometry(task).penetrates(pose); }

}  // namespace cfid::model
