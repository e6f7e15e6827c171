#include "estimator/model/voxmap_pointshell.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <fstream>

#include "common/demand.h"
#include "common/errors.h"
#include "estimator/model/mesh.h"
#include "estimator/model/pose.h"

namespace cfid::model {

namespace {

double dist_point_segment2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - p).norm();
}

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Indices of the convex hull's corners (Andrew's monotone chain, collinear points dropped).
// Exact: on integer coordinates in nanometres (points on one straight edge differ by
// rounding in their last bits, and a tolerance there breaks the chain's sort order).
std::vector<int> hull_corners(const std::vector<Eigen::Vector2d>& pts) {
  const int n = static_cast<int>(pts.size());
  std::vector<std::array<int64_t, 2>> ip(n);
  for (int i = 0; i < n; ++i)
    ip[i] = {static_cast<int64_t>(std::llround(pts[i].x() * 1e9)), static_cast<int64_t>(std::llround(pts[i].y() * 1e9))};
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](int a, int b) { return ip[a] < ip[b]; });
  idx.erase(std::unique(idx.begin(), idx.end(), [&](int a, int b) { return ip[a] == ip[b]; }), idx.end());
  const int m = static_cast<int>(idx.size());
  if (m < 3) return idx;
  const auto turn = [&](int o, int a, int b) {
    return (ip[a][0] - ip[o][0]) * (ip[b][1] - ip[o][1]) - (ip[a][1] - ip[o][1]) * (ip[b][0] - ip[o][0]);
  };
  std::vector<int> h(2 * m);
  int k = 0;
  for (int i = 0; i < m; ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], idx[i]) <= 0) --k;
    h[k++] = idx[i];
  }
  for (int i = m - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && turn(h[k - 2], h[k - 1], idx[i]) <= 0) --k;
    h[k++] = idx[i];
  }
  h.resize(std::max(k - 1, 1));
  return h;
}

}  // namespace

double default_voxel_size(const Task& task) {
  const BodyGeometry b(task.b, task.dim);
  return std::max(b.size / 40.0, 0.0005);
}

VoxmapPointshell::VoxmapPointshell(const Task& task, double voxel_size)
    : geometry_(std::make_unique<TaskGeometry>(task)) {
  if (!(voxel_size >= 0) || !std::isfinite(voxel_size))
    throw InputError("voxmap-pointshell: voxel size must be >= 0, got " + std::to_string(voxel_size));
  if (!task.a.octomap_path.empty()) {
    tree_ = std::make_unique<octomap::OcTree>(0.01);
    std::ifstream probe(task.a.octomap_path, std::ios::binary);
    if (!probe || !tree_->readBinary(task.a.octomap_path))
      throw InputError(task.a.octomap_path + ": cannot read OctoMap binary (.bt) file");
    if (tree_->size() == 0) throw InputError(task.a.octomap_path + ": OctoMap file holds no voxels");
    voxel_ = tree_->getResolution();
  } else {
    voxel_ = voxel_size > 0 ? voxel_size : task.voxel_size > 0 ? task.voxel_size : default_voxel_size(task);
    tree_ = std::make_unique<octomap::OcTree>(voxel_);
    build_map();
  }

  // Point shell of B at about voxel spacing.
  const BodyGeometry& b = geometry_->b();
  shell_of_element_.assign(b.elements.size(), {});
  const auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& inward, int element) {
    shell_of_element_[element].push_back(static_cast<int>(shell_.size()));
    shell_.push_back({p, inward.normalized(), element});
  };
  for (int vid : b.vertex_ids) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int s : b.elements[vid].super)
      if (b.elements[s].dim == b.top_dim()) n -= b.elements[s].normal;
    add(b.vertices[b.elements[vid].vertices[0]], n, vid);
  }
  for (int eid : b.edge_ids) {
    const Element& e = b.elements[eid];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    if (task.dim == 2) {
      n = -e.normal;
    } else {
      for (int s : e.super)
        if (b.elements[s].dim == 2) n -= b.elements[s].normal;
    }
    const int steps = std::max(1, static_cast<int>(std::ceil(e.length / voxel_)));
    for (int k = 1; k < steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      add((1 - s) * b.vertices[e.vertices[0]] + s * b.vertices[e.vertices[1]], n, eid);
    }
  }
  for (int fid : b.face_ids) {
    const Element& f = b.elements[fid];
    Eigen::Vector2d lo = f.loop2d[0], hi = f.loop2d[0];
    for (const auto& q : f.loop2d) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    for (double x = lo.x() + voxel_ / 2; x < hi.x(); x += voxel_)
      for (double y = lo.y() + voxel_ / 2; y < hi.y(); y += voxel_) {
        const Eigen::Vector2d q(x, y);
        if (!point_in_polygon(f.loop2d, q)) continue;
        double boundary = 1e300;
        for (size_t k = 0; k < f.loop2d.size(); ++k)
          boundary = std::min(boundary, dist_point_segment2(f.loop2d[k], f.loop2d[(k + 1) % f.loop2d.size()], q));
        if (boundary < voxel_ / 2) continue;  // the edge points cover the boundary
        add(x * f.u + y * f.v + f.offset * f.normal, -f.normal, fid);
      }
  }
}

VoxmapPointshell::~VoxmapPointshell() = default;

const octomap::OcTree& VoxmapPointshell::voxel_map() const { return *tree_; }

void VoxmapPointshell::build_map() {
  const Task& task = geometry_->task();
  const BodyGeometry& a = geometry_->a();
  const BodyGeometry& b = geometry_->b();
  double b_radius = 0;
  for (const auto& v : b.vertices) b_radius = std::max(b_radius, v.norm());
  const double grow = b_radius + task.contact_tolerance + 2 * voxel_;
  Eigen::Vector3d lo(task.x.lo, task.y.lo, task.dim == 2 ? 0.0 : task.z.lo);
  Eigen::Vector3d hi(task.x.hi, task.y.hi, task.dim == 2 ? 0.0 : task.z.hi);
  lo.array() -= grow;
  hi.array() += grow;
  if (task.dim == 2) {
    lo.z() = -voxel_;
    hi.z() = voxel_;
  }
  const auto inside_region = [&](const Eigen::Vector3d& p) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  };
  octomap::KeySet keys;
  const double step = voxel_ / 3;
  const int layers = 2;  // voxels beneath the surface voxel
  const auto mark = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& outward) {
    for (int k = 0; k <= layers; ++k) {
      const Eigen::Vector3d p = s - (k * voxel_) * outward;
      if (task.dim == 2) {
        for (double z : {-voxel_ / 2, voxel_ / 2}) {
          octomap::OcTreeKey key;
          if (tree_->coordToKeyChecked(octomap::point3d(p.x(), p.y(), z), key)) keys.insert(key);
        }
      } else {
        octomap::OcTreeKey key;
        if (tree_->coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), key)) keys.insert(key);
      }
    }
  };
  if (task.dim == 2) {
    for (int eid : a.edge_ids) {
      const Element& e = a.elements[eid];
      const int n = std::max(1, static_cast<int>(std::ceil(e.length / step)));
      for (int k = 0; k <= n; ++k) {
        const double s = static_cast<double>(k) / n;
        const Eigen::Vector3d p = (1 - s) * a.vertices[e.vertices[0]] + s * a.vertices[e.vertices[1]];
        if (inside_region(Eigen::Vector3d(p.x(), p.y(), 0))) mark(p, e.normal);
      }
    }
  } else {
    for (int fid : a.face_ids) {
      const Element& f = a.elements[fid];
      Eigen::Vector2d l2 = f.loop2d[0], h2 = f.loop2d[0];
      for (const auto& q : f.loop2d) {
        l2 = l2.cwiseMin(q);
        h2 = h2.cwiseMax(q);
      }
      // Skip faces whose bounding sphere misses the region.
      const Eigen::Vector3d c = f.center.cwiseMax(lo).cwiseMin(hi);
      if ((c - f.center).norm() > f.radius) continue;
      for (double x = l2.x(); x <= h2.x() + step / 2; x += step)
        for (double y = l2.y(); y <= h2.y() + step / 2; y += step) {
          const Eigen::Vector3d p = x * f.u + y * f.v + f.offset * f.normal;
          if (!inside_region(p)) continue;
          const Eigen::Vector2d q(x, y);
          bool on_face = point_in_polygon(f.loop2d, q);
          if (!on_face) {
            double d = 1e300;
            for (size_t k = 0; k < f.loop2d.size(); ++k)
              d = std::min(d, dist_point_segment2(f.loop2d[k], f.loop2d[(k + 1) % f.loop2d.size()], q));
            on_face = d <= step;
          }
          if (on_face) mark(p, f.normal);
        }
    }
  }
  for (const auto& key : keys) tree_->updateNode(key, true, true);
  tree_->updateInnerOccupancy();
}

bool VoxmapPointshell::occupied(const Eigen::Vector3d& w) const {
  const double tol = geometry_->tolerance();
  const auto at = [&](const Eigen::Vector3d& p) {
    const octomap::OcTreeNode* node = tree_->search(p.x(), p.y(), p.z());
    return node != nullptr && tree_->isNodeOccupied(node);
  };
  if (at(w)) return true;
  const int axes = geometry_->task().dim == 2 ? 2 : 3;
  for (int k = 0; k < axes; ++k)
    for (double s : {-tol, tol}) {
      Eigen::Vector3d p = w;
      p[k] += s;
      if (at(p)) return true;
    }
  return false;
}

std::vector<ContactPoint> VoxmapPointshell::contacts(const Pose& pose,
                                                     const std::vector<std::string>& principal_contacts) const {
  const TaskGeometry& g = *geometry_;
  const BodyGeometry& a = g.a();
  const BodyGeometry& b = g.b();
  const int dim = g.task().dim;
  const double tol = g.tolerance();
  const double radius = tol + voxel_;
  const Eigen::Isometry3d tf = pose_transform(pose, dim);
  const Eigen::Matrix3d rt = tf.linear().transpose();
  std::vector<ContactPoint> out;
  for (size_t ci = 0; ci < principal_contacts.size(); ++ci) {
    ContactPair pair;
    if (!g.resolve_contact(principal_contacts[ci], pair))
      throw InputError("voxmap-pointshell: '" + principal_contacts[ci] + "' is no principal contact of task '" +
                       g.task().name + "'");
    const Element& be = b.elements[pair.b];
    const Element& ae = a.elements[pair.a];
    // Shell points on B's element (its closure) that touch A near A's element.
    std::vector<int> ids = shell_of_element_[pair.b];
    for (int s : be.sub) ids.insert(ids.end(), shell_of_element_[s].begin(), shell_of_element_[s].end());
    std::vector<Eigen::Vector3d> group;  // B frame
    int nearest = -1;
    double nearest_d = 1e300;
    for (int id : ids) {
      const Eigen::Vector3d w = tf * shell_[id].point;
      const double d = (a.closest_point(pair.a, w) - w).norm();
      if (d < nearest_d) {
        nearest_d = d;
        nearest = id;
      }
      if (d <= radius && occupied(w)) group.push_back(shell_[id].point);
    }
    if (group.empty()) {
      CFID_DEMAND(nearest >= 0);
      group.push_back(shell_[nearest].point);
    }
    // Normal from the higher-dimensional side, in B's frame.
    const bool a_top = ae.dim == a.top_dim(), b_top = be.dim == b.top_dim();
    Eigen::Vector3d normal;
    if (a_top && b_top) {
      normal = (rt * ae.normal - be.normal).normalized();
    } else if (a_top) {
      normal = rt * ae.normal;
    } else if (b_top) {
      normal = -be.normal;
    } else {  // dim 3 crossing edges: the common perpendicular, pointing out of A
      Eigen::Vector3d m = (tf.linear() * be.direction).cross(ae.direction);
      if (m.norm() < 1e-9) m = ae.normal;
      m.normalize();
      if (m.dot(ae.normal) < 0) m = -m;
      normal = rt * m;
    }
    normal.normalize();
    // Reduce the group to its extreme points.
    std::vector<Eigen::Vector3d> points;
    if (be.dim == 0) {
      points.push_back(b.vertices[be.vertices[0]]);
    } else if (ae.dim == 0 || (dim == 3 && be.dim == 1 && ae.dim == 1)) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : group) mean += p;
      points.push_back(mean / static_cast<double>(group.size()));
    } else if (be.dim == 1 || ae.dim == 1) {
      // A segment: along B's edge, or along A's edge under B's face.
      const Eigen::Vector3d d = be.dim == 1 ? be.direction : Eigen::Vector3d(rt * ae.direction);
      auto mm = std::minmax_element(group.begin(), group.end(),
                                    [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q) { return p.dot(d) < q.dot(d); });
      points.push_back(*mm.first);
      if ((*mm.second - *mm.first).norm() > 1e-12) points.push_back(*mm.second);
    } else {
      // Face patch: the corners of the convex hull in B's face plane.
      std::vector<Eigen::Vector2d> q;
      for (const auto& p : group) q.emplace_back(p.dot(be.u), p.dot(be.v));
      std::vector<int> corners = hull_corners(q);
      // Drop corners that barely bend the outline (a jagged voxel edge).
      bool removed = true;
      while (removed && corners.size() > 3) {
        removed = false;
        for (size_t k = 0; k < corners.size(); ++k) {
          const Eigen::Vector2d& p0 = q[corners[(k + corners.size() - 1) % corners.size()]];
          const Eigen::Vector2d& p1 = q[corners[k]];
          const Eigen::Vector2d& p2 = q[corners[(k + 1) % corners.size()]];
          const double base = (p2 - p0).norm();
          const double h = base > 0 ? std::abs(cross2(p0, p2, p1)) / base : 0;
          if (h < 0.5 * voxel_) {
            corners.erase(corners.begin() + k);
            removed = true;
            break;
          }
        }
      }
      for (int c : corners) points.push_back(group[c]);
    }
    for (const auto& p : points) {
      ContactPoint cp;
      cp.point = p;
      if (dim == 2) cp.point.z() = 0;
      cp.normal = normal;
      cp.principal = static_cast<int>(ci);
      out.push_back(cp);
    }
  }
  return out;
}

}  // namespace cfid::model
