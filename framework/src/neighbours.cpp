#include "sphlab/neighbours.hpp"

#include <omp.h>

// The SIMD candidate compactions this build has (keep_in_support_*; all give the same pairs).
// The AVX-512 one filters labels bytewise (AVX512BW).
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#define SPHLAB_HAVE_AVX512 1
#endif
#if defined(__AVX2__)
#define SPHLAB_HAVE_AVX2 1
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "sphlab/dimension.hpp"
#include "sphlab/interfaces.hpp"
#include "sphlab/pair_pass.hpp"

namespace sphlab {

void CellGrid::configure(int dimension, const std::array<double, 3>& lo, const std::array<double, 3>& hi, double radius,
                         int subdivisions) {
  if (!(radius > 0) || subdivisions < 1 || subdivisions > kMaxSubdivisions)
    throw std::logic_error("CellGrid: the radius must be positive and the subdivisions in [1, " +
                           std::to_string(kMaxSubdivisions) + "]");
  const double cell_size = radius / subdivisions;
  reach_ = subdivisions;
  dimension_ = dimension;
  lo_ = lo;
  cell_size_ = cell_size;
  std::size_t total = 1;
  for (int d = 0; d < 3; ++d) {
    cells_[d] = d < dimension ? std::max(1, static_cast<int>(std::ceil((hi[d] - lo[d]) / cell_size))) : 1;
    total *= static_cast<std::size_t>(cells_[d]);
  }
  if (total > kMostCells) throw std::length_error("CellGrid: " + std::to_string(total) + " cells, more than 2^31");
  cell_start_.assign(total + 1, 0);
}

namespace {

/// Thread t's share of n items (blocks, particles) in an OpenMP static schedule of T threads (the first n % T
/// threads take one more), as [first, last) packed first | last << 32.
std::uint64_t static_share(std::size_t n, std::size_t T, std::size_t t) {
  const std::size_t q = n / T, r = n % T;
  const std::size_t first = t * q + std::min(t, r), last = first + q + (t < r ? 1 : 0);
  return static_cast<std::uint64_t>(first) | static_cast<std::uint64_t>(last) << 32;
}

/// Resizes with a sixteenth of slack when it must grow (the binned count varies with the
/// ghosts), instead of the library's doubling.
template <class T, class Allocator>
void resize_with_slack(std::vector<T, Allocator>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 16);
  v.resize(n);
}

}  // namespace

void CellGrid::build(const ParticleSet& particles, std::size_t count, const double* order_keys) {
  // Positions of the cell order are 32-bit, and the searches mark "no such position" (a row
  // without the searching particle) and "no index bound" by values near 2^32.
  if (count >= std::size_t{UINT32_MAX} - 16) throw std::length_error("CellGrid: more than 2^32 - 17 particles to bin");
  const auto x = particles.vector_field(ParticleSet::position_names());
  resize_with_slack(cell_of_, count);
  resize_with_slack(sorted_, count);
  resize_with_slack(rank_, count);
  resize_with_slack(by_line_, count);
  for (int d = 0; d < dimension_; ++d) resize_with_slack(sorted_x_[d], count);
  const auto nx = static_cast<std::uint32_t>(cells_[0]);
  const std::size_t lines = (cell_start_.size() - 1) / nx;
  line_start_.resize(lines + 1);
  // A stable sort in two counting passes, both in parallel, whose counting grows with the
  // particles and the lines of cells (the rows along x), not with the cells (in a tank, most
  // of them hold air): per cell it writes only the cell's start. Pass 1 sorts by line: the
  // persistent particles and the halos are each cut into one chunk per thread (thread t takes
  // chunks t and T + t: the rows the static loops over persistent particles and halos give it,
  // static_share, so that it reads what it wrote and a halo provider's next fill writes few
  // rows another core last read), chunk c counts its lines into line_counts_[c]; then every thread
  // scans all (line, chunk) counts itself (2 T additions per line: cheap while 2 lines T^2 is
  // far below the particles; no barrier between the scan and the fill) for the start of each
  // line and its own chunks' fill positions in each line (line by line, chunks in order), and
  // fills. Pass 2 sorts each line by the cell along x, then by order key within a cell, each
  // thread the lines of its share of the particles, and writes their ranks and cell-ordered
  // positions. The order is the serial stable sort's on any thread count; two barriers.
  // The per-chunk counters: each chunk's on whole cache lines of its own (the arrays start
  // on one, the strides are whole lines), as the threads write them for every line of cells.
  const auto max_threads = static_cast<std::size_t>(omp_get_max_threads());
  constexpr std::size_t kPerLine = kCacheLineBytes / sizeof(std::uint32_t);
  const std::size_t line_stride = (lines + kPerLine - 1) / kPerLine * kPerLine;
  const std::size_t x_stride = (std::size_t{nx} + kPerLine - 1) / kPerLine * kPerLine;
  resize_with_slack(line_counts_, 2 * max_threads * line_stride);
  resize_with_slack(line_fill_, 2 * max_threads * line_stride);
  resize_with_slack(x_counts_, max_threads * x_stride);
  const std::size_t persistent = std::min(particles.persistent_count(), count);
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto T = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t halos = count - persistent;
    const std::size_t chunks[2] = {t, T + t};
    const std::uint64_t own = static_share(persistent, T, t), halo_share = static_share(halos, T, t);
    const std::size_t chunk_first[2] = {own & 0xFFFFFFFFu, persistent + (halo_share & 0xFFFFFFFFu)};
    const std::size_t chunk_last[2] = {own >> 32, persistent + (halo_share >> 32)};
    // Local pointers: the uint32 stores below could otherwise alias every member. (Those
    // that share memory, counts and all_counts, line_of and rank, live in disjoint scopes.)
    std::uint32_t* __restrict cell_of = cell_of_.data();
    std::uint32_t* __restrict by_line = by_line_.data();
    std::uint32_t* __restrict sorted = sorted_.data();
    std::uint32_t* __restrict start = cell_start_.data();
    std::uint32_t* __restrict line_start = line_start_.data();
    // Consecutive particles mostly share a line (they are reordered by cell now and then): a
    // run of them is counted, and later filled, in a register, not through a chain of
    // increments of one counter in memory.
    constexpr std::uint32_t kNoLine = ~std::uint32_t{0};
    // Pass 1, with its scratch line_of in the memory of the ranks, which pass 2 writes.
    {
      std::uint32_t* __restrict line_of = rank_.data();
      for (int h = 0; h < 2; ++h) {
        std::uint32_t* __restrict counts = line_counts_.data() + chunks[h] * line_stride;
        std::fill(counts, counts + lines, 0u);
        const CellGrid& grid = *this;
        const bool three_d = dimension_ == 3;
        const auto ny = static_cast<std::uint32_t>(cells_[1]);
        std::uint32_t run_line = kNoLine, run = 0;
        for (std::size_t i = chunk_first[h]; i < chunk_last[h]; ++i) {
          const std::uint32_t line = (three_d ? static_cast<std::uint32_t>(grid.cell_coordinate(2, x[2][i])) * ny : 0) +
                                     static_cast<std::uint32_t>(grid.cell_coordinate(1, x[1][i]));
          cell_of[i] = line * nx + static_cast<std::uint32_t>(grid.cell_coordinate(0, x[0][i]));
          line_of[i] = line;
          if (line != run_line) {
            if (run_line != kNoLine) counts[run_line] += run;
            run_line = line;
            run = 0;
          }
          ++run;
        }
        if (run_line != kNoLine) counts[run_line] += run;
      }
#pragma omp barrier
      {  // Exclusive scan over (line, chunk); line_start written for this thread's share of lines.
        const std::uint32_t* all_counts = line_counts_.data();
        std::uint32_t* __restrict fill_own = line_fill_.data() + chunks[0] * line_stride;
        std::uint32_t* __restrict fill_halos = line_fill_.data() + chunks[1] * line_stride;
        const std::size_t line_first = lines * t / T, line_last = lines * (t + 1) / T;
        std::uint32_t position = 0;
        for (std::size_t l = 0; l < lines; ++l) {
          if (l >= line_first && l < line_last) line_start[l] = position;
          for (std::size_t k = 0; k < t; ++k) position += all_counts[k * line_stride + l];
          fill_own[l] = position;
          for (std::size_t k = t; k < T + t; ++k) position += all_counts[k * line_stride + l];
          fill_halos[l] = position;
          for (std::size_t k = T + t; k < 2 * T; ++k) position += all_counts[k * line_stride + l];
        }
        if (t + 1 == T) line_start[lines] = start[lines * nx] = static_cast<std::uint32_t>(count);
      }
      for (int h = 0; h < 2; ++h) {
        std::uint32_t* __restrict fill_at = line_fill_.data() + chunks[h] * line_stride;
        std::uint32_t run_line = kNoLine, fill = 0;
        for (std::size_t i = chunk_first[h]; i < chunk_last[h]; ++i) {
          if (line_of[i] != run_line) {
            if (run_line != kNoLine) fill_at[run_line] = fill;
            run_line = line_of[i];
            fill = fill_at[run_line];
          }
          by_line[fill++] = static_cast<std::uint32_t>(i);
        }
      }
    }
#pragma omp barrier
    // Pass 2: the lines that start in [count t / T, count (t + 1) / T) of the sorted order.
    std::uint32_t* __restrict rank = rank_.data();
    const auto first_line_from = [&](std::size_t k) {
      return static_cast<std::size_t>(std::lower_bound(line_start, line_start + lines, k) - line_start);
    };
    const std::size_t mine_first = t == 0 ? 0 : first_line_from(count * t / T);
    const std::size_t mine_last = t + 1 == T ? lines : first_line_from(count * (t + 1) / T);
    std::uint32_t* __restrict x_counts = x_counts_.data() + t * x_stride;
    for (std::size_t l = mine_first; l < mine_last; ++l) {
      const std::uint32_t begin = line_start[l], end = line_start[l + 1];
      std::uint32_t* cells = start + l * nx;
      if (begin == end) {
        std::fill(cells, cells + nx, begin);
        continue;
      }
      const auto line_cell = static_cast<std::uint32_t>(l * nx);
      std::fill(x_counts, x_counts + nx, 0u);
      for (std::uint32_t k = begin; k < end; ++k) ++x_counts[cell_of[by_line[k]] - line_cell];
      std::uint32_t fill = begin;
      for (std::uint32_t c = 0; c < nx; ++c) {
        cells[c] = fill;
        const std::uint32_t in_cell = x_counts[c];
        x_counts[c] = fill;
        fill += in_cell;
      }
      for (std::uint32_t k = begin; k < end; ++k) {
        const std::uint32_t i = by_line[k];
        sorted[x_counts[cell_of[i] - line_cell]++] = i;
      }
      if (order_keys != nullptr)  // a few particles per cell: insertion sort, stable, within cells only
        for (std::uint32_t k = begin + 1; k < end; ++k) {
          const std::uint32_t moving = sorted[k];
          const std::uint32_t cell = cell_of[moving];
          std::uint32_t m = k;
          for (; m > begin && cell_of[sorted[m - 1]] == cell && order_keys[sorted[m - 1]] > order_keys[moving]; --m)
            sorted[m] = sorted[m - 1];
          sorted[m] = moving;
        }
      for (std::uint32_t k = begin; k < end; ++k) rank[sorted[k]] = k;
      for (int d = 0; d < dimension_; ++d) {
        double* __restrict out = sorted_x_[d].data();
        const double* in = x[d];
        for (std::uint32_t k = begin; k < end; ++k) out[k] = in[sorted[k]];
      }
    }
  }
}

void RoleCountInCellOrder::build(const CellGrid& grid, const std::uint8_t* role, std::uint8_t kind) {
  const std::uint32_t* sorted = grid.sorted().data();
  const std::size_t binned = grid.sorted().size();
  before_.resize(binned + 1);
  of_role_.resize(binned);
  per_chunk_.assign(static_cast<std::size_t>(omp_get_max_threads()), 0);
  std::uint32_t* before = before_.data();
  std::uint8_t* of_role = of_role_.data();
  std::uint32_t* per_chunk = per_chunk_.data();
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto T = static_cast<std::size_t>(omp_get_num_threads());
    const std::size_t chunk_first = binned * t / T, chunk_last = binned * (t + 1) / T;
    std::uint32_t count = 0;
    for (std::size_t k = chunk_first; k < chunk_last; ++k) count += of_role[k] = role[sorted[k]] == kind;
    per_chunk[t] = count;
#pragma omp barrier
    count = 0;
    for (std::size_t c = 0; c < t; ++c) count += per_chunk[c];
    for (std::size_t k = chunk_first; k < chunk_last; ++k) {
      before[k] = count;
      count += of_role[k];
    }
    if (t + 1 == T) before[binned] = count;
  }
}

std::size_t CellGrid::memory_bytes() const {
  std::size_t bytes =
      (cell_of_.capacity() + cell_start_.capacity() + sorted_.capacity() + rank_.capacity() + by_line_.capacity() +
       line_start_.capacity() + line_counts_.capacity() + line_fill_.capacity() + x_counts_.capacity()) *
      4;
  for (const auto& s : sorted_x_) bytes += s.capacity() * sizeof(double);
  return bytes;
}

MergedSums::Sum& MergedSums::sum_for(const PairOnceBlock& block, const std::array<const double*, 3>& components,
                                     double scale, const std::array<double*, 3>& target,
                                     const std::array<double*, 3>& shares) {
  if (components[0] != block.dx[0] && components[0] != block.dv[0])
    throw std::logic_error("add_antisymmetric: a merged sum's pair vector must be the block's dx or dv");
  for (std::size_t s = 0; s < used; ++s) {
    Sum& sum = sums[s];
    if (sum.components[0] == components[0] && sum.scale == scale && sum.target[0] == target[0] &&
        sum.first_passive == block.first_passive && sum.drop_passive_shares == block.drop_passive_shares)
      return sum;
  }
  if (used == sums.size()) sums.emplace_back();
  Sum& sum = sums[used++];
  sum.components = components;
  sum.scale = scale;
  sum.target = target;
  sum.shares = shares;
  sum.first_passive = block.first_passive;
  sum.drop_passive_shares = block.drop_passive_shares;
  if (sum.wi.size() < pairs) {
    sum.wi.resize(std::max(pairs, 2 * sum.wi.size()));
    sum.wj.resize(sum.wi.size());
  }
  std::fill_n(sum.wi.data(), pairs, 0.0);
  std::fill_n(sum.wj.data(), pairs, 0.0);
  return sum;
}

std::size_t SweepScratch::memory_bytes() const {
  std::size_t bytes = 0;
  for (const auto& a : per_thread) {
    bytes += (a.offsets.capacity() + a.j.capacity() + a.kept.capacity()) * 4 +
             (a.candidate_r2.capacity() + a.r2.capacity() + a.W.capacity() + a.F.capacity() + a.work.capacity()) * 8;
    for (const auto& d : a.dx) bytes += d.capacity() * 8;
    for (const auto& share : a.shares) bytes += share.capacity() * 8;
    for (const auto& values : a.at_i) bytes += values.capacity() * 8;
    for (const auto& d : a.dv) bytes += d.capacity() * 8;
    for (const auto& g : a.gathered) bytes += g.capacity() * 8;
    for (const auto& sum : a.merged.sums) bytes += (sum.wi.capacity() + sum.wj.capacity()) * 8;
  }
  bytes += (records.capacity() + share_records.capacity()) * sizeof(double) + bodies.capacity() +
           bands_finished_size * sizeof(std::uint64_t);
  return bytes;
}

namespace {

void grow(SweepScratch::Arrays& a, int dimension, std::size_t needed) {
  const std::size_t size = std::max(needed, 2 * a.j.size());
  a.j.resize(size);
  for (int d = 0; d < dimension; ++d) a.dx[d].resize(size);  // dv and the gathered fields: sized by the sweep
  a.r2.resize(size);
  a.W.resize(size);
  a.F.resize(size);
}

/// Sizes the arrays grow() sizes and work for a block's pairs and their padding
/// (pair_padding(row_groups)), whose j all hold `index`, a valid particle (a term's groups of
/// four past a row read fields there); returns the padded size.
std::size_t pad_pairs(SweepScratch::Arrays& a, int dimension, std::size_t pairs, std::uint32_t row_groups,
                      std::uint32_t index) {
  const std::size_t padded = pairs + pair_padding(row_groups);
  if (a.j.size() < padded) grow(a, dimension, padded);
  std::fill(a.j.data() + pairs, a.j.data() + padded, index);
  if (a.work.size() < padded) a.work.resize(std::max(padded, 2 * a.work.size()));
  return padded;
}

/// The candidates of one row of stencil cells: a contiguous range of the cell-sorted
/// positions.
template <int D>
struct CandidateRow {
  std::array<const double*, D> x;  ///< positions of the candidates, cell order
  const std::uint32_t* index;      ///< their particle indices
  std::uint32_t length;
  std::uint32_t self;  ///< position of particle i in the row (outside [0, length) if not in it)
  std::uint32_t index_below = UINT32_MAX;  ///< candidates of this index or more are not kept
  /// A label per candidate (in the same order), and the label of those not kept (a rigid
  /// body's, or 0 for "not of the role"); null: no candidate is left out by a label.
  const std::uint8_t* labels_in_order = nullptr;
  std::uint8_t dropped = 0;
};

/// Where keep_in_support appends pairs: the scratch arrays j, x_ij and r^2, sized beforehand.
template <int D>
struct PairOutput {
  std::array<double*, D> dx;
  double* r2;
  std::uint32_t* j;
  explicit PairOutput(SweepScratch::Arrays& a) : r2(a.r2.data()), j(a.j.data()) {
    for (int d = 0; d < D; ++d) dx[d] = a.dx[d].data();
  }
};

/// Every keep_in_support_* appends the in-support candidates of `row` at pair n of `out` (j,
/// x_ij, r^2) and returns the new pair count; the values and their order are the same for
/// all of them (no FMA contraction: -ffp-contract=off). A SIMD one stores whole registers,
/// up to its width in entries past the pairs it appends (gather_block sizes the arrays so).

#if defined(SPHLAB_HAVE_AVX512)
/// Eight candidates at a time: masked loads (nothing is read past the row), their distances
/// in SIMD registers, a mask of the kept ones, compressed in registers and stored whole.
template <int D, bool Filtered>
[[gnu::always_inline]] inline std::size_t keep_in_support_avx512(const CandidateRow<D>& row, const double* xi,
                                                                 double radius_sq, const PairOutput<D>& out,
                                                                 std::size_t n, const std::uint8_t* labels,
                                                                 std::uint8_t wanted) {
  __m512d centre[D];
  for (int d = 0; d < D; ++d) centre[d] = _mm512_set1_pd(xi[d]);
  const __m512d limit = _mm512_set1_pd(radius_sq);
  for (std::uint32_t m = 0; m < row.length; m += 8) {
    const std::uint32_t left = row.length - m;
    const auto lanes = static_cast<__mmask8>(left >= 8 ? 0xFFu : (1u << left) - 1);
    __m512d dx[D];
    for (int d = 0; d < D; ++d) dx[d] = _mm512_sub_pd(centre[d], _mm512_maskz_loadu_pd(lanes, row.x[d] + m));
    const __m256i j = _mm256_maskz_loadu_epi32(lanes, row.index + m);
    __m512d r2 = _mm512_mul_pd(dx[0], dx[0]);
    for (int d = 1; d < D; ++d) r2 = _mm512_add_pd(r2, _mm512_mul_pd(dx[d], dx[d]));
    unsigned kept = _mm512_mask_cmp_pd_mask(lanes, r2, limit, _CMP_LT_OQ) &
                    _mm256_cmplt_epu32_mask(j, _mm256_set1_epi32(static_cast<int>(row.index_below)));
    if (row.self - m < 8) kept &= ~(1u << (row.self - m));
    if (row.labels_in_order != nullptr)
      kept &= _mm_mask_cmpneq_epi8_mask(lanes, _mm_maskz_loadu_epi8(lanes, row.labels_in_order + m),
                                        _mm_set1_epi8(static_cast<char>(row.dropped)));
    if constexpr (Filtered)
      for (unsigned lane_bits = kept; lane_bits != 0; lane_bits &= lane_bits - 1) {
        const int lane = std::countr_zero(lane_bits);
        if (labels[row.index[m + lane]] != wanted) kept &= ~(1u << lane);
      }
    const auto keep = static_cast<__mmask8>(kept);
    for (int d = 0; d < D; ++d) _mm512_storeu_pd(out.dx[d] + n, _mm512_maskz_compress_pd(keep, dx[d]));
    _mm512_storeu_pd(out.r2 + n, _mm512_maskz_compress_pd(keep, r2));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.j + n), _mm256_maskz_compress_epi32(keep, j));
    n += static_cast<std::size_t>(std::popcount(kept));
  }
  return n;
}
#endif

#if defined(SPHLAB_HAVE_AVX2)
/// Left-packing permutations, one per 4-bit mask of kept lanes: for 4 doubles
/// (_mm256_permutevar8x32_ps, two 32-bit lanes each) and for 4 indices (_mm_permutevar_ps).
struct LeftPack {
  std::array<std::array<std::int32_t, 8>, 16> doubles{};
  std::array<std::array<std::int32_t, 4>, 16> indices{};
};

constexpr LeftPack make_left_pack() {
  LeftPack t;
  for (int mask = 0; mask < 16; ++mask)
    for (int lane = 0, out = 0; lane < 4; ++lane)
      if (mask & (1 << lane)) {
        t.doubles[mask][2 * out] = 2 * lane;
        t.doubles[mask][2 * out + 1] = 2 * lane + 1;
        t.indices[mask][out++] = lane;
      }
  return t;
}

alignas(32) constexpr LeftPack kLeftPack = make_left_pack();

inline __m256d left_pack(__m256d values, __m256i permutation) {
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(values), permutation));
}

/// Four candidates at a time: their distances in SIMD registers, a mask of the kept ones,
/// left-packed by a permutation and stored whole.
template <int D, bool Filtered>
[[gnu::always_inline]] inline std::size_t keep_in_support_avx2(const CandidateRow<D>& row, const double* xi,
                                                               double radius_sq, const PairOutput<D>& out,
                                                               std::size_t n, const std::uint8_t* labels,
                                                               std::uint8_t wanted) {
  __m256d centre[D];
  for (int d = 0; d < D; ++d) centre[d] = _mm256_set1_pd(xi[d]);
  const __m256d limit = _mm256_set1_pd(radius_sq);
  const auto* index = reinterpret_cast<const int*>(row.index);
  for (std::uint32_t m = 0; m < row.length; m += 4) {
    const std::uint32_t left = row.length - m;
    __m256d dx[D];
    __m128i j;
    if (left >= 4) {
      for (int d = 0; d < D; ++d) dx[d] = _mm256_sub_pd(centre[d], _mm256_loadu_pd(row.x[d] + m));
      j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(index + m));
    } else {  // the row's last 1-3 candidates: masked loads read nothing past them
      const __m256i lanes = _mm256_cmpgt_epi64(_mm256_set1_epi64x(left), _mm256_setr_epi64x(0, 1, 2, 3));
      for (int d = 0; d < D; ++d) dx[d] = _mm256_sub_pd(centre[d], _mm256_maskload_pd(row.x[d] + m, lanes));
      j = _mm_maskload_epi32(index + m,
                             _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(left)), _mm_setr_epi32(0, 1, 2, 3)));
    }
    __m256d r2 = _mm256_mul_pd(dx[0], dx[0]);
    for (int d = 1; d < D; ++d) r2 = _mm256_add_pd(r2, _mm256_mul_pd(dx[d], dx[d]));
    const __m128i sign = _mm_set1_epi32(INT32_MIN);  // j < index_below unsigned, compared as signed
    const __m128i below =
        _mm_cmpgt_epi32(_mm_xor_si128(_mm_set1_epi32(static_cast<int>(row.index_below)), sign), _mm_xor_si128(j, sign));
    auto kept = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(r2, limit, _CMP_LT_OQ))) &
                static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(below)));
    if (left < 4) kept &= (1u << left) - 1;
    if (row.self - m < 4) kept &= ~(1u << (row.self - m));
    if (row.labels_in_order != nullptr) {  // the labels of the group's (up to) four candidates, widened to 32 bits
      std::int32_t labels4 = 0;
      std::memcpy(&labels4, row.labels_in_order + m, std::min<std::uint32_t>(left, 4));
      const __m128i same = _mm_cmpeq_epi32(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(labels4)), _mm_set1_epi32(row.dropped));
      kept &= ~static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(same)));
    }
    if constexpr (Filtered)
      for (unsigned lanes = kept; lanes != 0; lanes &= lanes - 1) {
        const int lane = std::countr_zero(lanes);
        if (labels[row.index[m + lane]] != wanted) kept &= ~(1u << lane);
      }
    const __m256i permutation = _mm256_load_si256(reinterpret_cast<const __m256i*>(kLeftPack.doubles[kept].data()));
    for (int d = 0; d < D; ++d) _mm256_storeu_pd(out.dx[d] + n, left_pack(dx[d], permutation));
    _mm256_storeu_pd(out.r2 + n, left_pack(r2, permutation));
    const __m128i lanes = _mm_load_si128(reinterpret_cast<const __m128i*>(kLeftPack.indices[kept].data()));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.j + n),
                     _mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps(j), lanes)));
    n += static_cast<std::size_t>(std::popcount(kept));
  }
  return n;
}
#endif

/// One candidate at a time (any CPU): their distances in a loop that vectorises, a
/// branch-free compaction, then x_ij of the kept ones.
template <int D, bool Filtered>
std::size_t keep_in_support_scalar(const CandidateRow<D>& row, const double* xi, double radius_sq,
                                   SweepScratch::Arrays& a, const PairOutput<D>& out, std::size_t n,
                                   const std::uint8_t* labels, std::uint8_t wanted) {
  if (row.length > a.candidate_r2.size()) a.candidate_r2.resize(2 * row.length);
  if (a.kept.size() < a.j.size()) a.kept.resize(a.j.size());
  double* r2_row = a.candidate_r2.data();
  for (std::uint32_t m = 0; m < row.length; ++m) {
    double r2 = 0;
    for (int d = 0; d < D; ++d) {
      const double dx = xi[d] - row.x[d][m];
      r2 += dx * dx;
    }
    r2_row[m] = r2;
  }
  const std::size_t row_first = n;
  std::uint32_t* kept = a.kept.data();
  for (std::uint32_t m = 0; m < row.length; ++m) {  // every candidate is written, only those kept advance n
    kept[n] = m;
    out.r2[n] = r2_row[m];
    bool keep = (r2_row[m] < radius_sq) & (m != row.self) & (row.index[m] < row.index_below);
    if (row.labels_in_order != nullptr) keep &= row.labels_in_order[m] != row.dropped;
    if constexpr (Filtered) keep &= labels[row.index[m]] == wanted;
    n += keep;
  }
  for (std::size_t p = row_first; p < n; ++p) {
    const std::uint32_t m = kept[p];
    out.j[p] = row.index[m];
    for (int d = 0; d < D; ++d) out.dx[d][p] = xi[d] - row.x[d][m];
  }
  return n;
}

/// Lanes: 1 (scalar) or the width of a SIMD compaction of this build (available_compaction_lanes()).
/// Inlined, as the SIMD ones, into each of the three gathers that call it (out of line, each
/// row's candidates cost a call); the scalar fallback stays a call.
template <int D, bool Filtered, int Lanes>
[[gnu::always_inline]] inline std::size_t keep_in_support(const CandidateRow<D>& row, const double* xi,
                                                          double radius_sq, SweepScratch::Arrays& a,
                                                          const PairOutput<D>& out, std::size_t n,
                                                          const std::uint8_t* labels, std::uint8_t wanted) {
#if defined(SPHLAB_HAVE_AVX512)
  if constexpr (Lanes == 8) return keep_in_support_avx512<D, Filtered>(row, xi, radius_sq, out, n, labels, wanted);
#endif
#if defined(SPHLAB_HAVE_AVX2)
  if constexpr (Lanes == 4) return keep_in_support_avx2<D, Filtered>(row, xi, radius_sq, out, n, labels, wanted);
#endif
  return keep_in_support_scalar<D, Filtered>(row, xi, radius_sq, a, out, n, labels, wanted);
}

/// The most rows of stencil cells of a particle: 2 reach + 1 in 2D, their square in 3D.
template <int D>
constexpr std::size_t kMaxStencilRows = (2 * CellGrid::kMaxSubdivisions + 1) *
                                        (D == 3 ? 2 * CellGrid::kMaxSubdivisions + 1 : 1);

/// The grid's cell order as raw pointers, loaded once per block (the scratch arrays' stores
/// would otherwise make the compiler reload them for every row).
template <int D>
struct CellOrder {
  const std::uint32_t* sorted;     ///< particle indices in cell order
  std::array<const double*, D> x;  ///< their positions
  explicit CellOrder(const CellGrid& grid) : sorted(grid.sorted().data()) {
    for (int d = 0; d < D; ++d) x[d] = grid.sorted_position(d);
  }
};

/// A cell's coordinates and the first and last cell along x of its stencil rows (within the
/// grid): three integer divisions, so the gathers ask once per cell, not once per particle.
struct StencilCell {
  int cx, cy, cz, x_lo, x_hi;
};
inline StencilCell stencil_of(const CellGrid& grid, std::uint32_t cell) {
  const int nx = grid.cells(0), ny = grid.cells(1), reach = grid.reach();
  const int cx = static_cast<int>(cell % nx), cy = static_cast<int>(cell / nx % ny),
            cz = static_cast<int>(cell / nx / ny);
  return {cx, cy, cz, std::max(cx - reach, 0), std::min(cx + reach, nx - 1)};
}

/// Appends the in-support candidates of the rows [row_begin[r], row_end[r]) of the cell order
/// (`candidates` in all) at pair n of `a`, grown for them first; `self`, the position of
/// particle i (at xi) in the cell order, is never kept, nor are candidates of index
/// `index_below` or more, nor, with `labels_in_order` (one per position of the cell order),
/// those labelled `dropped`. Returns the new pair count. Inlined into all three gathers: out of
/// line (GCC's choice for a function called from two), the 3D sweep ran 7-9 % slower.
template <int D, bool Filtered, int Lanes>
[[gnu::always_inline]] inline std::size_t keep_rows_in_support(
    const CellOrder<D>& order, std::span<const std::uint32_t> row_begin, std::span<const std::uint32_t> row_end,
    std::size_t candidates, const double* xi, std::uint32_t self, double radius_sq, SweepScratch::Arrays& a,
    std::size_t n, const std::uint8_t* labels, std::uint8_t wanted, std::uint32_t index_below = UINT32_MAX,
    const std::uint8_t* labels_in_order = nullptr, std::uint8_t dropped = 0) {
  const std::size_t needed = n + candidates + std::max<std::size_t>(kPairPadding, Lanes);
  if (needed > a.j.size()) grow(a, D, needed);
  const PairOutput<D> out(a);
  for (std::size_t r = 0; r < row_begin.size(); ++r) {
    CandidateRow<D> row;
    for (int d = 0; d < D; ++d) row.x[d] = order.x[d] + row_begin[r];
    row.index = order.sorted + row_begin[r];
    row.length = row_end[r] - row_begin[r];
    row.self = self - row_begin[r];  // wraps past the row when i is not in it
    row.index_below = index_below;
    if (labels_in_order != nullptr) {
      row.labels_in_order = labels_in_order + row_begin[r];
      row.dropped = dropped;
    }
    n = keep_in_support<D, Filtered, Lanes>(row, xi, radius_sq, a, out, n, labels, wanted);
  }
  return n;
}

template <int D, int Lanes>
std::size_t gather_near_with(const CellGrid& grid, const double* point, double radius_sq, SweepScratch::Arrays& a,
                             const RoleCountInCellOrder* only) {
  const CellOrder<D> order(grid);
  std::array<std::uint32_t, kMaxStencilRows<D>> row_begin, row_end;
  std::size_t rows = 0, candidates = 0;
  grid.for_each_candidate_row(point, [&](std::uint32_t begin, std::uint32_t end) {
    if (only != nullptr && !only->any(begin, end)) return;
    row_begin[rows] = begin;
    row_end[rows++] = end;
    candidates += end - begin;
  });
  // No candidate is the point itself: its position in the cell order is past every row.
  return keep_rows_in_support<D, false, Lanes>(order, {row_begin.data(), rows}, {row_end.data(), rows}, candidates,
                                               point, UINT32_MAX, radius_sq, a, 0, nullptr, 0, UINT32_MAX,
                                               only != nullptr ? only->of_role() : nullptr, 0);
}

/// The rigid body (a nonzero rigid_body label) of every candidate in the rows [row_begin[r],
/// row_end[r]) of the cell order, if they are all of one; else 0. A particle of that body whose
/// stencil lies within these rows has no neighbour to keep, and its search is skipped (the
/// inside of a wall, away from the fluid).
inline std::uint8_t single_rigid_body(const std::uint32_t* sorted, const std::uint8_t* rigid_body,
                                      std::span<const std::uint32_t> row_begin,
                                      std::span<const std::uint32_t> row_end) {
  std::uint8_t body = 0;
  for (std::size_t r = 0; r < row_begin.size(); ++r)
    for (std::uint32_t k = row_begin[r]; k < row_end[r]; ++k) {
      const std::uint8_t label = rigid_body[sorted[k]];
      if (label == 0 || (body != 0 && label != body)) return 0;
      body = label;
    }
  return body;
}

/// Gathers the neighbours of particles [first, last) into `a`; returns the pair count. When
/// Filtered, only neighbours j with labels[j] == wanted are kept. With rigid_body, a particle
/// with a nonzero label keeps no neighbour of its own label (sweep_pairs); bodies: the same
/// labels in the cell order (bodies_in_cell_order).
template <int D, bool Filtered, int Lanes>
std::size_t gather_block(const CellGrid& grid, const std::array<const double*, 3>& x, std::size_t first,
                         std::size_t last, double radius_sq, SweepScratch::Arrays& a, const std::uint8_t* labels,
                         std::uint8_t wanted, const std::uint8_t* rigid_body, const std::uint8_t* bodies) {
  const std::uint32_t* start = grid.cell_start().data();
  const CellOrder<D> order(grid);
  const int nx = grid.cells(0), ny = grid.cells(1), nz = grid.cells(2), reach = grid.reach();
  a.offsets.resize(last - first + 1);
  a.offsets[0] = 0;
  std::size_t n = 0;
  // The rows of stencil cells first, so that the arrays grow (and their pointers are loaded)
  // once per particle, not once per row; kept while the particles are of one cell (after a
  // reordering by cell, most of a cell's particles come one after another).
  std::array<std::uint32_t, kMaxStencilRows<D>> row_begin, row_end;
  std::size_t rows = 0, candidates = 0;
  std::uint32_t current_cell = UINT32_MAX;
  int stencil_body = -1;  // single_rigid_body of the current cell's stencil, -1 until asked
  for (std::size_t i = first; i < last; ++i) {
    const std::uint32_t cell = grid.cell_of(i);
    if (cell != current_cell) {
      current_cell = cell;
      stencil_body = -1;
      const StencilCell c = stencil_of(grid, cell);
      const int cy = c.cy, cz = c.cz, x_lo = c.x_lo, x_hi = c.x_hi;
      rows = 0;
      candidates = 0;
      for (int z = (D == 3 ? std::max(cz - reach, 0) : 0); z <= (D == 3 ? std::min(cz + reach, nz - 1) : 0); ++z)
        for (int y = std::max(cy - reach, 0); y <= std::min(cy + reach, ny - 1); ++y, ++rows) {
          const std::size_t cells_before = (static_cast<std::size_t>(z) * ny + y) * nx;
          row_begin[rows] = start[cells_before + x_lo];
          row_end[rows] = start[cells_before + x_hi + 1];
          candidates += row_end[rows] - row_begin[rows];
        }
    }
    if (rigid_body != nullptr && rigid_body[i] != 0) {
      if (stencil_body < 0)
        stencil_body = single_rigid_body(order.sorted, rigid_body, {row_begin.data(), rows}, {row_end.data(), rows});
      if (stencil_body == rigid_body[i]) {  // every candidate is of i's body
        a.offsets[i - first + 1] = static_cast<std::uint32_t>(n);
        ++a.searches_skipped;
        continue;
      }
    }
    double xi[3];
    for (int d = 0; d < D; ++d) xi[d] = x[d][i];
    const std::uint8_t body = rigid_body != nullptr ? rigid_body[i] : 0;
    n = keep_rows_in_support<D, Filtered, Lanes>(order, {row_begin.data(), rows}, {row_end.data(), rows}, candidates,
                                                 xi, grid.rank_of(i), radius_sq, a, n, labels, wanted, UINT32_MAX,
                                                 body != 0 ? bodies : nullptr, body);
    a.offsets[i - first + 1] = static_cast<std::uint32_t>(n);
  }
  return n;
}

/// Gathers the pairs of the particles at positions [first, last) of the cell order with the
/// candidates after them (sweep_pairs_once's half stencil) into `a`; returns the pair count.
/// Pairs of two passive particles (indices from first_passive on) are dropped, and with
/// rigid_body those of two particles with one nonzero label.
template <int D, int Lanes>
std::size_t gather_forward_block(const CellGrid& grid, std::uint32_t first, std::uint32_t last, double radius_sq,
                                 std::size_t first_passive, const std::uint8_t* rigid_body, const std::uint8_t* bodies,
                                 SweepScratch::Arrays& a) {
  const std::uint32_t* start = grid.cell_start().data();
  const CellOrder<D> order(grid);
  const std::uint32_t* sorted = order.sorted;
  const int nx = grid.cells(0), ny = grid.cells(1), nz = grid.cells(2), reach = grid.reach();
  a.offsets.resize(last - first + 1);
  a.offsets[0] = 0;
  std::size_t n = 0;
  // The stencil rows of the current cell (the particles of a cell come one after another):
  // the rest of i's row of cells, then the rows after it: in its plane (3D) the next rows
  // along y, then the next planes' rows.
  std::array<std::uint32_t, kMaxStencilRows<D>> row_begin, row_end;
  std::size_t rows = 0, later_candidates = 0;  // later: in the rows after i's
  std::uint32_t current_cell = UINT32_MAX, cell_first = 0;  // the current cell's first position
  int stencil_body = -1;  // single_rigid_body of the current cell's half stencil, -1 until asked
  for (std::uint32_t k = first; k < last; ++k) {
    const std::uint32_t i = sorted[k], cell = grid.cell_of(i);
    if (cell != current_cell) {
      current_cell = cell;
      stencil_body = -1;
      const StencilCell c = stencil_of(grid, cell);
      const int cy = c.cy, cz = c.cz, x_lo = c.x_lo, x_hi = c.x_hi;
      rows = 0;
      later_candidates = 0;
      const auto add_row = [&](int y, int z) {
        const std::size_t cells_before = (static_cast<std::size_t>(z) * ny + y) * nx;
        row_begin[rows] = start[cells_before + x_lo];
        row_end[rows] = start[cells_before + x_hi + 1];
        if (rows > 0) later_candidates += row_end[rows] - row_begin[rows];
        ++rows;
      };
      add_row(cy, cz);
      for (int y = cy + 1; y <= std::min(cy + reach, ny - 1); ++y) add_row(y, cz);
      if constexpr (D == 3)
        for (int z = cz + 1; z <= std::min(cz + reach, nz - 1); ++z)
          for (int y = std::max(cy - reach, 0); y <= std::min(cy + reach, ny - 1); ++y) add_row(y, z);
      cell_first = start[current_cell];
    }
    if (rigid_body != nullptr && rigid_body[i] != 0) {
      if (stencil_body < 0) {  // from the cell's first particle: every half stencil of the cell's particles
        row_begin[0] = cell_first;
        stencil_body = single_rigid_body(sorted, rigid_body, {row_begin.data(), rows}, {row_end.data(), rows});
      }
      if (stencil_body == rigid_body[i]) {  // every candidate is of i's body
        a.offsets[k - first + 1] = static_cast<std::uint32_t>(n);
        ++a.searches_skipped;
        continue;
      }
    }
    row_begin[0] = k + 1;  // i's row from the particle after i (the row starts at or before i)
    const std::size_t candidates = later_candidates + (row_end[0] - row_begin[0]);
    double xi[3];
    for (int d = 0; d < D; ++d) xi[d] = order.x[d][k];
    // i is in none of the rows (they start after it): its position k never matches. Pairs of
    // two passive particles are nobody's: a passive i keeps the j before first_passive only;
    // those of one rigid body add nothing.
    const auto index_below = i >= first_passive ? static_cast<std::uint32_t>(first_passive) : UINT32_MAX;
    const std::uint8_t body = rigid_body != nullptr ? rigid_body[i] : 0;
    n = keep_rows_in_support<D, false, Lanes>(order, {row_begin.data(), rows}, {row_end.data(), rows}, candidates, xi,
                                              k, radius_sq, a, n, nullptr, 0, index_below, body != 0 ? bodies : nullptr,
                                              body);
    a.offsets[k - first + 1] = static_cast<std::uint32_t>(n);
  }
  return n;
}

/// The rows of a block of either sweep for the gathers: row b is particle first + b (a
/// PairBlock) or particles[b] (a PairOnceBlock), its pairs [offsets[b], offsets[b + 1]).
struct BlockRows {
  std::size_t count = 0, first = 0;
  const std::uint32_t* particles = nullptr;
  const std::uint32_t* offsets = nullptr;
  const std::uint32_t* j = nullptr;
  std::size_t particle(std::size_t b) const { return particles != nullptr ? particles[b] : first + b; }
  std::uint32_t pairs() const { return offsets[count]; }
};
BlockRows rows_of(const PairBlock& block) {
  return {block.last - block.first, block.first, nullptr, block.offsets, block.j};
}
BlockRows rows_of(const PairOnceBlock& block) { return {block.count, 0, block.particles, block.offsets, block.j}; }

/// targets[s][k] = sources[s][j[k]] for the pairs [0, pairs) of S fields, in one loop: j[k]
/// loaded once for all of them, every pointer in a register.
template <std::size_t S>
void gather_fields(const std::uint32_t* __restrict j, std::uint32_t pairs, const double* const* sources,
                   double* const* targets) {
  std::array<const double*, S> in;
  std::array<double*, S> out;
  for (std::size_t s = 0; s < S; ++s) {
    in[s] = sources[s];
    out[s] = targets[s];
  }
#pragma GCC unroll 2
  for (std::uint32_t k = 0; k < pairs; ++k) {
    const std::uint32_t jk = j[k];
    for (std::size_t s = 0; s < S; ++s) out[s][k] = in[s][jk];
  }
}

/// gather_fields for 1 to 6 fields.
constexpr std::array kGatherFields{gather_fields<1>, gather_fields<2>, gather_fields<3>,
                                   gather_fields<4>, gather_fields<5>, gather_fields<6>};

/// Sizes the block's per-pair value arrays for `padded` entries (its pairs and their
/// padding) and lists where each value goes in a.value_targets: with relative_velocity,
/// v_ij's D components first, then the gathered fields (the order of the records,
/// build_records). Returns the v_ij arrays (null without).
std::array<double*, 3> size_value_arrays(SweepScratch::Arrays& a, int dimension, bool relative_velocity,
                                         std::size_t fields, std::size_t padded) {
  const auto fit = [padded](ScratchArray<double>& array) {
    if (array.size() < padded) array.resize(std::max(padded, 2 * array.size()));
    return array.data();
  };
  std::array<double*, 3> dv{};
  ScratchArray<double*>& targets = a.value_targets;
  targets.clear();
  if (relative_velocity)
    for (int d = 0; d < dimension; ++d) targets.push_back(dv[d] = fit(a.dv[d]));
  for (std::size_t s = 0; s < fields; ++s) targets.push_back(fit(a.gathered[s]));
  return dv;
}

/// Per pair k of the block, field by field: values[s][k] = fields[s][j[k]] (up to 6 fields
/// per loop), and with `relative_velocity` dv[d][k] = v_i - v_j.
template <int D>
void gather_values(const std::array<const double*, 3>& v, bool relative_velocity, std::span<const double* const> fields,
                   const BlockRows& block, double* const* values, const std::array<double*, 3>& dv) {
  const std::uint32_t pairs = block.pairs();
  const std::uint32_t* __restrict j = block.j;
  for (std::size_t s = 0; s < fields.size(); s += kGatherFields.size()) {
    const double* const* sources = fields.data() + s;
    double* const* targets = values + s;
    kGatherFields[std::min<std::size_t>(fields.size() - s, kGatherFields.size()) - 1](j, pairs, sources, targets);
  }
  if (!relative_velocity) return;
  std::array<double*, D> target;
  for (int d = 0; d < D; ++d) target[d] = dv[d];
  for (std::size_t b = 0; b < block.count; ++b) {
    const std::size_t i = block.particle(b);
    std::array<double, D> vi;
    for (int d = 0; d < D; ++d) vi[d] = v[d][i];
    const std::uint32_t k_end = block.offsets[b + 1];
#pragma GCC unroll 2
    for (std::uint32_t k = block.offsets[b]; k < k_end; ++k) {
      const std::uint32_t jk = j[k];
      for (int d = 0; d < D; ++d) target[d][k] = vi[d] - v[d][jk];
    }
  }
}

/// Doubles per record of `values` values (build_records), 0 when the sweep gathers field by
/// field: more than 8 values, none, or a build without AVX2.
std::size_t record_width(std::size_t values, bool enabled) {
#if defined(SPHLAB_HAVE_AVX2)
  if (enabled && values > 0 && values <= 8) return values <= 4 ? 4 : 8;
#endif
  (void)values;
  (void)enabled;
  return 0;
}

/// Grows `records` to at least `size` entries (zero where it grows), never shrinking it: the
/// sweeps of one step ask for other sizes (per particle and each pair once, or another count of
/// shared fields), and a vector shrunk and grown again zero-fills what it regrows. The
/// entries past `size` keep what they hold.
void grow_records(ScratchArray<double>& records, std::size_t size) {
  if (records.size() < size) records.resize(size);
}

/// records[i * width + c] = value c of particle i for every binned particle (v_i's
/// components first, then the fields; zero past them), unless width is 0, and with `sums`
/// the records of sums[i * sums_width, (i + 1) * sums_width) zeroed (sweep_pairs_once's j
/// shares; zeroed here, not after the sweep before, so that they are in cache when the sweep
/// adds to them: docs/benchmarks.md, "Threads that read what they wrote"): the
/// persistent particles [0, persistent) and the halos [persistent, binned) each split over
/// the team as a static loop (called by every thread of a parallel region; returns after the
/// team's barrier).
void build_records(double* records, std::size_t width, std::size_t persistent, std::size_t binned,
                   std::span<const double* const> velocity, std::span<const double* const> fields,
                   double* sums = nullptr, std::size_t sums_width = 0) {
  // Runs of kRun particles: the sums of a run zeroed in one call (one memset per particle was
  // 1.2 % of the Taylor-Green delta+ run's time).
  constexpr std::size_t kRun = 64;
  const auto write_run = [&](std::size_t begin, std::size_t end) {
    if (sums != nullptr) std::fill(sums + begin * sums_width, sums + end * sums_width, 0.0);
    if (width == 0) return;
    for (std::size_t i = begin; i < end; ++i) {
      double* record = records + i * width;
      std::size_t c = 0;
      for (const double* component : velocity) record[c++] = component[i];
      for (const double* field : fields) record[c++] = field[i];
      for (; c < width; ++c) record[c] = 0;
    }
  };
  // Split as the other loops over the persistent particles split (to a run), so that each
  // thread's rows stay in its cache (with the halos in one loop, a third of the 3D case's rows
  // moved).
  const std::size_t halos = binned - persistent;
#pragma omp for schedule(static) nowait
  for (std::size_t r = 0; r < (persistent + kRun - 1) / kRun; ++r)
    write_run(r * kRun, std::min(persistent, (r + 1) * kRun));
#pragma omp for schedule(static)
  for (std::size_t r = 0; r < (halos + kRun - 1) / kRun; ++r)
    write_run(persistent + r * kRun, persistent + std::min(halos, (r + 1) * kRun));
}

#if defined(SPHLAB_HAVE_AVX2)
/// A 4 x 4 block of doubles in four registers, transposed: out[c][r] = in[r][c].
inline void transpose_lanes(const __m256d in[4], __m256d out[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(in[0], in[1]), t1 = _mm256_unpackhi_pd(in[0], in[1]);
  const __m256d t2 = _mm256_unpacklo_pd(in[2], in[3]), t3 = _mm256_unpackhi_pd(in[2], in[3]);
  out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// Doubles [4 quad, 4 quad + 4) of the records of the pairs' neighbours j[0..3], transposed:
/// out[c][lane] = record(j[lane])[4 quad + c].
inline void transpose_records(const double* records, std::size_t width, const std::uint32_t* j, std::size_t quad,
                              __m256d out[4]) {
  const double* base = records + 4 * quad;
  const __m256d in[4] = {_mm256_load_pd(base + j[0] * width), _mm256_load_pd(base + j[1] * width),
                         _mm256_load_pd(base + j[2] * width), _mm256_load_pd(base + j[3] * width)};
  transpose_lanes(in, out);
}

/// gather_values from the records (one record of 4 or 8 doubles per particle: with
/// Velocity, v_j first, then the fields; Values of them): per particle i, its pairs in
/// groups of four transposed from four records, v_ij = v_i - v_j. A group that runs past the
/// particle's pairs writes entries the next particle (or the padding) then holds. With AtRows,
/// also at_i[c][k] = field c at i for each pair (sweep_pairs_once's PairOnceBlock::at_rows).
template <int D, bool Velocity, std::size_t Values, bool AtRows>
void gather_records(const double* records, const std::array<const double*, 3>& v, const BlockRows& block,
                    double* const* targets, double* const* at_i) {
  constexpr std::size_t width = Values <= 4 ? 4 : 8, velocities = Velocity ? D : 0;
  std::array<double*, Values> out;
  for (std::size_t c = 0; c < Values; ++c) out[c] = targets[c];
  for (std::size_t b = 0; b < block.count; ++b) {
    const std::size_t i = block.particle(b);
    __m256d vi[D] = {};
    if constexpr (Velocity)
      for (int d = 0; d < D; ++d) vi[d] = _mm256_set1_pd(v[d][i]);
    __m256d own[Values] = {};  // i's fields (AtRows)
    if constexpr (AtRows)
      for (std::size_t c = velocities; c < Values; ++c) own[c] = _mm256_broadcast_sd(records + i * width + c);
    const std::uint32_t k_end = block.offsets[b + 1];
    for (std::uint32_t k = block.offsets[b]; k < k_end; k += 4) {
      __m256d q[4];
      transpose_records(records, width, block.j + k, 0, q);
      for (std::size_t c = 0; c < 4 && c < Values; ++c)
        _mm256_storeu_pd(out[c] + k, Velocity && c < D ? _mm256_sub_pd(vi[c], q[c]) : q[c]);
      if constexpr (width == 8) {
        transpose_records(records, width, block.j + k, 1, q);
        for (std::size_t c = 4; c < Values; ++c) _mm256_storeu_pd(out[c] + k, q[c - 4]);
      }
      if constexpr (AtRows)
        for (std::size_t c = velocities; c < Values; ++c) _mm256_storeu_pd(at_i[c - velocities] + k, own[c]);
    }
  }
}

using GatherRecords = void (*)(const double*, const std::array<const double*, 3>&, const BlockRows&, double* const*,
                               double* const*);

template <int D, bool Velocity, bool AtRows, std::size_t... Values>
constexpr std::array<GatherRecords, sizeof...(Values)> gather_records_table(std::index_sequence<Values...>) {
  return {gather_records<D, Velocity, Values + 1, AtRows>...};
}

/// gather_records for 1 to 8 values, by dimension, velocity and whether i's values are
/// written per pair too.
GatherRecords select_gather_records(int dimension, bool velocity, std::size_t values, bool at_rows) {
  using Table = std::array<GatherRecords, 8>;
  const auto tables = [](auto dim, auto rows) {
    constexpr int D = decltype(dim)::value;
    constexpr bool R = decltype(rows)::value;
    return std::array<Table, 2>{gather_records_table<D, false, R>(std::make_index_sequence<8>{}),
                                gather_records_table<D, true, R>(std::make_index_sequence<8>{})};
  };
  static const std::array<std::array<std::array<Table, 2>, 2>, 2> kTable{
      {{tables(std::integral_constant<int, 2>{}, std::false_type{}),
        tables(std::integral_constant<int, 2>{}, std::true_type{})},
       {tables(std::integral_constant<int, 3>{}, std::false_type{}),
        tables(std::integral_constant<int, 3>{}, std::true_type{})}}};
  return kTable[dimension == 3][at_rows][velocity][values - 1];
}
#endif

/// Per pair k of [0, pairs), record(j[k])[s] += shares[s][k] for the S fields' shares, pair
/// after pair (records of `width` doubles): sweep_pairs_once's j shares. Leaves the shares
/// zero up to whole groups of four pairs (what the terms write), ready for the next block.
/// With AVX2, four pairs at a time, their shares transposed into four records' rows in
/// registers.
template <std::size_t S>
void scatter_shares(const std::uint32_t* __restrict j, std::uint32_t pairs, double* const* shares, double* records,
                    std::size_t width) {
  std::uint32_t k = 0;
#if defined(SPHLAB_HAVE_AVX2)
  constexpr std::size_t kQuads = (S + 3) / 4;
  for (; k < pairs; k += 4) {
    __m256d lanes[4 * kQuads];
    for (std::size_t s = 0; s < 4 * kQuads; ++s) {
      lanes[s] = s < S ? _mm256_loadu_pd(shares[s] + k) : _mm256_setzero_pd();
      if (s < S) _mm256_storeu_pd(shares[s] + k, _mm256_setzero_pd());
    }
    __m256d rows[kQuads][4];
    for (std::size_t q = 0; q < kQuads; ++q) transpose_lanes(lanes + 4 * q, rows[q]);
    const std::uint32_t group = std::min<std::uint32_t>(4, pairs - k);
    for (std::uint32_t lane = 0; lane < group; ++lane) {  // in pair order: the same j twice adds up
      double* record = records + std::size_t{j[k + lane]} * width;
      for (std::size_t q = 0; q < kQuads; ++q)
        _mm256_store_pd(record + 4 * q, _mm256_add_pd(_mm256_load_pd(record + 4 * q), rows[q][lane]));
    }
  }
#endif
  for (; k < pairs; ++k) {
    double* record = records + std::size_t{j[k]} * width;
    for (std::size_t s = 0; s < S; ++s) {
      record[s] += shares[s][k];
      shares[s][k] = 0;
    }
  }
  for (; k < ((pairs + 3) & ~3u); ++k)
    for (std::size_t s = 0; s < S; ++s) shares[s][k] = 0;
}

/// scatter_shares for 1 to kMaxSharedFields fields.
template <std::size_t... S>
constexpr auto scatter_shares_table(std::index_sequence<S...>) {
  return std::array{scatter_shares<S + 1>...};
}
constexpr auto kScatterShares = scatter_shares_table(std::make_index_sequence<kMaxSharedFields>{});

/// Per row b of the block and pair k of it, values[s][k] = fields[s][particle of row b] for
/// the S fields, in groups of four from the row's first pair (a group past the row's end
/// writes entries of the next row, filled after it, or the padding).
template <std::size_t S>
void fill_rows(const double* const* fields, const BlockRows& block, double* const* values) {
  for (std::size_t b = 0; b < block.count; ++b) {
    const std::uint32_t begin = block.offsets[b], groups_end = begin + ((block.offsets[b + 1] - begin + 3) & ~3u);
    for (std::size_t s = 0; s < S; ++s) {
      const double value = fields[s][block.particle(b)];
      double* __restrict out = values[s];
#pragma omp simd
      for (std::uint32_t k = begin; k < groups_end; ++k) out[k] = value;
    }
  }
}

/// fill_rows for 1 to 8 fields.
constexpr std::array kFillRows{fill_rows<1>, fill_rows<2>, fill_rows<3>, fill_rows<4>,
                               fill_rows<5>, fill_rows<6>, fill_rows<7>, fill_rows<8>};

/// The values a block's pairs read, into a.value_targets (as size_value_arrays lists them):
/// v_ij and the gathered fields at j, and with at_i the fields at each pair's row particle
/// too; from the records where the sweep built them (width > 0), else field by field.
void gather_pair_values(const BlockRows& rows, int dimension, const std::array<const double*, 3>& v,
                        bool relative_velocity, std::span<const double* const> fields, const double* records,
                        std::size_t width, SweepScratch::Arrays& a, const std::array<double*, 3>& dv,
                        double* const* at_i) {
  const std::size_t velocities = relative_velocity ? static_cast<std::size_t>(dimension) : 0;
#if defined(SPHLAB_HAVE_AVX2)
  if (width > 0) {
    select_gather_records(dimension, relative_velocity, velocities + fields.size(), at_i != nullptr)(
        records, v, rows, a.value_targets.data(), at_i);
    return;
  }
#endif
  (void)records;
  (void)width;
  double* const* fields_out = a.value_targets.data() + velocities;
  if (dimension == 2)
    gather_values<2>(v, relative_velocity, fields, rows, fields_out, dv);
  else
    gather_values<3>(v, relative_velocity, fields, rows, fields_out, dv);
  if (at_i != nullptr)
    for (std::size_t f = 0; f < fields.size(); f += kFillRows.size())
      kFillRows[std::min(fields.size() - f, kFillRows.size()) - 1](fields.data() + f, rows, at_i + f);
}

using GatherBlock = std::size_t (*)(const CellGrid&, const std::array<const double*, 3>&, std::size_t, std::size_t,
                                    double, SweepScratch::Arrays&, const std::uint8_t*, std::uint8_t,
                                    const std::uint8_t*, const std::uint8_t*);

/// rigid_body's labels (one per particle) in the grid's cell order, in scratch.bodies, so that
/// the compactions read a row's candidates' labels contiguously; null without rigid_body.
const std::uint8_t* bodies_in_cell_order(const CellGrid& grid, const std::uint8_t* rigid_body, SweepScratch& scratch) {
  if (rigid_body == nullptr) return nullptr;
  const std::uint32_t* sorted = grid.sorted().data();
  const auto binned = static_cast<std::ptrdiff_t>(grid.sorted().size());
  scratch.bodies.resize(static_cast<std::size_t>(binned));
  std::uint8_t* bodies = scratch.bodies.data();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < binned; ++k) bodies[k] = rigid_body[sorted[k]];
  return bodies;
}

template <int Lanes>
GatherBlock gather_block_for(int dimension, bool filtered) {
  if (dimension == 2) return filtered ? gather_block<2, true, Lanes> : gather_block<2, false, Lanes>;
  return filtered ? gather_block<3, true, Lanes> : gather_block<3, false, Lanes>;
}

GatherBlock select_gather_block(int dimension, bool filtered, int lanes) {
  switch (lanes) {
#if defined(SPHLAB_HAVE_AVX512)
    case 8:
      return gather_block_for<8>(dimension, filtered);
#endif
#if defined(SPHLAB_HAVE_AVX2)
    case 4:
      return gather_block_for<4>(dimension, filtered);
#endif
    case 1:
      return gather_block_for<1>(dimension, filtered);
    default:
      throw std::invalid_argument("SweepScratch::compaction_lanes = " + std::to_string(lanes) +
                                  ": not a compaction of this build (see available_compaction_lanes())");
  }
}

/// What a sweep's on_block threw inside the sweep's parallel region, rethrown after it (an
/// exception that leaves an OpenMP region terminates the process): the first exception
/// caught is kept; once one is, the threads begin no more work (blocks or strips) and go on to
/// the region's end, passing its barriers.
class SweepFailure {
 public:
  template <class Work>
  void run(Work&& work) {
    if (failed_.load(std::memory_order_relaxed)) return;
    try {
      work();
    } catch (...) {
      keep(std::current_exception());
    }
  }
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void keep(std::exception_ptr error) {
#pragma omp critical(sphlab_sweep_failure)
    if (!error_) error_ = std::move(error);
    failed_.store(true, std::memory_order_relaxed);
  }
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
};

/// Takes one block of `range` (its front or its back); false when none is left.
bool take_block(SweepScratch::BlockRange& range, bool front, std::uint32_t& block) {
  std::uint64_t bounds = range.bounds.load(std::memory_order_relaxed);
  for (;;) {
    const auto lo = static_cast<std::uint32_t>(bounds), hi = static_cast<std::uint32_t>(bounds >> 32);
    if (lo >= hi) return false;
    const std::uint64_t taken = front ? bounds + 1 : (std::uint64_t{hi - 1} << 32 | lo);
    if (range.bounds.compare_exchange_weak(bounds, taken, std::memory_order_acq_rel, std::memory_order_relaxed)) {
      block = front ? lo : hi - 1;
      return true;
    }
  }
}

}  // namespace

std::span<const int> available_compaction_lanes() {
  static constexpr int kLanes[] = {
#if defined(SPHLAB_HAVE_AVX512)
    8,
#endif
#if defined(SPHLAB_HAVE_AVX2)
    4,
#endif
    1
  };
  return kLanes;
}

void sweep_pairs(const CellGrid& grid, const ParticleSet& particles, std::size_t first_particle,
                 std::size_t last_particle, double radius, const Kernel& kernel, bool relative_velocity,
                 SweepScratch& scratch, const std::function<void(const PairBlock&)>& on_block, SourceFilter source,
                 std::span<const double* const> gathered_fields, const std::uint8_t* rigid_body) {
  const auto x = particles.vector_field(ParticleSet::position_names());
  std::array<const double*, 3> v{};
  if (relative_velocity) v = particles.vector_field(ParticleSet::velocity_names());
  const double radius_sq = radius * radius;
  const int D = particles.dimension();
  scratch.per_thread.resize(static_cast<std::size_t>(omp_get_max_threads()));
  const GatherBlock gather = select_gather_block(
      D, source.active(), scratch.compaction_lanes != 0 ? scratch.compaction_lanes : available_compaction_lanes()[0]);
  // Blocks start at multiples of kPairBlockSize (the first one may be shorter): with fields on
  // cache-line boundaries (ParticleSet), two threads never write rows in one cache line.
  const std::size_t base = first_particle - first_particle % kPairBlockSize;
  const auto blocks = last_particle <= first_particle
                          ? std::ptrdiff_t{0}
                          : static_cast<std::ptrdiff_t>((last_particle - base + kPairBlockSize - 1) / kPairBlockSize);
  if (blocks > std::ptrdiff_t{UINT32_MAX}) throw std::length_error("sweep_pairs: more than 2^32 blocks");
  const std::size_t threads = scratch.per_thread.size();
  if (scratch.ranges.size() != threads) scratch.ranges = std::vector<SweepScratch::BlockRange>(threads);
  for (std::size_t t = 0; t < threads; ++t)
    scratch.ranges[t].bounds.store(static_share(static_cast<std::size_t>(blocks), threads, t),
                                   std::memory_order_relaxed);
  // The values gathered per pair: v_j's components (for v_ij), then the fields.
  const std::size_t velocities = relative_velocity ? static_cast<std::size_t>(D) : 0;
  const std::size_t values = velocities + gathered_fields.size();
  const std::size_t width = record_width(values, scratch.gather_from_records);
  const std::size_t binned = grid.sorted().size();
  grow_records(scratch.records, binned * width);
  const std::uint8_t* bodies = bodies_in_cell_order(grid, rigid_body, scratch);
  SweepFailure failure;
#pragma omp parallel
  {
    const auto thread = static_cast<std::size_t>(omp_get_thread_num());
    SweepScratch::Arrays& a = scratch.per_thread[thread];
    if (width > 0)
      build_records(scratch.records.data(), width, std::min(particles.persistent_count(), binned), binned,
                    std::span<const double* const>(v.data(), velocities), gathered_fields);
    a.gathered.resize(std::max(a.gathered.size(), gathered_fields.size()));
    const auto run_block = [&](std::uint32_t b) {
      const std::size_t block_start = base + static_cast<std::size_t>(b) * kPairBlockSize;
      const std::size_t first = std::max(first_particle, block_start);
      const std::size_t last = std::min(last_particle, block_start + kPairBlockSize);
      const std::size_t pairs =
          gather(grid, x, first, last, radius_sq, a, source.labels, source.wanted, rigid_body, bodies);
      const std::uint32_t row_groups = uniform_row_groups(a.offsets.data(), last - first);
      const std::size_t padded = pad_pairs(a, D, pairs, row_groups, static_cast<std::uint32_t>(first));
      kernel.evaluate(a.r2.data(), a.W.data(), a.F.data(), pairs);
      PairBlock block;
      block.dimension = D;
      block.first = first;
      block.last = last;
      block.offsets = a.offsets.data();
      block.row_groups = row_groups;
      block.j = a.j.data();
      const std::array<double*, 3> dv = size_value_arrays(a, D, relative_velocity, gathered_fields.size(), padded);
      gather_pair_values(rows_of(block), D, v, relative_velocity, gathered_fields, scratch.records.data(), width, a, dv,
                         nullptr);
      for (int d = 0; d < D; ++d) {
        block.dx[d] = a.dx[d].data();
        block.dv[d] = dv[d];
      }
      block.r2 = a.r2.data();
      block.W = a.W.data();
      block.F = a.F.data();
      block.work = a.work.data();
      block.sources = gathered_fields.data();
      block.gathered = a.value_targets.data() + velocities;
      block.gathered_count = gathered_fields.size();
      on_block(block);
    };
    std::uint32_t b;
    while (take_block(scratch.ranges[thread], true, b)) failure.run([&] { run_block(b); });
    // Then the others' shares (also those of threads a smaller team than the maximum lacks).
    for (std::size_t k = 1; k < threads; ++k)
      while (take_block(scratch.ranges[(thread + k) % threads], false, b)) failure.run([&] { run_block(b); });
  }
  failure.rethrow();
}

using GatherForwardBlock = std::size_t (*)(const CellGrid&, std::uint32_t, std::uint32_t, double, std::size_t,
                                           const std::uint8_t*, const std::uint8_t*, SweepScratch::Arrays&);

template <int Lanes>
GatherForwardBlock gather_forward_block_for(int dimension) {
  return dimension == 2 ? gather_forward_block<2, Lanes> : gather_forward_block<3, Lanes>;
}

GatherForwardBlock select_gather_forward_block(int dimension, int lanes) {
  switch (lanes) {
#if defined(SPHLAB_HAVE_AVX512)
    case 8:
      return gather_forward_block_for<8>(dimension);
#endif
#if defined(SPHLAB_HAVE_AVX2)
    case 4:
      return gather_forward_block_for<4>(dimension);
#endif
    case 1:
      return gather_forward_block_for<1>(dimension);
    default:
      throw std::invalid_argument("SweepScratch::compaction_lanes = " + std::to_string(lanes) +
                                  ": not a compaction of this build (see available_compaction_lanes())");
  }
}

std::size_t gather_near(const CellGrid& grid, const double* point, double radius_sq, SweepScratch::Arrays& a,
                        const RoleCountInCellOrder* only, int lanes) {
  if (only != nullptr && only->size() != grid.sorted().size())
    throw std::logic_error("gather_near: the role count is not of the grid's last build");
  const bool three_d = grid.dimension() == 3;
  switch (lanes != 0 ? lanes : available_compaction_lanes()[0]) {
#if defined(SPHLAB_HAVE_AVX512)
    case 8:
      return three_d ? gather_near_with<3, 8>(grid, point, radius_sq, a, only)
                     : gather_near_with<2, 8>(grid, point, radius_sq, a, only);
#endif
#if defined(SPHLAB_HAVE_AVX2)
    case 4:
      return three_d ? gather_near_with<3, 4>(grid, point, radius_sq, a, only)
                     : gather_near_with<2, 4>(grid, point, radius_sq, a, only);
#endif
    case 1:
      return three_d ? gather_near_with<3, 1>(grid, point, radius_sq, a, only)
                     : gather_near_with<2, 1>(grid, point, radius_sq, a, only);
    default:
      throw std::invalid_argument("gather_near: " + std::to_string(lanes) +
                                  " lanes is not a compaction of this build (see available_compaction_lanes())");
  }
}

void sweep_bands(const CellGrid& grid, SweepBands& bands, std::size_t banded_from) {
  const auto strips = static_cast<std::uint32_t>(grid.cells(grid.dimension() - 1));
  const std::size_t cells_per_layer = (grid.cell_start().size() - 1) / strips;
  const std::size_t binned = grid.sorted().size();
  const auto reach = static_cast<std::uint32_t>(grid.reach());
  const bool banded = binned >= banded_from && strips > std::size_t{reach} * kSweepBands;
  const std::uint32_t least = banded ? reach : 1;
  const std::size_t target = banded ? (binned + kSweepBands - 1) / kSweepBands : 0;
  const std::uint32_t* start = grid.cell_start().data();
  std::vector<std::uint32_t>& first = bands.first_strips;
  first.assign(1, 0);
  for (std::uint32_t s = 1; s < strips; ++s)  // cut before strip s?
    if (s - first.back() >= least && start[s * cells_per_layer] - start[first.back() * cells_per_layer] >= target)
      first.push_back(s);
  if (first.size() > 1 && strips - first.back() < least) first.pop_back();
  first.push_back(strips);
  const std::size_t runs = first.size() - 1;
  const std::size_t run_colours = std::min<std::size_t>(runs, banded ? 2 : reach + 1);
  // Tiles of single-strip runs only (a tile of several strips is not one range of the cell
  // order): along the axis before the last, `inner` cells per cell of that axis.
  const int D = grid.dimension();
  const auto across = static_cast<std::size_t>(grid.cells(D - 2));
  const std::size_t inner = D == 3 ? static_cast<std::size_t>(grid.cells(0)) : 1;
  const std::size_t tiles =
      banded || runs >= kTiledBelowRuns
          ? 1
          : std::max<std::size_t>(
                1, std::min({across / (2 * reach), kSweepBands / runs, binned / (runs * kLeastTileParticles)}));
  const std::size_t tile_colours = tiles > 1 ? 2 : 1;
  bands.tiles = static_cast<std::uint32_t>(tiles);
  bands.colours = static_cast<int>(run_colours * tile_colours);
  const std::size_t count = runs * tiles;
  bands.starts.resize(count + 1);
  for (std::size_t r = 0; r < runs; ++r)
    for (std::size_t q = 0; q < tiles; ++q)
      bands.starts[r * tiles + q] = start[first[r] * cells_per_layer + across * q / tiles * inner];
  bands.starts[count] = start[strips * cells_per_layer];
  // The bands colour by colour, each colour's in the cell order.
  const auto colour_of = [&](std::size_t b) {
    return b / tiles % run_colours + run_colours * (b % tiles % tile_colours);
  };
  bands.of_colour.clear();
  bands.colour_starts.assign(1, 0);
  for (std::size_t c = 0; c < static_cast<std::size_t>(bands.colours); ++c) {
    for (std::size_t b = 0; b < count; ++b)
      if (colour_of(b) == c) bands.of_colour.push_back(static_cast<std::uint32_t>(b));
    bands.colour_starts.push_back(static_cast<std::uint32_t>(bands.of_colour.size()));
  }
  // Tiled, bands that may share a particle: runs at most reach apart (a strip's pairs reach
  // into the next reach strips) and tiles at most one apart (a tile is at least 2 reach cells
  // wide). Untiled, the colours are apart by barriers: no waits.
  bands.waits_for.clear();
  bands.wait_starts.assign(1, 0);
  for (std::size_t b = 0; b < count; ++b) {
    const std::size_t r = b / tiles, q = b % tiles;
    if (tiles > 1)
      for (std::size_t r2 = r - std::min<std::size_t>(r, reach); r2 <= std::min<std::size_t>(runs - 1, r + reach); ++r2)
        for (std::size_t q2 = q - std::min<std::size_t>(q, 1); q2 <= std::min(tiles - 1, q + 1); ++q2)
          if (colour_of(r2 * tiles + q2) < colour_of(b))
            bands.waits_for.push_back(static_cast<std::uint32_t>(r2 * tiles + q2));
    bands.wait_starts.push_back(static_cast<std::uint32_t>(bands.waits_for.size()));
  }
}

void sweep_pairs_once(const CellGrid& grid, const ParticleSet& particles, double radius, std::size_t first_passive,
                      const Kernel& kernel, bool relative_velocity, SweepScratch& scratch,
                      const std::function<void(const PairOnceBlock&)>& on_block,
                      std::span<const double* const> gathered_fields, std::span<double* const> shared_fields,
                      std::span<const std::size_t> share_rows, const std::uint8_t* rigid_body,
                      std::span<double* const> merged_fields) {
  const int D = grid.dimension();
  const double radius_sq = radius * radius;
  scratch.per_thread.resize(static_cast<std::size_t>(omp_get_max_threads()));
  const GatherForwardBlock gather = select_gather_forward_block(
      D, scratch.compaction_lanes != 0 ? scratch.compaction_lanes : available_compaction_lanes()[0]);
  std::array<const double*, 3> v{};
  if (relative_velocity) v = particles.vector_field(ParticleSet::velocity_names());
  const std::size_t velocities = relative_velocity ? static_cast<std::size_t>(D) : 0;
  const std::size_t values = velocities + gathered_fields.size();
  const std::size_t width = record_width(values, scratch.gather_from_records);
  const std::size_t binned = grid.sorted().size();
  grow_records(scratch.records, binned * width);
  static_assert(kScatterShares.size() == kMaxSharedFields);
  if (shared_fields.size() > kMaxSharedFields)
    throw std::invalid_argument("sweep_pairs_once: more than kMaxSharedFields shared fields");
  const std::size_t share_width = (shared_fields.size() + 3) / 4 * 4;  // whole registers of four
  grow_records(scratch.share_records, binned * share_width);
  if (!share_rows.empty() && share_rows.size() != shared_fields.size())
    throw std::invalid_argument("sweep_pairs_once: share_rows needs one entry per shared field");
  // Passive particles' shares are nobody's; share_rows_of[f]: the rows of field f that take them.
  std::array<std::size_t, kMaxSharedFields> share_rows_of{};
  std::size_t most_share_rows = 0;
  for (std::size_t f = 0; f < shared_fields.size(); ++f) {
    share_rows_of[f] = std::min({share_rows.empty() ? first_passive : share_rows[f], first_passive, binned});
    most_share_rows = std::max(most_share_rows, share_rows_of[f]);
  }
  sweep_bands(grid, scratch.bands, scratch.banded_from);
  const std::uint8_t* bodies = bodies_in_cell_order(grid, rigid_body, scratch);
  const std::uint32_t* band_starts = scratch.bands.starts.data();
  const std::size_t colours = static_cast<std::size_t>(scratch.bands.colours);
  const std::uint32_t* sorted = grid.sorted().data();
  // Thread t's share: the bands that start in [binned t / T, binned (t + 1) / T) of the cell
  // order (the rows a band adds to are mostly its own, and those of the next bands, which the
  // same thread mostly runs in the other colours); per colour, its bands of that colour, as
  // positions in the colour's list. Two bands of one colour share no particle, so whichever
  // thread runs a band, every particle sees the blocks that hold it in one order.
  const std::size_t threads = scratch.per_thread.size();
  const std::size_t most_ranges = threads * 2 * (CellGrid::kMaxSubdivisions + 1);  // the most colours
  if (scratch.band_ranges.size() < most_ranges)
    scratch.band_ranges = std::vector<SweepScratch::BlockRange>(most_ranges);
  const std::uint32_t* of_colour = scratch.bands.of_colour.data();
  const std::uint32_t* colour_starts = scratch.bands.colour_starts.data();
  const std::uint32_t* waits_for = scratch.bands.waits_for.data();
  const std::uint32_t* wait_starts = scratch.bands.wait_starts.data();
  const std::size_t band_count = scratch.bands.starts.size() - 1;
  if (scratch.bands_finished_size < band_count) {
    scratch.bands_finished = std::make_unique<std::atomic<std::uint64_t>[]>(band_count);
    scratch.bands_finished_size = band_count;
  }
  std::atomic<std::uint64_t>* finished = scratch.bands_finished.get();
  const std::uint64_t sweep = ++scratch.sweeps_begun;
  for (std::size_t colour = 0; colour < colours; ++colour) {
    const std::uint32_t* list = of_colour + colour_starts[colour];
    const std::uint32_t length = colour_starts[colour + 1] - colour_starts[colour];
    const auto before = [&](std::size_t k) {  // the colour's bands that start before position k
      return static_cast<std::uint64_t>(
          std::partition_point(list, list + length, [&](std::uint32_t band) { return band_starts[band] < k; }) - list);
    };
    for (std::size_t t = 0; t < threads; ++t) {
      const std::uint64_t lo = t == 0 ? 0 : before(binned * t / threads);
      const std::uint64_t hi = t + 1 == threads ? length : before(binned * (t + 1) / threads);
      scratch.band_ranges[colour * threads + t].bounds.store(lo | hi << 32, std::memory_order_relaxed);
    }
  }
  SweepFailure failure;
#pragma omp parallel
  {
    const auto thread = static_cast<std::size_t>(omp_get_thread_num());
    SweepScratch::Arrays& a = scratch.per_thread[thread];
    if (width > 0 || !shared_fields.empty())
      build_records(scratch.records.data(), width, std::min(particles.persistent_count(), binned), binned,
                    std::span<const double* const>(v.data(), velocities), gathered_fields,
                    shared_fields.empty() ? nullptr : scratch.share_records.data(), share_width);
    a.gathered.resize(std::max(a.gathered.size(), gathered_fields.size()));
    a.shares.resize(std::max(a.shares.size(), shared_fields.size()));
    a.at_i.resize(std::max(a.at_i.size(), gathered_fields.size()));
    a.at_i_pointers.resize(gathered_fields.size());
    a.share_pointers.resize(shared_fields.size());
    const auto run_band = [&](std::uint32_t band) {  // block after block: its strips in order
      const std::uint32_t band_end = band_starts[band + 1];
      for (std::uint32_t first = band_starts[band]; first < band_end;) {
        const auto last = static_cast<std::uint32_t>(std::min<std::size_t>(band_end, first + kPairBlockSize));
        const std::size_t pairs = gather(grid, first, last, radius_sq, first_passive, rigid_body, bodies, a);
        const std::uint32_t row_groups = uniform_row_groups(a.offsets.data(), last - first);
        const std::size_t padded = pad_pairs(a, D, pairs, row_groups, sorted[first]);
        kernel.evaluate(a.r2.data(), a.W.data(), a.F.data(), pairs);
        PairOnceBlock block;
        block.dimension = D;
        block.count = last - first;
        block.particles = sorted + first;
        block.offsets = a.offsets.data();
        block.row_groups = row_groups;
        block.j = a.j.data();
        const std::array<double*, 3> dv = size_value_arrays(a, D, relative_velocity, gathered_fields.size(), padded);
        for (std::size_t f = 0; f < gathered_fields.size(); ++f) {
          ScratchArray<double>& at_i = a.at_i[f];
          if (at_i.size() < padded) at_i.resize(std::max(padded, 2 * at_i.size()));
          a.at_i_pointers[f] = at_i.data();
        }
        gather_pair_values(rows_of(block), D, v, relative_velocity, gathered_fields, scratch.records.data(), width, a,
                           dv, a.at_i_pointers.data());
        for (int d = 0; d < D; ++d) {
          block.dx[d] = a.dx[d].data();
          block.dv[d] = dv[d];
        }
        block.r2 = a.r2.data();
        block.W = a.W.data();
        block.F = a.F.data();
        block.work = a.work.data();
        block.first_passive = first_passive;
        block.sources = gathered_fields.data();
        block.gathered = a.value_targets.data() + velocities;
        block.at_i = a.at_i_pointers.data();
        block.gathered_count = gathered_fields.size();
        // Zero as scatter_shares leaves them (new entries are value-initialised).
        for (std::size_t f = 0; f < shared_fields.size(); ++f) {
          ScratchArray<double>& share = a.shares[f];
          if (share.size() < padded) share.resize(std::max(padded, 2 * share.size()));
          a.share_pointers[f] = share.data();
        }
        block.share_targets = shared_fields.data();
        block.shares = a.share_pointers.data();
        block.share_count = shared_fields.size();
        a.merged.used = 0;
        if (!merged_fields.empty()) {
          a.merged.fields = merged_fields;
          a.merged.pairs = padded;
          block.merged = &a.merged;
        }
        try {
          on_block(block);
          if (a.merged.used > 0)
            with_dimension(D, [&](auto dim) { add_merged_sums<decltype(dim)::value>(block, a.merged); });
        } catch (...) {  // the shares stay zero for the scratch's next sweep, as scatter_shares leaves them
          for (std::size_t f = 0; f < shared_fields.size(); ++f) std::fill_n(a.share_pointers[f], padded, 0.0);
          throw;
        }
        if (!shared_fields.empty())
          kScatterShares[shared_fields.size() - 1](block.j, static_cast<std::uint32_t>(pairs), a.share_pointers.data(),
                                                   scratch.share_records.data(), share_width);
        first = last;
      }
    };
    // Colour after colour, each thread takes the bands of the colour from the front of its
    // share, then what is left of the others' shares from their back. Tiled, a band begins
    // once the bands it waits for are finished (each was taken before its taker moved to a
    // later colour, and a band is marked finished even where a failure skips it); else a
    // barrier ends each colour.
    const bool tiled = scratch.bands.tiles > 1;
    SweepScratch::BlockRange* ranges = scratch.band_ranges.data();
    for (std::size_t colour = 0; colour < colours; ++colour) {
      SweepScratch::BlockRange* colour_ranges = ranges + colour * threads;
      const std::uint32_t* list = of_colour + colour_starts[colour];
      std::uint32_t m;
      const auto run = [&] {
        const std::uint32_t band = list[m];
        for (std::uint32_t w = wait_starts[band]; w < wait_starts[band + 1]; ++w)
          for (unsigned spins = 1; finished[waits_for[w]].load(std::memory_order_acquire) != sweep; ++spins)
            if (spins % 64 == 0) std::this_thread::yield();
        failure.run([&] { run_band(band); });
        finished[band].store(sweep, std::memory_order_release);
      };
      while (take_block(colour_ranges[thread], true, m)) run();
      for (std::size_t k = 1; k < threads; ++k)
        while (take_block(colour_ranges[(thread + k) % threads], false, m)) run();
      if (!tiled || colour + 1 == colours) {
#pragma omp barrier
      }
    }
    if (!shared_fields.empty()) {  // j's shares to their fields, after each particle's own sums
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < most_share_rows; ++i) {
        const double* record = scratch.share_records.data() + i * share_width;
        for (std::size_t f = 0; f < shared_fields.size(); ++f)
          if (i < share_rows_of[f]) shared_fields[f][i] += record[f];
      }
    }
  }
  failure.rethrow();
}

}  // namespace sphlab
