#include "sphlab/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sphlab/dimension.hpp"
#include "sphlab/interfaces.hpp"

namespace sphlab {

void CellGrid::configure(int dimension, const std::array<double, 3>& lo, const std::array<double, 3>& hi, double radius,
                         int subdivisions) {
  if (!(radius > 0) || subdivisions < 1) throw std::logic_error("CellGrid: radius and subdivisions must be positive");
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
  if (total > (std::size_t{1} << 31)) throw std::logic_error("CellGrid: too many cells");
  cell_start_.assign(total + 1, 0);
}

int CellGrid::cell_coordinate(int axis, double position) const {
  const double c = std::floor((position - lo_[axis]) / cell_size_);
  if (!(c >= 0)) return 0;  // also catches NaN
  return c >= cells_[axis] ? cells_[axis] - 1 : static_cast<int>(c);
}

namespace {

/// Resizes with a sixteenth of slack when it must grow (the binned count varies with the
/// ghosts), instead of the library's doubling.
template <class T>
void resize_with_slack(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 16);
  v.resize(n);
}

}  // namespace

void CellGrid::build(const ParticleSet& particles, std::size_t count, const double* order_keys) {
  const auto x = particles.vector_field(ParticleSet::position_names());
  resize_with_slack(cell_of_, count);
  resize_with_slack(sorted_, count);
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  const auto n = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    std::size_t cell = 0;
    for (int d = dimension_ - 1; d >= 0; --d) cell = cell * cells_[d] + cell_coordinate(d, x[d][i]);
    cell_of_[i] = static_cast<std::uint32_t>(cell);
  }
  for (std::size_t i = 0; i < count; ++i) ++cell_start_[cell_of_[i] + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  // Stable counting sort: the fill position of each cell (kept in cell_start_[c], which then
  // ends at the cell's end) advances in particle order; a shift by one restores the starts.
  resize_with_slack(rank_, count);
  for (std::size_t i = 0; i < count; ++i) {
    rank_[i] = cell_start_[cell_of_[i]]++;
    sorted_[rank_[i]] = static_cast<std::uint32_t>(i);
  }
  for (std::size_t c = cell_start_.size() - 1; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
  if (order_keys != nullptr) {  // a few particles per cell: insertion sort, stable
    const auto cells = static_cast<std::ptrdiff_t>(cell_start_.size() - 1);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t c = 0; c < cells; ++c) {
      const std::uint32_t begin = cell_start_[c], end = cell_start_[c + 1];
      for (std::uint32_t k = begin + 1; k < end; ++k) {
        const std::uint32_t moving = sorted_[k];
        std::uint32_t m = k;
        for (; m > begin && order_keys[sorted_[m - 1]] > order_keys[moving]; --m) sorted_[m] = sorted_[m - 1];
        sorted_[m] = moving;
      }
      for (std::uint32_t k = begin; k < end; ++k) rank_[sorted_[k]] = k;
    }
  }
  for (int d = 0; d < dimension_; ++d) {
    resize_with_slack(sorted_x_[d], count);
    double* out = sorted_x_[d].data();
    const double* in = x[d];
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) out[k] = in[sorted_[k]];
  }
}

std::size_t CellGrid::memory_bytes() const {
  std::size_t bytes = (cell_of_.capacity() + cell_start_.capacity() + sorted_.capacity() + rank_.capacity()) * 4;
  for (const auto& s : sorted_x_) bytes += s.capacity() * sizeof(double);
  return bytes;
}

std::size_t SweepScratch::memory_bytes() const {
  std::size_t bytes = 0;
  for (const auto& a : per_thread) {
    bytes += (a.offsets.capacity() + a.j.capacity() + a.kept.capacity()) * 4 +
             (a.candidate_r2.capacity() + a.r2.capacity() + a.W.capacity() + a.F.capacity() + a.work.capacity()) * 8;
    for (const auto& d : a.dx) bytes += d.capacity() * 8;
    for (const auto& d : a.dv) bytes += d.capacity() * 8;
    for (const auto& g : a.gathered) bytes += g.capacity() * 8;
  }
  return bytes;
}

namespace {

void grow(SweepScratch::Arrays& a, int dimension, std::size_t needed) {
  const std::size_t size = std::max(needed, 2 * a.j.size());
  a.j.resize(size);
  a.kept.resize(size);
  for (int d = 0; d < dimension; ++d) a.dx[d].resize(size);  // dv and the gathered fields: sized by the sweep
  a.r2.resize(size);
  a.W.resize(size);
  a.F.resize(size);
}

/// Gathers the neighbours of particles [first, last) into `a`; returns the pair count. When
/// Filtered, only neighbours j with labels[j] == wanted are kept.
template <int D, bool Filtered>
std::size_t gather_block(const CellGrid& grid, const std::array<const double*, 3>& x, std::size_t first,
                         std::size_t last, double radius_sq, SweepScratch::Arrays& a, const std::uint8_t* labels,
                         std::uint8_t wanted) {
  const auto& start = grid.cell_start();
  const std::uint32_t* sorted = grid.sorted().data();
  const double* xs[3] = {grid.sorted_position(0), grid.sorted_position(1), D == 3 ? grid.sorted_position(2) : nullptr};
  const int nx = grid.cells(0), ny = grid.cells(1), nz = grid.cells(2), reach = grid.reach();
  a.offsets.resize(last - first + 1);
  a.offsets[0] = 0;
  std::size_t n = 0;
  for (std::size_t i = first; i < last; ++i) {
    const std::uint32_t cell = grid.cell_of(i);
    const int cx = static_cast<int>(cell % nx), cy = static_cast<int>(cell / nx % ny),
              cz = static_cast<int>(cell / nx / ny);
    const int x_lo = std::max(cx - reach, 0), x_hi = std::min(cx + reach, nx - 1);
    double xi[3];
    for (int d = 0; d < D; ++d) xi[d] = x[d][i];
    const std::uint32_t self = grid.rank_of(i);
    const std::size_t row_first = n;
    for (int z = (D == 3 ? std::max(cz - reach, 0) : 0); z <= (D == 3 ? std::min(cz + reach, nz - 1) : 0); ++z)
      for (int y = std::max(cy - reach, 0); y <= std::min(cy + reach, ny - 1); ++y) {
        const std::size_t row = (static_cast<std::size_t>(z) * ny + y) * nx;
        const std::uint32_t k_begin = start[row + x_lo], k_end = start[row + x_hi + 1];
        const std::uint32_t length = k_end - k_begin;
        if (n + length > a.j.size()) grow(a, D, n + length);
        if (length > a.candidate_r2.size()) a.candidate_r2.resize(2 * length);
        // Distances of the row's candidates (contiguous: vectorises), then branch-free
        // compaction of the in-support ones (every candidate is written, only those kept).
        double* r2_row = a.candidate_r2.data();
        for (std::uint32_t m = 0; m < length; ++m) {
          double r2 = 0;
          for (int d = 0; d < D; ++d) {
            const double dx = xi[d] - xs[d][k_begin + m];
            r2 += dx * dx;
          }
          r2_row[m] = r2;
        }
        std::uint32_t* kept = a.kept.data();
        double* out_r2 = a.r2.data();
        for (std::uint32_t m = 0; m < length; ++m) {
          kept[n] = k_begin + m;
          out_r2[n] = r2_row[m];
          bool keep = (r2_row[m] < radius_sq) & (k_begin + m != self);
          if constexpr (Filtered) keep &= labels[sorted[k_begin + m]] == wanted;
          n += keep;
        }
      }
    for (std::size_t p = row_first; p < n; ++p) {
      const std::uint32_t k = a.kept[p];
      a.j[p] = sorted[k];
      for (int d = 0; d < D; ++d) a.dx[d][p] = xi[d] - xs[d][k];
    }
    a.offsets[i - first + 1] = static_cast<std::uint32_t>(n);
  }
  return n;
}

/// The pass of gather_values over the block's pairs, with the number of fields (and whether
/// v_ij is wanted) fixed at compile time, so that every pointer stays in a register.
template <int D, bool RelativeVelocity, std::size_t Count>
void gather_pass(const PairBlock& block, const std::array<const double*, 3>& v, double* const* dv,
                 const double* const* fields, double* const* out) {
  const double* source[Count + 1];
  double* target[Count + 1];
  for (std::size_t s = 0; s < Count; ++s) {
    source[s] = fields[s];
    target[s] = out[s];
  }
  const std::uint32_t* j = block.j;
  for (std::size_t i = block.first; i < block.last; ++i) {
    double vi[3] = {};
    if constexpr (RelativeVelocity)
      for (int d = 0; d < D; ++d) vi[d] = v[d][i];
    for (std::uint32_t k = block.begin(i); k < block.end(i); ++k) {
      const std::uint32_t jk = j[k];
      if constexpr (RelativeVelocity)
        for (int d = 0; d < D; ++d) dv[d][k] = vi[d] - v[d][jk];
      for (std::size_t s = 0; s < Count; ++s) target[s][k] = source[s][jk];
    }
  }
}

template <int D, bool RelativeVelocity, std::size_t... Counts>
void dispatch_gather_pass(std::size_t count, std::index_sequence<Counts...>, const PairBlock& block,
                          const std::array<const double*, 3>& v, double* const* dv, const double* const* fields,
                          double* const* out) {
  // sweep_pairs checked count <= kMaxGatheredFields before its parallel region.
  (void)((count == Counts ? (gather_pass<D, RelativeVelocity, Counts>(block, v, dv, fields, out), true) : false) ||
         ...);
}

/// Per pair k of the block: out[s][k] = fields[s][j[k]], and with `relative_velocity` dv[d][k] =
/// v_i - v_j; one pass over j for all of them (their loads independent of each other).
template <int D>
void gather_values(const std::array<const double*, 3>& v, bool relative_velocity, std::span<const double* const> fields,
                   const PairBlock& block, std::vector<std::vector<double>>& out, std::vector<double*>& values,
                   std::array<std::vector<double>, 3>& dv_out) {
  const std::size_t pairs = block.end(block.last - 1);
  values.resize(fields.size());
  for (std::size_t s = 0; s < fields.size(); ++s) {
    if (out[s].size() < pairs) out[s].resize(std::max(pairs, 2 * out[s].size()));
    values[s] = out[s].data();
  }
  double* dv[3] = {};
  if (relative_velocity)
    for (int d = 0; d < D; ++d) {
      if (dv_out[d].size() < pairs) dv_out[d].resize(std::max(pairs, 2 * dv_out[d].size()));
      dv[d] = dv_out[d].data();
    }
  constexpr auto counts = std::make_index_sequence<kMaxGatheredFields + 1>{};
  if (relative_velocity)
    dispatch_gather_pass<D, true>(fields.size(), counts, block, v, dv, fields.data(), values.data());
  else
    dispatch_gather_pass<D, false>(fields.size(), counts, block, v, dv, fields.data(), values.data());
}

}  // namespace

void sweep_pairs(const CellGrid& grid, const ParticleSet& particles, std::size_t first_particle,
                 std::size_t last_particle, double radius, const Kernel& kernel, bool relative_velocity,
                 SweepScratch& scratch, const std::function<void(const PairBlock&)>& on_block, SourceFilter source,
                 std::span<const double* const> gathered_fields) {
  if (gathered_fields.size() > kMaxGatheredFields)
    throw std::logic_error("sweep_pairs: more gathered fields than kMaxGatheredFields");
  const auto x = particles.vector_field(ParticleSet::position_names());
  std::array<const double*, 3> v{};
  if (relative_velocity) v = particles.vector_field(ParticleSet::velocity_names());
  const double radius_sq = radius * radius;
  const int D = particles.dimension();
  scratch.per_thread.resize(static_cast<std::size_t>(omp_get_max_threads()));
  const std::size_t count = last_particle - first_particle;
  const auto blocks = static_cast<std::ptrdiff_t>((count + kPairBlockSize - 1) / kPairBlockSize);
#pragma omp parallel
  {
    SweepScratch::Arrays& a = scratch.per_thread[static_cast<std::size_t>(omp_get_thread_num())];
    a.gathered.resize(std::max(a.gathered.size(), gathered_fields.size()));
#pragma omp for schedule(dynamic, 2)
    for (std::ptrdiff_t b = 0; b < blocks; ++b) {
      const std::size_t first = first_particle + static_cast<std::size_t>(b) * kPairBlockSize;
      const std::size_t last = std::min(last_particle, first + kPairBlockSize);
      const std::uint8_t* labels = source.labels;
      const std::uint8_t wanted = source.wanted;
      const std::size_t pairs =
          !source.active() ? (D == 2 ? gather_block<2, false>(grid, x, first, last, radius_sq, a, labels, wanted)
                                     : gather_block<3, false>(grid, x, first, last, radius_sq, a, labels, wanted))
                           : (D == 2 ? gather_block<2, true>(grid, x, first, last, radius_sq, a, labels, wanted)
                                     : gather_block<3, true>(grid, x, first, last, radius_sq, a, labels, wanted));
      kernel.evaluate(a.r2.data(), a.W.data(), a.F.data(), pairs);
      if (a.work.size() < pairs) a.work.resize(std::max(pairs, 2 * a.work.size()));
      PairBlock block;
      block.dimension = D;
      block.first = first;
      block.last = last;
      block.offsets = a.offsets.data();
      block.j = a.j.data();
      if (D == 2)
        gather_values<2>(v, relative_velocity, gathered_fields, block, a.gathered, a.gathered_pointers, a.dv);
      else
        gather_values<3>(v, relative_velocity, gathered_fields, block, a.gathered, a.gathered_pointers, a.dv);
      for (int d = 0; d < D; ++d) {
        block.dx[d] = a.dx[d].data();
        if (relative_velocity) block.dv[d] = a.dv[d].data();
      }
      block.r2 = a.r2.data();
      block.W = a.W.data();
      block.F = a.F.data();
      block.work = a.work.data();
      block.sources = gathered_fields.data();
      block.gathered = a.gathered_pointers.data();
      block.gathered_count = gathered_fields.size();
      on_block(block);
    }
  }
}

}  // namespace sphlab
