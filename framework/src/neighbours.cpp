#include "sphlab/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sphlab/dimension.hpp"

namespace sphlab {

void CellGrid::configure(int dimension, const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                         double cell_size) {
  if (!(cell_size > 0)) throw std::logic_error("CellGrid: cell size must be positive");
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

void CellGrid::build(const ParticleSet& particles, std::size_t count) {
  const auto x = particles.vector_field(ParticleSet::position_names());
  cell_of_.resize(count);
  sorted_.resize(count);
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  for (std::size_t i = 0; i < count; ++i) {
    std::size_t cell = 0;
    for (int d = dimension_ - 1; d >= 0; --d) cell = cell * cells_[d] + cell_coordinate(d, x[d][i]);
    cell_of_[i] = static_cast<std::uint32_t>(cell);
    ++cell_start_[cell + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  // Stable counting sort: the fill position of each cell advances in particle order.
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < count; ++i) sorted_[cursor_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

namespace {

template <int D, bool kFill>
std::uint32_t scan_neighbours(const CellGrid& grid, const std::array<const double*, 3>& x, std::size_t i,
                              double radius_sq, std::uint32_t* out) {
  double xi[3] = {x[0][i], x[1][i], D == 3 ? x[2][i] : 0.0};
  std::uint32_t n = 0;
  grid.for_each_candidate(xi, [&](std::uint32_t j) {
    if (j == i) return;
    double r2 = 0;
    for (int d = 0; d < D; ++d) {
      const double dx = xi[d] - x[d][j];
      r2 += dx * dx;
    }
    if (r2 < radius_sq) {
      if constexpr (kFill) out[n] = j;
      ++n;
    }
  });
  return n;
}

}  // namespace

void build_neighbour_list(const CellGrid& grid, const ParticleSet& particles, std::size_t owner_count, double radius,
                          NeighbourList& list) {
  const auto x = particles.vector_field(ParticleSet::position_names());
  const double radius_sq = radius * radius;
  list.offsets.resize(owner_count + 1);
  list.offsets[0] = 0;
  with_dimension(particles.dimension(), [&](auto dim) {
    constexpr int D = decltype(dim)::value;
    const auto n = static_cast<std::ptrdiff_t>(owner_count);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      list.offsets[i + 1] = scan_neighbours<D, false>(grid, x, static_cast<std::size_t>(i), radius_sq, nullptr);
    for (std::size_t i = 0; i < owner_count; ++i) list.offsets[i + 1] += list.offsets[i];
    list.index.resize(list.offsets[owner_count]);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      scan_neighbours<D, true>(grid, x, static_cast<std::size_t>(i), radius_sq, list.index.data() + list.offsets[i]);
  });
  list.W.resize(list.index.size());
  list.F.resize(list.index.size());
}

}  // namespace sphlab
