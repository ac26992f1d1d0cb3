#pragma once
// Domain decomposition over the ranks of a Communicator (issue 15): slabs of whole cell
// columns of the neighbour grid, one per rank, with moving cuts, along the grid's longest axis
// across gravity (free-surface flows spread sideways; without gravity, the longest axis).
//
// - Ownership: a rank owns the persistent particles (fluid and wall) whose cell column lies in
//   its slab [cuts[r], cuts[r+1]). Between steps redistribute() hands particles that left the
//   slab to their owner, and moves the cuts when the load (fluid particles plus half the wall
//   particles per rank) is out of
//   balance by more than the threshold: the cuts are then the quantiles of the global
//   per-column histogram, every slab at least min_columns() wide.
// - Halos: append_halos() sends each neighbouring rank every particle this rank holds
//   (persistent ones and the ghosts and periodic images built from them) within band() columns
//   of that rank's slab. band() is the search reach plus one column, for the particles that
//   drift out of their slab during a step. update_halo_fields() resends the fields a sweep
//   stage wrote.
// - Results: with the neighbour order keyed by particle id (ParticleSet::order_keys()), every
//   particle sees the same neighbours in the same order as in one process, so the particles'
//   trajectories are bit-identical for any rank count; global sums (energy, forces) differ
//   by rounding only.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sphlab/communicator.hpp"
#include "sphlab/neighbours.hpp"
#include "sphlab/periodic_halo.hpp"

namespace sphlab {

class SlabDecomposition : public HaloProvider {
 public:
  /// `grid` must be configured (the global grid, the same on every rank). Throws InputError
  /// when the grid has too few columns for the ranks.
  SlabDecomposition(const CellGrid& grid, const std::array<double, 3>& gravity, const Communicator& communicator,
                    double rebalance_threshold = 1.1);

  void migrate(ParticleSet& particles) override { (void)particles; }  // between steps: redistribute()
  void redistribute(ParticleSet& particles) override;
  void append_halos(ParticleSet& particles) override;
  void update_halo_fields(ParticleSet& particles, const std::vector<std::string>& fields) override;

  /// Keeps only the particles this rank owns (after every rank placed all of them).
  void keep_own(ParticleSet& particles);

  /// Whether `point` lies in this rank's slab (where its halos cover the point's support).
  bool owns(const double* point) const { return owner_of(column_of(point[axis_])) == communicator_.rank(); }

  int axis() const { return axis_; }
  int band() const { return band_; }
  int min_columns() const { return 2 * band_ + 1; }
  const std::vector<int>& cuts() const { return cuts_; }
  void set_cuts(const std::vector<int>& cuts) { cuts_ = cuts; }
  /// Whether `cuts` are slabs of this grid: one per rank, from column 0 to columns(), each at
  /// least min_columns() wide (a checkpoint's, written on a grid of other cells, are not).
  bool fits(const std::vector<int>& cuts) const;
  int columns() const { return columns_; }

  struct Statistics {
    double imbalance = 1;            ///< largest rank's load over the mean, now
    double largest_imbalance = 1;    ///< the largest seen at a redistribution
    std::size_t rebalances = 0;      ///< times the cuts moved
    std::size_t halo_particles = 0;  ///< received by this rank at the last append_halos()
    std::size_t migrated = 0;        ///< persistent particles sent away, in all
    double halo_bytes = 0;           ///< bytes this rank sent for halos (and their updates), in all
    std::size_t halo_builds = 0;     ///< append_halos() calls
  };
  const Statistics& statistics() const { return statistics_; }

 private:
  int column_of(double position) const { return grid_.cell_coordinate(axis_, position); }
  int owner_of(int column) const;
  /// Global persistent-particle counts per column.
  std::vector<double> column_histogram(const ParticleSet& particles) const;
  /// Cuts at the quantiles of `histogram`, every slab at least min_columns() wide.
  std::vector<int> balanced_cuts(const std::vector<double>& histogram) const;
  double imbalance(const std::vector<double>& histogram, const std::vector<int>& cuts) const;

  const CellGrid& grid_;
  const Communicator& communicator_;
  double rebalance_threshold_;
  /// The load of a wall particle relative to a fluid particle's (it sweeps for its density
  /// only). Measured on the 3D dam break with a box, 2 ranks (s per step): weight 1: 0.313,
  /// 0.5: 0.239, 0.25: 0.257, 0: 0.312.
  double wall_weight_ = 0.5;
  int axis_ = 0;
  int columns_ = 1;
  int band_ = 1;
  std::vector<int> cuts_;
  std::vector<std::string> fields_;               ///< the fields packed, in order (every field, sorted by name)
  std::vector<std::vector<std::uint32_t>> sent_;  ///< per rank, the local particles sent as halos
  std::vector<std::size_t> received_first_, received_count_;  ///< per rank, its halos here
  std::vector<double> keys_;
  std::vector<std::vector<std::uint32_t>> by_owner_;  ///< scratch of redistribute(): per owner rank, its particles
  Statistics statistics_;
};

}  // namespace sphlab
