#include "estimator/model/task_geometry.h"

#include <fcl/fcl.h>

#include <algorithm>

#include "estimator/model/contact_name.h"
#include "estimator/model/mesh.h"
#include "estimator/model/pose.h"

namespace cfid::model {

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

fcl::Transform3d fcl_transform(const Eigen::Isometry3d& t) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = t.linear();
  out.translation() = t.translation();
  return out;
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
  fcl::CollisionObjectd ob(fcl_->b_eroded, fcl_transform(t));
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
  fcl::CollisionObjectd ob(fcl_->b, fcl_transform(t));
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
  return classify_contact_pairs(a_, b_, task_.dim, task_.contact_tolerance, pose);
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
