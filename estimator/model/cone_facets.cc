#include "estimator/model/cone_facets.h"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/demand.h"
#include "common/errors.h"
#include "estimator/model/chebyshev_centre.h"
#include "estimator/model/qhull_run.h"

namespace cfid::model {
namespace {

struct Span {
  Eigen::MatrixXd basis;       // d x r, orthonormal columns
  Eigen::MatrixXd complement;  // (d - r) x d, orthonormal rows
};

Span span_of(const Eigen::MatrixXd& columns, double rel_tol) {
  const int d = static_cast<int>(columns.rows());
  Span span;
  if (columns.cols() == 0) {
    span.basis.resize(d, 0);
    span.complement = Eigen::MatrixXd::Identity(d, d);
    return span;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(columns, Eigen::ComputeFullU);
  const Eigen::VectorXd& s = svd.singularValues();
  int rank = 0;
  const double tol = rel_tol * (s.size() > 0 ? s(0) : 0.0);
  for (int i = 0; i < s.size(); ++i)
    if (s(i) > tol && s(i) > 0) ++rank;
  span.basis = svd.matrixU().leftCols(rank);
  span.complement = svd.matrixU().rightCols(d - rank).transpose();
  return span;
}

constexpr double kRankTol = 1e-9;

// Non-zero columns, normalised, with their original indices.
void normalised_columns(const Eigen::MatrixXd& g, Eigen::MatrixXd& out, std::vector<int>& index) {
  double max_norm = 0;
  for (int j = 0; j < g.cols(); ++j) max_norm = std::max(max_norm, g.col(j).norm());
  index.clear();
  for (int j = 0; j < g.cols(); ++j) {
    const double n = g.col(j).norm();
    if (std::isfinite(n) && n > 1e-12 * max_norm && n > 0) index.push_back(j);
  }
  out.resize(g.rows(), static_cast<Eigen::Index>(index.size()));
  for (size_t k = 0; k < index.size(); ++k) out.col(k) = g.col(index[k]) / g.col(index[k]).norm();
}

struct ConeHRep {
  Eigen::MatrixXd facets;      // k x d
  Eigen::MatrixXd complement;  // e x d
  Eigen::MatrixXi support;     // (r - 1) x k: original column indices spanning each facet
  std::vector<int> extreme;    // original column indices of extreme generators
};

// Of the unit columns `candidates` (original indices) lying on one facet, `count` linearly
// independent ones: the first pivots of a column-pivoted QR (the best-conditioned choice),
// sorted. Fewer when the candidates span less (pivots below kRankTol of the largest count as
// zero).
std::vector<int> spanning_subset(const Eigen::MatrixXd& generators, const std::vector<int>& candidates,
                                 int count) {
  std::vector<int> out;
  if (count <= 0 || candidates.empty()) return out;
  Eigen::MatrixXd v(generators.rows(), static_cast<Eigen::Index>(candidates.size()));
  for (size_t j = 0; j < candidates.size(); ++j)
    v.col(j) = generators.col(candidates[j]) / generators.col(candidates[j]).norm();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(v);
  qr.setThreshold(kRankTol);
  const int rank = std::min<int>(count, static_cast<int>(qr.rank()));
  for (int i = 0; i < rank; ++i) out.push_back(candidates[qr.colsPermutation().indices()(i)]);
  std::sort(out.begin(), out.end());
  return out;
}

// One qhull run's cone facets in the span's coordinates: per facet an outward normal (not
// normalised) and the generators (columns of the reduced matrix) that are its vertices; and
// the extreme generators.
struct ReducedFacets {
  std::vector<Eigen::VectorXd> normals;
  std::vector<std::vector<int>> vertices;
  std::vector<int> extreme;
};

// A direction a with a . g >= rho > 0 for every unit column g of `reduced` (r x k), rho as
// large as it gets within the cube |a_i| <= 1 (the Chebyshev centre of the dual cone cut by
// the cube); empty when there is none with rho > 1e-6 (a cone with a lineality space, or
// too close to one for a well-conditioned projection).
Eigen::VectorXd projection_axis(const Eigen::MatrixXd& reduced) {
  const int r = static_cast<int>(reduced.rows());
  const int k = static_cast<int>(reduced.cols());
  Eigen::MatrixXd A(k + 2 * r, r);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(k + 2 * r);
  A.topRows(k) = -reduced.transpose();
  A.middleRows(k, r) = Eigen::MatrixXd::Identity(r, r);
  A.bottomRows(r) = -Eigen::MatrixXd::Identity(r, r);
  b.tail(2 * r).setOnes();
  const ChebyshevBall ball = chebyshev_centre(A, b);
  if (!ball.bounded || !(ball.radius > 1e-6)) return {};
  return ball.centre.normalized();
}

// The hull of the generators' central projection onto the hyperplane axis . x = 1 (axis
// unit, axis . g > 0 for every column g): a facet n . x + o <= 0 of it is the cone's facet
// (U n + o axis) . g <= 0, U an orthonormal basis of the hyperplane's directions.
bool projected_facets(const Eigen::MatrixXd& reduced, const Eigen::VectorXd& axis,
                      const char* options, ReducedFacets& out, std::string& failure) {
  const int r = static_cast<int>(reduced.rows());
  const int k = static_cast<int>(reduced.cols());
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(axis);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(r, r);
  const Eigen::MatrixXd u = q.rightCols(r - 1);  // orthogonal to axis
  std::vector<double> coords(static_cast<size_t>(r - 1) * k);
  for (int j = 0; j < k; ++j) {
    const Eigen::VectorXd x = u.transpose() * reduced.col(j) / axis.dot(reduced.col(j));
    for (int i = 0; i < r - 1; ++i) coords[static_cast<size_t>(j) * (r - 1) + i] = x(i);
  }
  QhullRun run(r - 1, coords, options);
  if (!run.ok()) {
    if (failure.empty()) failure = run.message();
    return false;
  }
  qhT* qh = run.get();
  facetT* facet;
  vertexT* vertex;
  vertexT** vertexp;
  FORALLfacets {
    Eigen::VectorXd n(r - 1);
    for (int i = 0; i < r - 1; ++i) n(i) = facet->normal[i];
    out.normals.push_back(u * n + facet->offset * axis);
    std::vector<int> ids;
    FOREACHvertex_(facet->vertices) {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && id < k) ids.push_back(id);
    }
    out.vertices.push_back(std::move(ids));
  }
  FORALLvertices {
    const int id = qh_pointid(qh, vertex->point);
    if (id >= 0 && id < k) out.extreme.push_back(id);
  }
  return true;
}

// The hull of the origin and the (unit) generators: its facets through the origin are the
// cone's. Extreme rays: for a pointed cone (the origin is a hull vertex) the generators on a
// facet through the origin; otherwise (a lineality space) every hull vertex, which still
// spans it.
bool origin_hull_facets(const Eigen::MatrixXd& reduced, const char* options, ReducedFacets& out,
                        std::string& failure) {
  const int r = static_cast<int>(reduced.rows());
  const int k = static_cast<int>(reduced.cols());
  std::vector<double> coords(static_cast<size_t>(r) * (k + 1), 0.0);  // point 0: the origin
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < r; ++i) coords[static_cast<size_t>(j + 1) * r + i] = reduced(i, j);
  QhullRun run(r, coords, options);
  if (!run.ok()) {
    if (failure.empty()) failure = run.message();
    return false;
  }
  qhT* qh = run.get();
  facetT* facet;
  vertexT* vertex;
  vertexT** vertexp;
  std::vector<char> on_origin_facet(static_cast<size_t>(k + 1), 0);
  FORALLfacets {
    bool through_origin = std::fabs(facet->offset) < 1e-10;
    if (!through_origin) {
      FOREACHvertex_(facet->vertices) {
        if (qh_pointid(qh, vertex->point) == 0) through_origin = true;
      }
    }
    if (!through_origin) continue;
    Eigen::VectorXd n(r);
    for (int i = 0; i < r; ++i) n(i) = facet->normal[i];
    out.normals.push_back(n);
    std::vector<int> ids;
    FOREACHvertex_(facet->vertices) {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 0 && id <= k) on_origin_facet[id] = 1;
      if (id >= 1 && id <= k) ids.push_back(id - 1);
    }
    out.vertices.push_back(std::move(ids));
  }
  bool pointed = false;
  FORALLvertices {
    if (qh_pointid(qh, vertex->point) == 0) pointed = true;
  }
  FORALLvertices {
    const int id = qh_pointid(qh, vertex->point);
    if (id >= 1 && id <= k && (!pointed || on_origin_facet[id])) out.extreme.push_back(id - 1);
  }
  return true;
}

// The cone's facet form from one qhull run on its reduced generators: each hull facet lifted
// to the span, stored as the hyperplane through r - 1 generators where every facet has one
// (facets_from_support), else with qhull's normals.
ConeHRep facets_from_hull(const ReducedFacets& hull, const Eigen::MatrixXd& generators, const Eigen::MatrixXd& unit,
                          const std::vector<int>& index, const Span& span, int r) {
  const int d = static_cast<int>(generators.rows());
  ConeHRep attempt;
  attempt.complement = span.complement;
  attempt.support.resize(r - 1, 0);
  std::vector<Eigen::VectorXd> rows;
  std::vector<std::vector<int>> supports;
  bool representable = true;
  for (size_t f = 0; f < hull.normals.size(); ++f) {
    Eigen::VectorXd row = span.basis * hull.normals[f];
    const double len = row.norm();
    if (!(len > 0)) continue;
    std::vector<int> on_plane;
    for (int id : hull.vertices[f])
      if (std::fabs(row.dot(unit.col(id))) <= 1e-9 * len) on_plane.push_back(index[id]);
    // The facet as the hyperplane through r - 1 of its generators (and the origin): its
    // normal is then a function of the generators alone (facets_from_support), so a model
    // file can store the indices. A merged qhull facet whose vertices do not lie on its
    // plane has no such support: the cone keeps qhull's normals. A hull facet whose
    // vertices all together span fewer than r - 1 dimensions is a flat sliver on a
    // lower-dimensional face (degenerate input), no facet of the cone: it is left out.
    std::vector<int> support = spanning_subset(generators, on_plane, r - 1);
    if (static_cast<int>(support.size()) != r - 1) {
      std::vector<int> all;
      for (int id : hull.vertices[f]) all.push_back(index[id]);
      if (static_cast<int>(spanning_subset(generators, all, r - 1).size()) != r - 1) continue;
      representable = false;
    }
    rows.push_back(row / len);
    supports.push_back(std::move(support));
  }
  for (int id : hull.extreme) attempt.extreme.push_back(index[id]);
  std::sort(attempt.extreme.begin(), attempt.extreme.end());
  attempt.facets.resize(static_cast<Eigen::Index>(rows.size()), d);
  for (size_t i = 0; i < rows.size(); ++i) attempt.facets.row(i) = rows[i].transpose();
  if (representable) {
    // Each facet once (a merged facet's pieces can give the same support).
    std::sort(supports.begin(), supports.end());
    supports.erase(std::unique(supports.begin(), supports.end()), supports.end());
    Eigen::MatrixXi support(r - 1, static_cast<Eigen::Index>(supports.size()));
    for (size_t f = 0; f < supports.size(); ++f)
      for (int i = 0; i < r - 1; ++i) support(i, static_cast<Eigen::Index>(f)) = supports[f][i];
    Eigen::MatrixXd facets = facets_from_support(generators, span.complement, support);
    // Through r - 1 generators exactly, a thin facet's plane may tilt against qhull's: keep
    // it only when it still holds every generator.
    if (facets.rows() == 0 || (facets * unit).maxCoeff() <= 1e-9) {
      attempt.facets = std::move(facets);
      attempt.support = std::move(support);
    }
  }
  return attempt;
}

ConeHRep cone_hrep(const Eigen::MatrixXd& generators) {
  const int d = static_cast<int>(generators.rows());
  for (int j = 0; j < generators.cols(); ++j)
    if (!generators.col(j).allFinite())
      throw Error("compute_facets: generator " + std::to_string(j) + " is not finite");
  ConeHRep rep;
  Eigen::MatrixXd unit;
  std::vector<int> index;
  normalised_columns(generators, unit, index);
  const Span span = span_of(unit, kRankTol);
  rep.complement = span.complement;
  const int r = static_cast<int>(span.basis.cols());
  rep.facets.resize(0, d);
  rep.support.resize(std::max(r - 1, 0), 0);
  if (r == 0) return rep;  // the cone {0}

  Eigen::MatrixXd reduced = span.basis.transpose() * unit;  // r x k
  for (int j = 0; j < reduced.cols(); ++j) reduced.col(j).normalize();

  if (r == 1) {
    int pos = -1, neg = -1;
    for (int j = 0; j < reduced.cols(); ++j) {
      if (reduced(0, j) > 0 && pos < 0) pos = j;
      if (reduced(0, j) < 0 && neg < 0) neg = j;
    }
    if (pos >= 0 && neg >= 0) {  // a line: the whole span
      rep.extreme = {index[pos], index[neg]};
    } else {  // a ray along +-u: one facet, the opposite direction
      const int j = pos >= 0 ? pos : neg;
      const double sign = pos >= 0 ? 1.0 : -1.0;
      rep.facets = -sign * span.basis.transpose();
      rep.support.resize(0, 1);
      rep.extreme = {index[j]};
    }
    return rep;
  }

  // A pointed cone is the cone over the polytope where it meets a hyperplane a . x = 1 with
  // a . g > 0 for every generator g (the central projection of the generators): its facets
  // are the polytope's facets, through the origin, and its extreme rays the polytope's
  // vertices. That hull, in r - 1 dimensions, has only the facets that are wanted. Otherwise (a
  // lineality space, or r == 2) the hull of the origin and the generators, whose facets
  // through the origin are the cone's.
  const int k = static_cast<int>(reduced.cols());
  const Eigen::VectorXd axis = r >= 3 ? projection_axis(reduced) : Eigen::VectorXd();
  // Merged facets can miss a generator slightly in 5-D/6-D; then qhull runs again with other
  // options (joggled input gives simplicial facets exact to ~1e-10), and the best result is
  // kept.
  double best_worst = std::numeric_limits<double>::infinity();
  ConeHRep best;
  std::string failure;
  for (const char* options : {"Qs", "Qs Q12", "QJ"}) {
    ReducedFacets hull;
    const bool ok = axis.size() > 0 ? projected_facets(reduced, axis, options, hull, failure)
                                    : origin_hull_facets(reduced, options, hull, failure);
    if (!ok) continue;
    ConeHRep attempt = facets_from_hull(hull, generators, unit, index, span, r);
    const double worst = attempt.facets.rows() > 0 ? (attempt.facets * unit).maxCoeff() : 0.0;
    if (worst < best_worst) {
      best_worst = worst;
      best = std::move(attempt);
    }
    if (worst <= 1e-7) break;
  }
  if (!std::isfinite(best_worst))
    throw Error("compute_facets: qhull failed on a cone of rank " + std::to_string(r) + " with " +
                std::to_string(k) + " generators: " + failure);
  // A facet that cuts a generator by more than this would reject true wrenches.
  if (best_worst > 1e-3)
    throw Error("compute_facets: qhull facets miss a generator by " + std::to_string(best_worst) +
                " (rank " + std::to_string(r) + ", " + std::to_string(k) + " generators)");
  rep = std::move(best);
  return rep;
}

}  // namespace

Eigen::MatrixXd facets_from_support(const Eigen::MatrixXd& source, const Eigen::MatrixXd& complement,
                                    const Eigen::MatrixXi& support) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
  const int d = static_cast<int>(source.rows());
  const int e = static_cast<int>(complement.rows());
  const int k = static_cast<int>(support.cols());
  Eigen::MatrixXd out(k, d);
  if (k == 0) return out;
  CFID_DEMAND(d <= 8 && complement.cols() == d && support.rows() + e == d - 1);
  // The side the generators are on: the sum of the unit generators (strictly inside every
  // facet's half-space, since every facet leaves some generator off it).
  Eigen::VectorXd inside = Eigen::VectorXd::Zero(d);
  double max_norm = 0;
  for (int j = 0; j < source.cols(); ++j) max_norm = std::max(max_norm, source.col(j).norm());
  for (int j = 0; j < source.cols(); ++j) {
    const double n = source.col(j).norm();
    if (n > 1e-12 * max_norm && n > 0) inside += source.col(j) / n;
  }
  Mat m(d, d - 1);
  for (int i = 0; i < e; ++i) m.col(support.rows() + i) = complement.row(i).transpose();
  for (int f = 0; f < k; ++f) {
    for (int i = 0; i < support.rows(); ++i) {
      const int j = support(i, f);
      CFID_DEMAND(j >= 0 && j < source.cols());
      m.col(i) = source.col(j) / source.col(j).norm();
    }
    // The unit vector orthogonal to the d - 1 columns: the last column of Q in m = Q R.
    const Eigen::HouseholderQR<Mat> qr(m);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1> n = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>::Unit(d, d - 1);
    n.applyOnTheLeft(qr.householderQ());
    if (n.dot(inside) > 0) n = -n;
    out.row(f) = n.transpose() / n.norm();
  }
  return out;
}

void compute_facets(WrenchCone& cone) {
  ConeHRep rep = cone_hrep(cone.generators);
  cone.facets = std::move(rep.facets);
  cone.complement = std::move(rep.complement);
  cone.facet_support = std::move(rep.support);
}

void compute_facets_from(WrenchCone& cone, const Eigen::MatrixXd& outer_generators) {
  if (outer_generators.rows() != cone.generators.rows())
    throw Error("compute_facets_from: outer generators have " +
                std::to_string(outer_generators.rows()) + " rows, the cone " +
                std::to_string(cone.generators.rows()));
  ConeHRep outer = cone_hrep(outer_generators);
  Eigen::MatrixXd unit;
  std::vector<int> index;
  normalised_columns(cone.generators, unit, index);
  const Span span = span_of(unit, kRankTol);
  if (span.complement.rows() != outer.complement.rows())
    throw Error("compute_facets_from: the outer cone spans " +
                std::to_string(outer_generators.rows() - outer.complement.rows()) +
                " dimensions, the cone " + std::to_string(span.basis.cols()));
  // The facets are functions of the outer generators and the complement: recomputed with the
  // cone's own complement (when it differs from the outer cone's) so that
  // facets_from_support(outer, complement, support) gives them. Without a support (qhull's
  // normals kept) the outer facets stay as they are.
  const bool same_complement = span.complement.rows() == outer.complement.rows() &&
                               (span.complement.array() == outer.complement.array()).all();
  cone.facets = !same_complement && outer.support.cols() == outer.facets.rows() &&
                        outer.facets.rows() > 0
                    ? facets_from_support(outer_generators, span.complement, outer.support)
                    : std::move(outer.facets);
  cone.complement = span.complement;
  cone.facet_support = std::move(outer.support);
}

Eigen::MatrixXd extreme_generators(const Eigen::MatrixXd& generators, int max_hull_generators) {
  std::vector<int> keep;
  Eigen::MatrixXd unit;
  normalised_columns(generators, unit, keep);
  // Distinct directions first (rounded to 1e-10).
  {
    std::set<std::vector<long long>> seen;
    std::vector<int> distinct;
    for (size_t k = 0; k < keep.size(); ++k) {
      std::vector<long long> key(static_cast<size_t>(unit.rows()));
      for (int i = 0; i < unit.rows(); ++i) key[i] = std::llround(unit(i, k) * 1e10);
      if (seen.insert(key).second) distinct.push_back(keep[k]);
    }
    keep.swap(distinct);
  }
  Eigen::MatrixXd reduced(generators.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t j = 0; j < keep.size(); ++j) reduced.col(j) = generators.col(keep[j]);
  const bool small = static_cast<int>(keep.size()) <= max_hull_generators;
  if (small || span_of(reduced, kRankTol).basis.cols() <= 3) {
    try {
      std::vector<int> extreme = cone_hrep(reduced).extreme;
      for (int& e : extreme) e = keep[e];
      keep.swap(extreme);
    } catch (const Error&) {
      // keep the distinct directions
    }
  }
  Eigen::MatrixXd out(generators.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t j = 0; j < keep.size(); ++j) out.col(j) = generators.col(keep[j]);
  return out;
}

bool facets_contain(const WrenchCone& cone, const Eigen::VectorXd& w, double tol) {
  const double scale = tol * std::max(w.norm(), 1e-300);
  for (int i = 0; i < cone.facets.rows(); ++i)
    if (cone.facets.row(i).dot(w) > scale) return false;
  double e2 = 0;
  for (int i = 0; i < cone.complement.rows(); ++i) {
    const double v = cone.complement.row(i).dot(w);
    e2 += v * v;
  }
  return std::sqrt(e2) <= scale;
}

double facet_distance_bound(const WrenchCone& cone, const Eigen::VectorXd& w) {
  double e2 = 0;
  for (int i = 0; i < cone.complement.rows(); ++i) {
    const double v = cone.complement.row(i).dot(w);
    e2 += v * v;
  }
  double worst = 0;
  for (int i = 0; i < cone.facets.rows(); ++i) worst = std::max(worst, cone.facets.row(i).dot(w));
  return std::sqrt(e2 + worst * worst);
}

double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w, NnlsWorkspace& ws) {
  if (cone.generators.cols() == 0) return w.norm();
  return nnls(cone.generators, w, ws).residual;
}

double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w) {
  NnlsWorkspace ws;
  return cone_distance(cone, w, ws);
}

}  // namespace cfid::model
