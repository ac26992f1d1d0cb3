#pragma once
// Cell-linked neighbour search, O(N): uniform cells of the kernel support radius, particles
// counting-sorted by cell (stable, so neighbour order never depends on the thread count).
#include <array>
#include <cstdint>
#include <vector>

#include "sphlab/particles.hpp"

namespace sphlab {

class CellGrid {
 public:
  /// A grid covering [lo, hi] with cells of at least `cell_size`; particles outside are
  /// clamped into the border cells (which keeps every in-range pair within one cell step).
  void configure(int dimension, const std::array<double, 3>& lo, const std::array<double, 3>& hi, double cell_size);
  /// Bins particles [0, count) of `particles` by cell.
  void build(const ParticleSet& particles, std::size_t count);

  /// Cell coordinate of a position along one axis (clamped).
  int cell_coordinate(int axis, double position) const;

  /// Calls f(j) for every binned particle in the 3^D cells around `point` (candidates only;
  /// the caller tests the distance). Cold path: for observers and tests.
  template <class F>
  void for_each_candidate(const double* point, F&& f) const {
    std::array<int, 3> c{0, 0, 0};
    for (int d = 0; d < dimension_; ++d) c[d] = cell_coordinate(d, point[d]);
    const int z_span = dimension_ == 3 ? 1 : 0;
    for (int dz = -z_span; dz <= z_span; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
          if (cx < 0 || cy < 0 || cz < 0 || cx >= cells_[0] || cy >= cells_[1] || cz >= cells_[2]) continue;
          const std::size_t cell = (static_cast<std::size_t>(cz) * cells_[1] + cy) * cells_[0] + cx;
          for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) f(sorted_[k]);
        }
  }

 private:
  int dimension_ = 2;
  std::array<double, 3> lo_{0, 0, 0};
  std::array<int, 3> cells_{1, 1, 1};
  double cell_size_ = 1.0;
  std::vector<std::uint32_t> cell_of_;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint32_t> cursor_;  // counting-sort fill positions
};

/// In-range neighbours of particles [0, owner_count) in compressed rows, with the kernel
/// values filled in by the kernel plugin: W[k] = W(r_ij, h), F[k] = (dW/dr)/r so that
/// grad_i W_ij = F[k] * (x_i - x_j). A particle is not its own neighbour.
struct NeighbourList {
  std::vector<std::uint32_t> offsets;  ///< size owner_count + 1
  std::vector<std::uint32_t> index;    ///< neighbour j of pair k
  std::vector<double> W;
  std::vector<double> F;
  std::size_t owner_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t pair_count() const { return index.size(); }
};

/// Fills `list` with all j in [0, grid-binned count) with |x_i - x_j| < radius, i != j, for
/// i in [0, owner_count). Rows keep the grid's order. W and F are sized but not filled.
void build_neighbour_list(const CellGrid& grid, const ParticleSet& particles, std::size_t owner_count, double radius,
                          NeighbourList& list);

}  // namespace sphlab
