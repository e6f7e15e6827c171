#include "estimator/model/convex_hull.h"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/model/chebyshev_centre.h"
#include "estimator/model/qhull_run.h"

namespace cfid::model {

double cross_2d(const Eigen::Vector2d& o, const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return (u.x() - o.x()) * (v.y() - o.y()) - (u.y() - o.y()) * (v.x() - o.x());
}

std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p, double merge_below) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() < v.x() || (u.x() == v.x() && u.y() < v.y());
  });
  if (merge_below > 0)
    p.erase(std::unique(p.begin(), p.end(),
                        [&](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return (u - v).norm() < merge_below; }),
            p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross_2d(h[k - 2], h[k - 1], p[i]) <= 1e-15) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross_2d(h[k - 2], h[k - 1], p[i - 1]) <= 1e-15) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

ConvexHull convex_hull(const Eigen::MatrixXd& points) {
  ConvexHull hull;
  const int d = static_cast<int>(points.rows());
  const int n = static_cast<int>(points.cols());
  hull.dim = d;
  hull.normals.resize(0, d);
  hull.offsets.resize(0);
  hull.vertices.resize(d, 0);
  if (d < 2 || d > 8) throw Error("convex_hull: dimension " + std::to_string(d) + " unsupported");
  if (!points.allFinite()) throw Error("convex_hull: points are not finite");
  if (n < d + 1) return hull;
  const Eigen::VectorXd centre = points.rowwise().mean();
  const Eigen::MatrixXd centred = points.colwise() - centre;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
  const Eigen::VectorXd& s = svd.singularValues();
  if (!(s(0) > 0) || s(d - 1) <= 1e-10 * s(0)) return hull;  // flat

  std::vector<double> coords(static_cast<size_t>(d) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < d; ++i) coords[static_cast<size_t>(j) * d + i] = centred(i, j);
  std::string failure;
  auto run = run_qhull(d, coords, {"Qs Qt", "Qs Qt Q12", "QJ"}, failure);
  if (!run)
    throw Error("convex_hull: qhull failed on " + std::to_string(n) + " points in " +
                std::to_string(d) + "-D: " + failure);
  qhT* qh = run->get();
  facetT* facet;
  vertexT* vertex;
  vertexT** vertexp;
  // Vertices, numbered by their input point.
  std::vector<int> column_of(static_cast<size_t>(n), -1);
  int vertices = 0;
  FORALLvertices { ++vertices; }
  hull.vertices.resize(d, vertices);
  int col = 0;
  FORALLvertices {
    for (int i = 0; i < d; ++i) hull.vertices(i, col) = vertex->point[i] + centre(i);
    const int id = qh_pointid(qh, vertex->point);
    if (id >= 0 && id < n) column_of[id] = col;
    ++col;
  }
  hull.interior = hull.vertices.rowwise().mean();
  // Facets: the triangulated output ('Qt') repeats a merged facet's hyperplane once per
  // triangle; keep each hyperplane once, and every triangle for the sampling simplices.
  std::set<std::vector<long long>> seen;
  std::vector<Eigen::VectorXd> normals;
  std::vector<double> offsets;
  std::vector<std::vector<int>> simplices;
  FORALLfacets {
    Eigen::VectorXd nrm(d);
    for (int i = 0; i < d; ++i) nrm(i) = facet->normal[i];
    const double off = nrm.dot(centre) - facet->offset;  // n . (x - centre) + offset <= 0
    std::vector<long long> key(static_cast<size_t>(d) + 1);
    for (int i = 0; i < d; ++i) key[i] = std::llround(nrm(i) * 1e9);
    key[d] = std::llround(facet->offset * 1e9);
    if (seen.insert(key).second) {
      normals.push_back(nrm);
      offsets.push_back(off);
    }
    std::vector<int> tri;
    FOREACHvertex_(facet->vertices) {
      const int id = qh_pointid(qh, vertex->point);
      tri.push_back(id >= 0 && id < n ? column_of[id] : -1);
    }
    if (static_cast<int>(tri.size()) == d &&
        std::find(tri.begin(), tri.end(), -1) == tri.end())
      simplices.push_back(tri);
  }
  hull.normals.resize(static_cast<Eigen::Index>(normals.size()), d);
  hull.offsets.resize(static_cast<Eigen::Index>(normals.size()));
  for (size_t k = 0; k < normals.size(); ++k) {
    hull.normals.row(k) = normals[k].transpose();
    hull.offsets(k) = offsets[k];
  }
  hull.simplices.resize(d, static_cast<Eigen::Index>(simplices.size()));
  hull.simplex_volumes.resize(static_cast<Eigen::Index>(simplices.size()));
  double factorial = 1;
  for (int k = 2; k <= d; ++k) factorial *= k;
  Eigen::MatrixXd edge(d, d);
  for (size_t s = 0; s < simplices.size(); ++s) {
    for (int i = 0; i < d; ++i) {
      hull.simplices(i, s) = simplices[s][i];
      edge.col(i) = hull.vertices.col(simplices[s][i]) - hull.interior;
    }
    hull.simplex_volumes(s) = std::fabs(edge.determinant()) / factorial;
  }
  qh_getarea(qh, qh->facet_list);
  hull.volume = qh->totvol;
  hull.full_dimensional = true;
  return hull;
}

bool hull_contains(const ConvexHull& hull, const Eigen::VectorXd& x, double tol) {
  if (!hull.full_dimensional) return false;
  const double slack = tol * std::max(1.0, hull.offsets.size() ? hull.offsets.cwiseAbs().maxCoeff() : 1.0);
  for (int k = 0; k < hull.normals.rows(); ++k)
    if (hull.normals.row(k).dot(x) > hull.offsets(k) + slack) return false;
  return true;
}

Eigen::MatrixXd sample_hull(const ConvexHull& hull, int n, unsigned long long seed) {
  const int d = hull.dim;
  if (!hull.full_dimensional || hull.simplices.cols() == 0)
    throw Error("sample_hull: the hull has no volume");
  // Simplices chosen in proportion to their volume, points uniform in each (Dirichlet(1,..,1)
  // barycentric weights).
  std::vector<double> cumulative(static_cast<size_t>(hull.simplices.cols()));
  double total = 0;
  for (int s = 0; s < hull.simplices.cols(); ++s) {
    total += hull.simplex_volumes(s);
    cumulative[s] = total;
  }
  // std::mt19937_64 through a std:: distribution, not common/rng.h: the 3D models' sampled
  // similarities, and so their files and hashes, are made of this stream.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::MatrixXd out(d, n);
  Eigen::VectorXd weights(d + 1);
  for (int j = 0; j < n; ++j) {
    const double pick = uniform(rng) * total;
    const size_t s = std::min<size_t>(
        static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) -
                            cumulative.begin()),
        cumulative.size() - 1);
    double sum = 0;
    for (int i = 0; i <= d; ++i) {
      weights(i) = -std::log(std::max(uniform(rng), 1e-300));
      sum += weights(i);
    }
    Eigen::VectorXd x = weights(d) / sum * hull.interior;
    for (int i = 0; i < d; ++i) x += weights(i) / sum * hull.vertices.col(hull.simplices(i, s));
    out.col(j) = x;
  }
  return out;
}

double intersection_volume(const ConvexHull& a, const ConvexHull& b, double min_depth) {
  if (!a.full_dimensional || !b.full_dimensional) return 0;
  if (a.dim != b.dim) throw Error("intersection_volume: hulls of different dimension");
  const int d = a.dim;
  auto inside = [](const ConvexHull& h, const Eigen::MatrixXd& pts) {
    const double tol = 1e-9 * std::max(1.0, h.offsets.cwiseAbs().maxCoeff());
    for (int j = 0; j < pts.cols(); ++j)
      if (((h.normals * pts.col(j)) - h.offsets).maxCoeff() > tol) return false;
    return true;
  };
  if (inside(a, b.vertices)) return b.volume;
  if (inside(b, a.vertices)) return a.volume;

  // Both hulls' halfspaces, without (near) duplicates: shared facets would give coincident dual
  // points, a classic source of qhull precision failures.
  const int m_all = a.facet_count() + b.facet_count();
  Eigen::MatrixXd A_all(m_all, d);
  Eigen::VectorXd off_all(m_all);
  A_all << a.normals, b.normals;
  off_all << a.offsets, b.offsets;
  std::set<std::vector<long long>> seen;
  std::vector<int> keep;
  const double off_scale = std::max(1.0, off_all.cwiseAbs().maxCoeff());
  for (int k = 0; k < m_all; ++k) {
    std::vector<long long> key(static_cast<size_t>(d) + 1);
    for (int i = 0; i < d; ++i) key[i] = std::llround(A_all(k, i) * 1e8);
    key[d] = std::llround(off_all(k) / off_scale * 1e8);
    if (seen.insert(key).second) keep.push_back(k);
  }
  const int m = static_cast<int>(keep.size());
  Eigen::MatrixXd A(m, d);
  Eigen::VectorXd off(m);
  for (int k = 0; k < m; ++k) {
    A.row(k) = A_all.row(keep[k]);
    off(k) = off_all(keep[k]);
  }
  const ChebyshevBall ball = chebyshev_centre(A, off);
  if (!ball.bounded) throw Error("intersection_volume: unbounded intersection of two hulls");
  if (!(ball.radius > min_depth)) return 0;

  // Halfspace intersection by duality about the centre: a_k . y <= s_k (s_k > 0) maps to the dual
  // point a_k / s_k; each facet (nu, o) of the dual hull is the vertex centre + nu / (-o).
  const Eigen::VectorXd slack = off - A * ball.centre;
  std::vector<double> coords(static_cast<size_t>(m) * d);
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < d; ++i) coords[static_cast<size_t>(k) * d + i] = A(k, i) / slack(k);
  std::vector<Eigen::VectorXd> vertices;
  {
    std::string failure;
    auto run = run_qhull(d, coords, {"Qs", "Qs Q12", "QJ"}, failure);
    if (!run)
      throw Error("intersection_volume: qhull failed on the dual of " + std::to_string(m) +
                  " halfspaces: " + failure);
    qhT* qh = run->get();
    facetT* facet;
    FORALLfacets {
      if (!(facet->offset < 0)) continue;  // cannot happen for a bounded intersection
      Eigen::VectorXd v(d);
      for (int i = 0; i < d; ++i) v(i) = facet->normal[i] / (-facet->offset);
      vertices.push_back(ball.centre + v);
    }
  }
  Eigen::MatrixXd pts(d, static_cast<Eigen::Index>(vertices.size()));
  for (size_t j = 0; j < vertices.size(); ++j) pts.col(j) = vertices[j];
  const ConvexHull meet = convex_hull(pts);
  return std::min(meet.volume, std::min(a.volume, b.volume));
}

}  // namespace cfid::model
