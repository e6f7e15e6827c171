// Triangle meshes (STL ascii and binary, Wavefront OBJ) and their conversion into the
// polyhedra of task files: coplanar neighbouring triangles merged into one face loop.
// Also the polygon helpers the geometry needs (ear clipping, simplicity, planarity).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "estimator/model/task.h"

namespace cfid::model {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   // deduplicated, in order of first appearance
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
};

// Reads STL (ascii or binary, told apart by content) or OBJ (by extension .obj).
// Throws InputError naming the file (and line for text formats) on bad content.
TriangleMesh load_triangle_mesh(const std::string& path);
TriangleMesh parse_stl(const std::string& bytes, const std::string& name);
TriangleMesh parse_obj(const std::string& text, const std::string& name);

// Merges coplanar neighbouring triangles into faces, numbered in order of their first
// triangle; drops vertices that end inside a face or on a straight edge between two faces;
// keeps the remaining vertices in their order of first appearance. Throws InputError
// (prefixed by `where`) for an open or inconsistently oriented mesh, a degenerate
// triangle, or a merged face with a hole.
Polyhedron merge_coplanar_triangles(const TriangleMesh& mesh, const std::string& where);

// load_triangle_mesh + merge_coplanar_triangles + validate_polyhedron.
Polyhedron load_mesh_polyhedron(const std::string& path);

// Checks a polyhedron as the task format requires: indices in range, every vertex used,
// planar faces with simple loops, closed and consistently oriented (every edge used once in
// each direction), counter-clockwise seen from outside (positive volume).
void validate_polyhedron(const Polyhedron& poly, const std::string& where);

// Checks a dim-2 polygon: >= 3 finite vertices, no repeated vertices, simple, CCW.
void validate_polygon(const std::vector<Eigen::Vector2d>& polygon, const std::string& where);

// Twice the signed area (positive: counter-clockwise).
double signed_area2(const std::vector<Eigen::Vector2d>& polygon);
// True when two non-adjacent edges of the closed polygon intersect or touch.
bool polygon_self_intersects(const std::vector<Eigen::Vector2d>& polygon);
bool point_in_polygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);
// Ear clipping of a simple polygon (either orientation); indices into `polygon`.
std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Eigen::Vector2d>& polygon);

// Newell normal of a 3D loop (unit; zero for a degenerate loop).
Eigen::Vector3d loop_normal(const std::vector<Eigen::Vector3d>& pts, const std::vector<int>& loop);
// Projects a planar 3D loop onto its plane: 2D coordinates in a basis (u, v) with u x v = n.
std::vector<Eigen::Vector2d> project_loop(const std::vector<Eigen::Vector3d>& pts,
                                          const std::vector<int>& loop, const Eigen::Vector3d& n);
// Two unit vectors u, v with (u, v, n) right-handed and orthonormal.
void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& u, Eigen::Vector3d& v);

}  // namespace cfid::model
