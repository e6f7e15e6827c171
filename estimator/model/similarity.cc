#include "estimator/model/similarity.h"

#include "common/parallel_for.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <numeric>
#include <chrono>
#include <exception>
#include <functional>
#include <thread>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_set>

#include "common/errors.h"
#include "estimator/model/progress.h"

namespace cfid::model {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Eigen::Vector3d unit_in_plane(const Eigen::Vector3d& n, int dim) {
  Eigen::Vector3d u = n;
  if (dim == 2) u.z() = 0;
  const double len = u.norm();
  if (!(len > 1e-12) || !u.allFinite()) throw InputError("contact normal: not a direction");
  return u / len;
}

int group_count(const ContactFormation& cf) {
  int groups = static_cast<int>(cf.contacts.size());
  for (const auto& pose : cf.poses)
    for (const auto& c : pose.contacts) groups = std::max(groups, c.principal + 1);
  return groups;
}

// Sorted, merged, disjoint arcs in [0, 2pi).
std::vector<std::pair<double, double>> merge_arcs(std::vector<std::pair<double, double>> arcs) {
  std::sort(arcs.begin(), arcs.end());
  std::vector<std::pair<double, double>> out;
  for (const auto& a : arcs) {
    if (!out.empty() && a.first <= out.back().second) {
      out.back().second = std::max(out.back().second, a.second);
    } else {
      out.push_back(a);
    }
  }
  return out;
}

void add_arc(std::vector<std::pair<double, double>>& arcs, double start, double length) {
  if (length >= kTwoPi) {
    arcs.emplace_back(0.0, kTwoPi);
    return;
  }
  start = std::fmod(start, kTwoPi);
  if (start < 0) start += kTwoPi;
  const double end = start + length;
  if (end <= kTwoPi) {
    arcs.emplace_back(start, end);
  } else {
    arcs.emplace_back(start, kTwoPi);
    arcs.emplace_back(0.0, end - kTwoPi);
  }
}

// Smallest covering arc of a set of angles: start and length.
void covering_arc(std::vector<double> angles, double& start, double& length) {
  for (double& a : angles) {
    a = std::fmod(a, kTwoPi);
    if (a < 0) a += kTwoPi;
  }
  std::sort(angles.begin(), angles.end());
  double best_gap = angles.front() + kTwoPi - angles.back();
  size_t after = 0;
  for (size_t i = 1; i < angles.size(); ++i) {
    const double gap = angles[i] - angles[i - 1];
    if (gap > best_gap) {
      best_gap = gap;
      after = i;
    }
  }
  start = angles[after];
  length = kTwoPi - best_gap;
}

// dim 3: a region of directions: a polyhedral cone (facets) or an elliptic cone (figures).
struct DirectionRegion {
  std::vector<Eigen::Vector3d> facets;  // inside iff f . d <= 0 for all
  bool elliptic = false;
  PrincipalConeFigures shape;
  bool contains(const Eigen::Vector3d& d) const {
    if (elliptic) {
      const double z = d.dot(shape.axis);
      if (!(z > 0)) return false;
      const double x = d.dot(shape.e1) / z / std::max(shape.semi_axis_1, 1e-300);
      const double y = d.dot(shape.e2) / z / std::max(shape.semi_axis_2, 1e-300);
      return x * x + y * y <= 1;
    }
    for (const auto& f : facets)
      if (f.dot(d) > 0) return false;
    return !facets.empty();
  }
};

// Conic hull of directions as facet normals (2D hull of the gnomonic projection about `axis`).
DirectionRegion polyhedral_region(const std::vector<Eigen::Vector3d>& dirs,
                                  const Eigen::Vector3d& axis_in) {
  DirectionRegion region;
  const Eigen::Vector3d axis = axis_in.normalized();
  const Eigen::Vector3d a =
      std::fabs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (a - a.dot(axis) * axis).normalized();
  const Eigen::Vector3d t2 = axis.cross(t1);
  std::vector<Eigen::Vector2d> p;
  for (const auto& d : dirs) {
    const double z = d.dot(axis);
    if (!(z > 1e-9)) throw Error("gamma_f: a contact's force directions spread over a hemisphere");
    p.emplace_back(d.dot(t1) / z, d.dot(t2) / z);
  }
  const std::vector<Eigen::Vector2d> h = convex_hull_2d(std::move(p));
  if (h.size() < 3) return region;  // no area
  for (size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector3d u = axis + h[i].x() * t1 + h[i].y() * t2;
    const Eigen::Vector3d v = axis + h[(i + 1) % h.size()].x() * t1 + h[(i + 1) % h.size()].y() * t2;
    Eigen::Vector3d f = v.cross(u);  // counter-clockwise hull seen from +axis: outward
    if (f.norm() < 1e-15) continue;
    f.normalize();
    if (f.dot(axis) > 0) f = -f;
    region.facets.push_back(f);
  }
  return region;
}

std::vector<DirectionRegion> force_regions_3d(const ContactFormation& cf, const Task& task,
                                              const SimilarityParams& params) {
  std::vector<DirectionRegion> regions;
  if (params.paper_resulting_cones) {
    const ResultingCone rc = resulting_cone(cf, task, params.wrench_space);
    for (const auto& fig : rc.contacts) {
      DirectionRegion r;
      r.elliptic = true;
      r.shape = fig;
      regions.push_back(r);
    }
    return regions;
  }
  const int groups = group_count(cf);
  for (int group = -1; group < groups; ++group) {
    std::vector<Eigen::Vector3d> dirs;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& pose : cf.poses)
      for (const auto& c : pose.contacts) {
        if (std::max(c.principal, -1) != group) continue;
        const Eigen::Vector3d n = unit_in_plane(c.normal, 3);
        mean += n;
        for (const auto& e : friction_cone_edges(n, task.friction, task.cone_sides, 3))
          dirs.push_back(e);
      }
    if (dirs.empty()) continue;
    if (mean.norm() < 1e-9) throw Error("gamma_f: a contact's normals cancel out");
    if (task.friction == 0) {
      // Frictionless: the force directions are the normals alone; no area on the sphere. Use a
      // tiny cap so that identical contacts still compare as equal (documented limitation).
      std::vector<Eigen::Vector3d> widened;
      for (const auto& d : dirs)
        for (const auto& e : friction_cone_edges(d, 1e-3, 8, 3)) widened.push_back(e);
      dirs.swap(widened);
    }
    regions.push_back(polyhedral_region(dirs, mean));
  }
  return regions;
}

// Per-thread working memory of the pair tests.
struct Scratch {
  std::vector<double> buffer;  // facets x chunk products
  std::vector<int> recent;     // facets that rejected recent samples, most recent first
  Eigen::MatrixXd survivors;   // d x chunk: samples no recent facet rejected
};

// Hash of a rounded point for merging.
struct KeyHash {
  size_t operator()(const std::vector<int64_t>& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t v : k) {
      h ^= static_cast<uint64_t>(v) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<size_t>(h);
  }
};

}  // namespace

void SimilarityParams::validate() const {
  if (hull_cone_sides < 3)
    throw InputError("similarity params: hull_cone_sides: must be >= 3, got " +
                     std::to_string(hull_cone_sides));
  if (!(merge_tolerance >= 0) || !std::isfinite(merge_tolerance) || merge_tolerance > 0.1)
    throw InputError("similarity params: merge_tolerance: must be in [0, 0.1], got " +
                     std::to_string(merge_tolerance));
  if (sphere_samples < 1000 || sphere_samples > 10000000)
    throw InputError("similarity params: sphere_samples: must be in [1000, 1e7], got " +
                     std::to_string(sphere_samples));
  if (max_rays_per_point < 3)
    throw InputError("similarity params: max_rays_per_point: must be >= 3, got " +
                     std::to_string(max_rays_per_point));
  if (intersection_samples < 1000 || intersection_samples > 10000000)
    throw InputError("similarity params: intersection_samples: must be in [1000, 1e7], got " +
                     std::to_string(intersection_samples));
  wrench_space.validate();
}

double wrench_length_scale(const std::vector<ContactFormation>& cfs) {
  double scale = 0;
  for (const auto& cf : cfs)
    for (const auto& pose : cf.poses)
      for (const auto& c : pose.contacts)
        if (c.point.allFinite()) scale = std::max(scale, c.point.norm());
  return std::max(scale, 1e-6);
}

namespace {

// dim 3: the boundary rays of a set of unit force directions (their conic hull's extreme rays,
// at most `max_rays`, dropping the vertex whose removal loses the least area first) plus their
// mean direction, which stands in for the spherical bulge between them. dim 2: all of them.
std::vector<Eigen::Vector3d> reduced_rays(const std::vector<Eigen::Vector3d>& dirs, int dim,
                                          int max_rays) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& d : dirs) mean += d;
  if (mean.norm() < 1e-9) return dirs;  // spread over a half-space: keep all
  mean.normalize();
  if (dim == 2) return dirs;  // 3-D hulls stay small: every edge, as the paper
  const Eigen::Vector3d a =
      std::fabs(mean.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = (a - a.dot(mean) * mean).normalized();
  const Eigen::Vector3d t2 = mean.cross(t1);
  std::vector<Eigen::Vector2d> p;
  for (const auto& d : dirs) {
    const double z = d.dot(mean);
    if (!(z > 1e-6)) return dirs;
    p.emplace_back(d.dot(t1) / z, d.dot(t2) / z);
  }
  std::vector<Eigen::Vector2d> h = convex_hull_2d(std::move(p));
  while (static_cast<int>(h.size()) > std::max(3, max_rays)) {
    size_t worst = 0;
    double least = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < h.size(); ++i) {
      const double area = std::fabs(
          cross_2d(h[(i + h.size() - 1) % h.size()], h[i], h[(i + 1) % h.size()]));
      if (area < least) {
        least = area;
        worst = i;
      }
    }
    h.erase(h.begin() + static_cast<long>(worst));
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& q : h) out.push_back((mean + q.x() * t1 + q.y() * t2).normalized());
  out.push_back(mean);
  return out;
}

}  // namespace

Eigen::MatrixXd hypervolume_points(const ContactFormation& cf, const Task& task,
                                   const SimilarityParams& params, double length_scale) {
  const int wd = wrench_dim(task);
  const Eigen::Vector3d eta = task.contact_uncertainty.cwiseAbs();
  std::vector<Eigen::Vector3d> offsets;
  const int corners = task.dim == 2 ? 4 : 8;
  for (int k = 0; k < corners; ++k) {
    Eigen::Vector3d d((k & 1) ? eta.x() : -eta.x(), (k & 2) ? eta.y() : -eta.y(),
                      task.dim == 2 ? 0.0 : ((k & 4) ? eta.z() : -eta.z()));
    offsets.push_back(d);
  }
  // Force directions per distinct contact point over all poses. At a fixed point the wrench map
  // f -> (f, p x f) is linear, so the boundary rays of the point's force directions carry its
  // part of the hull; interior directions only add facets.
  std::map<std::vector<long long>, std::pair<Eigen::Vector3d, std::vector<Eigen::Vector3d>>> groups;
  for (const auto& pose : cf.poses)
    for (const auto& c : pose.contacts) {
      Eigen::Vector3d p = c.point;
      if (task.dim == 2) p.z() = 0;
      if (!p.allFinite()) throw InputError("CF '" + cf.name + "': contact point not finite");
      std::vector<long long> key = {std::llround(p.x() * 1e9), std::llround(p.y() * 1e9),
                                    std::llround(p.z() * 1e9)};
      auto& g = groups[key];
      g.first = p;
      for (const auto& e :
           friction_cone_edges(c.normal, task.friction, params.hull_cone_sides, task.dim))
        g.second.push_back(e);
    }
  const double grid = params.merge_tolerance;
  std::unordered_set<std::vector<int64_t>, KeyHash> seen;
  std::vector<Eigen::VectorXd> points;
  points.push_back(Eigen::VectorXd::Zero(wd));  // the origin: zero force is in every cone
  auto add = [&](const Eigen::VectorXd& w) {
    if (grid > 0) {
      std::vector<int64_t> key(static_cast<size_t>(wd));
      for (int i = 0; i < wd; ++i) key[i] = static_cast<int64_t>(std::llround(w(i) / grid));
      if (!seen.insert(key).second) return;
    }
    points.push_back(w);
  };
  for (const auto& [key, group] : groups) {
    const std::vector<Eigen::Vector3d> rays =
        reduced_rays(group.second, task.dim, params.max_rays_per_point);
    for (const auto& off : offsets)
      for (const auto& e : rays) {
        Eigen::VectorXd w = contact_wrench(group.first + off, e, task.dim);
        w.tail(task.dim == 2 ? 1 : 3) /= length_scale;  // torques
        add(w);
      }
  }
  Eigen::MatrixXd out(wd, static_cast<Eigen::Index>(points.size()));
  for (size_t j = 0; j < points.size(); ++j) out.col(j) = points[j];
  return out;
}

ConvexHull hypervolume(const ContactFormation& cf, const Task& task,
                       const SimilarityParams& params, double length_scale) {
  return convex_hull(hypervolume_points(cf, task, params, length_scale));
}

std::vector<std::pair<double, double>> force_arcs(const ContactFormation& cf, const Task& task) {
  std::vector<std::pair<double, double>> arcs;
  const int groups = group_count(cf);
  for (int group = -1; group < groups; ++group) {
    std::vector<double> angles;
    for (const auto& pose : cf.poses)
      for (const auto& c : pose.contacts) {
        if (std::max(c.principal, -1) != group) continue;
        for (const auto& e :
             friction_cone_edges(unit_in_plane(c.normal, 2), task.friction, 2, 2))
          angles.push_back(std::atan2(e.y(), e.x()));
      }
    if (angles.empty()) continue;
    double start = 0, length = 0;
    covering_arc(angles, start, length);
    if (length < 1e-9) {  // frictionless with a constant normal: a tiny arc so equal CFs compare equal
      start -= 1e-3;
      length = 2e-3;
    }
    add_arc(arcs, start, length);
  }
  return merge_arcs(arcs);
}

double arcs_length(const std::vector<std::pair<double, double>>& a) {
  double s = 0;
  for (const auto& x : a) s += x.second - x.first;
  return s;
}

double arcs_intersection(const std::vector<std::pair<double, double>>& a,
                         const std::vector<std::pair<double, double>>& b) {
  double s = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const double lo = std::max(a[i].first, b[j].first);
    const double hi = std::min(a[i].second, b[j].second);
    if (hi > lo) s += hi - lo;
    if (a[i].second < b[j].second) {
      ++i;
    } else {
      ++j;
    }
  }
  return s;
}

std::vector<Eigen::Vector3d> sphere_directions(int n) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(n));
  const double golden = kPi * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n;
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const double t = golden * i;
    out.emplace_back(r * std::cos(t), r * std::sin(t), z);
  }
  return out;
}

Similarity compute_similarity(const std::vector<ContactFormation>& cfs, const Task& task) {
  return compute_similarity(cfs, task, SimilarityParams{});
}

namespace {

using CfPairs = std::vector<std::pair<int, int>>;

// Neighbour pairs (i < j), either direction of the lists counts.
CfPairs neighbour_pairs(const std::vector<ContactFormation>& cfs) {
  const int n = static_cast<int>(cfs.size());
  CfPairs pairs;
  for (int i = 0; i < n; ++i)
    for (int j : cfs[i].neighbours) {
      if (j < 0 || j >= n)
        throw InputError("CF '" + cfs[i].name + "': neighbour index " + std::to_string(j) +
                         " out of range (" + std::to_string(n) + " CFs)");
      if (j != i) pairs.emplace_back(std::min(i, j), std::max(i, j));
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

// gamma_f of each pair: the intersection over the union of the two CFs' force directions
// (dim 2: arcs of the circle; dim 3: the share of a sphere grid).
void force_similarity(const std::vector<ContactFormation>& cfs, const Task& task, const SimilarityParams& params,
                      const CfPairs& pairs, Eigen::MatrixXd& gamma_f) {
  const int n = static_cast<int>(cfs.size());
  if (task.dim == 2) {
    std::vector<std::vector<std::pair<double, double>>> arcs(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) arcs[i] = force_arcs(cfs[i], task);
    for (const auto& [i, j] : pairs) {
      const double inter = arcs_intersection(arcs[i], arcs[j]);
      const double uni = arcs_length(arcs[i]) + arcs_length(arcs[j]) - inter;
      const double g = uni > 0 ? inter / uni : 0.0;
      gamma_f(i, j) = gamma_f(j, i) = g;
    }
    return;
  }
  const std::vector<Eigen::Vector3d> dirs = sphere_directions(params.sphere_samples);
  const size_t words = (dirs.size() + 63) / 64;
  std::vector<std::vector<uint64_t>> bits(static_cast<size_t>(n), std::vector<uint64_t>(words, 0));
  for (int i = 0; i < n; ++i) {
    const auto regions = force_regions_3d(cfs[i], task, params);
    for (size_t s = 0; s < dirs.size(); ++s)
      for (const auto& r : regions)
        if (r.contains(dirs[s])) {
          bits[i][s / 64] |= uint64_t{1} << (s % 64);
          break;
        }
  }
  for (const auto& [i, j] : pairs) {
    long long inter = 0, uni = 0;
    for (size_t w = 0; w < words; ++w) {
      inter += __builtin_popcountll(bits[i][w] & bits[j][w]);
      uni += __builtin_popcountll(bits[i][w] | bits[j][w]);
    }
    const double g = uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
    gamma_f(i, j) = gamma_f(j, i) = g;
  }
}

// The hypervolume hull of every CF in a pair (`used`), with its size in the report. One queue
// over the CFs on every core (common/parallel_for.h), most points first: hull costs differ by
// 100x. Each i writes only its own slots (qhull is the reentrant libqhull_r, one qhT per call).
std::vector<ConvexHull> hypervolume_hulls(const std::vector<ContactFormation>& cfs, const Task& task,
                                          const SimilarityParams& params, const std::vector<char>& used,
                                          int threads, const StageFn& stage, SimilarityReport& report) {
  const int n = static_cast<int>(cfs.size());
  std::vector<ConvexHull> hulls(static_cast<size_t>(n));
  report.hull_points.assign(static_cast<size_t>(n), 0);
  report.hull_facets.assign(static_cast<size_t>(n), 0);
  report.hull_volume.assign(static_cast<size_t>(n), 0.0);
  std::vector<Eigen::MatrixXd> points(static_cast<size_t>(n));
  std::vector<int> order;
  for (int i = 0; i < n; ++i)
    if (used[i]) {
      points[i] = hypervolume_points(cfs[i], task, params, report.length_scale);
      order.push_back(i);
    }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return points[a].cols() > points[b].cols(); });
  long units = 0;  // a hull's cost grows with its points
  for (int i : order) units += static_cast<long>(points[i].cols());
  StageCounter counter(stage, "similarity hulls", units);
  parallel_for_queued(order, threads, [&](int i, int) {
    report.hull_points[i] = static_cast<int>(points[i].cols());
    try {
      hulls[i] = convex_hull(points[i]);
    } catch (const Error& e) {
      throw Error("similarity: hypervolume of CF '" + cfs[i].name + "': " + e.what());
    }
    const long cost = static_cast<long>(points[i].cols());
    points[i].resize(0, 0);
    report.hull_facets[i] = hulls[i].facet_count();
    report.hull_volume[i] = hulls[i].volume;
    counter.add(cost);
  });
  return hulls;
}

// Share of `pts` inside `h`. A sample outside usually leaves through a facet that an earlier
// sample left through: each sample is first tested against the few most recent such facets;
// the rest are tested against all facets by blocked (facets x d) * (d x chunk) products into a
// buffer that only grows (large temporaries per pair cost more in page faults than in
// arithmetic). The same test, facet by facet, as one full product.
double share_inside(const Eigen::MatrixXd& pts, const ConvexHull& h, Scratch& s) {
  const double slack = 1e-12 * std::max(1.0, h.offsets.cwiseAbs().maxCoeff());
  const Eigen::Index chunk = 64;
  const Eigen::Index rows = h.normals.rows();
  const int d = static_cast<int>(pts.rows());
  if (s.buffer.size() < static_cast<size_t>(rows * chunk)) s.buffer.resize(static_cast<size_t>(rows * chunk));
  s.recent.clear();
  s.survivors.resize(d, chunk);
  long long inside = 0;
  for (Eigen::Index start = 0; start < pts.cols(); start += chunk) {
    const Eigen::Index c = std::min(chunk, pts.cols() - start);
    Eigen::Index kept = 0;
    for (Eigen::Index k = 0; k < c; ++k) {
      const auto x = pts.col(start + k);
      bool out = false;
      for (size_t r = 0; r < s.recent.size() && !out; ++r) {
        const int f = s.recent[r];
        if (h.normals.row(f).dot(x) - h.offsets(f) > slack) {
          out = true;
          std::rotate(s.recent.begin(), s.recent.begin() + static_cast<long>(r),
                      s.recent.begin() + static_cast<long>(r) + 1);
        }
      }
      if (!out) s.survivors.col(kept++) = x;
    }
    if (kept == 0) continue;
    Eigen::Map<Eigen::MatrixXd> m(s.buffer.data(), rows, kept);
    m.noalias() = h.normals * s.survivors.leftCols(kept);
    m.colwise() -= h.offsets;
    for (Eigen::Index k = 0; k < kept; ++k) {
      Eigen::Index worst = 0;
      if (m.col(k).maxCoeff(&worst) <= slack) {
        ++inside;
      } else {
        s.recent.insert(s.recent.begin(), static_cast<int>(worst));
        if (s.recent.size() > 8) s.recent.pop_back();
      }
    }
  }
  return static_cast<double>(inside) / static_cast<double>(pts.cols());
}

bool all_inside(const ConvexHull& outer, const ConvexHull& inner) {
  for (int k = 0; k < inner.vertices.cols(); ++k)
    if (!hull_contains(outer, inner.vertices.col(k), 1e-9)) return false;
  return true;
}

// The hulls and, for sampled intersections, each hull's samples.
struct Hypervolumes {
  std::vector<ConvexHull> hulls;
  std::vector<Eigen::MatrixXd> samples;  // empty unless sampled
  bool sampled = false;
};

// gamma and gamma_iou of pair (i, j) from the two hulls; true when it fell back to gamma_f
// (a hull without volume). Each pair writes only its own entries (i, j) and (j, i): threads
// share nothing else.
bool hull_similarity(const std::vector<ContactFormation>& cfs, const Hypervolumes& hv, int i, int j,
                     Scratch& buffer, Similarity& sim) {
  const ConvexHull& hi = hv.hulls[i];
  const ConvexHull& hj = hv.hulls[j];
  if (!hi.full_dimensional || !hj.full_dimensional || !(hi.volume > 0) || !(hj.volume > 0)) {
    sim.gamma(i, j) = sim.gamma(j, i) = sim.gamma_iou(i, j) = sim.gamma_iou(j, i) = sim.gamma_f(i, j);
    return true;
  }
  double share_i = 0, share_j = 0, inter = 0;  // share_i = vol(H_i ∩ H_j) / vol(H_i)
  try {
    if (all_inside(hj, hi)) {
      inter = hi.volume;
      share_i = 1;
      share_j = std::min(1.0, hi.volume / hj.volume);
    } else if (all_inside(hi, hj)) {
      inter = hj.volume;
      share_j = 1;
      share_i = std::min(1.0, hj.volume / hi.volume);
    } else if (hv.sampled) {
      share_i = share_inside(hv.samples[i], hj, buffer);
      share_j = share_inside(hv.samples[j], hi, buffer);
      inter = 0.5 * (share_i * hi.volume + share_j * hj.volume);
    } else {
      inter = std::min(intersection_volume(hi, hj, 1e-9), std::min(hi.volume, hj.volume));
      share_i = inter / hi.volume;
      share_j = inter / hj.volume;
    }
  } catch (const Error& e) {
    throw Error("similarity: '" + cfs[i].name + "' and '" + cfs[j].name + "': " + e.what());
  }
  const double uni = hi.volume + hj.volume - inter;
  sim.gamma(i, j) = share_i;  // (j, i) = vol(H_j ∩ H_i) / vol(H_j)
  sim.gamma(j, i) = share_j;
  sim.gamma_iou(i, j) = sim.gamma_iou(j, i) = uni > 0 ? std::min(1.0, inter / uni) : 0.0;
  return false;
}

// hull_similarity of every pair on every core, costliest pairs first (a pair's tests grow
// with both hulls' facets); returns how many fell back to gamma_f.
int pair_similarities(const std::vector<ContactFormation>& cfs, const Hypervolumes& hv, const CfPairs& pairs,
                      int threads, const StageFn& stage, Similarity& sim) {
  std::vector<int> fallbacks(static_cast<size_t>(threads), 0);
  std::vector<Scratch> buffers(static_cast<size_t>(threads));
  std::vector<int> order(pairs.size());
  std::iota(order.begin(), order.end(), 0);
  auto cost = [&](int k) {
    return static_cast<long long>(hv.hulls[pairs[k].first].facet_count()) + hv.hulls[pairs[k].second].facet_count();
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost(a) > cost(b); });
  long units = 0;
  for (size_t k = 0; k < pairs.size(); ++k) units += cost(static_cast<int>(k)) + 1;
  StageCounter counter(stage, "similarity pairs", units);
  parallel_for_queued(order, threads, [&](int k, int t) {
    fallbacks[t] += hull_similarity(cfs, hv, pairs[k].first, pairs[k].second, buffers[t], sim) ? 1 : 0;
    counter.add(cost(k) + 1);
  });
  int total = 0;
  for (int f : fallbacks) total += f;
  return total;
}

}  // namespace

Similarity compute_similarity(const std::vector<ContactFormation>& cfs, const Task& task,
                              const SimilarityParams& params, SimilarityReport* report_out,
                              const StageFn& stage) {
  params.validate();
  const int n = static_cast<int>(cfs.size());
  SimilarityReport report;
  Similarity sim;
  sim.gamma_f = Eigen::MatrixXd::Identity(n, n);
  sim.gamma = Eigen::MatrixXd::Identity(n, n);
  sim.gamma_iou = Eigen::MatrixXd::Identity(n, n);
  const CfPairs pairs = neighbour_pairs(cfs);
  report.pairs = static_cast<int>(pairs.size());

  auto t0 = std::chrono::steady_clock::now();
  force_similarity(cfs, task, params, pairs, sim.gamma_f);
  report.seconds_force = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  report.length_scale = wrench_length_scale(cfs);
  std::vector<char> used(static_cast<size_t>(n), 0);
  for (const auto& [i, j] : pairs) used[i] = used[j] = 1;
  const int threads = build_threads();
  Hypervolumes hv;
  hv.hulls = hypervolume_hulls(cfs, task, params, used, threads, stage, report);
  for (int i = 0; i < n; ++i)
    if (used[i] && (!hv.hulls[i].full_dimensional || !(hv.hulls[i].volume > 0))) ++report.degenerate_hulls;
  report.seconds_hulls = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  hv.sampled = wrench_dim(task) == 6 && !params.exact_6d_intersections;
  // Samples of every hull first (fixed seeds), so the pairs can run on threads.
  hv.samples.resize(static_cast<size_t>(n));
  if (hv.sampled) {
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    parallel_for_queued(order, threads, [&](int i, int) {
      if (used[i] && hv.hulls[i].full_dimensional && hv.hulls[i].volume > 0)
        hv.samples[i] = sample_hull(hv.hulls[i], params.intersection_samples,
                                    0x5eed0000ull + static_cast<unsigned long long>(i));
    });
  }
  report.fallback_pairs += pair_similarities(cfs, hv, pairs, threads, stage, sim);
  report.seconds_pairs = seconds_since(t0);
  if (report_out) *report_out = std::move(report);
  return sim;
}

}  // namespace cfid::model
