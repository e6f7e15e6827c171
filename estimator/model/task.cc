// Parsing and validation of cfid-task/1 files (docs/formats.md, "Task files").
//
// Required keys: format, dim, static, moving, friction, pose_limits.
// Optional keys and their defaults: name (the file's stem), cone_sides 60,
// contact_uncertainty [0, 0, 0], contact_tolerance 0.0005, force_threshold 1.0, goal (none),
// voxel_size 0 (cfid extension: 0 picks default_voxel_size()).
#include "estimator/model/task.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/model/contact_name.h"
#include "estimator/model/task_geometry.h"
#include "estimator/model/mesh.h"

namespace cfid::model {

namespace {

std::string dir_of(const std::string& path) {
  const size_t k = path.find_last_of('/');
  return k == std::string::npos ? std::string() : path.substr(0, k + 1);
}

std::string stem_of(const std::string& path) {
  std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  for (const char* ext : {".yaml", ".yml"}) {
    const std::string e(ext);
    if (base.size() > e.size() && base.compare(base.size() - e.size(), e.size(), e) == 0)
      return base.substr(0, base.size() - e.size());
  }
  return base;
}

std::string resolve(const std::string& task_path, const std::string& file) {
  if (!file.empty() && file[0] == '/') return file;
  return dir_of(task_path) + file;
}

bool readable(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return static_cast<bool>(in);
}

std::vector<double> point(const YAML::Node& node, const std::string& file, const std::string& what, int n) {
  if (!node.IsSequence() || static_cast<int>(node.size()) != n)
    throw InputError(yaml::where(file, node) + ": '" + what + "': expected a list of " + std::to_string(n) +
                     " numbers");
  std::vector<double> out;
  for (const auto& e : node) out.push_back(yaml::as_double(e, file, what));
  return out;
}

YAML::Node require(const YAML::Node& map, const char* key, const std::string& file, const std::string& ctx) {
  const YAML::Node n = map[key];
  if (!n) {
    throw InputError(yaml::where(file, map) + ": missing key '" + (ctx.empty() ? "" : ctx + ".") + key + "'");
  }
  return n;
}

Body parse_body(const YAML::Node& node, const std::string& file, const std::string& ctx, int dim, bool is_a) {
  if (!node.IsMap()) throw InputError(yaml::where(file, node) + ": '" + ctx + "': expected a mapping");
  if (is_a)
    yaml::check_keys(node, file, ctx, {"name", "polygon", "polyhedron", "mesh", "octomap"});
  else
    yaml::check_keys(node, file, ctx, {"name", "polygon", "polyhedron", "mesh"});
  Body body;
  body.name = ctx == "static" ? "A" : "B";
  yaml::read(node, "name", body.name, file, ctx);
  if (dim == 2) {
    for (const char* k : {"polyhedron", "mesh", "octomap"})
      if (node[k])
        throw InputError(yaml::where(file, node[k]) + ": key '" + ctx + "." + k +
                         "': not allowed in a dim-2 task (use 'polygon')");
    const YAML::Node poly = require(node, "polygon", file, ctx);
    const std::string what = ctx + ".polygon";
    if (!poly.IsSequence()) throw InputError(yaml::where(file, poly) + ": '" + what + "': expected a list of [x, y]");
    for (const auto& p : poly) {
      const auto xy = point(p, file, what, 2);
      body.polygon.emplace_back(xy[0], xy[1]);
    }
    validate_polygon(body.polygon, yaml::where(file, poly) + ": '" + what + "'");
    return body;
  }
  if (node["polygon"])
    throw InputError(yaml::where(file, node["polygon"]) + ": key '" + ctx +
                     ".polygon': not allowed in a dim-3 task (use 'polyhedron' or 'mesh')");
  if (node["polyhedron"] && node["mesh"])
    throw InputError(yaml::where(file, node["mesh"]) + ": '" + ctx + "': give either 'polyhedron' or 'mesh', not both");
  if (node["polyhedron"]) {
    const YAML::Node ph = node["polyhedron"];
    const std::string what = ctx + ".polyhedron";
    if (!ph.IsMap()) throw InputError(yaml::where(file, ph) + ": '" + what + "': expected a mapping");
    yaml::check_keys(ph, file, what, {"vertices", "faces"});
    const YAML::Node vs = require(ph, "vertices", file, what);
    const YAML::Node fs = require(ph, "faces", file, what);
    if (!vs.IsSequence()) throw InputError(yaml::where(file, vs) + ": '" + what + ".vertices': expected a list");
    if (!fs.IsSequence()) throw InputError(yaml::where(file, fs) + ": '" + what + ".faces': expected a list");
    for (const auto& v : vs) {
      const auto p = point(v, file, what + ".vertices", 3);
      body.polyhedron.vertices.emplace_back(p[0], p[1], p[2]);
    }
    for (const auto& f : fs) {
      if (!f.IsSequence())
        throw InputError(yaml::where(file, f) + ": '" + what + ".faces': each face is a list of vertex indices");
      std::vector<int> face;
      for (const auto& i : f) {
        try {
          if (!i.IsScalar()) throw YAML::Exception(i.Mark(), "");
          face.push_back(i.as<int>());
        } catch (const YAML::Exception&) {
          throw InputError(yaml::where(file, i) + ": '" + what + ".faces': expected an integer vertex index");
        }
      }
      body.polyhedron.faces.push_back(face);
    }
    validate_polyhedron(body.polyhedron, yaml::where(file, ph) + ": '" + what + "'");
  } else if (node["mesh"]) {
    const std::string rel = yaml::get_string(node, "mesh", file, ctx);
    body.mesh_path = resolve(file, rel);
    if (!readable(body.mesh_path))
      throw InputError(yaml::where(file, node["mesh"]) + ": key '" + ctx + ".mesh': cannot open '" + body.mesh_path +
                       "'");
    try {
      body.polyhedron = load_mesh_polyhedron(body.mesh_path);
    } catch (const InputError& e) {
      throw InputError(yaml::where(file, node["mesh"]) + ": key '" + ctx + ".mesh': " + e.what());
    }
  } else {
    throw InputError(yaml::where(file, node) + ": '" + ctx + "': missing key 'polyhedron' or 'mesh'" +
                     (is_a ? " (an octomap needs one of them for the element names)" : ""));
  }
  if (is_a && node["octomap"]) {
    const std::string rel = yaml::get_string(node, "octomap", file, ctx);
    body.octomap_path = resolve(file, rel);
    if (!readable(body.octomap_path))
      throw InputError(yaml::where(file, node["octomap"]) + ": key '" + ctx + ".octomap': cannot open '" +
                       body.octomap_path + "'");
  }
  return body;
}

Range parse_range(const YAML::Node& limits, const char* key, const std::string& file, double lo_bound,
                  double hi_bound) {
  const std::string what = std::string("pose_limits.") + key;
  const YAML::Node n = require(limits, key, file, "pose_limits");
  const auto v = point(n, file, what, 2);
  if (v[0] > v[1])
    throw InputError(yaml::where(file, n) + ": '" + what + "': min " + std::to_string(v[0]) + " > max " +
                     std::to_string(v[1]));
  if (v[0] < lo_bound || v[1] > hi_bound)
    throw InputError(yaml::where(file, n) + ": '" + what + "': must lie within [" + std::to_string(lo_bound) + ", " +
                     std::to_string(hi_bound) + "]");
  return Range{v[0], v[1]};
}

}  // namespace

Task parse_task(const std::string& yaml_text, const std::string& path) {
  const std::string file = path.empty() ? std::string("<task>") : path;
  const YAML::Node root = yaml::load_string(yaml_text, file);
  if (!root.IsMap()) throw InputError(file + ": a task file is a YAML mapping");
  yaml::check_keys(root, file, "",
                   {"format", "name", "dim", "static", "moving", "friction", "cone_sides", "contact_uncertainty",
                    "contact_tolerance", "force_threshold", "pose_limits", "goal", "voxel_size"});
  Task task;
  task.path = path;
  const std::string format = yaml::get_string(root, "format", file, "");
  if (format != "cfid-task/1")
    throw InputError(yaml::where(file, root["format"]) + ": key 'format': unknown format '" + format +
                     "' (expected cfid-task/1)");
  task.name = stem_of(file);
  yaml::read(root, "name", task.name, file, "");
  task.dim = yaml::get_int(root, "dim", file, "");
  if (task.dim != 2 && task.dim != 3)
    throw InputError(yaml::where(file, root["dim"]) + ": key 'dim': must be 2 or 3, got " + std::to_string(task.dim));
  task.a = parse_body(require(root, "static", file, ""), file, "static", task.dim, true);
  task.b = parse_body(require(root, "moving", file, ""), file, "moving", task.dim, false);

  task.friction = yaml::get_double(root, "friction", file, "");
  if (task.friction < 0)
    throw InputError(yaml::where(file, root["friction"]) + ": key 'friction': must be >= 0");
  yaml::read(root, "cone_sides", task.cone_sides, file, "");
  if (task.cone_sides < 3 || task.cone_sides > 1000)
    throw InputError(yaml::where(file, root["cone_sides"]) + ": key 'cone_sides': must be in [3, 1000]");
  if (root["contact_uncertainty"]) {
    const auto eta = point(root["contact_uncertainty"], file, "contact_uncertainty", 3);
    for (double e : eta)
      if (e < 0)
        throw InputError(yaml::where(file, root["contact_uncertainty"]) +
                         ": key 'contact_uncertainty': each half-extent must be >= 0");
    task.contact_uncertainty = Eigen::Vector3d(eta[0], eta[1], eta[2]);
  }
  task.contact_tolerance = 0.0005;
  yaml::read(root, "contact_tolerance", task.contact_tolerance, file, "");
  if (task.contact_tolerance <= 0)
    throw InputError(yaml::where(file, root["contact_tolerance"]) + ": key 'contact_tolerance': must be > 0");
  yaml::read(root, "force_threshold", task.force_threshold, file, "");
  if (task.force_threshold < 0)
    throw InputError(yaml::where(file, root["force_threshold"]) + ": key 'force_threshold': must be >= 0");
  yaml::read(root, "voxel_size", task.voxel_size, file, "");
  if (task.voxel_size < 0 || (task.voxel_size > 0 && task.voxel_size < 1e-5))
    throw InputError(yaml::where(file, root["voxel_size"]) +
                     ": key 'voxel_size': must be 0 (default) or at least 1e-5 m");

  const YAML::Node limits = require(root, "pose_limits", file, "");
  if (!limits.IsMap()) throw InputError(yaml::where(file, limits) + ": key 'pose_limits': expected a mapping");
  const double big = 1e6;
  if (task.dim == 2) {
    yaml::check_keys(limits, file, "pose_limits", {"x", "y", "theta"});
    task.x = parse_range(limits, "x", file, -big, big);
    task.y = parse_range(limits, "y", file, -big, big);
    task.theta = parse_range(limits, "theta", file, -M_PI, M_PI);
  } else {
    yaml::check_keys(limits, file, "pose_limits", {"x", "y", "z", "roll", "pitch", "yaw"});
    task.x = parse_range(limits, "x", file, -big, big);
    task.y = parse_range(limits, "y", file, -big, big);
    task.z = parse_range(limits, "z", file, -big, big);
    task.roll = parse_range(limits, "roll", file, -M_PI, M_PI);
    task.pitch = parse_range(limits, "pitch", file, -M_PI / 2, M_PI / 2);
    task.yaw = parse_range(limits, "yaw", file, -M_PI, M_PI);
  }
  const double b_size = [&] {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    if (task.dim == 2)
      for (const auto& p : task.b.polygon) {
        lo.head<2>() = lo.head<2>().cwiseMin(p);
        hi.head<2>() = hi.head<2>().cwiseMax(p);
      }
    else
      for (const auto& p : task.b.polyhedron.vertices) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    if (task.dim == 2) lo.z() = hi.z() = 0;
    return (hi - lo).norm();
  }();
  if (task.contact_tolerance > 0.05 * b_size)
    throw InputError(yaml::where(file, root["contact_tolerance"] ? root["contact_tolerance"] : root) +
                     ": key 'contact_tolerance': " + std::to_string(task.contact_tolerance) +
                     " m is too coarse for a moving part of size " + std::to_string(b_size) + " m (at most 5%)");

  if (root["goal"]) {
    task.goal = yaml::get_string(root, "goal", file, "");
    const std::string at = yaml::where(file, root["goal"]) + ": key 'goal': '" + task.goal + "' ";
    const auto contacts = split_cf_name(task.goal);
    if (contacts.empty()) throw InputError(at + "is not a contact formation");
    const TaskGeometry geometry(task);
    for (const auto& c : contacts) {
      ContactPair pair;
      if (!geometry.resolve_contact(c, pair))
        throw InputError(at + "is not a canonical CF name: '" + c +
                         "' is not a principal contact B.<element>/A.<element> of this task's geometry");
    }
    if (cf_name(contacts) != task.goal)
      throw InputError(at + "is not a canonical CF name (expected '" + cf_name(contacts) +
                       "': contacts sorted by byte order, joined by ' + ')");
    for (size_t i = 1; i < contacts.size(); ++i)
      if (contacts[i] == contacts[i - 1]) throw InputError(at + "names '" + contacts[i] + "' twice");
  }
  return task;
}

Task load_task(const std::string& path) { return parse_task(read_file(path, "task file"), path); }

double body_radius(const Task& task) {
  double r = 0;
  for (const auto& v : task.b.polygon) r = std::max(r, v.norm());
  for (const auto& v : task.b.polyhedron.vertices) r = std::max(r, v.norm());
  return r > 0 ? r : 1.0;
}

double pose_distance(const Task& task, double radius, const Pose& a, const Pose& b) {
  if (task.dim == 2) {
    double dth = std::remainder(a[2] - b[2], 2 * M_PI);
    return std::hypot((a.head<2>() - b.head<2>()).norm(), radius * dth);
  }
  Eigen::Quaterniond qa(a[3], a[4], a[5], a[6]), qb(b[3], b[4], b[5], b[6]);
  double angle = qa.angularDistance(qb);
  return std::hypot((a.head<3>() - b.head<3>()).norm(), radius * angle);
}

}  // namespace cfid::model
