#pragma once
// Cell-linked neighbour search, O(N), without a stored neighbour list.
//
// CellGrid bins particles into uniform cells of the kernel support radius R or a fraction of
// it (run.cell_size: by default R in 2D, R/2 in 3D) with a stable counting sort and keeps
// cell-ordered copies of their positions, so that each row of cells of the stencil is one
// contiguous range. Smaller cells hold fewer candidates (in 2D 9 R^2 for 3x3 cells of R,
// 6.25 R^2 for 5x5 of R/2) in more, shorter rows: in 2D the fewer rows are the faster
// (docs/benchmarks.md, "Cells of one support radius in 2D"). sweep_pairs() walks one kind's particles in
// blocks: for a block it gathers the in-support neighbours of each particle (compacted,
// with x_ij, r^2, W and dW/dr / r) into per-thread scratch arrays and hands the block to
// the caller, which runs every selected pair term on it while the block is still in cache.
// Neighbour order depends only on the particle order (or the order keys: ParticleSet::
// order_keys()), never on the thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "sphlab/particles.hpp"

namespace sphlab {

class CellGrid {
 public:
  static constexpr int kMaxSubdivisions = 4;
  /// The most cells a grid may have (its cell starts are 32-bit positions; configure refuses more).
  static constexpr std::size_t kMostCells = std::size_t{1} << 31;
  /// A grid covering [lo, hi] with cells of at least radius / subdivisions, so that every
  /// pair closer than `radius` is at most `subdivisions` cells apart along each axis. Particles
  /// outside are clamped into the border cells (clamping never increases a cell distance).
  /// subdivisions: 1 to kMaxSubdivisions.
  void configure(int dimension, const std::array<double, 3>& lo, const std::array<double, 3>& hi, double radius,
                 int subdivisions = 2);
  /// Bins particles [0, count) of `particles` by cell; within a cell in particle order, or
  /// by increasing order_keys[i] (ties in particle order) when given.
  void build(const ParticleSet& particles, std::size_t count, const double* order_keys = nullptr);

  int dimension() const { return dimension_; }
  /// Cell coordinate of a position along one axis (clamped).
  int cell_coordinate(int axis, double position) const {
    const double c = std::floor((position - lo_[axis]) / cell_size_);
    if (!(c >= 0)) return 0;  // also catches NaN
    return c >= cells_[axis] ? cells_[axis] - 1 : static_cast<int>(c);
  }
  int cells(int axis) const { return cells_[axis]; }
  /// Cells searched on each side of a particle's cell.
  int reach() const { return reach_; }
  /// Edge of every cell [m].
  double cell_size() const { return cell_size_; }
  /// Binned particles in cell order (original indices) and the start of each cell in it.
  const std::vector<std::uint32_t>& sorted() const { return sorted_; }
  const std::vector<std::uint32_t>& cell_start() const { return cell_start_; }
  /// Cell of binned particle i (x fastest, then y, then z).
  std::uint32_t cell_of(std::size_t i) const { return cell_of_[i]; }
  /// Position of binned particle i in sorted().
  std::uint32_t rank_of(std::size_t i) const { return rank_[i]; }
  /// Positions along `axis` in cell order: sorted_position(axis)[k] is particle sorted()[k].
  const double* sorted_position(int axis) const { return sorted_x_[axis].data(); }
  /// Bytes the grid holds (for the memory report).
  std::size_t memory_bytes() const;

  /// Calls f(begin, end) for each row along x of the cells within reach() of `point` (z, then
  /// y, ascending): its candidates are sorted()[k] for k in [begin, end), at the positions
  /// sorted_position(d)[k], contiguous (the caller tests the distance).
  template <class F>
  void for_each_candidate_row(const double* point, F&& f) const {
    std::array<int, 3> c{0, 0, 0};
    for (int d = 0; d < dimension_; ++d) c[d] = cell_coordinate(d, point[d]);
    const int z_span = dimension_ == 3 ? reach_ : 0;
    const int x_lo = std::max(c[0] - reach_, 0), x_hi = std::min(c[0] + reach_, cells_[0] - 1);
    for (int cz = std::max(c[2] - z_span, 0); cz <= std::min(c[2] + z_span, cells_[2] - 1); ++cz)
      for (int cy = std::max(c[1] - reach_, 0); cy <= std::min(c[1] + reach_, cells_[1] - 1); ++cy) {
        const std::size_t line = (static_cast<std::size_t>(cz) * cells_[1] + cy) * cells_[0];
        f(cell_start_[line + x_lo], cell_start_[line + x_hi + 1]);
      }
  }
  /// Calls f(j) for every binned particle in the cells within reach() of `point`, in the order
  /// of for_each_candidate_row (candidates only; the caller tests the distance). Cold path:
  /// for observers and tests.
  template <class F>
  void for_each_candidate(const double* point, F&& f) const {
    for_each_candidate_row(point, [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t k = begin; k < end; ++k) f(sorted_[k]);
    });
  }

 private:
  int dimension_ = 2;
  std::array<double, 3> lo_{0, 0, 0};
  std::array<int, 3> cells_{1, 1, 1};
  double cell_size_ = 1.0;
  int reach_ = 1;
  std::vector<std::uint32_t> cell_of_;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint32_t> rank_;
  std::vector<std::uint32_t> by_line_;     ///< build(): the particles sorted by line only
  std::vector<std::uint32_t> line_start_;  ///< build(): start of each line of cells along x in sorted_
  // build()'s per-chunk and per-thread counters, each on cache lines of its own (no false sharing).
  std::vector<std::uint32_t, CacheLineAllocator<std::uint32_t>> line_counts_;  ///< per chunk of particles, per line
  std::vector<std::uint32_t, CacheLineAllocator<std::uint32_t>> line_fill_;    ///< per chunk, where it fills each line
  std::vector<std::uint32_t, CacheLineAllocator<std::uint32_t>> x_counts_;     ///< per thread, per cell of one line
  std::array<std::vector<double>, 3> sorted_x_;
};

/// How many particles of one role come before each position of a grid's cell order, so that a
/// query of the cells around a point can skip the rows of cells without such a particle
/// (CellGrid::for_each_candidate_row gives rows as ranges of the cell order).
class RoleCountInCellOrder {
 public:
  /// Counts, for the grid's binned particles (role: one per particle), those whose role is
  /// `kind`: one chunk of the cell order per thread, then each chunk's counts from the totals
  /// of the chunks before it.
  void build(const CellGrid& grid, const std::uint8_t* role, std::uint8_t kind);
  /// Whether positions [begin, end) of the cell order hold a particle of the role.
  bool any(std::uint32_t begin, std::uint32_t end) const { return before_[end] != before_[begin]; }
  /// Of the role among positions [0, k).
  std::uint32_t before(std::uint32_t k) const { return before_[k]; }
  /// Per position of the cell order, 1 where the particle has the role, else 0.
  const std::uint8_t* of_role() const { return of_role_.data(); }
  /// The positions counted: the grid's binned particles at the last build().
  std::size_t size() const { return of_role_.size(); }

 private:
  std::vector<std::uint32_t> before_, per_chunk_;
  std::vector<std::uint8_t> of_role_;
};

/// The per-pair values gathered[s] of the field sources[s] == field (a sweep's gathered fields).
inline const double* gathered_values(const double* const* sources, const double* const* gathered, std::size_t count,
                                     const double* field) {
  for (std::size_t s = 0; s < count; ++s)
    if (sources[s] == field) return gathered[s];
  throw std::logic_error("at_neighbours: a field the sweep did not gather (see PairTerm::neighbour_fields())");
}

/// The in-support neighbours of the particles [first, last), in compressed rows:
/// pairs [begin(i), end(i)) belong to particle i. Per pair k: j[k] (never i), x_ij = x_i -
/// x_j in dx[d][k], r2[k] = |x_ij|^2, W[k] = W(r_ij, h), F[k] = (dW/dr)/r, so that
/// grad_i W_ij = F[k] x_ij; when asked for, v_ij = v_i - v_j in dv[d][k], and the values
/// field[j[k]] of the fields the sweep gathered (at_neighbours). Every per-pair array has
/// pair_padding(row_groups) readable entries past the block's last pair (whole SIMD loads of
/// a row's groups of four pairs; j holds a valid particle index there, the other values are
/// unspecified, possibly Inf or NaN, and a result never depends on them). Valid only during
/// the call it is passed to.
struct PairBlock {
  int dimension = 2;
  std::size_t first = 0, last = 0;
  const std::uint32_t* offsets = nullptr;  ///< last - first + 1 entries, offsets[0] = 0
  /// The groups of four pairs the row sums (lane_sum) run on every row of the block, masked
  /// past its end, so that their loops run as often on every row (uniform_row_groups); 0:
  /// each row its own.
  std::uint32_t row_groups = 0;
  const std::uint32_t* j = nullptr;
  std::array<const double*, 3> dx{};
  std::array<const double*, 3> dv{};  ///< null unless the sweep was asked for v_ij
  const double* r2 = nullptr;
  const double* W = nullptr;
  const double* F = nullptr;
  /// One value per pair, free for a term to use during its accumulate() (per-pair weights).
  /// weighted_sum and weighted_total write it for a particle's pairs and up to 3 past them
  /// (pair_weights), so it does not keep values across their calls.
  double* work = nullptr;
  /// The gathered fields: gathered[s][k] = sources[s][j[k]].
  const double* const* sources = nullptr;
  const double* const* gathered = nullptr;
  std::size_t gathered_count = 0;
  std::uint32_t begin(std::size_t i) const { return offsets[i - first]; }
  std::uint32_t end(std::size_t i) const { return offsets[i - first + 1]; }
  /// field[j[k]] for every pair k, unit stride (so that a term's loop over pairs vectorises
  /// without gathers); `field` must be one the sweep was asked to gather
  /// (PairTerm::neighbour_fields()).
  const double* at_neighbours(const double* field) const {
    return gathered_values(sources, gathered, gathered_count, field);
  }
};

class Kernel;

/// A per-pair array of the sweep's scratch. Its first element is on a cache-line boundary,
/// so that a SIMD loop from pair 0 loads and stores whole aligned registers: with the heap's
/// 16-byte alignment, arrays at 16 mod 32 bytes made the pair terms' loops run up to twice
/// as long (docs/benchmarks.md, "Scratch alignment and records").
template <class T>
using ScratchArray = std::vector<T, CacheLineAllocator<T>>;

/// sweep_pairs_once's bands (sweep_bands): from this many binned particles on, and where the
/// strips are thin (more than reach() x kSweepBands of them), runs of strips of about 1 /
/// kSweepBands of the particles each; else each strip its own band. Measured on the dam break
/// (docs/benchmarks.md, "Bands of strips"), bands against strips: 1.03 / 1.11 at 1e5 / 1e6
/// fluid particles in 2D on one thread, 1.02 / 1.09 on two; 0.99 in 3D (46 656 particles in 18
/// strips, so bands of 2 strips, the least), at 3e4 0.96-0.99, and at 1e4 on 2 threads
/// 0.85-0.90: strips alone there.
inline constexpr std::size_t kBandedFromParticles = 65536;
inline constexpr std::size_t kSweepBands = 128;

/// Where sweep_bands cuts strips into tiles along the axis before the last: below this many
/// strips (3D: the 2D scenes from 1e4 particles have more), in tiles of at least
/// kLeastTileParticles particles on average. Tiled, a band waits only for the bands of earlier
/// colours it may share a particle with; untiled, each colour ends in a barrier (waits in place
/// of the barriers: 0.96 of the rate in 2D at 1e4 on 2 threads, docs/benchmarks.md, stop 46).
inline constexpr std::size_t kTiledBelowRuns = kSweepBands / 4;
inline constexpr std::size_t kLeastTileParticles = 128;

/// The bands of sweep_pairs_once (sweep_bands): run r is the strips [first_strips[r],
/// first_strips[r + 1]); band b is tile b % tiles of run b / tiles, the cell-order positions
/// [starts[b], starts[b + 1]) (the bands in the cell order). Colour c's bands are
/// of_colour[colour_starts[c], colour_starts[c + 1]), in the cell order. Tiled, band b waits
/// for the bands waits_for[wait_starts[b], wait_starts[b + 1]): those of earlier colours that
/// may share a particle with it (untiled, none: barriers keep the colours apart).
struct SweepBands {
  std::vector<std::uint32_t> first_strips, starts;
  std::uint32_t tiles = 1;
  int colours = 1;
  std::vector<std::uint32_t> of_colour, colour_starts;
  std::vector<std::uint32_t> waits_for, wait_starts;
};

struct PairOnceBlock;

/// Each pair once, the sums of one block that terms add with add_antisymmetric (pair_pass.hpp)
/// to a vector field that several terms share (sweep_pairs_once's merged_fields): the weights
/// (w_i, w_j) of terms with the same pair vector, scale and rows are added up pair by pair in
/// one Sum, and after the block's terms the sweep adds each Sum's shares to j and its sums to
/// the rows of i once (add_merged_sums), Sum after Sum in the order they began, as each term
/// did by itself before. So the paper's pressure gradient and artificial viscosity, both
/// -sum_j w x_ij into the acceleration, cost one share loop and one row sum instead of two.
struct MergedSums {
  struct Sum {
    std::array<const double*, 3> components{};  ///< the pair vector (a block's dx or dv)
    double scale = 0;
    std::array<double*, 3> target{}, shares{};
    std::size_t first_passive = 0;  ///< the rows and shares of the terms' block
    bool drop_passive_shares = false;
    ScratchArray<double> wi, wj;  ///< per pair: sum of the terms' w_i, and of their w_j
  };
  /// Fields several terms add shares to; a vector field is merged where its first component is one.
  std::span<double* const> fields;
  std::vector<Sum> sums;  ///< [0, used): the block's, in the order they began
  std::size_t used = 0;
  std::size_t pairs = 0;  ///< the block's pairs with their padding (what wi and wj must hold)
  bool merges(const double* target) const { return std::find(fields.begin(), fields.end(), target) != fields.end(); }
  /// The Sum a term's weights go to in `block` (a new one with its weights zero).
  Sum& sum_for(const PairOnceBlock& block, const std::array<const double*, 3>& components, double scale,
               const std::array<double*, 3>& target, const std::array<double*, 3>& shares);
};

/// Per-thread scratch of sweep_pairs() and sweep_pairs_once(), kept between sweeps so that a
/// step allocates nothing once the arrays have grown to the largest block.
struct SweepScratch {
  /// On cache-line boundaries: see ScratchArray. Each thread's Arrays also on cache lines of
  /// its own: a sweep writes the vectors' own members (sizes, value_targets) for every block,
  /// and two threads' Arrays in one cache line made every block of 2 threads 10-13 % slower
  /// (docs/benchmarks.md, "False sharing of the per-thread scratch").
  struct alignas(kCacheLineBytes) Arrays {
    ScratchArray<std::uint32_t> offsets, j;
    ScratchArray<std::uint32_t> kept;   ///< the scalar compaction's (compaction_lanes 1)
    ScratchArray<double> candidate_r2;  ///< the same
    std::array<ScratchArray<double>, 3> dx, dv;
    ScratchArray<double> r2, W, F, work;
    std::vector<ScratchArray<double>> gathered;
    std::vector<ScratchArray<double>> shares;  ///< sweep_pairs_once's j shares
    ScratchArray<double*> share_pointers;
    std::vector<ScratchArray<double>> at_i;  ///< sweep_pairs_once's gathered fields at each pair's i
    ScratchArray<double*> at_i_pointers;
    /// Where each gathered value goes: v_ij's components (when asked for), then the fields.
    ScratchArray<double*> value_targets;
    /// sweep_pairs_once's merged sums of the block (merged_fields).
    MergedSums merged;
    /// Rows whose search the sweeps skipped since the scratch was made: particles of a rigid
    /// body whose stencil holds only their body's particles (`rigid_body`).
    std::size_t searches_skipped = 0;
  };
  std::vector<Arrays> per_thread;
  /// The values a sweep gathers per pair of every binned particle, interleaved: one record of
  /// 4 or 8 doubles per particle (v's components when v_ij is asked for, then the gathered
  /// fields), rebuilt by each sweep that gathers from records.
  ScratchArray<double> records;
  /// sweep_pairs_once's sums of j's shares, one record of 4, 8, 12 or 16 doubles per particle
  /// (one or two cache lines per j instead of one per shared field), added to the fields
  /// after the sweep.
  ScratchArray<double> share_records;
  /// The sweep's rigid-body labels in the cell order (when it has them).
  ScratchArray<std::uint8_t> bodies;
  /// The blocks [front, back) a thread has still to take, packed front | back << 32 (one
  /// cache line each): sweep_pairs' work sharing.
  struct alignas(kCacheLineBytes) BlockRange {
    std::atomic<std::uint64_t> bounds{0};
  };
  std::vector<BlockRange> ranges;
  /// sweep_pairs_once's bands of each colour a thread has still to take (as ranges; sized for
  /// the most colours, 2 (CellGrid::kMaxSubdivisions + 1)).
  std::vector<BlockRange> band_ranges;
  /// Per band of sweep_pairs_once, the number of the last sweep (sweeps_begun) that finished
  /// it; a band begins once the bands it waits for (SweepBands::waits_for) hold this sweep's.
  std::unique_ptr<std::atomic<std::uint64_t>[]> bands_finished;
  std::size_t bands_finished_size = 0;
  std::uint64_t sweeps_begun = 0;
  /// sweep_pairs_once's bands (sweep_bands), and from how many binned particles on they may
  /// hold several strips: kBandedFromParticles; tests set 0 and SIZE_MAX (never) in turn.
  SweepBands bands;
  std::size_t banded_from = kBandedFromParticles;
  /// The candidate compaction of the sweeps (available_compaction_lanes()): 0 for the widest
  /// of this build; tests set each one in turn.
  int compaction_lanes = 0;
  /// Whether a sweep that gathers 1 to 8 values per pair (v_j's components and fields) reads
  /// them from the records, four pairs at a time transposed in SIMD registers (AVX2 builds),
  /// instead of field by field: one cache line per neighbour instead of one per value, the
  /// same values either way; tests set each in turn.
  bool gather_from_records = true;
  std::size_t memory_bytes() const;
};

/// Candidates per step of the distance-and-compaction loops of this build, widest first: 8
/// (AVX-512), 4 (AVX2), and 1 (scalar, always). All of them keep the same pairs in the same
/// order with the same values.
std::span<const int> available_compaction_lanes();

/// The binned particles closer than sqrt(radius_sq) (at most the grid's radius) to `point`:
/// their indices in a.j, point - x_j in a.dx and the squared distances in a.r2, in the order of
/// CellGrid::for_each_candidate_row (the cell order), through the sweeps' candidate compaction
/// (`lanes`: one of available_compaction_lanes(), 0 for the widest), the arrays grown as
/// needed; returns how many. With `only` (built on this grid since its last build), those of its
/// role only, and the rows of cells without one are not searched. `radius_sq`: at most the square
/// of the radius the grid was configured with (its stencil reaches no farther).
std::size_t gather_near(const CellGrid& grid, const double* point, double radius_sq, SweepScratch::Arrays& a,
                        const RoleCountInCellOrder* only = nullptr, int lanes = 0);

/// Particles per block of sweep_pairs() and sweep_pairs_once() (their pair arrays stay within
/// the L2 cache).
inline constexpr std::size_t kPairBlockSize = 16;
/// Readable entries past the last pair of every per-pair array of a PairBlock (a SIMD
/// register of 4 doubles loaded or stored whole at any pair), at the least.
inline constexpr std::size_t kPairPadding = 4;

/// A block whose longest row has at most this many groups of four pairs runs that many on
/// every row (uniform_row_groups); in a block with a longer row every row runs its own. 32
/// pairs: more than a 2D row has (about 10 each pair once, 20 per particle), fewer than a 3D
/// row (about 37 and 74), where a mispredicted exit is a small part of a row and the lengths
/// spread wider (docs/benchmarks.md, "Rows of any length").
inline constexpr std::uint32_t kMostUniformRowGroups = 8;

/// The row_groups of a block of `rows` rows [offsets[r], offsets[r + 1]): ceil(pairs / 4) of
/// its longest row, or 0 (each row its own) if that is more than kMostUniformRowGroups.
inline std::uint32_t uniform_row_groups(const std::uint32_t* offsets, std::size_t rows) {
  std::uint32_t most = 0;
  for (std::size_t r = 0; r < rows; ++r) most = std::max(most, (offsets[r + 1] - offsets[r] + 3) / 4);
  return most <= kMostUniformRowGroups ? most : 0;
}

/// Readable entries past a block's last pair: the row sums load row_groups whole groups of
/// four from the start of any row, the last one too (or a row's own groups, with 0).
inline std::size_t pair_padding(std::uint32_t row_groups) {
  return std::max<std::size_t>(kPairPadding, 4 * std::size_t{row_groups});
}

/// Which neighbours a sweep gathers: all, or those j with labels[j] == wanted (labels: one
/// byte per particle, such as the roles ParticleSet::kind(), or the body of each wall particle).
struct SourceFilter {
  const std::uint8_t* labels = nullptr;
  std::uint8_t wanted = 0;
  bool active() const { return labels != nullptr; }
};

/// Calls on_block(block) for consecutive blocks of particles [first, last) (one kind's
/// range; each block within one multiple of kPairBlockSize and the next, so the first may be
/// shorter), in parallel over blocks: the blocks are split into omp_get_max_threads() shares
/// as an OpenMP static schedule splits a loop (with a full team, about the particles a static
/// loop over them gives each thread, whose rows then stay in its cache); each thread takes
/// its share's blocks from the front, then what is left of the other shares from their back
/// (a thread on a busy core is not waited for). The neighbours are the binned particles of
/// `grid` within `radius` (at most the radius the grid was configured with) that pass `source`
/// (all of them, whatever their kind, by default).
/// `kernel` fills W and F; with `relative_velocity`, dv is filled too; each field of
/// `gathered_fields` (one value per particle) is gathered per pair. With `rigid_body` (one
/// label per binned particle: 0, or its rigid body's), a particle with a nonzero label has no
/// neighbour of its own label: pairs within one rigid body, whose distance never changes, are
/// left out for terms whose pair value vanishes there (PairTerm::vanishes_within_rigid_bodies).
/// on_block must only write to the rows of its block's particles. An exception thrown by on_block is rethrown after the
/// sweep (the first one; blocks not yet begun then are skipped, so the rows are incomplete).
void sweep_pairs(const CellGrid& grid, const ParticleSet& particles, std::size_t first, std::size_t last, double radius,
                 const Kernel& kernel, bool relative_velocity, SweepScratch& scratch,
                 const std::function<void(const PairBlock&)>& on_block, SourceFilter source = {},
                 std::span<const double* const> gathered_fields = {}, const std::uint8_t* rigid_body = nullptr);

/// A block of sweep_pairs_once(): consecutive particles of the cell order, each with the pairs
/// it is the first of. Pairs [begin(b), end(b)) belong to particles[b] (its "row" b); per
/// pair k as in a PairBlock: j[k], x_ij in dx, r2, W and F, v_ij in dv when asked for, the
/// gathered fields at j (at_neighbours) and at i (at_rows: the row's value at each of its
/// pairs, so that a loop over all the block's pairs reads both unit-stride),
/// pair_padding(row_groups) readable entries past the last pair.
/// j's shares: shares_of(field)[k] starts at 0 for every pair; after the block's call the
/// sweep adds them, pair after pair, to j's record of sums, and after the sweep the records to
/// the fields (a passive particle's are dropped). A term writes i's own sums to the rows of the row
/// particles before first_passive only (owns_row). Valid only during the call it is passed to.
struct PairOnceBlock {
  int dimension = 2;
  std::size_t count = 0;
  const std::uint32_t* particles = nullptr;
  const std::uint32_t* offsets = nullptr;  ///< count + 1 entries, offsets[0] = 0
  std::uint32_t row_groups = 0;            ///< as PairBlock's
  const std::uint32_t* j = nullptr;
  std::array<const double*, 3> dx{};
  std::array<const double*, 3> dv{};  ///< null unless the sweep was asked for v_ij
  const double* r2 = nullptr;
  const double* W = nullptr;
  const double* F = nullptr;
  /// One value per pair free for a term during its call (i's per-pair weights).
  double* work = nullptr;
  /// Particles from here on (wall particles, then halos) are neighbours only: no term writes
  /// their rows, their shares are dropped.
  std::size_t first_passive = 0;
  /// Whether the term must drop j's shares at particles from first_passive on itself, because
  /// the sweep adds shares of one of its fields there (DBC: continuity adds to the wall
  /// particles' drho, delta-SPH adds to the fluid's only). add_symmetric and add_antisymmetric
  /// do so.
  bool drop_passive_shares = false;
  const double* const* sources = nullptr;  ///< the gathered fields (as PairBlock's)
  const double* const* gathered = nullptr;
  const double* const* at_i = nullptr;  ///< at_i[s][k] = sources[s][i] for pair k of row i
  std::size_t gathered_count = 0;
  double* const* share_targets = nullptr;  ///< the fields j's shares go to
  double* const* shares = nullptr;         ///< shares[s][k]: pair k's share of share_targets[s]
  std::size_t share_count = 0;
  /// The sums of vector fields several terms add to (null: none merged): add_antisymmetric
  /// adds its weights there, and the sweep the shares and row sums after the block's terms.
  MergedSums* merged = nullptr;
  std::uint32_t begin(std::size_t b) const { return offsets[b]; }
  std::uint32_t end(std::size_t b) const { return offsets[b + 1]; }
  /// Whether row b's particle is not passive (a term adds i's sums to its rows).
  bool owns_row(std::size_t b) const { return particles[b] < first_passive; }
  const double* at_neighbours(const double* field) const {
    return gathered_values(sources, gathered, gathered_count, field);
  }
  /// field[i] of each pair's row particle i, per pair (a gathered field).
  const double* at_rows(const double* field) const { return gathered_values(sources, at_i, gathered_count, field); }
  /// j's shares of `field`, one per pair (add to them for the block's pairs only); `field`
  /// must be one the sweep was given to share.
  double* shares_of(const double* field) const {
    for (std::size_t s = 0; s < share_count; ++s)
      if (share_targets[s] == field) return shares[s];
    throw std::logic_error(
        "PairOnceBlock::shares_of: a field the sweep does not share (see PairTerm::shared_fields())");
  }
};

/// The most shared fields of sweep_pairs_once (one record of up to 16 sums per particle, in
/// whole registers of four).
inline constexpr std::size_t kMaxSharedFields = 16;

/// sweep_pairs_once's bands of `grid`'s strips into `bands` (a strip: the cell-order
/// positions of one layer of cells along the last axis, y in 2D, z in 3D, whose pairs reach
/// into the next grid.reach() strips). With `banded_from` binned particles or more and more
/// than reach() x kSweepBands strips, a band is cut after its first strip that brings it to at
/// least reach() strips and ceil(binned / kSweepBands) particles (a last run of fewer than
/// reach() strips joins the band before it), in 2 colours: runs 2 apart share no particle.
/// Else each strip is a run, in reach() + 1 colours (runs reach() + 1 apart share no particle).
/// Fewer runs than colours: one colour each. Where there are fewer than kTiledBelowRuns runs
/// (each a strip), so that the bands of a colour are few and the threads wait for the last (3D),
/// each run is cut along the axis before the last (x in 2D, y in 3D) into `tiles` tiles of
/// whole cells, at least 2 reach() cells wide, as many as bring the bands to about
/// kSweepBands, of kLeastTileParticles particles or more on average, in twice the colours (odd
/// and even tiles apart: tiles 2 apart share no particle), and each band waits for the bands of earlier
/// colours that may share a particle with it (waits_for). So bands of one colour share no
/// particle. Depends on the grid alone, never on the thread count.
void sweep_bands(const CellGrid& grid, SweepBands& bands, std::size_t banded_from = kBandedFromParticles);

/// Every pair of binned particles closer than `radius` once, except pairs of two particles
/// from first_passive on (passive: wall particles the terms do not act on, halos): with i the one of the two that comes
/// first in the grid's cell order, found in the half of i's stencil after it (the rest of its row of cells, the rows
/// after it), in the bands of sweep_bands: one colour after the other, each band by one
/// thread (tiled: once the bands of earlier colours it may share a particle with are done, so
/// no thread waits for a whole colour), block after block in the cell order (so that in a band of several strips the
/// records a strip's pairs read and add to are still in cache for the next strips, which read
/// most of them again). Thread t first takes the bands that start in its share [n t / T, n (t +
/// 1) / T) of the n binned particles' cell order, then those the others have not begun, from
/// the back. So two blocks that run at the same time
/// never share a particle (as i or as j), and every particle sees the blocks that hold it in
/// one order whatever the thread count: on_block may add to the rows of i and of j. `radius`:
/// at most the one the grid was configured with (its stencil reaches no farther), as for
/// sweep_pairs. With `relative_velocity`, dv is filled; each of `gathered_fields` is gathered
/// per pair (as by sweep_pairs); each of `shared_fields` (at most kMaxSharedFields) gets a
/// share array per block, added to it at j after the sweep (PairOnceBlock), in its rows [0,
/// share_rows[f]) (share_rows: one entry per shared field, each at most first_passive; empty:
/// first_passive for all). With `rigid_body`, pairs of two particles of one rigid body are left
/// out too (as by sweep_pairs). The vector fields whose first component is one of
/// `merged_fields` (shared fields several terms add to) are summed by MergedSums.
/// An exception thrown by on_block is rethrown after the sweep, as by sweep_pairs (the shared
/// fields then hold part of the shares; the scratch serves the next sweep).
void sweep_pairs_once(const CellGrid& grid, const ParticleSet& particles, double radius, std::size_t first_passive,
                      const Kernel& kernel, bool relative_velocity, SweepScratch& scratch,
                      const std::function<void(const PairOnceBlock&)>& on_block,
                      std::span<const double* const> gathered_fields = {}, std::span<double* const> shared_fields = {},
                      std::span<const std::size_t> share_rows = {}, const std::uint8_t* rigid_body = nullptr,
                      std::span<double* const> merged_fields = {});

}  // namespace sphlab
