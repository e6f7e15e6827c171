// Meshes: STL ascii and binary, OBJ, merging coplanar triangles into faces, and the polygon
// helpers (ear clipping, simplicity).
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "common/errors.h"
#include "estimator/model/mesh.h"
#include "tests/support/test_paths.h"

using namespace cfid::model;

namespace {

std::string data(const char* name) { return cfid::test::source_dir() + "/tests/estimator/model/data/" + name; }

// The 40 x 20 x 10 mm box of data/box.*: the bottom quad's triangles come first
// (vertices (-x-y), (-x+y), (+x+y), (+x-y)), the top is four triangles around a centre
// vertex that the merge drops.
void check_box(const Polyhedron& p) {
  REQUIRE(p.vertices.size() == 8);
  REQUIRE(p.faces.size() == 6);
  for (const auto& f : p.faces) CHECK(f.size() == 4);
  // Order of first appearance.
  CHECK(p.vertices[0].isApprox(Eigen::Vector3d(-0.02, -0.01, -0.005), 1e-6));
  CHECK(p.vertices[1].isApprox(Eigen::Vector3d(-0.02, 0.01, -0.005), 1e-6));
  CHECK(p.vertices[2].isApprox(Eigen::Vector3d(0.02, 0.01, -0.005), 1e-6));
  CHECK(p.vertices[3].isApprox(Eigen::Vector3d(0.02, -0.01, -0.005), 1e-6));
  // Faces in order of their first triangle: bottom first, the merged top last.
  CHECK(loop_normal(p.vertices, p.faces[0]).isApprox(Eigen::Vector3d(0, 0, -1), 1e-9));
  CHECK(loop_normal(p.vertices, p.faces[5]).isApprox(Eigen::Vector3d(0, 0, 1), 1e-9));
  CHECK(loop_normal(p.vertices, p.faces[1]).isApprox(Eigen::Vector3d(0, -1, 0), 1e-9));
  // Still a valid closed solid.
  CHECK_NOTHROW(validate_polyhedron(p, "box"));
}

}  // namespace

TEST_CASE("STL ascii, STL binary and OBJ give the same merged box") {
  check_box(load_mesh_polyhedron(data("box.stl")));
  check_box(load_mesh_polyhedron(data("box_binary.stl")));  // its header starts with "solid"
  check_box(load_mesh_polyhedron(data("box.obj")));
  const TriangleMesh raw = load_triangle_mesh(data("box.stl"));
  CHECK(raw.vertices.size() == 9);  // with the top's centre vertex
  CHECK(raw.triangles.size() == 14);
}

TEST_CASE("bad meshes are refused with the file named") {
  CHECK_THROWS_WITH(load_mesh_polyhedron(data("open_box.stl")), Catch::Contains("open_box.stl") && Catch::Contains("not closed"));
  CHECK_THROWS_WITH(load_mesh_polyhedron(data("bad_index.obj")), Catch::Contains("bad_index.obj:5") && Catch::Contains("out of range"));
  CHECK_THROWS_AS(load_mesh_polyhedron(data("missing.stl")), cfid::InputError);
  CHECK_THROWS_WITH(parse_stl("solid x\n  facet normal 0 0 1\n outer loop\n vertex 0 0\n", "t.stl"),
                    Catch::Contains("t.stl:4"));
  CHECK_THROWS_WITH(parse_stl(std::string(90, 'x'), "junk.stl"), Catch::Contains("not an STL"));
  CHECK_THROWS_AS(load_triangle_mesh(data("box.ply")), cfid::InputError);
}

TEST_CASE("an open sheet of triangles is refused") {
  // A flat square annulus alone: not a closed solid.
  TriangleMesh m;
  const double o = 1, i = 0.5;
  const Eigen::Vector3d pts[8] = {{-o, -o, 0}, {o, -o, 0}, {o, o, 0}, {-o, o, 0},
                                  {-i, -i, 0}, {i, -i, 0}, {i, i, 0}, {-i, i, 0}};
  for (const auto& p : pts) m.vertices.push_back(p);
  for (int k = 0; k < 4; ++k) {
    const int a = k, b = (k + 1) % 4, c = 4 + (k + 1) % 4, d = 4 + k;
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  }
  CHECK_THROWS_WITH(merge_coplanar_triangles(m, "annulus"), Catch::Contains("not closed"));
}

TEST_CASE("polygon helpers") {
  // An L-shaped (non-convex) polygon: ear clipping gives n - 2 triangles covering its area.
  const std::vector<Eigen::Vector2d> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const auto tris = triangulate_polygon(l);
  REQUIRE(tris.size() == 4);
  double area = 0;
  for (const auto& t : tris) {
    const Eigen::Vector2d a = l[t[0]], b = l[t[1]], c = l[t[2]];
    const double a2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    CHECK(a2 > 0);  // counter-clockwise
    area += a2 / 2;
  }
  CHECK(area == Approx(3.0));
  CHECK(signed_area2(l) == Approx(6.0));
  CHECK_FALSE(polygon_self_intersects(l));
  const std::vector<Eigen::Vector2d> bow = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  CHECK(polygon_self_intersects(bow));
  CHECK_THROWS_WITH(validate_polygon(bow, "here"), Catch::Contains("self-intersecting"));
  std::vector<Eigen::Vector2d> cw(l.rbegin(), l.rend());
  CHECK_THROWS_WITH(validate_polygon(cw, "here"), Catch::Contains("clockwise"));
  CHECK(point_in_polygon(l, {0.5, 1.5}));
  CHECK_FALSE(point_in_polygon(l, {1.5, 1.5}));
}

TEST_CASE("polyhedron validation") {
  Polyhedron cube;
  for (int k = 0; k < 8; ++k) cube.vertices.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
  cube.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  CHECK_NOTHROW(validate_polyhedron(cube, "cube"));
  Polyhedron inside_out = cube;
  for (auto& f : inside_out.faces) std::reverse(f.begin(), f.end());
  CHECK_THROWS_WITH(validate_polyhedron(inside_out, "cube"), Catch::Contains("clockwise"));
  Polyhedron open = cube;
  open.faces.pop_back();
  CHECK_THROWS_WITH(validate_polyhedron(open, "cube"), Catch::Contains("not closed"));
  Polyhedron bent = cube;
  bent.vertices[7].z() = 1.2;  // the top face (4, 5, 7, 6) is no longer planar
  CHECK_THROWS_WITH(validate_polyhedron(bent, "cube"), Catch::Contains("not planar"));
  Polyhedron bad_index = cube;
  bad_index.faces[0][0] = 8;
  CHECK_THROWS_WITH(validate_polyhedron(bad_index, "cube"), Catch::Contains("out of range"));
}
