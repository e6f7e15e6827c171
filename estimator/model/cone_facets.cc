#include "estimator/model/cone_facets.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <initializer_list>
#include <memory>
#include <random>
#include <set>
#include <string>

#include "common/demand.h"
#include "common/errors.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace cfid::model {
namespace {

// One qhull run on row-major coordinates; frees qhull's memory when destroyed. qhull's messages
// go to a memory stream so that a failure can be reported in the exception.
class QhullRun {
 public:
  QhullRun(int dim, std::vector<double>& coords, const char* options)
      : qh_(std::make_unique<qhT>()) {
    err_ = open_memstream(&err_text_, &err_size_);
    qh_zero(qh_.get(), err_);
    std::string cmd = std::string("qhull ") + options;
    std::vector<char> cmd_buf(cmd.begin(), cmd.end());
    cmd_buf.push_back('\0');
    const int count = static_cast<int>(coords.size() / static_cast<size_t>(dim));
    exit_code_ = qh_new_qhull(qh_.get(), dim, count, coords.data(), False, cmd_buf.data(),
                              nullptr, err_);
  }
  ~QhullRun() {
    qh_freeqhull(qh_.get(), !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh_.get(), &curlong, &totlong);
    if (err_) fclose(err_);
    std::free(err_text_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  bool ok() const { return exit_code_ == 0; }
  qhT* get() { return qh_.get(); }
  std::string message() {
    if (err_) fflush(err_);
    std::string text = err_text_ ? std::string(err_text_, err_size_) : std::string();
    // The first lines say what went wrong; the rest is qhull's option dump.
    const size_t cut = text.find("\n\n");
    if (cut != std::string::npos) text = text.substr(0, cut);
    if (text.size() > 600) text = text.substr(0, 600) + "...";
    return text.empty() ? std::string("qhull exit code ") + std::to_string(exit_code_) : text;
  }

 private:
  std::unique_ptr<qhT> qh_;
  FILE* err_ = nullptr;
  char* err_text_ = nullptr;
  size_t err_size_ = 0;
  int exit_code_ = 0;
};

// Runs qhull with the first option set that succeeds (precision problems in 5-D and 6-D are
// usually cured by allowing wide merges, 'Q12', or by joggling the input, 'QJ').
std::unique_ptr<QhullRun> run_qhull(int dim, std::vector<double>& coords,
                                    std::initializer_list<const char*> option_sets,
                                    std::string& failure) {
  failure.clear();
  for (const char* options : option_sets) {
    auto run = std::make_unique<QhullRun>(dim, coords, options);
    if (run->ok()) return run;
    if (failure.empty()) failure = run->message();
  }
  return nullptr;
}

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
// sorted. Fewer when the candidates span less.
std::vector<int> spanning_subset(const Eigen::MatrixXd& generators, const std::vector<int>& candidates,
                                 int count) {
  std::vector<int> out;
  if (count <= 0 || candidates.empty()) return out;
  Eigen::MatrixXd v(generators.rows(), static_cast<Eigen::Index>(candidates.size()));
  for (size_t j = 0; j < candidates.size(); ++j)
    v.col(j) = generators.col(candidates[j]) / generators.col(candidates[j]).norm();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(v);
  const int rank = std::min<int>(count, static_cast<int>(qr.rank()));
  for (int i = 0; i < rank; ++i) out.push_back(candidates[qr.colsPermutation().indices()(i)]);
  std::sort(out.begin(), out.end());
  return out;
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

  // Hull of the origin (point 0) and the normalised reduced generators. Merged facets can miss
  // a generator slightly in 5-D/6-D; then qhull runs again with other options (joggled input
  // gives simplicial facets exact to ~1e-10), and the best result is kept.
  const int k = static_cast<int>(reduced.cols());
  double best_worst = std::numeric_limits<double>::infinity();
  ConeHRep best;
  std::string failure;
  for (const char* options : {"Qs", "Qs Q12", "QJ"}) {
    std::vector<double> coords(static_cast<size_t>(r) * (k + 1), 0.0);
    for (int j = 0; j < k; ++j)
      for (int i = 0; i < r; ++i) coords[static_cast<size_t>(j + 1) * r + i] = reduced(i, j);
    QhullRun run(r, coords, options);
    if (!run.ok()) {
      if (failure.empty()) failure = run.message();
      continue;
    }
    ConeHRep attempt;
    attempt.complement = rep.complement;
    attempt.support.resize(r - 1, 0);
    qhT* qh = run.get();
    facetT* facet;
    vertexT* vertex;
    vertexT** vertexp;
    std::vector<Eigen::VectorXd> rows;
    std::vector<std::vector<int>> supports;
    bool representable = true;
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
      Eigen::VectorXd row = span.basis * n;
      const double len = row.norm();
      std::vector<int> on_plane;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        if (id >= 0 && id <= k) on_origin_facet[id] = 1;
        if (len > 0 && id >= 1 && id <= k && std::fabs(row.dot(unit.col(id - 1))) <= 1e-9 * len)
          on_plane.push_back(index[id - 1]);
      }
      if (!(len > 0)) continue;
      rows.push_back(row / len);
      // The facet as the hyperplane through r - 1 of its generators (and the origin): its
      // normal is then a function of the generators alone (facets_from_support), so a model
      // file can store the indices. A merged qhull facet whose vertices do not lie on its
      // plane has no such support: the cone keeps qhull's normals.
      std::vector<int> support = spanning_subset(generators, on_plane, r - 1);
      if (static_cast<int>(support.size()) != r - 1) representable = false;
      supports.push_back(std::move(support));
    }
    // Extreme rays: for a pointed cone (the origin is a hull vertex) the generators on a facet
    // through the origin; otherwise (a lineality space) every hull vertex, which still spans it.
    bool pointed = false;
    FORALLvertices {
      if (qh_pointid(qh, vertex->point) == 0) pointed = true;
    }
    FORALLvertices {
      const int id = qh_pointid(qh, vertex->point);
      if (id >= 1 && id <= k && (!pointed || on_origin_facet[id]))
        attempt.extreme.push_back(index[id - 1]);
    }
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
      Eigen::MatrixXd facets = facets_from_support(generators, rep.complement, support);
      // Through r - 1 generators exactly, a thin facet's plane may tilt against qhull's: keep
      // it only when it still holds every generator.
      if (facets.rows() == 0 || (facets * unit).maxCoeff() <= 1e-9) {
        attempt.facets = std::move(facets);
        attempt.support = std::move(support);
      }
    }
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

// ----- cones --------------------------------------------------------------------------------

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
  // cone's own complement so that facets_from_support(outer, complement, support) gives them.
  // Without a support (qhull's normals kept) the outer facets stay as they are.
  cone.facets = outer.support.cols() == outer.facets.rows() && outer.facets.rows() > 0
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

// ----- non-negative least squares -----------------------------------------------------------

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, NnlsWorkspace& ws) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  const int d = static_cast<int>(A.rows());
  const int m = static_cast<int>(A.cols());
  CFID_DEMAND(d <= 6 && b.size() == d);
  NnlsResult result;
  if (ws.gradient.size() < m) ws.gradient.resize(m);  // grows only
  ws.in_passive.assign(static_cast<size_t>(m), 0);
  ws.passive.clear();
  ws.passive.reserve(7);

  double col_scale = 0;
  for (int j = 0; j < m; ++j) col_scale = std::max(col_scale, A.col(j).norm());
  const double tol = 1e-12 * std::max(col_scale * b.norm(), 1e-300);

  Vec x(0);         // values of the passive columns, in ws.passive order
  Vec r = b;        // residual b - A x
  Mat ap(d, 0);
  const int max_outer = 3 * m + 10;
  for (int outer = 0; outer < max_outer; ++outer) {
    ++result.iterations;
    // Gradient of -0.5 |A x - b|^2 over the columns outside the passive set.
    int best = -1;
    double best_value = tol;
    for (int j = 0; j < m; ++j) {
      if (ws.in_passive[j]) continue;
      const double g = A.col(j).dot(r);
      ws.gradient(j) = g;
      if (g > best_value) {
        best_value = g;
        best = j;
      }
    }
    if (best < 0 || static_cast<int>(ws.passive.size()) >= d) {
      result.converged = true;
      break;
    }
    ws.passive.push_back(best);
    ws.in_passive[best] = 1;
    x.conservativeResize(static_cast<Eigen::Index>(ws.passive.size()));
    x(x.size() - 1) = 0;

    bool stalled = false;
    for (int inner = 0; inner < 3 * d + 3; ++inner) {
      const int p = static_cast<int>(ws.passive.size());
      ap.resize(d, p);
      for (int k = 0; k < p; ++k) ap.col(k) = A.col(ws.passive[k]);
      Eigen::ColPivHouseholderQR<Mat> qr(ap);
      const Vec z = qr.solve(b);
      if (z.minCoeff() > 0) {
        x = z;
        break;
      }
      // Step back to the boundary of the feasible set and drop the columns that hit zero.
      double alpha = 1;
      for (int k = 0; k < p; ++k)
        if (z(k) <= 0) alpha = std::min(alpha, x(k) / (x(k) - z(k)));
      x = x + alpha * (z - x);
      int write = 0;
      bool dropped_new = false;
      for (int k = 0; k < p; ++k) {
        if (x(k) > 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff())) {
          ws.passive[write] = ws.passive[k];
          x(write) = x(k);
          ++write;
        } else {
          ws.in_passive[ws.passive[k]] = 0;
          if (ws.passive[k] == best) dropped_new = true;
        }
      }
      ws.passive.resize(write);
      x.conservativeResize(write);
      if (dropped_new && write == p - 1 && alpha == 0) {  // no progress possible: rounding
        stalled = true;
        break;
      }
    }
    r = b;
    for (size_t k = 0; k < ws.passive.size(); ++k) r -= x(k) * A.col(ws.passive[k]);
    if (stalled) {
      result.converged = true;
      break;
    }
  }
  result.residual = r.norm();
  result.active_count = static_cast<int>(ws.passive.size());
  for (int k = 0; k < result.active_count; ++k) {
    result.active_index[k] = ws.passive[k];
    result.active_value[k] = x(k);
  }
  return result;
}

double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w, NnlsWorkspace& ws) {
  if (cone.generators.cols() == 0) return w.norm();
  return nnls(cone.generators, w, ws).residual;
}

double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w) {
  NnlsWorkspace ws;
  return cone_distance(cone, w, ws);
}

// ----- convex hulls -------------------------------------------------------------------------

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

ChebyshevBall chebyshev_centre(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  // Primal: max t s.t. a_k . x + t <= b_k. Dual (standard form, n = d + 1 rows):
  //   min b . y  s.t.  sum_k y_k (a_k, 1) = (0, ..., 0, 1),  y >= 0.
  // Solved by a two-phase revised simplex with an explicit inverse (n <= 9); the primal optimum
  // is the simplex multiplier vector.
  const int d = static_cast<int>(A.cols());
  const int m = static_cast<int>(A.rows());
  const int n = d + 1;
  ChebyshevBall ball;
  ball.centre = Eigen::VectorXd::Zero(d);
  CFID_DEMAND(b.size() == m);
  if (m == 0) {
    ball.bounded = false;
    return ball;
  }
  auto column = [&](int k, Eigen::VectorXd& out) {
    if (k < m) {
      out.head(d) = A.row(k).transpose();
      out(d) = 1;
    } else {
      out.setZero();
      out(k - m) = 1;
    }
  };
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  rhs(d) = 1;
  std::vector<int> basis(n);
  std::vector<char> is_basic(static_cast<size_t>(m + n), 0);
  for (int i = 0; i < n; ++i) {
    basis[i] = m + i;
    is_basic[m + i] = 1;
  }
  Eigen::MatrixXd B(n, n), Binv(n, n);
  Eigen::VectorXd col(n), u(n), xb(n), pi(n), cb(n);
  const double b_scale = std::max(1.0, b.cwiseAbs().maxCoeff());

  auto run_phase = [&](int phase) -> bool {  // false: iteration cap
    const int cap = 50 * (m + n) + 1000;
    int stall = 0;
    double last_objective = std::numeric_limits<double>::infinity();
    for (int it = 0; it < cap; ++it) {
      for (int i = 0; i < n; ++i) {
        column(basis[i], col);
        B.col(i) = col;
      }
      Binv = B.partialPivLu().inverse();
      xb = Binv * rhs;
      for (int i = 0; i < n; ++i) {
        const int k = basis[i];
        cb(i) = phase == 1 ? (k >= m ? 1.0 : 0.0) : (k < m ? b(k) : 0.0);
      }
      const double objective = cb.dot(xb);
      stall = objective < last_objective - 1e-12 * b_scale ? 0 : stall + 1;
      last_objective = std::min(last_objective, objective);
      const bool bland = stall > 2 * n;
      pi = Binv.transpose() * cb;
      // Entering column: most negative reduced cost (Bland's smallest index when stalling).
      int enter = -1;
      double best = -1e-11 * (phase == 1 ? 1.0 : b_scale);
      const int candidates = phase == 1 ? m + n : m;  // artificials never re-enter in phase 2
      for (int k = 0; k < candidates; ++k) {
        if (is_basic[k]) continue;
        const double cost = phase == 1 ? (k >= m ? 1.0 : 0.0) : b(k);
        double reduced = cost;
        if (k < m) {
          reduced -= A.row(k).dot(pi.head(d)) + pi(d);
        } else {
          reduced -= pi(k - m);
        }
        if (reduced < best) {
          best = reduced;
          enter = k;
          if (bland) break;
        }
      }
      if (enter < 0) return true;
      column(enter, col);
      u = Binv * col;
      int leave = -1;
      double ratio = std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        if (u(i) <= 1e-12) continue;
        const double q = std::max(0.0, xb(i)) / u(i);
        if (q < ratio - 1e-15 || (q <= ratio + 1e-15 && leave >= 0 && basis[i] < basis[leave])) {
          ratio = q;
          leave = i;
        }
      }
      if (leave < 0) return true;  // unbounded dual: cannot happen (primal is feasible)
      is_basic[basis[leave]] = 0;
      basis[leave] = enter;
      is_basic[enter] = 1;
    }
    return false;
  };

  run_phase(1);
  for (int i = 0; i < n; ++i) {
    column(basis[i], col);
    B.col(i) = col;
  }
  Binv = B.partialPivLu().inverse();
  xb = Binv * rhs;
  double infeasibility = 0;
  for (int i = 0; i < n; ++i)
    if (basis[i] >= m) infeasibility += std::max(0.0, xb(i));
  if (infeasibility > 1e-9) {
    ball.bounded = false;  // dual infeasible: the primal is unbounded
    ball.radius = std::numeric_limits<double>::infinity();
    return ball;
  }
  // Drive remaining (zero-level) artificials out of the basis where a real column can replace them.
  for (int i = 0; i < n; ++i) {
    if (basis[i] < m) continue;
    for (int k = 0; k < m; ++k) {
      if (is_basic[k]) continue;
      column(k, col);
      u = Binv * col;
      if (std::fabs(u(i)) > 1e-9) {
        is_basic[basis[i]] = 0;
        basis[i] = k;
        is_basic[k] = 1;
        for (int c = 0; c < n; ++c) {
          column(basis[c], col);
          B.col(c) = col;
        }
        Binv = B.partialPivLu().inverse();
        break;
      }
    }
  }
  run_phase(2);
  for (int i = 0; i < n; ++i) {
    column(basis[i], col);
    B.col(i) = col;
    const int k = basis[i];
    cb(i) = k < m ? b(k) : 0.0;
  }
  Binv = B.partialPivLu().inverse();
  pi = Binv.transpose() * cb;
  ball.centre = pi.head(d);
  // Report the radius the centre actually achieves (robust against rounding in the LP).
  ball.radius = (b - A * ball.centre).minCoeff();
  return ball;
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
