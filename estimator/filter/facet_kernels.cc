#include "estimator/filter/facet_kernels.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace cfid::filter {

namespace {

constexpr double kTol = 1e-9;
constexpr double kPi = 3.14159265358979323846;

// Unit columns, near-duplicates removed.
Eigen::MatrixXd unit_columns(const Eigen::MatrixXd& g) {
  std::vector<Eigen::VectorXd> kept;
  for (int j = 0; j < g.cols(); ++j) {
    const double n = g.col(j).norm();
    if (!(n > 1e-12)) continue;
    Eigen::VectorXd u = g.col(j) / n;
    bool dup = false;
    for (const auto& k : kept) dup = dup || (k - u).squaredNorm() < 1e-20;
    if (!dup) kept.push_back(u);
  }
  Eigen::MatrixXd out(g.rows(), static_cast<int>(kept.size()));
  for (size_t j = 0; j < kept.size(); ++j) out.col(static_cast<int>(j)) = kept[j];
  return out;
}

Eigen::MatrixXd rows_of(const std::vector<Eigen::VectorXd>& rows, int n) {
  Eigen::MatrixXd out(static_cast<int>(rows.size()), n);
  for (size_t i = 0; i < rows.size(); ++i) out.row(static_cast<int>(i)) = rows[i].transpose();
  return out;
}

void add_unique(std::vector<Eigen::VectorXd>& rows, const Eigen::VectorXd& r) {
  for (const auto& k : rows)
    if (k.dot(r) > 1 - 1e-9) return;
  rows.push_back(r);
}

// Facets (in r-dim coordinates) of a cone given by unit columns c (r x m), r = its rank.
std::vector<Eigen::VectorXd> facets_in_span(const Eigen::MatrixXd& c) {
  const int r = static_cast<int>(c.rows());
  const int m = static_cast<int>(c.cols());
  std::vector<Eigen::VectorXd> out;
  if (r == 1) {
    const double lo = c.minCoeff(), hi = c.maxCoeff();
    if (lo >= -kTol) out.push_back(Eigen::VectorXd::Constant(1, -1.0));
    else if (hi <= kTol) out.push_back(Eigen::VectorXd::Constant(1, 1.0));
    return out;
  }
  if (r == 2) {
    std::vector<double> a(m);
    for (int j = 0; j < m; ++j) a[j] = std::atan2(c(1, j), c(0, j));
    std::sort(a.begin(), a.end());
    // The largest angular gap between consecutive generators (cyclically).
    double gap = a[0] + 2 * kPi - a[m - 1];
    double start = a[0], end = a[m - 1];  // the cone runs counter-clockwise start -> end
    for (int j = 0; j + 1 < m; ++j) {
      const double g = a[j + 1] - a[j];
      if (g > gap) {
        gap = g;
        start = a[j + 1];
        end = a[j];
      }
    }
    if (gap < kPi - 1e-9) return out;  // the whole plane
    Eigen::Vector2d n_start(std::sin(start), -std::cos(start));
    out.push_back(n_start);
    if (gap > kPi + 1e-9) out.push_back(Eigen::Vector2d(-std::sin(end), std::cos(end)));
    return out;
  }
  // r == 3
  Eigen::Vector3d mean = c.rowwise().sum();
  bool pointed = mean.norm() > kTol;
  Eigen::Vector3d axis = pointed ? Eigen::Vector3d(mean.normalized()) : Eigen::Vector3d::UnitZ();
  if (pointed) pointed = (axis.transpose() * c).minCoeff() > 1e-6;
  if (pointed) {
    // Gnomonic projection onto the plane tangent at `axis`, then a 2D convex hull: each hull
    // edge is a facet through the origin. The hull is written out here, not taken from
    // model::convex_hull_2d, because it keeps each hull point's generator index.
    Eigen::Vector3d u = axis.unitOrthogonal();
    Eigen::Vector3d v = axis.cross(u);
    struct P {
      double x, y;
      int j;
    };
    std::vector<P> pts(m);
    for (int j = 0; j < m; ++j) {
      const double h = axis.dot(c.col(j));
      pts[j] = {u.dot(c.col(j)) / h, v.dot(c.col(j)) / h, j};
    }
    std::sort(pts.begin(), pts.end(),
              [](const P& p, const P& q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
    auto cross = [](const P& o, const P& a, const P& b) {
      return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<P> hull(2 * m);
    int k = 0;
    for (int i = 0; i < m; ++i) {
      while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-15) --k;
      hull[k++] = pts[i];
    }
    for (int i = m - 2, t = k + 1; i >= 0; --i) {
      while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 1e-15) --k;
      hull[k++] = pts[i];
    }
    hull.resize(std::max(k - 1, 1));
    const Eigen::Vector3d inside = axis;
    for (size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector3d gi = c.col(hull[i].j);
      const Eigen::Vector3d gj = c.col(hull[(i + 1) % hull.size()].j);
      Eigen::Vector3d n = gi.cross(gj);
      if (n.norm() < 1e-12) continue;
      n.normalize();
      if (n.dot(inside) > 0) n = -n;
      add_unique(out, n);
    }
    return out;
  }
  // Not pointed (contains a line): a plane through two generators is a facet when every
  // generator lies on one side of it.
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      Eigen::Vector3d n = Eigen::Vector3d(c.col(i)).cross(Eigen::Vector3d(c.col(j)));
      if (n.norm() < 1e-9) continue;
      n.normalize();
      const Eigen::RowVectorXd s = n.transpose() * c;
      if (s.maxCoeff() <= kTol) add_unique(out, n);
      else if (s.minCoeff() >= -kTol) add_unique(out, -n);
    }
  }
  return out;
}

}  // namespace

ConeHRep low_dim_cone_facets(const Eigen::MatrixXd& generators) {
  const int n = static_cast<int>(generators.rows());
  ConeHRep out;
  const Eigen::MatrixXd g = unit_columns(generators);
  if (g.cols() == 0) {
    out.facets.resize(0, n);
    out.complement = Eigen::MatrixXd::Identity(n, n);
    return out;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeFullU);
  const Eigen::VectorXd s = svd.singularValues();
  int r = 0;
  for (int i = 0; i < s.size(); ++i) r += s[i] > 1e-9 ? 1 : 0;
  const Eigen::MatrixXd basis = svd.matrixU().leftCols(r);
  out.complement = svd.matrixU().rightCols(n - r).transpose();
  const Eigen::MatrixXd coords = basis.transpose() * g;
  Eigen::MatrixXd unit_coords = coords;
  for (int j = 0; j < coords.cols(); ++j) unit_coords.col(j).normalize();
  std::vector<Eigen::VectorXd> f;
  for (const auto& fr : facets_in_span(unit_coords)) f.push_back((basis * fr).normalized());
  out.facets = rows_of(f, n);
  return out;
}

namespace {

// The hot loop of every likelihood: with the dimension known at compile time (N > 0) the
// inner product unrolls and w stays in registers (2-3x over the runtime-n loop on 6-D cones).
template <int N, typename T>
void facet_parts_n(const T* facets, int k, const T* complement, int e, int n, const double* w,
                   double& off2, double& worst) {
  const int dim = N > 0 ? N : n;
  off2 = 0;
  for (int i = 0; i < e; ++i) {
    double d = 0;
    for (int j = 0; j < dim; ++j) d += complement[i * dim + j] * w[j];
    off2 += d * d;
  }
  worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < k; ++i) {
    double d = 0;
    for (int j = 0; j < dim; ++j) d += facets[i * dim + j] * w[j];
    worst = d > worst ? d : worst;
  }
}

template <typename T>
void facet_parts_t(const T* facets, int k, const T* complement, int e, int n, const double* w,
                   double& off2, double& worst) {
  switch (n) {
    case 2: return facet_parts_n<2>(facets, k, complement, e, n, w, off2, worst);
    case 3: return facet_parts_n<3>(facets, k, complement, e, n, w, off2, worst);
    case 6: return facet_parts_n<6>(facets, k, complement, e, n, w, off2, worst);
    default: return facet_parts_n<0>(facets, k, complement, e, n, w, off2, worst);
  }
}

template <typename T>
double facet_distance_t(const T* facets, int k, const T* complement, int e, int n, const double* w) {
  double off2 = 0, worst = 0;
  facet_parts_t(facets, k, complement, e, n, w, off2, worst);
  const double out = worst > 0 ? worst : 0;
  return std::sqrt(off2 + out * out);
}

}  // namespace

void facet_parts(const float* facets, int k, const float* complement, int e, int n,
                 const double* w, double& off2, double& worst) {
  facet_parts_t(facets, k, complement, e, n, w, off2, worst);
}

void facet_parts(const double* facets, int k, const double* complement, int e, int n,
                 const double* w, double& off2, double& worst) {
  facet_parts_t(facets, k, complement, e, n, w, off2, worst);
}

double facet_distance(const double* facets, int k, const double* complement, int e, int n,
                      const double* w) {
  return facet_distance_t(facets, k, complement, e, n, w);
}

namespace {

template <typename T>
int append_blocks(const double* rows, int k, int n, std::vector<T>& out) {
  const int blocks = (k + kFacetBlock - 1) / kFacetBlock;
  for (int b = 0; b < blocks; ++b) {
    for (int j = 0; j < n; ++j) {
      for (int l = 0; l < kFacetBlock; ++l) {
        const int row = std::min(b * kFacetBlock + l, k - 1);  // padding: the last facet again
        out.push_back(static_cast<T>(rows[static_cast<size_t>(row) * n + j]));
      }
    }
  }
  return blocks;
}

}  // namespace

int append_facet_blocks(const double* rows, int k, int n, std::vector<float>& out) {
  return append_blocks(rows, k, n, out);
}
int append_facet_blocks(const double* rows, int k, int n, std::vector<double>& out) {
  return append_blocks(rows, k, n, out);
}

namespace {

// Each lane's sum runs over j in order, as facet_parts_n does (0 + x is exact, so starting from
// the first product changes nothing); no FMA contraction in either clone (the avx2 target does
// not include FMA), so the result is the same on every machine.
template <int N, typename T>
inline __attribute__((always_inline)) double block_max_n(const T* b, int n_blocks, int n,
                                                         const double* w) {
  const int dim = N > 0 ? N : n;
  double best[kFacetBlock];
  for (int l = 0; l < kFacetBlock; ++l) best[l] = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_blocks; ++k, b += dim * kFacetBlock) {
    double acc[kFacetBlock];
    for (int l = 0; l < kFacetBlock; ++l) acc[l] = static_cast<double>(b[l]) * w[0];
    for (int j = 1; j < dim; ++j)
      for (int l = 0; l < kFacetBlock; ++l) acc[l] += static_cast<double>(b[j * kFacetBlock + l]) * w[j];
    for (int l = 0; l < kFacetBlock; ++l) best[l] = acc[l] > best[l] ? acc[l] : best[l];
  }
  double m = best[0];
  for (int l = 1; l < kFacetBlock; ++l) m = best[l] > m ? best[l] : m;
  return m;
}

template <int N, typename T>
inline __attribute__((always_inline)) double block_maxima_n(const T* b, int n_blocks, int n,
                                                            const double* w, double* out) {
  const int dim = N > 0 ? N : n;
  double m = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_blocks; ++k, b += dim * kFacetBlock) {
    double acc[kFacetBlock];
    for (int l = 0; l < kFacetBlock; ++l) acc[l] = static_cast<double>(b[l]) * w[0];
    for (int j = 1; j < dim; ++j)
      for (int l = 0; l < kFacetBlock; ++l)
        acc[l] += static_cast<double>(b[j * kFacetBlock + l]) * w[j];
    double bm = acc[0];
    for (int l = 1; l < kFacetBlock; ++l) bm = acc[l] > bm ? acc[l] : bm;
    out[k] = bm;
    m = bm > m ? bm : m;
  }
  return m;
}

// x86-64: an AVX2 clone and a baseline one, picked at load time (no -march needed); elsewhere
// (ARM: NEON is baseline) the plain build.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define CFID_FACET_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define CFID_FACET_CLONES
#endif

CFID_FACET_CLONES double block_max_3(const float* b, int nb, const double* w) {
  return block_max_n<3>(b, nb, 3, w);
}
CFID_FACET_CLONES double block_max_2(const float* b, int nb, const double* w) {
  return block_max_n<2>(b, nb, 2, w);
}
CFID_FACET_CLONES double block_max_6(const float* b, int nb, const double* w) {
  return block_max_n<6>(b, nb, 6, w);
}
CFID_FACET_CLONES double block_maxima_3(const float* b, int nb, const double* w, double* out) {
  return block_maxima_n<3>(b, nb, 3, w, out);
}
CFID_FACET_CLONES double block_maxima_6(const float* b, int nb, const double* w, double* out) {
  return block_maxima_n<6>(b, nb, 6, w, out);
}
// Force cones (the friction-cone gate): double tables, 2 or 3 dimensions.
CFID_FACET_CLONES double block_max_d2(const double* b, int nb, const double* w) {
  return block_max_n<2>(b, nb, 2, w);
}
CFID_FACET_CLONES double block_max_d3(const double* b, int nb, const double* w) {
  return block_max_n<3>(b, nb, 3, w);
}
CFID_FACET_CLONES double block_maxima_d2(const double* b, int nb, const double* w, double* out) {
  return block_maxima_n<2>(b, nb, 2, w, out);
}
CFID_FACET_CLONES double block_maxima_d3(const double* b, int nb, const double* w, double* out) {
  return block_maxima_n<3>(b, nb, 3, w, out);
}

}  // namespace

double facet_block_max(const float* blocks, int n_blocks, int n, const double* w) {
  if (n_blocks <= 0) return -std::numeric_limits<double>::infinity();
  switch (n) {
    case 2: return block_max_2(blocks, n_blocks, w);
    case 3: return block_max_3(blocks, n_blocks, w);
    case 6: return block_max_6(blocks, n_blocks, w);
    default: return block_max_n<0>(blocks, n_blocks, n, w);
  }
}

double facet_block_maxima(const float* blocks, int n_blocks, int n, const double* w, double* out) {
  if (n_blocks <= 0) return -std::numeric_limits<double>::infinity();
  switch (n) {
    case 3: return block_maxima_3(blocks, n_blocks, w, out);
    case 6: return block_maxima_6(blocks, n_blocks, w, out);
    default: return block_maxima_n<0>(blocks, n_blocks, n, w, out);
  }
}

double facet_block_maxima(const double* blocks, int n_blocks, int n, const double* w, double* out) {
  if (n_blocks <= 0) return -std::numeric_limits<double>::infinity();
  switch (n) {
    case 2: return block_maxima_d2(blocks, n_blocks, w, out);
    case 3: return block_maxima_d3(blocks, n_blocks, w, out);
    default: return block_maxima_n<0>(blocks, n_blocks, n, w, out);
  }
}

double facet_block_max(const double* blocks, int n_blocks, int n, const double* w) {
  if (n_blocks <= 0) return -std::numeric_limits<double>::infinity();
  switch (n) {
    case 2: return block_max_d2(blocks, n_blocks, w);
    case 3: return block_max_d3(blocks, n_blocks, w);
    default: return block_max_n<0>(blocks, n_blocks, n, w);
  }
}

}  // namespace cfid::filter
