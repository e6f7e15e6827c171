// CF graph enumeration: the hand-derived CF set of the paper's 2D corner, the edge rule on
// hand-made contact sets, pose samples that classify back, and the physics demonstrations'
// transitions being graph edges.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "estimator/model/cf_enumeration.h"
#include "estimator/model/contact_name.h"
#include "estimator/model/task_geometry.h"
#include "estimator/model/task.h"
#include "tests/support/test_paths.h"

using namespace cfid::model;

namespace {

std::vector<std::string> names_of(const CfGraph& g) {
  std::vector<std::string> out;
  for (const auto& cf : g.cfs) out.push_back(cf.name);
  return out;
}

int find(const CfGraph& g, const std::string& name) {
  for (size_t i = 0; i < g.cfs.size(); ++i)
    if (g.cfs[i].name == name) return static_cast<int>(i);
  return -1;
}

bool has_edge(const CfGraph& g, int i, int j) {
  const std::pair<int, int> e(std::min(i, j), std::max(i, j));
  return std::find(g.edges.begin(), g.edges.end(), e) != g.edges.end();
}

// The `sequence` array of a truth.json file (plain strings, no escapes in CF names).
std::vector<std::string> truth_sequence(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const size_t start = text.find("\"sequence\"");
  REQUIRE(start != std::string::npos);
  const size_t open = text.find('[', start), close = text.find(']', start);
  const std::string body = text.substr(open + 1, close - open - 1);
  std::vector<std::string> out;
  std::regex item("\"([^\"]*)\"");
  for (std::sregex_iterator it(body.begin(), body.end(), item), end; it != end; ++it) out.push_back((*it)[1]);
  return out;
}

void check_samples(const TaskGeometry& geometry, const CfGraph& graph) {
  for (const auto& cf : graph.cfs) {
    INFO(cf.name);
    REQUIRE(!cf.poses.empty());
    for (const auto& p : cf.poses) {
      CHECK(cf_name(geometry.classify(p)) == cf.name);
      CHECK_FALSE(geometry.penetrates(p));
      CHECK(geometry.in_limits(p));
    }
  }
}

}  // namespace

TEST_CASE("rect_corner_2d: the enumerated CFs are the 9 derived by hand") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml");
  // Derivation. B's corners v0 (-w,-h), v1 (w,-h), v2 (w,h), v3 (-w,h), |theta| <= 0.6 < pi/2.
  // Floor A.e2 (y = 0) and wall A.e3 (x = 0) are the only reachable parts of A (the limits keep
  // B away from A's far convex vertices v2, v4). For theta > 0 the lowest corner is v0 and the
  // leftmost v3; for theta < 0 the lowest is v1 and the leftmost v0; at theta = 0 edge e0 lies
  // on the floor and e3 against the wall. Singles: each of those corners or edges alone.
  // Doubles: the lowest corner on the floor and the leftmost at the wall (per sign of theta),
  // and at theta = 0 both edges flush (B's 90 degree corner fills A's corner). A corner in A's
  // corner with theta != 0 would penetrate. B.e0/A.e2 with B.v0 at the wall is the flush pair.
  const std::set<std::string> expected = {
      "B.v0/A.e2", "B.v1/A.e2", "B.e0/A.e2", "B.v0/A.e3", "B.v3/A.e3", "B.e3/A.e3",
      "B.v0/A.e2 + B.v3/A.e3", "B.v0/A.e3 + B.v1/A.e2", "B.e0/A.e2 + B.e3/A.e3"};
  EnumerationParams params;
  const auto t0 = std::chrono::steady_clock::now();
  EnumerationStatus status;
  const CfGraph graph = enumerate_contact_formations(task, params, &status);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("rect_corner_2d: %zu CFs, %zu edges, %.2f s, %ld attempts\n", graph.cfs.size(), graph.edges.size(),
              secs, status.attempts);
  const auto names = names_of(graph);
  CHECK(std::set<std::string>(names.begin(), names.end()) == expected);
  CHECK(graph.cfs.size() == 9);
  // Order: by number of contacts, then name.
  for (size_t i = 1; i < graph.cfs.size(); ++i) {
    const auto &p = graph.cfs[i - 1], &q = graph.cfs[i];
    CHECK((p.contacts.size() < q.contacts.size() || (p.contacts.size() == q.contacts.size() && p.name < q.name)));
  }
  for (const auto& e : graph.edges) CHECK(e.first < e.second);
  const TaskGeometry geometry(task);
  check_samples(geometry, graph);
  // Every CF with a degree of freedom gets its full set; the goal (both edges flush in the
  // corner) is rigid: one pose.
  for (const auto& cf : graph.cfs) {
    INFO(cf.name);
    if (cf.name == "B.e0/A.e2 + B.e3/A.e3")
      CHECK(cf.poses.size() == 1);
    else
      CHECK(static_cast<int>(cf.poses.size()) == params.poses_per_cf);
  }

  // Hand-checked edges: vertex into flush edge; single into double; no edge between CFs
  // that share nothing.
  const int v0e3 = find(graph, "B.v0/A.e3"), e3e3 = find(graph, "B.e3/A.e3");
  const int goal = find(graph, "B.e0/A.e2 + B.e3/A.e3"), v1e2 = find(graph, "B.v1/A.e2");
  const int dbl = find(graph, "B.v0/A.e3 + B.v1/A.e2"), v3e3 = find(graph, "B.v3/A.e3");
  CHECK(has_edge(graph, v0e3, e3e3));
  CHECK(has_edge(graph, e3e3, goal));
  CHECK(has_edge(graph, v1e2, dbl));
  CHECK(has_edge(graph, dbl, goal));
  CHECK_FALSE(has_edge(graph, v1e2, v3e3));
  CHECK_FALSE(has_edge(graph, v0e3, v1e2));

  // Determinism.
  const CfGraph again = enumerate_contact_formations(task, params);
  REQUIRE(names_of(again) == names);
  CHECK(again.edges == graph.edges);
  for (size_t i = 0; i < graph.cfs.size(); ++i) CHECK(again.cfs[i].poses == graph.cfs[i].poses);
}

TEST_CASE("rect_corner_2d: pose samples span the CF's degrees of freedom") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml");
  const CfGraph graph = enumerate_contact_formations(task, EnumerationParams{});
  // A vertex on the floor slides along it and turns: x and theta both vary widely.
  const auto& cf = graph.cfs.at(find(graph, "B.v0/A.e2"));
  double xmin = 1e9, xmax = -1e9, tmin = 1e9, tmax = -1e9;
  for (const auto& p : cf.poses) {
    xmin = std::min(xmin, p[0]);
    xmax = std::max(xmax, p[0]);
    tmin = std::min(tmin, p[2]);
    tmax = std::max(tmax, p[2]);
  }
  CHECK(xmax - xmin > 0.1);   // of the 0.2 m x range
  CHECK(tmax - tmin > 0.35);  // of the (0, 0.6] feasible theta range
  // A flush edge only slides: theta fixed at 0.
  for (const auto& p : graph.cfs.at(find(graph, "B.e0/A.e2")).poses) CHECK(std::abs(p[2]) < 1e-9);
}

TEST_CASE("edge rule on hand-made contact sets") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml");
  const TaskGeometry g(task);
  // Plain strict subset.
  CHECK(cf_neighbours(g, {"B.v0/A.e3"}, {"B.v0/A.e3", "B.v1/A.e2"}));
  CHECK(cf_neighbours(g, {"B.v0/A.e3", "B.v1/A.e2"}, {"B.v0/A.e3"}));
  // A vertex sliding into the flush edge it ends: B.e3 runs v3 -> v0.
  CHECK(cf_neighbours(g, {"B.v0/A.e3"}, {"B.e3/A.e3"}));
  CHECK(cf_neighbours(g, {"B.v3/A.e3"}, {"B.e3/A.e3"}));
  // Not an end of B.e3.
  CHECK_FALSE(cf_neighbours(g, {"B.v1/A.e3"}, {"B.e3/A.e3"}));
  // Different A element.
  CHECK_FALSE(cf_neighbours(g, {"B.v0/A.e2"}, {"B.e3/A.e3"}));
  // Equal sets are not neighbours.
  CHECK_FALSE(cf_neighbours(g, {"B.e0/A.e2"}, {"B.e0/A.e2"}));
  // Crossing pairs (neither contains the other).
  CHECK_FALSE(cf_neighbours(g, {"B.v0/A.e2"}, {"B.v0/A.e3"}));
  // A's convex vertex under B's edge is contained in B's edge flush on that A edge
  // (A.v2 is the convex end of A.e2); A.v3 is concave and never named.
  CHECK(cf_neighbours(g, {"B.e0/A.v2"}, {"B.e0/A.e2"}));
  CHECK_THROWS(expand_contacts(g, {"B.e0/A.v3"}));
  // Expansion of a flush contact: itself, B's ends on A's edge, B's edge on A's convex end.
  const auto ex = expand_contacts(g, {"B.e0/A.e2"});
  CHECK(ex.size() == 4);
  // Vertex/vertex pairs are excluded: B.v0/A.e2 expands to itself only (A.e2's convex end
  // v2 would make a vertex/vertex pair).
  CHECK(expand_contacts(g, {"B.v0/A.e2"}).size() == 1);
}

TEST_CASE("block_corner_3d: enumeration is realisable and contains the goal path") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/block_corner_3d.yaml");
  const auto t0 = std::chrono::steady_clock::now();
  EnumerationStatus status;
  const CfGraph graph = enumerate_contact_formations(task, EnumerationParams{}, &status);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("block_corner_3d: %zu CFs, %zu edges, %.2f s, %ld attempts, %d short of poses\n", graph.cfs.size(),
              graph.edges.size(), secs, status.attempts, status.cfs_short_of_poses);
  for (const auto& cf : graph.cfs)
    if (static_cast<int>(cf.poses.size()) < EnumerationParams{}.poses_per_cf)
      std::printf("  %zu poses: %s\n", cf.poses.size(), cf.name.c_str());
  const TaskGeometry geometry(task);
  check_samples(geometry, graph);
  for (const char* name : {"B.f0/A.f6", "B.f0/A.f6 + B.f5/A.f7", "B.f0/A.f6 + B.f2/A.f8 + B.f5/A.f7", "B.v3/A.f6",
                           "B.e2_3/A.f6"}) {
    INFO(name);
    CHECK(find(graph, name) >= 0);
  }
  CHECK(graph.cfs.size() < 400);
}

TEST_CASE("peg_hole_3d: a manageable graph at the hole's entrance") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/peg_hole_3d.yaml");
  const auto t0 = std::chrono::steady_clock::now();
  EnumerationStatus status;
  const CfGraph graph = enumerate_contact_formations(task, EnumerationParams{}, &status);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("peg_hole_3d: %zu CFs, %zu edges, %.2f s, %ld attempts, %d short of poses\n", graph.cfs.size(),
              graph.edges.size(), secs, status.attempts, status.cfs_short_of_poses);
  if (std::getenv("CFID_PRINT_CFS"))
    for (const auto& cf : graph.cfs) std::printf("  %2zu poses: %s\n", cf.poses.size(), cf.name.c_str());
  const TaskGeometry geometry(task);
  check_samples(geometry, graph);
  CHECK(find(graph, task.goal) >= 0);     // inserted, in the hole's front-left corner
  CHECK(find(graph, "B.f2/A.f4") >= 0);   // a side flush on one wall
  CHECK(find(graph, "B.f0/A.f0") >= 0);   // off-axis, the bottom rests partly on the rim
  for (const auto& cf : graph.cfs)
    for (const auto& c : cf.contacts) CHECK(c.find("A.f8") == std::string::npos);  // bottom out of reach
  CHECK(graph.cfs.size() >= 10);
  CHECK(graph.cfs.size() <= 200);
  // No contact names a seam between the top quads or the hole's concave corners.
  for (const auto& cf : graph.cfs)
    for (const auto& c : cf.contacts) {
      ContactPair p;
      CHECK(geometry.resolve_contact(c, p));
    }
}

namespace {

// Every demonstrated CF of each demo_XXX.task.yaml in DIR (up to 10) is a CF of its task's
// graph, and every demonstrated transition an edge. Returns the number of demonstrations.
int check_demonstrated_transitions(const std::string& dir) {
  int checked = 0;
  for (int d = 0; d < 10; ++d) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "/demo_%03d", d);
    const std::string task_path = dir + stem + ".task.yaml";
    if (!std::ifstream(task_path)) continue;
    INFO(task_path);
    const Task task = load_task(task_path);
    EnumerationParams params;
    params.poses_per_cf = 4;
    const CfGraph graph = enumerate_contact_formations(task, params);
    const auto seq = truth_sequence(dir + stem + ".truth.json");
    CHECK(!seq.empty());
    for (size_t k = 0; k < seq.size(); ++k) {
      INFO(seq[k]);
      CHECK(find(graph, seq[k]) >= 0);
    }
    for (size_t k = 1; k < seq.size(); ++k) {
      INFO(seq[k - 1] + " -> " + seq[k]);
      const int i = find(graph, seq[k - 1]), j = find(graph, seq[k]);
      if (i >= 0 && j >= 0) CHECK(has_edge(graph, i, j));
    }
    ++checked;
  }
  return checked;
}

}  // namespace

TEST_CASE("physics demonstrations (bundled): every demonstrated transition is a graph edge") {
  const std::string dir = cfid::test::bundled_physics_dir();
  CHECK(check_demonstrated_transitions(dir + "/rect_corner_2d") == 2);
  CHECK(check_demonstrated_transitions(dir + "/box_corner_3d") == 1);
}

// All of physics-dev: its own CTest test (model_test_cf_enumeration_physics_dev), skipped
// without the set.
TEST_CASE("physics-dev: every demonstrated transition is a graph edge", "[.shared]") {
  const std::string test = "model_test_cf_enumeration_physics_dev";
  const std::string rect = cfid::test::shared_data_or_skip(test, "physics-dev/rect_corner_2d", "demo_000.task.yaml");
  const std::string box = cfid::test::shared_data_or_skip(test, "physics-dev/box_corner_3d", "demo_000.task.yaml");
  CHECK(check_demonstrated_transitions(rect) == 10);
  CHECK(check_demonstrated_transitions(box) == 6);
}
