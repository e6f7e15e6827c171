#include "estimator/model/mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace cfid::model {

namespace {

// Deduplicates vertices by exact coordinates, keeping the order of first appearance.
class VertexPool {
 public:
  explicit VertexPool(TriangleMesh& mesh) : mesh_(mesh) {}
  int add(const Eigen::Vector3d& p) {
    auto key = std::make_tuple(p.x(), p.y(), p.z());
    auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    const int i = static_cast<int>(mesh_.vertices.size());
    mesh_.vertices.push_back(p);
    index_.emplace(key, i);
    return i;
  }

 private:
  TriangleMesh& mesh_;
  std::map<std::tuple<double, double, double>, int> index_;
};

double scale_of(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.empty()) return 1.0;
  Eigen::Vector3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return std::max((hi - lo).norm(), 1e-9);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2, double eps) {
  auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return cross2(b - a, c - a);
  };
  auto on_segment = [eps](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return std::min(a.x(), b.x()) - eps <= c.x() && c.x() <= std::max(a.x(), b.x()) + eps &&
           std::min(a.y(), b.y()) - eps <= c.y() && c.y() <= std::max(a.y(), b.y()) + eps;
  };
  const double d1 = orient(q1, q2, p1), d2 = orient(q1, q2, p2);
  const double d3 = orient(p1, p2, q1), d4 = orient(p1, p2, q2);
  const double e = eps * std::max({(p2 - p1).norm(), (q2 - q1).norm(), 1e-12});
  if (((d1 > e && d2 < -e) || (d1 < -e && d2 > e)) && ((d3 > e && d4 < -e) || (d3 < -e && d4 > e)))
    return true;
  if (std::abs(d1) <= e && on_segment(q1, q2, p1)) return true;
  if (std::abs(d2) <= e && on_segment(q1, q2, p2)) return true;
  if (std::abs(d3) <= e && on_segment(p1, p2, q1)) return true;
  if (std::abs(d4) <= e && on_segment(p1, p2, q2)) return true;
  return false;
}

}  // namespace

// ---------------------------------------------------------------- polygons

double signed_area2(const std::vector<Eigen::Vector2d>& polygon) {
  double a = 0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) a += cross2(polygon[i], polygon[(i + 1) % n]);
  return a;
}

bool polygon_self_intersects(const std::vector<Eigen::Vector2d>& polygon) {
  const size_t n = polygon.size();
  if (n < 3) return true;
  double scale = 0;
  for (const auto& p : polygon) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(scale, 1e-9);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Adjacent edges share one vertex; they must not fold back onto each other.
        const size_t shared = (j == i + 1) ? j : i;
        const Eigen::Vector2d& s = polygon[shared];
        const Eigen::Vector2d a = polygon[(shared + n - 1) % n] - s;
        const Eigen::Vector2d b = polygon[(shared + 1) % n] - s;
        if (std::abs(cross2(a, b)) <= 1e-12 * a.norm() * b.norm() && a.dot(b) > 0) return true;
        continue;
      }
      if (segments_intersect(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n], eps))
        return true;
    }
  }
  return false;
}

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  const size_t n = poly.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y())) {
      const double x = poly[j].x() + (p.y() - poly[j].y()) * (poly[i].x() - poly[j].x()) /
                                         (poly[i].y() - poly[j].y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::array<int, 3>> out;
  const int n = static_cast<int>(polygon.size());
  if (n < 3) return out;
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  if (signed_area2(polygon) < 0) std::reverse(idx.begin(), idx.end());
  auto inside_tri = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const Eigen::Vector2d& p) {
    return cross2(b - a, p - a) >= 0 && cross2(c - b, p - b) >= 0 && cross2(a - c, p - c) >= 0;
  };
  int guard = 0;
  while (idx.size() > 3 && guard < 10 * n * n) {
    ++guard;
    const int m = static_cast<int>(idx.size());
    bool clipped = false;
    for (int k = 0; k < m; ++k) {
      const int i0 = idx[(k + m - 1) % m], i1 = idx[k], i2 = idx[(k + 1) % m];
      const Eigen::Vector2d &a = polygon[i0], &b = polygon[i1], &c = polygon[i2];
      const double turn = cross2(b - a, c - b);
      if (turn <= 0) {
        if (std::abs(turn) <= 1e-15 && (b - a).dot(c - b) > 0) {
          idx.erase(idx.begin() + k);  // collinear vertex: drop without a triangle
          clipped = true;
          break;
        }
        continue;
      }
      bool ear = true;
      for (int q = 0; q < m && ear; ++q) {
        const int iq = idx[q];
        if (iq == i0 || iq == i1 || iq == i2) continue;
        if (polygon[iq] == a || polygon[iq] == b || polygon[iq] == c) continue;
        if (inside_tri(a, b, c, polygon[iq])) ear = false;
      }
      if (!ear) continue;
      out.push_back({i0, i1, i2});
      idx.erase(idx.begin() + k);
      clipped = true;
      break;
    }
    if (!clipped) break;  // numerically degenerate remainder: fan it
  }
  for (size_t k = 1; k + 1 < idx.size(); ++k) out.push_back({idx[0], idx[k], idx[k + 1]});
  return out;
}

void validate_polygon(const std::vector<Eigen::Vector2d>& polygon, const std::string& where) {
  if (polygon.size() < 3)
    throw InputError(where + ": needs at least 3 vertices, got " + std::to_string(polygon.size()));
  for (size_t i = 0; i < polygon.size(); ++i)
    for (size_t j = i + 1; j < polygon.size(); ++j)
      if ((polygon[i] - polygon[j]).norm() <= 1e-12)
        throw InputError(where + ": vertices " + std::to_string(i) + " and " + std::to_string(j) +
                         " coincide");
  if (polygon_self_intersects(polygon)) throw InputError(where + ": polygon is self-intersecting");
  if (signed_area2(polygon) <= 0)
    throw InputError(where + ": polygon is clockwise (must be counter-clockwise)");
}

// ---------------------------------------------------------------- 3D loops

Eigen::Vector3d loop_normal(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& loop) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  const size_t m = loop.size();
  for (size_t i = 0; i < m; ++i) {
    const Eigen::Vector3d& a = pts[loop[i]];
    const Eigen::Vector3d& b = pts[loop[(i + 1) % m]];
    n += a.cross(b);
  }
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  u = n.cross(helper).normalized();
  v = n.cross(u);
  // (u, v, n): u x v = u x (n x u) = n (u.u) - u (u.n) = n.
}

std::vector<Eigen::Vector2d> project_loop(const std::vector<Eigen::Vector3d>& pts,
                                          const std::vector<int>& loop, const Eigen::Vector3d& n) {
  Eigen::Vector3d u, v;
  plane_basis(n, u, v);
  std::vector<Eigen::Vector2d> out;
  for (int i : loop) out.emplace_back(pts[i].dot(u), pts[i].dot(v));
  return out;
}

void validate_polyhedron(const Polyhedron& poly, const std::string& where) {
  const int nv = static_cast<int>(poly.vertices.size());
  if (nv < 4) throw InputError(where + ": a solid needs at least 4 vertices, got " + std::to_string(nv));
  if (poly.faces.size() < 4)
    throw InputError(where + ": a solid needs at least 4 faces, got " + std::to_string(poly.faces.size()));
  const double scale = scale_of(poly.vertices);
  std::vector<int> used(nv, 0);
  std::map<std::pair<int, int>, int> directed;  // directed edge -> face
  for (size_t f = 0; f < poly.faces.size(); ++f) {
    const auto& face = poly.faces[f];
    const std::string fw = where + ": face " + std::to_string(f);
    if (face.size() < 3) throw InputError(fw + ": needs at least 3 vertices");
    std::set<int> seen;
    for (int i : face) {
      if (i < 0 || i >= nv)
        throw InputError(fw + ": vertex index " + std::to_string(i) + " out of range [0, " +
                         std::to_string(nv - 1) + "]");
      if (!seen.insert(i).second) throw InputError(fw + ": vertex " + std::to_string(i) + " repeated");
      used[i] = 1;
    }
    const Eigen::Vector3d n = loop_normal(poly.vertices, face);
    if (n.norm() == 0) throw InputError(fw + ": degenerate (zero area)");
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : face) centroid += poly.vertices[i];
    centroid /= face.size();
    for (int i : face) {
      const double off = std::abs(n.dot(poly.vertices[i] - centroid));
      if (off > 1e-6 * scale)
        throw InputError(fw + ": not planar (vertex " + std::to_string(i) + " is " + std::to_string(off) +
                         " m off the face's plane)");
    }
    if (polygon_self_intersects(project_loop(poly.vertices, face, n)))
      throw InputError(fw + ": loop is self-intersecting");
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      if (!directed.emplace(std::make_pair(a, b), static_cast<int>(f)).second)
        throw InputError(fw + ": edge " + std::to_string(a) + "->" + std::to_string(b) +
                         " is used twice in the same direction (faces inconsistently oriented or "
                         "the solid is not manifold)");
    }
  }
  for (int i = 0; i < nv; ++i)
    if (!used[i]) throw InputError(where + ": vertex " + std::to_string(i) + " is used by no face");
  for (const auto& kv : directed) {
    if (!directed.count({kv.first.second, kv.first.first}))
      throw InputError(where + ": the solid is not closed: edge " + std::to_string(kv.first.first) + "-" +
                       std::to_string(kv.first.second) + " of face " + std::to_string(kv.second) +
                       " has no neighbouring face");
  }
  // Signed volume by the divergence theorem over the fan triangulation of each face.
  double volume6 = 0;
  for (const auto& face : poly.faces) {
    const Eigen::Vector3d& p0 = poly.vertices[face[0]];
    for (size_t k = 1; k + 1 < face.size(); ++k)
      volume6 += p0.dot(poly.vertices[face[k]].cross(poly.vertices[face[k + 1]]));
  }
  if (volume6 <= 0)
    throw InputError(where + ": faces are clockwise seen from outside (the solid is inside out)");
}

// ---------------------------------------------------------------- STL / OBJ

TriangleMesh parse_stl(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  VertexPool pool(mesh);
  // Binary STL: 80-byte header, u32 count, 50 bytes per triangle. Some binary files begin
  // with "solid" too, so the size decides first.
  if (bytes.size() >= 84) {
    uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (static_cast<uint64_t>(84) + 50ull * count == bytes.size()) {
      for (uint32_t t = 0; t < count; ++t) {
        const char* rec = bytes.data() + 84 + 50ull * t;
        std::array<int, 3> tri{};
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, rec + 12 + 12 * k, 12);
          for (float c : xyz)
            if (!std::isfinite(c))
              throw InputError(name + ": triangle " + std::to_string(t) + ": non-finite coordinate");
          tri[k] = pool.add(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]));
        }
        mesh.triangles.push_back(tri);
      }
      if (mesh.triangles.empty()) throw InputError(name + ": STL file has no triangles");
      return mesh;
    }
  }
  if (bytes.compare(0, 5, "solid") != 0)
    throw InputError(name + ": not an STL file (neither ascii 'solid' nor a binary STL of consistent size)");
  std::istringstream in(bytes);
  std::string line;
  int lineno = 0;
  std::vector<int> loop;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    const std::string at = name + ":" + std::to_string(lineno) + ": ";
    if (word == "vertex") {
      double x, y, z;
      if (!(ls >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw InputError(at + "'vertex' needs three finite numbers");
      loop.push_back(pool.add(Eigen::Vector3d(x, y, z)));
    } else if (word == "outer") {
      loop.clear();
    } else if (word == "endloop") {
      if (loop.size() != 3)
        throw InputError(at + "facet loop has " + std::to_string(loop.size()) + " vertices, expected 3");
      mesh.triangles.push_back({loop[0], loop[1], loop[2]});
      loop.clear();
    } else if (word != "solid" && word != "facet" && word != "endfacet" && word != "endsolid") {
      throw InputError(at + "unexpected '" + word + "' in ascii STL");
    }
  }
  if (mesh.triangles.empty()) throw InputError(name + ": STL file has no triangles");
  return mesh;
}

TriangleMesh parse_obj(const std::string& text, const std::string& name) {
  TriangleMesh mesh;
  VertexPool pool(mesh);
  std::vector<Eigen::Vector3d> raw;  // OBJ's own vertex list (1-based in faces)
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string at = name + ":" + std::to_string(lineno) + ": ";
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word) || word[0] == '#') continue;
    if (word == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw InputError(at + "'v' needs three finite numbers");
      raw.emplace_back(x, y, z);
    } else if (word == "f") {
      std::vector<int> face;
      std::string tok;
      while (ls >> tok) {
        const std::string head = tok.substr(0, tok.find('/'));
        int i = 0;
        try {
          size_t used = 0;
          i = std::stoi(head, &used);
          if (used != head.size()) throw std::invalid_argument("");
        } catch (const std::exception&) {
          throw InputError(at + "bad face index '" + tok + "'");
        }
        const int n = static_cast<int>(raw.size());
        const int k = i > 0 ? i - 1 : n + i;
        if (i == 0 || k < 0 || k >= n)
          throw InputError(at + "face index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                           " vertices so far)");
        face.push_back(k);
      }
      if (face.size() < 3) throw InputError(at + "a face needs at least 3 vertices");
      std::vector<int> pooled;
      for (int k : face) pooled.push_back(pool.add(raw[k]));
      if (face.size() == 3) {
        mesh.triangles.push_back({pooled[0], pooled[1], pooled[2]});
      } else {
        const Eigen::Vector3d n = loop_normal(mesh.vertices, pooled);
        if (n.norm() == 0) throw InputError(at + "degenerate face");
        for (const auto& t : triangulate_polygon(project_loop(mesh.vertices, pooled, n)))
          mesh.triangles.push_back({pooled[t[0]], pooled[t[1]], pooled[t[2]]});
      }
    }
    // Other records (vn, vt, o, g, s, usemtl, mtllib, l) carry nothing the geometry needs.
  }
  if (mesh.triangles.empty()) throw InputError(name + ": OBJ file has no faces");
  return mesh;
}

TriangleMesh load_triangle_mesh(const std::string& path) {
  const std::string bytes = read_file(path);
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const auto ends = [&](const char* ext) {
    const size_t n = std::strlen(ext);
    return lower.size() >= n && lower.compare(lower.size() - n, n, ext) == 0;
  };
  if (ends(".obj")) return parse_obj(bytes, path);
  if (ends(".stl")) return parse_stl(bytes, path);
  throw InputError(path + ": unknown mesh type (expected .stl or .obj)");
}

Polyhedron merge_coplanar_triangles(const TriangleMesh& mesh, const std::string& where) {
  const double scale = scale_of(mesh.vertices);
  const int nt = static_cast<int>(mesh.triangles.size());
  std::vector<Eigen::Vector3d> normal(nt);
  for (int t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d c = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                  .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    if (c.norm() <= 1e-14 * scale * scale)
      throw InputError(where + ": triangle " + std::to_string(t) + " is degenerate (zero area)");
    normal[t] = c.normalized();
  }
  // Directed edge -> triangle; a closed, consistently oriented mesh has each edge once per direction.
  std::map<std::pair<int, int>, int> directed;
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
      if (!directed.emplace(std::make_pair(a, b), t).second)
        throw InputError(where + ": edge " + std::to_string(a) + "-" + std::to_string(b) +
                         " is used twice in the same direction (inconsistent orientation or not manifold)");
    }
  for (const auto& kv : directed)
    if (!directed.count({kv.first.second, kv.first.first}))
      throw InputError(where + ": the mesh is not closed (triangle " + std::to_string(kv.second) +
                       " has an open edge)");
  // Union-find over coplanar neighbours.
  std::vector<int> parent(nt);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  for (const auto& kv : directed) {
    const int t = kv.second, u = directed.at({kv.first.second, kv.first.first});
    if (normal[t].dot(normal[u]) < 1 - 1e-9) continue;
    const Eigen::Vector3d& p = mesh.vertices[mesh.triangles[t][0]];
    bool coplanar = true;
    for (int k = 0; k < 3; ++k)
      coplanar = coplanar && std::abs(normal[t].dot(mesh.vertices[mesh.triangles[u][k]] - p)) <= 1e-7 * scale;
    if (!coplanar) continue;
    const int ra = find(t), rb = find(u);
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  // Faces in order of their first triangle.
  std::map<int, int> face_of_root;
  std::vector<int> face_of(nt);
  for (int t = 0; t < nt; ++t) {
    const int r = find(t);
    auto it = face_of_root.find(r);
    if (it == face_of_root.end()) it = face_of_root.emplace(r, static_cast<int>(face_of_root.size())).first;
    face_of[t] = it->second;
  }
  const int nf = static_cast<int>(face_of_root.size());
  std::vector<std::map<int, int>> next(nf);  // boundary: vertex -> next vertex, per face
  for (const auto& kv : directed) {
    const int t = kv.second, u = directed.at({kv.first.second, kv.first.first});
    if (face_of[t] == face_of[u]) continue;  // interior edge of a merged face
    auto& nx = next[face_of[t]];
    if (!nx.emplace(kv.first.first, kv.first.second).second)
      throw InputError(where + ": merged face " + std::to_string(face_of[t]) + " touches itself at vertex " +
                       std::to_string(kv.first.first));
  }
  std::vector<std::vector<int>> loops(nf);
  for (int f = 0; f < nf; ++f) {
    auto& nx = next[f];
    const int start = nx.begin()->first;  // smallest vertex index: deterministic
    std::vector<int> loop{start};
    for (int v = nx.at(start); v != start; v = nx.at(v)) {
      loop.push_back(v);
      if (loop.size() > nx.size()) break;
    }
    if (loop.size() != nx.size())
      throw InputError(where + ": merged face " + std::to_string(f) +
                       " has a hole or several boundaries (not supported: split it into faces)");
    loops[f] = loop;
  }
  // Vertices on exactly two faces lie on the straight line where those planes meet: drop them.
  std::vector<std::set<int>> faces_at(mesh.vertices.size());
  for (int f = 0; f < nf; ++f)
    for (int v : loops[f]) faces_at[v].insert(f);
  std::vector<int> new_index(mesh.vertices.size(), -1);
  Polyhedron poly;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (faces_at[v].size() < 3) continue;
    new_index[v] = static_cast<int>(poly.vertices.size());
    poly.vertices.push_back(mesh.vertices[v]);
  }
  for (int f = 0; f < nf; ++f) {
    std::vector<int> face;
    for (int v : loops[f])
      if (new_index[v] >= 0) face.push_back(new_index[v]);
    poly.faces.push_back(face);
  }
  return poly;
}

Polyhedron load_mesh_polyhedron(const std::string& path) {
  Polyhedron poly = merge_coplanar_triangles(load_triangle_mesh(path), path);
  validate_polyhedron(poly, path);
  return poly;
}

}  // namespace cfid::model
