#pragma once
// Shared plumbing of pair terms: raw pointers of the fields most terms read, fetched once per
// sweep in prepare(), the dimension dispatch of a block, and Eigen views of the per-particle
// vectors and matrices stored component by component.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "sphlab/dimension.hpp"
#include "sphlab/interfaces.hpp"
#include "sphlab/params.hpp"

namespace sphlab {

/// Raw views of the fields most pair terms read; volume = m / rho (refreshed by the solver).
struct PairFields {
  std::array<const double*, 3> x{};
  std::array<const double*, 3> v{};
  const double* rho = nullptr;
  const double* mass = nullptr;
  const double* volume = nullptr;
  PairFields() = default;
  explicit PairFields(const ParticleSet& particles)
      : x(particles.vector_field(ParticleSet::position_names())),
        v(particles.vector_field(ParticleSet::velocity_names())),
        rho(particles.field("rho")),
        mass(particles.field("mass")),
        volume(particles.field("volume")) {}
};

template <int D>
using Vector = Eigen::Matrix<double, D, 1>;
template <int D>
using Matrix = Eigen::Matrix<double, D, D>;

/// Row i of a vector stored as component arrays: a field (ParticleSet::vector_field) or, at
/// pair k, a block's x_ij (dx) or v_ij (dv).
template <int D, class T>
Vector<D> row(const std::array<T*, 3>& components, std::size_t i) {
  Vector<D> value;
  for (int d = 0; d < D; ++d) value[d] = components[d][i];
  return value;
}

template <int D>
void add_to_row(const std::array<double*, 3>& components, std::size_t i, const Vector<D>& value) {
  for (int d = 0; d < D; ++d) components[d][i] += value[d];
}

/// Row i of a D x D matrix field (ParticleSet::matrix_field, row-major components).
template <int D, class T>
Matrix<D> matrix_row(const std::array<T*, 9>& components, std::size_t i) {
  Matrix<D> value;
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) value(r, c) = components[3 * r + c][i];
  return value;
}

template <int D>
void set_matrix_row(const std::array<double*, 9>& components, std::size_t i, const Matrix<D>& value) {
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) components[3 * r + c][i] = value(r, c);
}

/// a_k . b_k of pair k for two component arrays of a block (v_ij . x_ij, say).
template <int D>
double pair_dot(const std::array<const double*, 3>& a, const std::array<const double*, 3>& b, std::uint32_t k) {
  double dot = 0;
  for (int d = 0; d < D; ++d) dot += a[d][k] * b[d][k];
  return dot;
}

/// Four doubles in one SIMD register (GCC and Clang vector extension; element-wise IEEE
/// operations, the same results as four scalar lanes).
using Lanes = double __attribute__((vector_size(4 * sizeof(double))));
using LaneMask = std::int64_t __attribute__((vector_size(4 * sizeof(std::int64_t))));

/// v = p[0, 4), unaligned. (An output argument: a function returning a 32-byte vector has
/// another ABI with AVX than without, which GCC warns of in portable builds, -Wpsabi.)
inline void load_lanes(Lanes& v, const double* p) { std::memcpy(&v, p, sizeof v); }

/// Whether each lane of the group of four pairs from `first` (counted from the row's first
/// pair) is one of the row's n pairs.
[[gnu::always_inline]] inline LaneMask lanes_within(std::size_t first, std::size_t n) {
  return LaneMask{0, 1, 2, 3} + static_cast<std::int64_t>(first) < static_cast<std::int64_t>(n);
}

/// Calls add_group(k, keep) for the groups of four pairs k, k + 4, ... of a row of n pairs,
/// keep: which of the group's lanes are the row's. With `groups` (a block's row_groups; it
/// must be at least ceil(n / 4), so n at most one row's pairs) that many groups, each blended:
/// the loop runs as often on every row of the block, so that its exit is predicted where row
/// lengths vary (docs/benchmarks.md, "Rows of any length"). With 0 the row's ceil(n / 4)
/// groups: its whole groups unblended, then its last partial one.
template <class AddGroup>
[[gnu::always_inline]] inline void for_each_group(std::uint32_t groups, std::size_t n, AddGroup&& add_group) {
  if (groups != 0) {
    for (std::size_t k = 0; k < 4 * std::size_t{groups}; k += 4) add_group(k, lanes_within(k, n));
  } else {
    const std::size_t full = n - n % 4;
    for (std::size_t k = 0; k < full; k += 4) add_group(k, LaneMask{-1, -1, -1, -1});
    if (full < n) add_group(full, lanes_within(full, n));
  }
}

/// sum over the pairs [begin, end) of w[k] times the pair's vector in `components` (arrays
/// of a PairBlock), in four interleaved partial sums added in a fixed order (independent
/// chains, one SIMD register per component; pair begin + 4 g + l goes to lane l, so the
/// result depends on the neighbour order only, never on the thread count or on `groups`).
/// Loads the groups of for_each_group (`groups`, or with 0 ceil((end - begin) / 4)): the
/// arrays must be readable that far from begin (pair_padding), and [begin, end) within one row.
template <int D>
[[gnu::always_inline]] inline Vector<D> lane_sum(const std::array<const double*, 3>& components, std::uint32_t begin,
                                                 std::uint32_t end, std::uint32_t groups, const double* w) {
  const double* weights = w + begin;
  std::array<Lanes, D> sum;
  for (int d = 0; d < D; ++d) sum[d] = Lanes{0, 0, 0, 0};
  for_each_group(groups, end - begin, [&](std::size_t k, LaneMask keep) {
    Lanes wk, ck;
    load_lanes(wk, weights + k);
    for (int d = 0; d < D; ++d) {
      load_lanes(ck, components[d] + begin + k);
      sum[d] = keep ? sum[d] + wk * ck : sum[d];
    }
  });
  Vector<D> value;
  for (int d = 0; d < D; ++d) value[d] = (sum[d][0] + sum[d][1]) + (sum[d][2] + sum[d][3]);
  return value;
}

/// sum over the pairs [begin, end) of w[k] (a PairBlock array), in four partial sums and
/// the groups of for_each_group, as lane_sum.
[[gnu::always_inline]] inline double lane_total(std::uint32_t begin, std::uint32_t end, std::uint32_t groups,
                                                const double* w) {
  const double* weights = w + begin;
  Lanes sum{0, 0, 0, 0};
  for_each_group(groups, end - begin, [&](std::size_t k, LaneMask keep) {
    Lanes wk;
    load_lanes(wk, weights + k);
    sum = keep ? sum + wk : sum;
  });
  return (sum[0] + sum[1]) + (sum[2] + sum[3]);
}

/// sum over the pairs [begin, end) of w[k] c_k c_k^T, c_k the pair's vector in `components`
/// (a symmetric matrix: its upper triangle summed, in four partial sums and the groups of
/// for_each_group, as lane_sum).
template <int D>
[[gnu::always_inline]] inline Matrix<D> lane_outer_sum(const std::array<const double*, 3>& components,
                                                       std::uint32_t begin, std::uint32_t end, std::uint32_t groups,
                                                       const double* w) {
  constexpr int kEntries = D * (D + 1) / 2;
  const double* weights = w + begin;
  std::array<Lanes, kEntries> sum;
  for (int e = 0; e < kEntries; ++e) sum[e] = Lanes{0, 0, 0, 0};
  for_each_group(groups, end - begin, [&](std::size_t k, LaneMask keep) {
    Lanes wk;
    std::array<Lanes, D> c;
    load_lanes(wk, weights + k);
    for (int d = 0; d < D; ++d) load_lanes(c[d], components[d] + begin + k);
    int e = 0;
    for (int a = 0; a < D; ++a)
      for (int b = a; b < D; ++b, ++e) sum[e] = keep ? sum[e] + wk * c[a] * c[b] : sum[e];
  });
  Matrix<D> value;
  int e = 0;
  for (int a = 0; a < D; ++a)
    for (int b = a; b < D; ++b, ++e) value(a, b) = value(b, a) = (sum[e][0] + sum[e][1]) + (sum[e][2] + sum[e][3]);
  return value;
}

/// end rounded up to whole groups of four pairs from begin (the groups pair_weights computes).
inline std::uint32_t lane_groups_end(std::uint32_t begin, std::uint32_t end) {
  return begin + ((end - begin + 3) & ~std::uint32_t{3});
}

/// Computes w[k] = weight(k) into block.work for the pairs [begin, end) rounded up to whole
/// groups of four: one vector loop without a remainder and without alias checks (omp simd).
/// Past `end`, weight runs on the next particle's pairs or on the block's padding (PairBlock:
/// valid j, other values unspecified); lane_sum and lane_total, which load the block's
/// row_groups groups from begin (past groups_end, work holds values of other rows or blocks),
/// blend the lanes past `end` away. So weight must only read the block's pair arrays, fields
/// at j[k] and values of i. (A loop over the block's row_groups
/// groups, as the sums', gave 1.01 of this one: what its exit's prediction saves, the extra
/// weights cost.)
template <class Weight>
const double* pair_weights(const PairBlock& block, std::uint32_t begin, std::uint32_t end, Weight& weight) {
  double* __restrict w = block.work;
  const std::uint32_t groups_end = lane_groups_end(begin, end);
#pragma omp simd
  for (std::uint32_t k = begin; k < groups_end; ++k) w[k] = weight(k);
  return w;
}

/// sum over the pairs [begin, end) of weight(k) times the pair's vector in `components`: the
/// shape of most pair terms (grad_i W_ij = F x_ij, so a gradient sum is weighted_sum(block,
/// block.dx, ..., coefficient_k F[k])). The weights are computed first (pair_weights), then
/// summed by lane_sum.
template <int D, class Weight>
Vector<D> weighted_sum(const PairBlock& block, const std::array<const double*, 3>& components, std::uint32_t begin,
                       std::uint32_t end, Weight&& weight) {
  return lane_sum<D>(components, begin, end, block.row_groups, pair_weights(block, begin, end, weight));
}

/// sum over the pairs [begin, end) of weight(k) c_k c_k^T, c_k the pair's vector in
/// `components` (pair_weights, then lane_outer_sum).
template <int D, class Weight>
Matrix<D> weighted_outer_sum(const PairBlock& block, const std::array<const double*, 3>& components,
                             std::uint32_t begin, std::uint32_t end, Weight&& weight) {
  return lane_outer_sum<D>(components, begin, end, block.row_groups, pair_weights(block, begin, end, weight));
}

/// sum over the pairs [begin, end) of weight(k) (pair_weights, then lane_total).
template <class Weight>
double weighted_total(const PairBlock& block, std::uint32_t begin, std::uint32_t end, Weight&& weight) {
  return lane_total(begin, end, block.row_groups, pair_weights(block, begin, end, weight));
}

/// What pair k of a PairOnceBlock adds, weighted, to its row's particle i and to j.
struct PairWeights {
  double i, j;
};

/// Calls loop(drop, j, first_passive) with drop a compile-time bool: whether the shares to j
/// from first_passive on are to be dropped (PairOnceBlock::drop_passive_shares), so that the
/// share loops of add_antisymmetric and add_symmetric test j only where they must.
template <class Loop>
void for_share_mask(const PairOnceBlock& block, Loop&& loop) {
  const auto first_passive = static_cast<std::uint32_t>(block.first_passive);
  if (block.drop_passive_shares)
    loop(std::true_type{}, block.j, first_passive);
  else
    loop(std::false_type{}, block.j, first_passive);
}

/// Adds (w_i, w_j) = weight(k) of the block's pairs, rounded up to whole groups of four, to
/// wi and wj; w_j is 0 where j is passive and the block drops passive shares. One loop, so that
/// a term's weight is called from three loops in all (add_antisymmetric's two), which GCC
/// still inlines (with six, particle shifting's once form ran twice as long; docs/benchmarks.md,
/// stop 47).
template <class Weight>
void add_pair_weights(const PairOnceBlock& block, double* __restrict wi, double* __restrict wj, Weight&& weight) {
  const std::uint32_t pairs = lane_groups_end(0, block.end(block.count - 1));
  const std::uint32_t* j = block.j;
  const auto first_passive = static_cast<std::uint32_t>(block.first_passive);
  const bool drop = block.drop_passive_shares;
#pragma omp simd
  for (std::uint32_t k = 0; k < pairs; ++k) {
    const PairWeights w = weight(k);
    wi[k] += w.i;
    wj[k] += drop && j[k] >= first_passive ? 0.0 : w.j;
  }
}

/// scale sum_k w_i(k) c_k, over each row's pairs, to the target's rows of the block's row
/// particles before first_passive (add_antisymmetric's and add_merged_sums' row sums).
template <int D>
[[gnu::always_inline]] inline void add_row_sums(const PairOnceBlock& block, std::size_t first_passive,
                                                const std::array<const double*, 3>& components, double scale,
                                                const std::array<double*, 3>& target, const double* wi) {
  for (std::size_t b = 0; b < block.count; ++b)
    if (block.particles[b] < first_passive)
      add_to_row<D>(target, block.particles[b],
                    scale * lane_sum<D>(components, block.begin(b), block.end(b), block.row_groups, wi));
}

/// Each pair once, a term sum_j w c_ij of a pair vector that changes sign with the pair (x_ij,
/// v_ij: c_ji = -c_ij) in `components`, (w_i, w_j) = weight(k): adds scale sum_k w_i(k) c_k
/// to the row of each row particle i of `target` but passive ones (owns_row), and scale w_j(k)
/// c_ji to j's `shares` (PairOnceBlock::shares_of the target's components). The weights in one loop over all the
/// block's pairs (weight reads the block's per-pair arrays only: at_rows for i's values),
/// rounded up to whole groups of four (the padding), then i's sums row by row as
/// weighted_sum's (lane_sum). Where the block says so (drop_passive_shares), no share goes to
/// a passive j. Where the block merges the target (PairOnceBlock::merged), the weights go to
/// its Sum, and the sweep adds the shares and row sums after the block's terms
/// (add_merged_sums): `components` must then be the block's dx or dv, and the target's rows
/// hold the sum only after the block.
template <int D, class Weight>
void add_antisymmetric(const PairOnceBlock& block, const std::array<const double*, 3>& components, double scale,
                       const std::array<double*, 3>& target, const std::array<double*, 3>& shares, Weight&& weight) {
  if (block.merged != nullptr && block.merged->merges(target[0])) {
    MergedSums::Sum& sum = block.merged->sum_for(block, components, scale, target, shares);
    add_pair_weights(block, sum.wi.data(), sum.wj.data(), weight);
    return;
  }
  double* __restrict wi = block.work;
  std::array<double*, D> share;
  std::array<const double*, D> c;
  for (int d = 0; d < D; ++d) {
    share[d] = shares[d];
    c[d] = components[d];
  }
  const std::uint32_t pairs = lane_groups_end(0, block.end(block.count - 1));
  for_share_mask(block, [&](auto drop, const std::uint32_t* j, std::uint32_t first_passive) {
#pragma omp simd
    for (std::uint32_t k = 0; k < pairs; ++k) {
      const PairWeights w = weight(k);
      wi[k] = w.i;
      const double wj = drop && j[k] >= first_passive ? 0.0 : w.j;
      for (int d = 0; d < D; ++d) share[d][k] -= scale * wj * c[d][k];
    }
  });
  add_row_sums<D>(block, block.first_passive, components, scale, target, wi);
}

/// After a block's terms, each of its merged Sums (MergedSums) as add_antisymmetric adds a
/// term's: scale w_j(k) c_ji to j's shares, then scale sum_k w_i(k) c_k to the rows of i.
template <int D>
void add_merged_sums(const PairOnceBlock& block, const MergedSums& merged) {
  const std::uint32_t pairs = lane_groups_end(0, block.end(block.count - 1));
  for (std::size_t s = 0; s < merged.used; ++s) {
    const MergedSums::Sum& sum = merged.sums[s];
    const double* __restrict wj = sum.wj.data();
    std::array<double*, D> share;
    std::array<const double*, D> c;
    for (int d = 0; d < D; ++d) {
      share[d] = sum.shares[d];
      c[d] = sum.components[d];
    }
    const double scale = sum.scale;
#pragma omp simd
    for (std::uint32_t k = 0; k < pairs; ++k)
      for (int d = 0; d < D; ++d) share[d][k] -= scale * wj[k] * c[d][k];
    add_row_sums<D>(block, sum.first_passive, sum.components, scale, sum.target, sum.wi.data());
  }
}

/// Each pair once, a term sum_j w of a pair value that is the same seen from both particles,
/// (w_i, w_j) = weight(k): adds row_factor[i] sum_k w_i(k) to target[i] for each row particle
/// i but passive ones (row_factor: a per-particle field, or null for 1), and w_j(k) to j's
/// `shares`; loops and passive shares as add_antisymmetric.
template <class Weight>
void add_symmetric(const PairOnceBlock& block, const double* row_factor, double* target, double* shares,
                   Weight&& weight) {
  double* __restrict wi = block.work;
  double* __restrict share = shares;
  const std::uint32_t pairs = lane_groups_end(0, block.end(block.count - 1));
  for_share_mask(block, [&](auto drop, const std::uint32_t* j, std::uint32_t first_passive) {
#pragma omp simd
    for (std::uint32_t k = 0; k < pairs; ++k) {
      const PairWeights w = weight(k);
      wi[k] = w.i;
      share[k] += drop && j[k] >= first_passive ? 0.0 : w.j;
    }
  });
  for (std::size_t b = 0; b < block.count; ++b) {
    if (!block.owns_row(b)) continue;
    const std::size_t i = block.particles[b];
    const double total = lane_total(block.begin(b), block.end(b), block.row_groups, wi);
    target[i] += row_factor != nullptr ? row_factor[i] * total : total;
  }
}

/// The first `dimension` of a vector field's component names (ParticleSet::acceleration_names()).
inline std::vector<std::string> component_names(const std::array<std::string, 3>& names, int dimension) {
  return {names.begin(), names.begin() + dimension};
}

/// shares_of() of each component of a vector field.
inline std::array<double*, 3> vector_shares(const PairOnceBlock& block, const std::array<double*, 3>& field) {
  std::array<double*, 3> shares{};
  for (int d = 0; d < block.dimension; ++d) shares[d] = block.shares_of(field[d]);
  return shares;
}

/// Option of the terms that can use the kernel gradient correction (plugin
/// kernel_gradient_correction): grad W_ij replaced by L_i grad W_ij.
inline ParamSpec corrected_gradient_param() {
  return ParamSpec::boolean("corrected_gradient", false,
                            "use L_i grad W_ij (needs kernel_gradient_correction in /models/corrections)");
}

/// The correction matrix L_i of a term with corrected_gradient: the field kgc_L, read in a
/// sweep after the correction stage wrote it.
struct GradientCorrection {
  bool enabled = false;
  std::array<const double*, 9> L{};
  explicit GradientCorrection(const Params& params) : enabled(params.boolean("corrected_gradient")) {}
  std::vector<std::string> reads() const {
    return enabled ? std::vector<std::string>{"kgc_L"} : std::vector<std::string>{};
  }
  void prepare(const ParticleSet& particles) {
    if (enabled) L = particles.matrix_field("kgc_L");
  }
  /// L_i v for a corrected term, v otherwise: sum_j c_j L_i grad W_ij = L_i sum_j c_j grad W_ij.
  template <int D>
  Vector<D> apply(std::size_t i, const Vector<D>& v) const {
    return enabled ? Vector<D>(matrix_row<D>(L, i) * v) : v;
  }
};

/// Base of the terms that add a velocity to the position update only, x' = v + dv (XSPH,
/// particle shifting): registers the fields ParticleSet::position_correction_names() and has
/// them zeroed before each evaluation, so that such terms add up.
class PositionCorrectionTerm : public PairTerm {
 public:
  void add_fields(ParticleSet& particles) const override {
    for (int d = 0; d < particles.dimension(); ++d) particles.add_field(ParticleSet::position_correction_names()[d]);
  }
  std::vector<std::string> accumulated_fields(int dimension) const override {
    const auto& names = ParticleSet::position_correction_names();
    return {names.begin(), names.begin() + dimension};
  }
};

/// Calls body(dim, i, k_begin, k_end) for every particle i of the block, with dim =
/// std::integral_constant<int, D>: body is a generic lambda, D fixed at compile time.
template <class Body>
void for_each_particle(const PairBlock& block, Body&& body) {
  with_dimension(block.dimension, [&](auto dim) {
    for (std::size_t i = block.first; i < block.last; ++i) body(dim, i, block.begin(i), block.end(i));
  });
}

/// Calls body(dim, i) for every particle i of [0, rows) in parallel (a static schedule, as the
/// solver's other loops over particles), dim as in for_each_particle: a finish_sweep's pass.
template <class Body>
void for_each_row(int dimension, std::size_t rows, Body&& body) {
  with_dimension(dimension, [&](auto dim) {
    const auto n = static_cast<std::ptrdiff_t>(rows);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) body(dim, static_cast<std::size_t>(i));
  });
}

}  // namespace sphlab
