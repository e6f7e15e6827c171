// The filter's facet kernels: the facet form (H-representation) of small polyhedral cones,
// the distance from a point to a cone in facet form, and the blocked facet tables of the
// likelihood's hot loop. (The wrench cones' facets are computed offline by
// model/cone_facets.h.) The filter needs force cones (dim 2 or 3) in facet form to apply the
// friction-cone gate of the measurement model, and tests use the same routine to write down
// the 3-dimensional wrench cones of planar tasks.
//
// A cone { G a : a >= 0 } becomes { w : F w <= 0, E w = 0 }, with F's rows unit outward facet
// normals lying in the cone's span and E's rows an orthonormal basis of the span's orthogonal
// complement (as model.h's WrenchCone).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace cfid::filter {

struct ConeHRep {
  Eigen::MatrixXd facets;      // k x n
  Eigen::MatrixXd complement;  // e x n
};

// For generators with at most 3 rows (any rank: rays, wedges, half-planes, pointed or not).
// Columns shorter than 1e-12 are ignored; no columns gives the cone {0}. A second facet
// routine beside model::compute_facets (qhull, any dimension) because the filter computes its
// force cones with it at start-up, without qhull: the two agree only up to rounding, and the
// filter's likelihoods, so identify's output, follow these bits.
ConeHRep low_dim_cone_facets(const Eigen::MatrixXd& generators);

// The distance from w to the cone, approximated by its facets: sqrt(|E w|^2 + max(0, max_k
// F_k w)^2). Exact when w lies inside, or its nearest point lies in the relative interior of
// one facet (or the cone is a subspace); a lower bound otherwise. `facets`/`complement` are
// row-major arrays of k (e) rows of n numbers.
double facet_distance(const double* facets, int k, const double* complement, int e, int n,
                      const double* w);
// The distance's two parts over facets stored as float (the filter's tables: half the memory
// traffic of the hot loop, which reads every facet of every state it weighs): off2, the
// squared distance of w from the cone's span (complement rows), and worst, the largest facet
// value (negative inside; -inf without facets). facet_distance = sqrt(off2 + max(worst, 0)^2).
void facet_parts(const float* facets, int k, const float* complement, int e, int n,
                 const double* w, double& off2, double& worst);
void facet_parts(const double* facets, int k, const double* complement, int e, int n,
                 const double* w, double& off2, double& worst);

// The filter's facet tables for the hot loop: facets in blocks of kFacetBlock, dimension-major
// (block[j * kFacetBlock + l] is component j of facet l), the last block padded with copies of
// its last facet (the maximum is unchanged), so that the loop runs across facets in SIMD lanes.
constexpr int kFacetBlock = 8;
// Appends k row-major facet rows of n numbers to `out` in that layout; returns the blocks added.
int append_facet_blocks(const double* rows, int k, int n, std::vector<float>& out);
int append_facet_blocks(const double* rows, int k, int n, std::vector<double>& out);
// The largest facet value max_k F_k w over n_blocks such blocks of n-dimensional facets (-inf
// without blocks); each F_k w is summed in double in the same order as facet_parts, so the two
// agree to the last bit. Compiled for AVX2 and for baseline x86-64, picked at load time.
double facet_block_max(const float* blocks, int n_blocks, int n, const double* w);
double facet_block_max(const double* blocks, int n_blocks, int n, const double* w);
// The same per block: out[b] = the largest facet value of block b (each summed as above);
// returns their maximum, facet_block_max to the last bit.
double facet_block_maxima(const float* blocks, int n_blocks, int n, const double* w, double* out);
double facet_block_maxima(const double* blocks, int n_blocks, int n, const double* w, double* out);

}  // namespace cfid::filter
