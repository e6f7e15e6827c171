// Task files (task-format.md): the bundled tasks load, defaults, element names, and each
// error the spec lists names the file, the place and what is wrong.
#include <catch2/catch.hpp>

#include <regex>
#include <string>

#include "common/errors.h"
#include "estimator/model/body_geometry.h"
#include "estimator/model/task.h"
#include "tests/support/test_paths.h"

using namespace cfid::model;

namespace {

const char* kBase = R"(format: cfid-task/1
name: t
dim: 2
static:
  name: corner
  polygon: [[-0.1,-0.1], [0.3,-0.1], [0.3,0.0], [0.0,0.0], [0.0,0.3], [-0.1,0.3]]
moving:
  name: block
  polygon: [[-0.04,-0.025], [0.04,-0.025], [0.04,0.025], [-0.04,0.025]]
friction: 0.3
pose_limits:
  x: [-0.05, 0.30]
  y: [0.00, 0.30]
  theta: [-0.6, 0.6]
goal: "B.e0/A.e2 + B.e3/A.e3"
)";

std::string with(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const size_t k = s.find(from);
  REQUIRE(k != std::string::npos);
  return s.replace(k, from.size(), to);
}

// Parsing must fail with a message holding every fragment.
void refused(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    parse_task(text, "dir/task.yaml");
    FAIL("accepted");
  } catch (const cfid::InputError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(msg.find("dir/task.yaml") == 0);
    for (const char* f : fragments) CHECK(msg.find(f) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("the bundled tasks load") {
  for (const char* name : {"rect_corner_2d", "block_corner_3d", "peg_hole_3d"}) {
    INFO(name);
    const Task t = load_task(cfid::test::source_dir() + "/config/tasks/" + name + ".yaml");
    CHECK(t.name == name);
    CHECK(!t.goal.empty());
  }
}

TEST_CASE("keys, defaults and element names") {
  const Task t = parse_task(kBase, "dir/task.yaml");
  CHECK(t.dim == 2);
  CHECK(t.friction == 0.3);
  CHECK(t.cone_sides == 60);            // default
  CHECK(t.contact_tolerance == 0.0005);  // default
  CHECK(t.force_threshold == 1.0);       // default
  CHECK(t.contact_uncertainty.isZero());
  CHECK(t.voxel_size == 0);
  CHECK(t.x.lo == -0.05);
  CHECK(t.theta.hi == 0.6);
  CHECK(t.a.polygon.size() == 6);
  const BodyGeometry a(t.a, 2);
  // v3 (0, 0) is A's concave corner, the rest convex; edges e<i> from v<i> to v<i+1>.
  CHECK_FALSE(a.element(a.find("v3")).convex);
  CHECK(a.element(a.find("v2")).convex);
  CHECK(a.element(a.find("e2")).vertices == std::vector<int>{2, 3});
  CHECK(a.element(a.find("e5")).vertices == std::vector<int>{5, 0});
  const Task named = parse_task(with("name: t\n", ""), "dir/my_task.yaml");
  CHECK(named.name == "my_task");
  const Task vox = parse_task(std::string(kBase) + "voxel_size: 0.001\n", "dir/task.yaml");
  CHECK(vox.voxel_size == 0.001);
}

TEST_CASE("a mesh task resolves its mesh next to the task file") {
  const Task t = load_task(cfid::test::source_dir() + "/tests/estimator/model/data/mesh_task.yaml");
  CHECK(t.b.mesh_path.find("tests/estimator/model/data/box.stl") != std::string::npos);
  CHECK(t.b.polyhedron.faces.size() == 6);
  const BodyGeometry b(t.b, 3);
  // dim-3 edges e<i>_<j> with i < j between the merged box's vertices; 12 of them.
  CHECK(b.edge_ids.size() == 12);
  CHECK(b.find("e0_1") >= 0);
  CHECK(b.find("f5") >= 0);
  CHECK(b.find("f6") < 0);
}

TEST_CASE("every error the spec lists is refused with file, place and reason") {
  refused(with("format: cfid-task/1", "format: cfid-task/2"), {"dir/task.yaml:1:", "format", "unknown format"});
  refused(with("dim: 2", "dim: 4"), {"task.yaml:3:", "dim", "2 or 3"});
  refused(with("dim: 2", "dim: 3"), {"static.polygon", "dim-3"});
  refused(with("[0.04,-0.025], [0.04,0.025], [-0.04,0.025]", "[0.04,0.025], [0.04,-0.025], [-0.04,0.025]"),
          {"moving.polygon", "self-intersecting"});
  refused(with("[-0.04,-0.025], [0.04,-0.025], [0.04,0.025], [-0.04,0.025]",
               "[-0.04,0.025], [0.04,0.025], [0.04,-0.025], [-0.04,-0.025]"),
          {"moving.polygon", "clockwise"});
  refused(with("friction: 0.3", "friction: -0.1"), {"task.yaml:10:", "friction", ">= 0"});
  refused(with("x: [-0.05, 0.30]", "x: [0.30, -0.05]"), {"task.yaml:12:", "pose_limits.x", "min"});
  refused(with("friction: 0.3", "friction: 0.3\nfricton: 0.2"), {"task.yaml:11:", "unknown key 'fricton'"});
  refused(with("friction: 0.3\n", ""), {"missing key 'friction'"});
  refused(with("  theta: [-0.6, 0.6]\n", "  theta: [-0.6, 0.6]\n  z: [0, 1]\n"), {"unknown key 'pose_limits.z'"});
  refused(with("  theta: [-0.6, 0.6]\n", ""), {"missing key 'pose_limits.theta'"});
  refused(with("\"B.e0/A.e2 + B.e3/A.e3\"", "\"B.e3/A.e3 + B.e0/A.e2\""), {"task.yaml:15:", "goal", "canonical"});
  refused(with("\"B.e0/A.e2 + B.e3/A.e3\"", "\"B.e0/A.e9\""), {"goal", "B.e0/A.e9"});
  refused(with("\"B.e0/A.e2 + B.e3/A.e3\"", "\"B.e0/A.v3\""), {"goal"});  // A's concave vertex
  refused(with("\"B.e0/A.e2 + B.e3/A.e3\"", "\"B.v0/A.v2\""), {"goal"});  // vertex/vertex
  refused(with("friction: 0.3", "friction: abc"), {"friction", "number"});
  refused(with("  name: block\n  polygon", "  name: block\n  mesh: nowhere.stl\n  polygon"), {"moving.mesh", "dim-2"});
  refused("format: [", {"YAML"});
}

TEST_CASE("dim-3 errors: not planar, not closed, missing files") {
  const std::string base = R"(format: cfid-task/1
dim: 3
static:
  polyhedron:
    vertices: [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,1],[1,0,1],[1,1,1],[0,1,1]]
    faces: [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]
moving:
  polyhedron:
    vertices: [[-0.1,-0.1,-0.1],[0.1,-0.1,-0.1],[0.1,0.1,-0.1],[-0.1,0.1,-0.1],[-0.1,-0.1,0.1],[0.1,-0.1,0.1],[0.1,0.1,0.1],[-0.1,0.1,0.1]]
    faces: [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]
friction: 0.3
pose_limits: {x: [0, 1], y: [0, 1], z: [1, 2], roll: [0, 0], pitch: [0, 0], yaw: [0, 0]}
)";
  CHECK_NOTHROW(parse_task(base, "dir/task.yaml"));
  const auto edit = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    const size_t k = s.find(from);
    REQUIRE(k != std::string::npos);
    return s.replace(k, from.size(), to);
  };
  refused(edit("[1,1,1],[0,1,1]]\n    faces", "[1,1,1.5],[0,1,1]]\n    faces"), {"task.yaml:5:", "static.polyhedron", "not planar"});
  refused(edit("[2,3,7,6],[3,0,4,7]]\nfriction", "[2,3,7,6]]\nfriction"), {"moving.polyhedron", "not closed"});
  refused(edit("  polyhedron:\n    vertices: [[0,0,0]", "  mesh: nothere.stl\n  octomap: x.bt\n  polyhedron:\n    vertices: [[0,0,0]"),
          {"static", "either"});
  refused(edit("moving:\n  polyhedron:\n    vertices: [[-0.1,-0.1,-0.1],[0.1,-0.1,-0.1],[0.1,0.1,-0.1],[-0.1,0.1,-0.1],[-0.1,-0.1,0.1],[0.1,-0.1,0.1],[0.1,0.1,0.1],[-0.1,0.1,0.1]]\n    faces: [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]",
               "moving:\n  mesh: nothere.stl"),
          {"task.yaml:8:", "moving.mesh", "cannot open", "dir/nothere.stl"});
  refused(edit("static:\n  polyhedron", "static:\n  octomap: scene.bt\n  polyhedron"), {"static.octomap", "cannot open", "dir/scene.bt"});
  refused(edit("roll: [0, 0]", "roll: [0, 0], theta: [0, 1]"), {"unknown key 'pose_limits.theta'"});
  refused(edit("pitch: [0, 0]", "pitch: [0, 2]"), {"pose_limits.pitch", "within"});
}
