#include "estimator/model/body_geometry.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "common/demand.h"
#include "estimator/model/closest_points.h"
#include "estimator/model/mesh.h"

namespace cfid::model {

namespace {

using VertexPair = std::pair<int, int>;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

void bounding_sphere(const std::vector<Eigen::Vector3d>& pts, Element& el) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : el.vertices) c += pts[i];
  c /= static_cast<double>(el.vertices.size());
  double r = 0;
  for (int i : el.vertices) r = std::max(r, (pts[i] - c).norm());
  el.center = c;
  el.radius = r;
}

// The bounding box of the vertices, its diagonal, and an element "v<i>" per vertex.
void add_vertices(BodyGeometry& g) {
  const int nv = static_cast<int>(g.vertices.size());
  g.box_lo = g.box_hi = g.vertices[0];
  for (const auto& p : g.vertices) {
    g.box_lo = g.box_lo.cwiseMin(p);
    g.box_hi = g.box_hi.cwiseMax(p);
  }
  g.size = (g.box_hi - g.box_lo).norm();
  for (int i = 0; i < nv; ++i) {
    Element e;
    e.dim = 0;
    e.name = "v" + std::to_string(i);
    e.vertices = {i};
    e.center = g.vertices[i];
    g.vertex_ids.push_back(static_cast<int>(g.elements.size()));
    g.elements.push_back(e);
  }
}

// dim 2: edge "e<i>" runs from vertex i to i + 1, its outward normal to the right of it (the
// polygon runs counter-clockwise); a vertex is convex where the boundary turns left.
void add_polygon_edges(BodyGeometry& g) {
  const auto& vertices = g.vertices;
  const int nv = static_cast<int>(vertices.size());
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
    const int id = static_cast<int>(g.elements.size());
    e.sub = {g.vertex_ids[i], g.vertex_ids[j]};
    g.elements[g.vertex_ids[i]].super.push_back(id);
    g.elements[g.vertex_ids[j]].super.push_back(id);
    g.edge_ids.push_back(id);
    g.elements.push_back(e);
  }
  for (int i = 0; i < nv; ++i) {
    const Eigen::Vector3d& prev = vertices[(i + nv - 1) % nv];
    const Eigen::Vector3d& next = vertices[(i + 1) % nv];
    const Eigen::Vector3d a = vertices[i] - prev, b = next - vertices[i];
    g.elements[g.vertex_ids[i]].convex = cross2(a.head<2>(), b.head<2>()) > 1e-12 * a.norm() * b.norm();
  }
}

// dim 3: an edge "e<i>_<j>" (i < j) for each side of a face loop, in (i, j) order; returns
// their element ids by (i, j) and fills which face holds each directed side.
std::map<VertexPair, int> add_polyhedron_edges(BodyGeometry& g, const std::vector<std::vector<int>>& faces,
                                               std::map<VertexPair, int>& face_of_directed) {
  std::set<VertexPair> undirected;
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      face_of_directed[{a, b}] = static_cast<int>(f);
      undirected.insert({std::min(a, b), std::max(a, b)});
    }
  std::map<VertexPair, int> edge_id_of;
  for (const auto& ij : undirected) {
    Element e;
    e.dim = 1;
    e.name = "e" + std::to_string(ij.first) + "_" + std::to_string(ij.second);
    e.vertices = {ij.first, ij.second};
    const Eigen::Vector3d d = g.vertices[ij.second] - g.vertices[ij.first];
    e.length = d.norm();
    e.direction = d / e.length;
    bounding_sphere(g.vertices, e);
    const int id = static_cast<int>(g.elements.size());
    e.sub = {g.vertex_ids[ij.first], g.vertex_ids[ij.second]};
    g.elements[g.vertex_ids[ij.first]].super.push_back(id);
    g.elements[g.vertex_ids[ij.second]].super.push_back(id);
    edge_id_of[ij] = id;
    g.edge_ids.push_back(id);
    g.elements.push_back(e);
  }
  return edge_id_of;
}

// dim 3: a face "f<k>" per loop, with its plane, its loop in plane coordinates and its
// triangles; returns the face normals.
std::vector<Eigen::Vector3d> add_polyhedron_faces(BodyGeometry& g, const std::vector<std::vector<int>>& faces,
                                                  const std::map<VertexPair, int>& edge_id_of) {
  std::vector<Eigen::Vector3d> face_normal(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    Element e;
    e.dim = 2;
    e.name = "f" + std::to_string(f);
    e.vertices = faces[f];
    e.normal = loop_normal(g.vertices, faces[f]);
    face_normal[f] = e.normal;
    e.offset = e.normal.dot(g.vertices[faces[f][0]]);
    plane_basis(e.normal, e.u, e.v);
    for (int i : faces[f]) e.loop2d.emplace_back(g.vertices[i].dot(e.u), g.vertices[i].dot(e.v));
    bounding_sphere(g.vertices, e);
    const int id = static_cast<int>(g.elements.size());
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      const int eid = edge_id_of.at({std::min(a, b), std::max(a, b)});
      e.loop_edges.push_back(eid);
      e.sub.push_back(g.vertex_ids[a]);
      e.sub.push_back(eid);
      g.elements[g.vertex_ids[a]].super.push_back(id);
      g.elements[eid].super.push_back(id);
    }
    for (const auto& t : triangulate_polygon(e.loop2d))
      g.triangles.push_back({faces[f][t[0]], faces[f][t[1]], faces[f][t[2]]});
    g.face_ids.push_back(id);
    g.elements.push_back(e);
  }
  return face_normal;
}

// dim 3: edge convexity from the dihedral: with face F1 holding i -> j and F2 holding j -> i,
// the edge is convex when (n1 x n2) points along i -> j. A vertex is convex when all its
// edges are.
void classify_polyhedron_convexity(BodyGeometry& g, const std::map<VertexPair, int>& edge_id_of,
                                   const std::map<VertexPair, int>& face_of_directed,
                                   const std::vector<Eigen::Vector3d>& face_normal) {
  for (const auto& kv : edge_id_of) {
    const int i = kv.first.first, j = kv.first.second;
    Element& e = g.elements[kv.second];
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
  const int nv = static_cast<int>(g.vertices.size());
  for (int i = 0; i < nv; ++i) {
    bool convex = true;
    for (int s : g.elements[g.vertex_ids[i]].super)
      if (g.elements[s].dim == 1) convex = convex && g.elements[s].convex;
    g.elements[g.vertex_ids[i]].convex = convex;
  }
}

}  // namespace

BodyGeometry::BodyGeometry(const Body& body, int dim_in) : dim(dim_in) {
  if (dim == 2) {
    for (const auto& p : body.polygon) vertices.emplace_back(p.x(), p.y(), 0.0);
  } else {
    vertices = body.polyhedron.vertices;
  }
  const int nv = static_cast<int>(vertices.size());
  CFID_DEMAND(nv >= 3);
  add_vertices(*this);
  if (dim == 2) {
    add_polygon_edges(*this);
    return;
  }
  const auto& faces = body.polyhedron.faces;
  std::map<VertexPair, int> face_of_directed;
  const std::map<VertexPair, int> edge_id_of = add_polyhedron_edges(*this, faces, face_of_directed);
  const std::vector<Eigen::Vector3d> face_normal = add_polyhedron_faces(*this, faces, edge_id_of);
  classify_polyhedron_convexity(*this, edge_id_of, face_of_directed, face_normal);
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

}  // namespace cfid::model
