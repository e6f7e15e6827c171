// Voxmap-pointshell contacts against exact geometry: points within one voxel of the true
// contact points, normals within a few degrees, in dim 2 and dim 3, and from a .bt file.
#include <catch2/catch.hpp>

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "common/errors.h"
#include "estimator/model/contact_name.h"
#include "estimator/model/pose.h"
#include "estimator/model/task_geometry.h"
#include "estimator/model/task.h"
#include "estimator/model/voxmap_pointshell.h"
#include "tests/support/test_paths.h"

using namespace cfid::model;

namespace {

Task bundled(const char* name) { return load_task(cfid::test::source_dir() + "/config/tasks/" + name); }

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

// Each expected point has a found point of that principal contact within `tol`, and
// every found point is within `tol` of an expected one.
void check_points(const std::vector<ContactPoint>& found, int principal, const std::vector<Eigen::Vector3d>& expected,
                  double tol) {
  std::vector<Eigen::Vector3d> got;
  for (const auto& c : found)
    if (c.principal == principal) got.push_back(c.point);
  REQUIRE(!got.empty());
  for (const auto& e : expected) {
    double best = 1e9;
    for (const auto& g : got) best = std::min(best, (g - e).norm());
    INFO("expected point " << e.transpose());
    CHECK(best <= tol);
  }
  for (const auto& g : got) {
    double best = 1e9;
    for (const auto& e : expected) best = std::min(best, (g - e).norm());
    INFO("found point " << g.transpose());
    CHECK(best <= tol);
  }
}

// Pose that puts B's vertex `v` (B frame) at world point `w` with rotation r.
Pose place(const Eigen::Matrix3d& r, const Eigen::Vector3d& v, const Eigen::Vector3d& w, int dim) {
  Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
  tf.linear() = r;
  tf.translation() = w - r * v;
  return make_pose(tf, dim);
}

}  // namespace

TEST_CASE("default voxel size follows B's scale") {
  const Task task = bundled("rect_corner_2d.yaml");
  // B is 80 x 50 mm: diagonal 94.3 mm / 40.
  CHECK(default_voxel_size(task) == Approx(std::hypot(0.08, 0.05) / 40));
  Task tiny = task;
  for (auto& p : tiny.b.polygon) p *= 0.01;
  CHECK(default_voxel_size(tiny) == 0.0005);
}

TEST_CASE("dim 2: flush edge, tilted vertex, both walls") {
  const Task task = bundled("rect_corner_2d.yaml");
  const VoxmapPointshell vp(task);
  const double voxel = vp.voxel_size();
  CHECK(vp.shell_points() > 4);
  const TaskGeometry& g = vp.geometry();

  // B.e0 flush on the floor: the segment ends are B's corners v0, v1.
  {
    const Pose pose = make_pose_2d(0.1, 0.025, 0.0);
    REQUIRE(g.classify(pose) == std::vector<std::string>{"B.e0/A.e2"});
    const auto c = vp.contacts(pose, {"B.e0/A.e2"});
    check_points(c, 0, {{-0.04, -0.025, 0}, {0.04, -0.025, 0}}, voxel);
    for (const auto& p : c) CHECK(angle_deg(p.normal, {0, 1, 0}) < 2);
  }
  // B.v0 on the floor, tilted by 0.3 rad: the vertex, normal = floor normal in B's frame.
  {
    const double th = 0.3;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Pose pose = place(r, {-0.04, -0.025, 0}, {0.1, 0, 0}, 2);
    REQUIRE(g.classify(pose) == std::vector<std::string>{"B.v0/A.e2"});
    const auto c = vp.contacts(pose, {"B.v0/A.e2"});
    check_points(c, 0, {{-0.04, -0.025, 0}}, voxel);
    const Eigen::Vector3d expected = r.transpose() * Eigen::Vector3d(0, 1, 0);  // (sin, cos)
    for (const auto& p : c) CHECK(angle_deg(p.normal, expected) < 2);
  }
  // In the corner, both edges flush: two segments, normals +y (floor) and +x (wall).
  {
    const Pose pose = make_pose_2d(0.04, 0.025, 0.0);
    const std::vector<std::string> cf{"B.e0/A.e2", "B.e3/A.e3"};
    REQUIRE(g.classify(pose) == cf);
    const auto c = vp.contacts(pose, cf);
    check_points(c, 0, {{-0.04, -0.025, 0}, {0.04, -0.025, 0}}, voxel);
    check_points(c, 1, {{-0.04, -0.025, 0}, {-0.04, 0.025, 0}}, voxel);
    for (const auto& p : c) CHECK(angle_deg(p.normal, p.principal == 0 ? Eigen::Vector3d(0, 1, 0)
                                                                        : Eigen::Vector3d(1, 0, 0)) < 2);
  }
  CHECK_THROWS_AS(vp.contacts(make_pose_2d(0.1, 0.025, 0), {"B.e0/A.e9"}), cfid::InputError);
}

TEST_CASE("dim 3: face on face, edge on face, vertex on face") {
  const Task task = bundled("block_corner_3d.yaml");
  const VoxmapPointshell vp(task);
  const double voxel = vp.voxel_size();
  const TaskGeometry& g = vp.geometry();
  const double w = 0.03, d = 0.035, h = 0.025;  // B's half extents
  // Flat on the floor: the patch's hull corners are the bottom face's four corners.
  {
    Pose pose = Pose::Zero();
    pose << 0.1, 0.1, h, 1, 0, 0, 0;
    REQUIRE(cf_name(g.classify(pose)) == "B.f0/A.f6");
    const auto c = vp.contacts(pose, {"B.f0/A.f6"});
    check_points(c, 0, {{-w, -d, -h}, {w, -d, -h}, {w, d, -h}, {-w, d, -h}}, voxel);
    for (const auto& p : c) CHECK(angle_deg(p.normal, {0, 0, 1}) < 2);
  }
  // Rolled about x by 0.3 rad onto the bottom edge v0-v1 (y = -d, z = -h).
  {
    const Eigen::Matrix3d r = rotation_from_rpy(0.3, 0, 0);
    const Pose pose = place(r, {0, -d, -h}, {0.1, 0.1, 0}, 3);
    REQUIRE(cf_name(g.classify(pose)) == "B.e0_1/A.f6");
    const auto c = vp.contacts(pose, {"B.e0_1/A.f6"});
    check_points(c, 0, {{-w, -d, -h}, {w, -d, -h}}, voxel);
    const Eigen::Vector3d expected = r.transpose() * Eigen::Vector3d::UnitZ();
    for (const auto& p : c) CHECK(angle_deg(p.normal, expected) < 3);
  }
  // Tilted about two axes onto the corner v0.
  {
    const Eigen::Matrix3d r = rotation_from_rpy(0.3, -0.25, 0.1);
    // The lowest vertex after the rotation.
    const BodyGeometry& b = g.b();
    int low = 0;
    for (int i = 1; i < 8; ++i)
      if ((r * b.vertices[i]).z() < (r * b.vertices[low]).z()) low = i;
    const Pose pose = place(r, b.vertices[low], {0.1, 0.1, 0}, 3);
    const std::string name = "B.v" + std::to_string(low) + "/A.f6";
    REQUIRE(cf_name(g.classify(pose)) == name);
    const auto c = vp.contacts(pose, {name});
    check_points(c, 0, {b.vertices[low]}, voxel);
    const Eigen::Vector3d expected = r.transpose() * Eigen::Vector3d::UnitZ();
    for (const auto& p : c) CHECK(angle_deg(p.normal, expected) < 2);
  }
  // Into the corner: three faces flush, normals along the three walls.
  {
    Pose pose = Pose::Zero();
    pose << w, d, h, 1, 0, 0, 0;
    const std::vector<std::string> cf{"B.f0/A.f6", "B.f2/A.f8", "B.f5/A.f7"};
    REQUIRE(g.classify(pose) == cf);
    const auto c = vp.contacts(pose, cf);
    check_points(c, 1, {{-w, -d, -h}, {w, -d, -h}, {w, -d, h}, {-w, -d, h}}, voxel);
    const Eigen::Vector3d normals[3] = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}};
    for (const auto& p : c) CHECK(angle_deg(p.normal, normals[p.principal]) < 2);
  }
}

TEST_CASE("a task's octomap .bt file is used as the voxel map") {
  const Task task = bundled("block_corner_3d.yaml");
  const VoxmapPointshell built(task, 0.004);
  REQUIRE(built.voxel_size() == 0.004);
  char dir_template[] = "/tmp/cfid_vp_XXXXXX";
  const std::string dir = mkdtemp(dir_template);
  octomap::OcTree copy(built.voxel_map());
  REQUIRE(copy.writeBinary(dir + "/scene.bt"));
  // The same task, with the octomap next to it.
  std::ifstream in(cfid::test::source_dir() + "/config/tasks/block_corner_3d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string key = "  name: corner3\n";
  REQUIRE(text.find(key) != std::string::npos);
  text.replace(text.find(key), key.size(), key + "  octomap: scene.bt\n");
  const Task with_map = parse_task(text, dir + "/task.yaml");
  REQUIRE(with_map.a.octomap_path == dir + "/scene.bt");
  const VoxmapPointshell loaded(with_map);
  CHECK(loaded.voxel_size() == Approx(0.004));
  CHECK(loaded.voxel_map().size() == built.voxel_map().size());
  Pose pose = Pose::Zero();
  pose << 0.1, 0.1, 0.025, 1, 0, 0, 0;
  const auto c = loaded.contacts(pose, {"B.f0/A.f6"});
  check_points(c, 0, {{-0.03, -0.035, -0.025}, {0.03, -0.035, -0.025}, {0.03, 0.035, -0.025}, {-0.03, 0.035, -0.025}},
               0.004);
  // Shell points above the floor are free, points at the floor are occupied.
  CHECK(loaded.occupied({0.1, 0.1, 0.0}));
  CHECK_FALSE(loaded.occupied({0.1, 0.1, 0.02}));
  // A .bt file that is not one.
  std::ofstream(dir + "/bad.bt") << "not an octree";
  std::string bad = text;
  bad.replace(bad.find("octomap: scene.bt"), 17, "octomap: bad.bt  ");
  CHECK_THROWS_AS(VoxmapPointshell(parse_task(bad, dir + "/task.yaml")), cfid::InputError);
  std::remove((dir + "/scene.bt").c_str());
  std::remove((dir + "/bad.bt").c_str());
  rmdir(dir.c_str());
}
